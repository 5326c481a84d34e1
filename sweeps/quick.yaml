# A sweep in a couple of minutes: the quickstart scenario, two seeds, both readouts of the
# paper's world (the simulator reports the hand).
name: quick
scenario: ../scenarios/quickstart.yaml
seeds: [1, 2]
grid:
  world: [paper]
  method: [paper, local]
