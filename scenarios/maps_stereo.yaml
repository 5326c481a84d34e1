# `maps.yaml` with two eyes (method: maps-stereo): the accuracy in the maps, no raw rows, and the
# depth from the disparity between the eyes, which one eye on a table cannot see (a target's
# centre lies within 2.5 mm of the table's height). Measured with scenarios/control.yaml's
# schedule, seeds 7, 23, 29, step 1000: probe 100 %, within 1 cm 99.3 %, median 0.18 cm (one eye,
# method maps: 100 %, 88.0 %, 0.55 cm).
name: maps_stereo
seed: 23
steps: 1000
checkpoint_every: 25
workspace: table
method: maps-stereo
experience_capacity: 0
bootstrap: {gaze_iterations: 1000, arm_iterations: 1000, eye_hand_iterations: 1000, epochs: 40}
schedule:
  babble: {gaze: 2, arm: 5, eye_hand: 2}
  replay_epochs: 1
  reach_attempts: 5
probe: {every: 100, targets: 100}
