# In free space with two eyes (method maps-stereo), the right eye's camera turned in its mount by 2 degrees of yaw and 1 of pitch, then set right.
# Part of the benchmark of changes (sweeps/changes_free.yaml): the change at step 300 of 1000, the
# repair at step 700, the probe every 50 steps; `learning: false` is the frozen baseline.
name: free_camera_offset
seed: 1
steps: 1000
checkpoint_every: 50
workspace: free
method: maps-stereo
experience_capacity: 0
bootstrap: {gaze_iterations: 1000, arm_iterations: 1000, eye_hand_iterations: 1000, epochs: 40}
schedule:
  babble: {gaze: 2, arm: 5, eye_hand: 2}
  replay_epochs: 1
  reach_attempts: 5
probe: {every: 50, targets: 100}
events:
  - at: 300
    camera_offset: {yaw_deg: 2, pitch_deg: 1}
  - at: 700
    camera_offset: {yaw_deg: 0, pitch_deg: 0}
