# The lifelong agent that keeps its accuracy in its maps: every neuron carries a local model
# learnt from every sample and every reach (method: maps), and no raw rows are remembered
# (experience_capacity: 0, so replay is skipped). No events: `sweeps/arm_maps_size.yaml` runs it
# over the arm's motor map's activity threshold.
name: maps
seed: 23
steps: 1000
checkpoint_every: 25
workspace: table
world: paper  # maps has one eye: a readout of the paper's world
sensing: senses  # ... learning from the senses here, set alone, as its figures were measured
method: maps
experience_capacity: 0
bootstrap: {gaze_iterations: 1000, arm_iterations: 1000, eye_hand_iterations: 1000, epochs: 40}
schedule:
  babble: {gaze: 2, arm: 5, eye_hand: 2}
  replay_epochs: 1
  reach_attempts: 5
probe: {every: 100, targets: 100}
