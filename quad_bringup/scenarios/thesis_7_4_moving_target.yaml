# Thesis section 7.4 with the target moving at 1 m/s along y (thesis figures 7.7 and 7.8).
initial: {position: [-1, 4, 3], yaw: 0}
final:   {position: [3, -4, 3], yaw: 1.5708}
target:  {position: [0, 0, 0.478], velocity: [0, 1, 0]}
closure_class: auto
mode: global
guess: {closure_class: horizontal, zeta: 1.5708, xi: 0.4854, xi_rate: 0, duration: 0.1, direction: 1}
