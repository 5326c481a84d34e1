"""The compiled kernels (numba), each beside the numpy reference the tests check it against.

| module | kernel | its reference |
|---|---|---|
| ``gwr`` | the GWR's per-sample step, exact hash-grid search | ``gwr_reference.ReferenceGWR`` |
| ``local_fit`` | the local readouts' blend and Gauss-Newton steps | ``blend_reference``, ``inverse_steps_reference`` |
| ``nearest`` | the k nearest samples in one pass | ``k_nearest_reference`` |
| ``circle`` | the trimmed circle fit of a ball's outline | ``trimmed_circle_reference`` |
| ``kinematics`` | every frame of NICO's joint tree for many poses | ``nico_life.body.kinematics.frames_reference`` (the plain kinematics from the joint table) |

Nothing here imports the rest of the package; the callers import a kernel when they first need
it, so that reading a scenario or a memory never loads the compiler.
"""
