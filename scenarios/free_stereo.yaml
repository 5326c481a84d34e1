# Two eyes, free space: the ball anywhere NICO can reach and see, its depth from the disparity
# between the eyes (maps-stereo; one eye cannot sense a hand's depth here). The right shoulder's
# r_shoulder_z servo locks at 0 degrees at step 500, as in shoulder_lock.yaml.
name: free-stereo
seed: 7
steps: 1500
checkpoint_every: 25
workspace: free
method: maps-stereo
bootstrap: {gaze_iterations: 1000, arm_iterations: 1000, eye_hand_iterations: 1000, epochs: 40}
schedule:
  babble: {gaze: 2, arm: 5, eye_hand: 2}
  replay_epochs: 1
  reach_attempts: 5
probe: {every: 100, targets: 100}
events:
  - at: 500
    lock_joint: {joint: r_shoulder_z, angle_deg: 0}
