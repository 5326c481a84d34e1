# What the maps' size buys: the maps-only agent (`scenarios/maps.yaml`) with the arm's motor map
# grown to about 660, 1670 or 3000 neurons, the maps readouts' cap (after the bootstrap; its
# activity threshold a_T, the paper's 0.1: the cap binds down to about 1e-6, since a_T is
# exp(-distance) and the joints span tens of degrees), two seeds each. `nico-life report DIR`
# draws maps.png: the last probe's accuracy against the neurons. Measured (step 1000, seeds 1
# and 2, the probe's arm error): 660 neurons 0.24-0.29 cm, 1670 0.12, 3000 0.08 (a_T 1e-6) and
# 0.09-0.10 (0.1); within 1 cm 78-84, 85-86, 86-90 %.
name: arm-maps-size
scenario: ../scenarios/maps.yaml
seeds: [1, 2]
grid:
  maps.arm_motor_activity_threshold: [1.0e-10, 1.0e-8, 1.0e-6, 0.1]
