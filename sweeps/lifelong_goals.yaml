# Does a lifelong learner adapt to a locked shoulder and come back when it is freed, over seeds?
# The lock-and-repair scenario over three seeds; `sweeps/control_over_seeds.yaml` is its control.
name: lifelong-goals
scenario: ../scenarios/lock_unlock.yaml
seeds: [7, 1, 2]
