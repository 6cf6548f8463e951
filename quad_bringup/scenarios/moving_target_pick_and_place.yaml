# A pick of a target that moves on its own and turns (moving_target_turns: by 20 degrees at t = 3.94 s,
# nobody tells the planner), re-planned in flight, then a place of it at a fixed point: a sequence whose
# pick leg re-plans as a single pick does. The place is planned, once, from where the pick was planned to end.
grasps:
  - action: pick
    initial: {position: [0, 4, 3], yaw: -2.35619}
    final:   {position: [0, -4, 3], yaw: -2.35619}
    start_time: 2.0
    target:
      position: [0, -5.0, 0.478]
      velocity: [0, 1, 0]
      meeting: free
      motion:
        - {at: 3.94, velocity: [0.34202, 0.93969, 0], ramp: 0.2}
  - action: place
    final:   {position: [0, 4, 3], yaw: -2.35619}
    target:  {position: [2, 0, 0.478], velocity: [0, 0, 0]}
