# Default demo: the maneuver of thesis section 7.2 (hover at (0, 4, 3) -> hover at (0, -4, 3)) to grasp a
# target that moves on its own at 1 m/s along y. Nobody synchronises it with the planner: the mission plans
# from its motion-capture estimate (/target/estimate), choosing where and when to meet it (meeting: free),
# and re-plans while the approach is flown. The maneuver starts at sim time 2 s.
initial: {position: [0, 4, 3], yaw: -2.35619}
final:   {position: [0, -4, 3], yaw: -2.35619}
start_time: 2.0            # [s] sim time of the maneuver's start (the target's motion is from t = 0)
target:
  position: [0, -5.0, 0.478]  # at sim time 0 [m]: it passes y = 0 at t = 5 s
  velocity: [0, 1, 0]         # [m/s]
  meeting: free
closure_class: auto        # auto | horizontal | vertical
mode: global               # global | local | fixed
guess: {closure_class: horizontal, zeta: 1.5708, xi: 0.7854, xi_rate: 0, duration: 0.1, direction: 1}
