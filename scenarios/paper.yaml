# The paper's curriculum at its sizes (1000 babbling iterations per stage, 40 epochs), then a
# stretch of lifelong learning with the paper's readout, to compare against `--method local`.
name: paper
seed: 0
steps: 500
checkpoint_every: 25
workspace: table
method: paper
world: paper  # the reproduction: the paper's simulator reported the hand to its model
bootstrap: {gaze_iterations: 1000, arm_iterations: 1000, eye_hand_iterations: 1000, epochs: 40}
schedule:
  babble: {gaze: 2, arm: 5, eye_hand: 2}
  replay_epochs: 1
  reach_attempts: 5
