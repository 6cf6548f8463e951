# Parameters of a gripper-closure trajectory (thesis ch. 6.1-6.3).
# circle about a vertical axis through the target, constant rate
string CLASS_HORIZONTAL=horizontal
# circle about a horizontal axis through the target, xi(t) from ODE 6.12
string CLASS_VERTICAL=vertical

string closure_class   # CLASS_HORIZONTAL or CLASS_VERTICAL
float64 zeta           # zeta_g: azimuth of the rotating frame at t_g [rad]
float64 xi             # xi_g: zenith angle of the CoM seen from the target at t_g [rad]
float64 xi_rate        # vertical only: xi_dot at t_g [rad/s]
float64 duration       # T_g: closure duration [s]
int8 direction         # horizontal only: sign of Omega_zeta, +1 counter-clockwise seen from above, -1 clockwise
