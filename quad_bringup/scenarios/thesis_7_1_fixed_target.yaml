# Thesis section 7.1: hover (0, 4, 3) -> hover (0, -4, 3), yaw -3 pi/4 (the gripper faces the target),
# target fixed at (0, 0, 0.478). Guess: the hovering closure of the thesis (zeta = pi/2, xi = pi - beta).
initial: {position: [0, 4, 3], yaw: -2.35619}
final:   {position: [0, -4, 3], yaw: -2.35619}
target:  {position: [0, 0, 0.478], velocity: [0, 0, 0]}
closure_class: auto
mode: global
guess: {closure_class: horizontal, zeta: 1.5708, xi: 0.7854, xi_rate: 0, duration: 0.1, direction: 1}
