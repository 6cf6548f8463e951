# A compound grasp trajectory: approach transfer, gripper closure, departure transfer (thesis ch. 6).
Header header            # frame_id world; stamp = time of t=0 (zero: start on receipt)
float64 sample_period    # spacing of points [s]
float64 grasp_time       # t_g: start of the closure, from t=0 [s]
float64 grasp_duration   # T_g [s]
float64 duration         # T_i + T_g + T_f [s]
TrajectoryPoint[] points
