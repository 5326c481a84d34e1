# What the maps' size buys: the maps-only agent (`scenarios/maps.yaml`) with the arm's motor map
# grown to about 1100, 2400, 5400 or 6000 neurons (after the bootstrap; its activity threshold
# a_T, the paper's 0.1: the cap binds down to about 1e-4, since a_T is exp(-distance) and the
# joints span tens of degrees), two seeds each. `nico-life report DIR` draws maps.png: the last
# probe's accuracy against the neurons.
name: arm-maps-size
scenario: ../scenarios/maps.yaml
seeds: [1, 2]
grid:
  maps.arm_motor_activity_threshold: [1.0e-10, 1.0e-8, 1.0e-6, 0.1]
