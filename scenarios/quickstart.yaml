# A first run in about two minutes (the first compiles the kernels): a small curriculum, then 60 steps of lifelong learning with a
# shoulder lock half-way, probed every 15 steps, learning from what NICO senses (the defaults: maps-stereo, senses). `nico-life stats` and `nico-life report` show
# what happened.
name: quickstart
seed: 1
steps: 60
checkpoint_every: 10
workspace: table
bootstrap: {gaze_iterations: 150, arm_iterations: 150, eye_hand_iterations: 150, epochs: 10}
schedule:
  babble: {gaze: 1, arm: 3, eye_hand: 1}
  replay_epochs: 1
  reach_attempts: 5
probe: {every: 15, targets: 50}
events:
  - at: 30
    lock_joint: {joint: r_shoulder_z, angle_deg: 0}
