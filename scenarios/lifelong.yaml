# A longer life: the shoulder locks, is repaired, then the targets move into a small region and
# the eye gets noisier. Set steps: null to run until stopped (SIGINT or SIGTERM checkpoints).
name: lifelong
seed: 11
steps: 4000
checkpoint_every: 50
workspace: table
bootstrap: {gaze_iterations: 1000, arm_iterations: 1000, eye_hand_iterations: 1000, epochs: 40}
schedule:
  babble: {gaze: 2, arm: 5, eye_hand: 2}
  replay_epochs: 1
  reach_attempts: 5
experience_capacity: 20000
events:
  - at: 1000
    lock_joint: {joint: r_shoulder_z, angle_deg: 0}
  - at: 2000
    unlock_joint: {joint: r_shoulder_z}
  - at: 3000
    target_region: {center_cm: [36, -20, 80], radius_cm: 10}
  - at: 3500
    sensor_noise: {pixels: 0.5}
