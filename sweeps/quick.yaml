# A sweep in a couple of minutes: the quickstart scenario, two seeds, both readouts.
name: quick
scenario: ../scenarios/quickstart.yaml
seeds: [1, 2]
grid:
  method: [paper, local]
