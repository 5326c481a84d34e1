# The control of `sweeps/lifelong_goals.yaml`: the same runs without events.
name: control-over-seeds
scenario: ../scenarios/control.yaml
seeds: [7, 1, 2]
