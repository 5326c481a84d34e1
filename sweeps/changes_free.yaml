# The benchmark of changes in free space with two eyes (issue 20): the encoder offset and the
# turned eye, made at step 300 of 1000 and repaired at 700, over three seeds, learning beside
# frozen; sweeps/changes.yaml has every kind on the table.
name: changes-free
scenario:
  - ../scenarios/changes/free_encoder_offset.yaml
  - ../scenarios/changes/free_camera_offset.yaml
seeds: [1, 2, 3]
grid:
  learning: [true, false]
