# Thesis section 7.5: two pick-and-place operations in sequence, four compound trajectories. Each
# entry after the first starts where the previous plan ends. `action: place` opens the gripper at the
# meeting point instead of closing it (the place point moves with its carrier's velocity).
grasps:
  - action: pick
    initial: {position: [0, 4, 3], yaw: -2.35619}
    final:   {position: [2, 0, 3], yaw: -2.35619}
    target:  {position: [0, 1.5, 0.478], velocity: [0, 0.5, 0]}
  - action: place
    final:   {position: [0, -4, 3], yaw: -2.35619}
    target:  {position: [2, -2, 0.478], velocity: [0, 0, 0]}
  - action: pick
    final:   {position: [-2, 0, 3], yaw: -2.35619}
    target:  {position: [0, -1.5, 0.478], velocity: [0, -0.5, 0]}
  - action: place
    final:   {position: [0, 4, 3], yaw: -2.35619}
    target:  {position: [-2, 2, 0.478], velocity: [0, 0, 0]}
