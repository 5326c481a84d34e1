# One eye or two in free space: the three readouts over three seeds (the stereo scenario, its
# method replaced by each in turn).
name: readouts-free
scenario: ../scenarios/free_stereo.yaml
seeds: {first: 1, count: 3}
grid:
  method: [paper, local, stereo]
  # one eye cannot sense a hand's depth in free space: the readouts side by side in the paper's
  # world, whose simulator reports the hand
  world: [paper]
