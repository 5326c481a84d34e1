# Lock and repair: the right shoulder's r_shoulder_z servo is locked at 0 degrees at step 500 and
# freed at step 1000. The probe (held-out targets, no learning) shows the drop, the adaptation
# towards what the locked arm can reach at all (its ceiling), and the return of the full body.
name: lock-unlock
seed: 7
steps: 1500
checkpoint_every: 25
workspace: table
bootstrap: {gaze_iterations: 1000, arm_iterations: 1000, eye_hand_iterations: 1000, epochs: 40}
schedule:
  babble: {gaze: 2, arm: 5, eye_hand: 2}
  replay_epochs: 1
  reach_attempts: 5
probe: {every: 100, targets: 100}
events:
  - at: 500
    lock_joint: {joint: r_shoulder_z, angle_deg: 0}
  - at: 1000
    unlock_joint: {joint: r_shoulder_z}
