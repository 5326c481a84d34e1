# The benchmark of changes (issue 20): every kind of body or world change, made at step 300 of
# 1000 and repaired at step 700, over three seeds, by a lifelong learner and by the frozen
# baseline (`learning: false`, the paper's original model). `nico-life sweep` prints, per kind,
# the ceiling, the probe just after the change, the plateau, the steps to 95 % of the ceiling,
# the plateau over the ceiling and the backward transfer after the repair; `nico-life report DIR`
# draws the curves.
name: changes
scenario:
  - ../scenarios/changes/encoder_offset.yaml
  - ../scenarios/changes/camera_offset.yaml
  - ../scenarios/changes/tool.yaml
  - ../scenarios/changes/weak_joint.yaml
  - ../scenarios/changes/ball.yaml
  - ../scenarios/changes/lock_joint.yaml
seeds: [1, 2, 3]
grid:
  learning: [true, false]
