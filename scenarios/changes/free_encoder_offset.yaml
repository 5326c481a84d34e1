# In free space with two eyes (method maps-stereo), the right elbow's encoder reads 6 degrees more than the joint's true angle (a servo horn re-mounted one spline off), then is repaired.
# Part of the benchmark of changes (sweeps/changes_free.yaml): the change at step 300 of 1000, the
# repair at step 700, the probe every 50 steps; `learning: false` is the frozen baseline.
name: free_encoder_offset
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
    encoder_offset: {joint: r_elbow_y, degrees: 6}
  - at: 700
    encoder_offset: {joint: r_elbow_y, degrees: 0}
