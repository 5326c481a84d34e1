# A smaller ball (1.5 cm radius against the paper's 2.5 cm: a third of its pixels), then the paper's again.
# Part of the benchmark of changes (sweeps/changes.yaml): the change at step 300 of 1000, the
# repair at step 700, the probe every 50 steps; `learning: false` is the frozen baseline.
name: ball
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
    ball: {radius_cm: 1.5}
  - at: 700
    ball: {radius_cm: 2.5}
