# The paper's environmental change, as a lifelong run: the right shoulder's r_shoulder_z servo is
# locked at 0 degrees at step 500; the success rate drops, then recovers through the agent's own
# babbling and reach attempts.
name: shoulder-lock
seed: 7
steps: 1500
checkpoint_every: 25
workspace: table
bootstrap: {gaze_iterations: 1000, arm_iterations: 1000, eye_hand_iterations: 1000, epochs: 40}
schedule:
  babble: {gaze: 2, arm: 5, eye_hand: 2}
  replay_epochs: 1
  reach_attempts: 5
probe: {every: 100, targets: 100}
events:
  - at: 500
    lock_joint: {joint: r_shoulder_z, angle_deg: 0}
