# The default demo's target speeds up from 1 to 1.3 m/s 1.5 s before the grasp the first plan makes (t_g = 3.44 s after the
# maneuver's start at 2 s, so at sim time 5.44 s): nobody tells the planner. Flown with re-planning on,
# the grasp holds; with replan:=false it misses (the pipeline rostests check both).
initial: {position: [0, 4, 3], yaw: -2.35619}
final:   {position: [0, -4, 3], yaw: -2.35619}
start_time: 2.0
target:
  position: [0, -5.0, 0.478]
  velocity: [0, 1, 0]
  meeting: free
  motion:
    - {at: 3.94, velocity: [0, 1.3, 0], ramp: 0.2}
closure_class: auto
mode: global
guess: {closure_class: horizontal, zeta: 1.5708, xi: 0.7854, xi_rate: 0, duration: 0.1, direction: 1}
