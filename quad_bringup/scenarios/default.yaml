# Default demo: thesis section 7.2, a target moving at 1 m/s along y, first set of states.
initial: {position: [0, 4, 3], yaw: -2.35619}
final:   {position: [0, -4, 3], yaw: -2.35619}
target:  {position: [0, 0, 0.478], velocity: [0, 1, 0]}
closure_class: auto        # auto | horizontal | vertical
mode: global               # global | local | fixed
guess: {closure_class: horizontal, zeta: 1.5708, xi: 0.7854, xi_rate: 0, duration: 0.1, direction: 1}
