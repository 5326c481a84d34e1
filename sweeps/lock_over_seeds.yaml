# Does the recovery after the shoulder lock hold over seeds? The shipped shoulder-lock scenario
# (1500 steps, lock at step 500) over five seeds; add a grid to compare settings, e.g.
#   grid:
#     schedule.replay_epochs: [0, 1]
name: lock-over-seeds
scenario: ../scenarios/shoulder_lock.yaml
seeds: {first: 1, count: 5}
