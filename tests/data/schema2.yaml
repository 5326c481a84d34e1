# written by nico-life at adc74f9 (schema 2, one generator for everything): tests/data/schema2.db
name: schema2
seed: 3
steps: 4
checkpoint_every: 2
workspace: table
method: local
bootstrap: {gaze_iterations: 30, arm_iterations: 30, eye_hand_iterations: 30, epochs: 2}
schedule:
  babble: {gaze: 1, arm: 2, eye_hand: 1}
  replay_epochs: 1
  reach_attempts: 2
experience_capacity: 500
probe: {every: 2, targets: 8}
events:
  - at: 1
    lock_joint: {joint: r_shoulder_z, angle_deg: 0}
  - at: 3
    sensor_noise: {pixels: 0.3}
