# The control of the shoulder-lock scenario: the same run without any event, to tell what the
# lock changes from what a lifelong learner does anyway (practice, replay, probes).
name: control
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
