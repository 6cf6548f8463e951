uint8 OPEN=0
uint8 CLOSING=1
uint8 CLOSED=2
Header header
uint8 state              # OPEN, CLOSING or CLOSED
bool holding             # true once a grasp succeeded and the target rides with the gripper
float64 position_error   # |r_G - r_T| [m]
float64 velocity_error   # |v_G - v_T| [m/s]
