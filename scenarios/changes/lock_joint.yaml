# The paper's locked shoulder: r_shoulder_z stuck at 0 degrees, then freed.
# Part of the benchmark of changes (sweeps/changes.yaml): the change at step 300 of 1000, the
# repair at step 700, the probe every 50 steps; `learning: false` is the frozen baseline.
name: lock_joint
seed: 1
steps: 1000
checkpoint_every: 50
workspace: table
experience_capacity: 0
bootstrap: {gaze_iterations: 1000, arm_iterations: 1000, eye_hand_iterations: 1000, epochs: 40}
schedule:
  babble: {gaze: 2, arm: 5, eye_hand: 2}
  replay_epochs: 1
  reach_attempts: 5
probe: {every: 50, targets: 100}
events:
  - at: 300
    lock_joint: {joint: r_shoulder_z, angle_deg: 0}
  - at: 700
    unlock_joint: {joint: r_shoulder_z}
