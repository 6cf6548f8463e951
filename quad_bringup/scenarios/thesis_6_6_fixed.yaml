# Thesis section 6.6's example (the thesis withholds its numbers): hover at (0, -10, 2) to the zeta_g = 0
# horizontal closure (xi_g = 0.4, T_g = 0.2 s) of a target at the origin, then hover at (0, 10, 2). A planner
# example, not a demo: the thesis' transfer space has no feasible approach at any duration, so plan it with
# extra control points, e.g. `rosrun quad_grasp_planner plan_grasp thesis_6_6_fixed --margin 1 --extra 12`
# (README, "Optimality"). The target sits on the floor (z = 0).
initial: {position: [0, -10, 2], yaw: 0}
final:   {position: [0, 10, 2], yaw: 0}
target:  {position: [0, 0, 0], velocity: [0, 0, 0]}
mode: fixed
guess: {closure_class: horizontal, zeta: 0, xi: 0.4, xi_rate: 0, duration: 0.2, direction: 1}
