# One flown grasp of a mission (quad_bringup mission node), measured on ground truth.
Header header
uint32 grasp                   # 1-based index in the scenario
uint32 grasps                  # how many the scenario has
bool place                     # a place (open at the meeting point) rather than a pick
bool success                   # planned and flown, and held (pick) or released (place)
bool holding                   # gripper holding after the closure
float64 max_closure_error      # max |r_G - r_T| during the planned closure [m]
float64 rms_tracking_error     # RMS |r_B - r_planned| over the maneuver [m]
float64 final_hover_error      # |r_B - r_final| after settling [m]
float64 saturated_time         # time the commanded rotor forces sat at a limit during the maneuver [s]
float64 total_time             # planned maneuver duration [s]
float64 planning_time          # [s]
string message
