# A physical NICO's imperfections: what `reality: nico` simulates. Every number has its source
# below (`sources:`); a user's own file takes this one's shape (`reality: path/to/mine.yaml`),
# and a field it leaves out keeps the value here.
robot:
  # this robot's deviations from its URDF, drawn once from the run's seed: standard deviations
  joint_zero_deg: 1.0
  link_mm: 0.5
  axis_deg: 0.3
  eye_mount_mm: 1.0
  eye_mount_deg: 0.7
  focal_share: 0.03
  principal_point_px: 10.0
  distortion: [-0.0335, 0.0636, -0.0752, 0.0520]
servos:
  encoder_step_deg: 0.087890625
  backlash_deg: 0.333333333
  stiffness_nm_per_rad: 24.88
  damping_nm_s_per_rad: 0.676
  friction_nm: 0.09
  armature_kg_m2: 0.012
  torque_limit_nm: 4.74
  stopped_deg_s: 0.684
eyes:
  noise_dn: 3.0
  jpeg_quality: 75
  exposure_drift: 0.06
  white_balance_drift: 0.03
  light_drift: 0.03
  drift_looks: 40
  frame_age_s: 0.067
sources:
  robot.joint_zero_deg: "assumed: NICO-software ships api/examples/nicomotion/joint_calibrator.py to find each joint's zero, and gives no figure; an MX-64 horn on its spline and a printed coupling, about a degree"
  robot.link_mm: "assumed: printed parts within +-0.3 mm, stacked over two parts a link"
  robot.axis_deg: "assumed: a joint's axis tilted by its bearing's seat, 0.5 mm over 10 cm"
  robot.eye_mount_mm: "assumed: a webcam board screwed into a printed head"
  robot.eye_mount_deg: "assumed: the same board's tilt; NICO.md puts the eye's own position at +-1.5 cm of knowledge, not of build"
  robot.focal_share: "a stock lens's focal length within +-5 % (two sigma 6 %)"
  robot.principal_point_px: "NICO-software json/nico_vision_calibration_params.json, Logitech C905 (046d:080a) at 640x480: cx 324.1, cy 203.8 (4 and -36 px from the centre); 10 px a sigma at 640x480"
  robot.distortion: "the same file's fisheye coefficients k1..k4 for the C905 (OpenCV's fisheye model), applied over the nominal field of view"
  servos.encoder_step_deg: "ROBOTIS e-manual, MX-64 (protocol 1): 4096 steps a turn"
  servos.backlash_deg: "ROBOTIS e-manual, MX-64: backlash 20 arcmin"
  servos.stiffness_nm_per_rad: "Rhoban BAM bam/params/mx64/m1.json: duty = 0.158 P error, kt 1.62 N m/A, R 3.95 ohm; at the default P 32 and 12 V: 0.158 x 32 x 12 x 1.62 / 3.95"
  servos.damping_nm_s_per_rad: "BAM m1.json: back-EMF kt^2 / R = 0.664 and viscous friction 0.0117"
  servos.friction_nm: "BAM m1.json: Coulomb friction 0.09 N m"
  servos.armature_kg_m2: "BAM m1.json: armature 0.012 kg m^2"
  servos.torque_limit_nm: "BAM m1.json: duty clipped at 0.9625, so kt x 12 V x 0.9625 / R at stall (the e-manual's stall torque is 6.0 N m)"
  servos.stopped_deg_s: "ROBOTIS e-manual, MX-64: Present Speed's unit, 0.114 rpm: a move ends when every servo reads 0"
  eyes.noise_dn: "assumed: a webcam sensor's noise at 640x480, 3 of 255 a pixel (scaled to the rendered size)"
  eyes.jpeg_quality: "NICO-software api-doc/Ros/Vision.rst: the cameras stream MJPG; its quality is the driver's, assumed 75"
  eyes.exposure_drift: "NICO-software json/nico_vision_Logitech_C905_settings.json: aperture-priority auto exposure (exposure_auto 3); 6 % a sigma of the log gain, assumed"
  eyes.white_balance_drift: "the same file: white_balance_temperature_auto 1; 3 % a channel, assumed"
  eyes.light_drift: "assumed: a room's light changing colour by 3 % a channel, which the white balance follows late"
  eyes.drift_looks: "assumed: the drifts forget their past over about 40 looks"
  eyes.frame_age_s: "NICO-software api-doc/Ros/Vision.rst: 15 fps with both cameras; nico-life's camera backend grabs the buffered frames away after a move (physical/cameras.py), so the first frame may still be the one exposed over the move's last frame period (67 ms)"
