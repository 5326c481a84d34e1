# What the maps' size buys: the maps-only agent (`scenarios/maps.yaml`) with the arm's motor map
# grown to a few hundred, a few thousand or 6000 neurons (its activity threshold a_T; the
# paper's 0.1), two seeds each. `nico-life report DIR` draws maps.png: the last probe's accuracy
# against the neurons.
name: arm-maps-size
scenario: ../scenarios/maps.yaml
seeds: [1, 2]
grid:
  maps.arm_motor_activity_threshold: [0.001, 0.01, 0.03, 0.1]
