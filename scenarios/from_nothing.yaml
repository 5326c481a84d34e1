# A start from nothing (issue 38): no curriculum; from its first motion the agent practises by goal
# babbling (goals on the table chosen by the learning progress of their regions), reaches once a
# step, and is probed every 2 steps. `nico-life stats` shows the probe against motions and the
# robot's clock (minutes of NICO's motion). `goals: random` is the baseline beside it. The readout
# `chain-stereo` learns the arm's kinematics in a revolute chain's basis: exact from ~100 rows.
name: from-nothing
seed: 7
steps: 60
checkpoint_every: 10
workspace: table
method: chain-stereo
bootstrap: none
schedule:
  babble: {gaze: 1, arm: 0, eye_hand: 4}
  goals: interest
  replay_epochs: 1
  reach_attempts: 1
probe: {every: 2, targets: 50}
snapshots: {every: 0}
