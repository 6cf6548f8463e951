# Thesis section 7.4, second set of states: hover (-1, 4, 3) yaw 0 -> hover (3, -4, 3) yaw pi/2,
# target fixed at (0, 0, 0.478). Guess: the thesis' non-hovering horizontal guess (xi = pi - beta - 0.3).
initial: {position: [-1, 4, 3], yaw: 0}
final:   {position: [3, -4, 3], yaw: 1.5708}
target:  {position: [0, 0, 0.478], velocity: [0, 0, 0]}
closure_class: auto
mode: global
guess: {closure_class: horizontal, zeta: 1.5708, xi: 0.4854, xi_rate: 0, duration: 0.1, direction: 1}
