# Camera calibration: the cell's ChArUco board (config/charuco_board.yaml) at six known poses,
# flat on the table and on 30-degree wedge fixtures (the wedges are not drawn), under the
# overhead camera, whose mounting is off its nominal pose by up to 1 cm and 1 degree per seed.
# `brickkit render --board-views DIR` renders one image per pose and DIR/views.yaml;
# `brickkit calibrate` estimates the camera from them (README, "brickkit calibrate").
name: calibration
family: calibration
physics: {timestep: 0.002, settle_s: 0.1}
table: {centre: [0.45, 0.0], size: [1.1, 1.3], thickness: 0.04, colour: white}
robot:
  model: models/panda/panda.xml
  q: [0.0, -1.7, 0.0, -3.0, 0.0, 1.4, 0.785]   # folded back, out of the camera's view
bin: {centre: [0.85, -0.5], size: [0.20, 0.22, 0.06], wall: 0.006, colour: light_grey}
camera:
  position: [0.45, 0.0, 0.95]
  look_at: [0.45, 0.0, 0.0]
  fovy_deg: 42
  width: 640
  height: 480
  jitter_position: 0.01
  jitter_angle_deg: 1.0
  noise_sigma: [1, 2]
lights:
  count: 2
  intensity: [0.7, 0.8]
  elevation_deg: [60, 80]
  azimuth_deg: [0, 360]
  temperature_k: [5000, 6000]
  ambient: 0.35
  shadows: false
shadows: {pole: true, forearm_probability: 0}
calibration:
  board: config/charuco_board.yaml
  thickness: 0.004
  poses:   # the board's printed face: its centre (m) and roll, pitch, yaw (deg) in B
    - {xyz: [0.45, 0.00, 0.004], rpy_deg: [0, 0, 0]}        # flat on the table
    - {xyz: [0.45, 0.00, 0.154], rpy_deg: [0, 0, 90]}       # flat on a 15 cm block
    - {xyz: [0.40, -0.14, 0.10], rpy_deg: [40, 0, 0]}       # on wedges
    - {xyz: [0.50, 0.14, 0.10], rpy_deg: [-40, 0, 0]}
    - {xyz: [0.30, 0.05, 0.10], rpy_deg: [0, 40, 0]}
    - {xyz: [0.60, -0.05, 0.10], rpy_deg: [0, -40, 0]}
    - {xyz: [0.35, -0.15, 0.10], rpy_deg: [30, 30, 20]}
    - {xyz: [0.55, 0.15, 0.10], rpy_deg: [-30, -30, -20]}
    - {xyz: [0.35, 0.15, 0.10], rpy_deg: [-30, 30, -20]}
    - {xyz: [0.55, -0.15, 0.10], rpy_deg: [30, -30, 20]}
    - {xyz: [0.45, 0.00, 0.08], rpy_deg: [0, 25, 90]}
    - {xyz: [0.45, 0.00, 0.08], rpy_deg: [25, 0, 45]}
  held:   # the board on a bracket in the gripper: the face 3 cm beyond the TCP, facing back
    mount: {xyz: [0, 0, 0.03], rpy_deg: [180, 0, 0]}
    poses:   # where the face is wanted (the arm is put there by IK), in B
      - {xyz: [0.45, 0.00, 0.30], rpy_deg: [0, 0, 0]}
      - {xyz: [0.40, 0.10, 0.25], rpy_deg: [20, 0, 0]}
      - {xyz: [0.50, -0.10, 0.25], rpy_deg: [-20, 10, 0]}
      - {xyz: [0.45, 0.10, 0.35], rpy_deg: [0, 20, 30]}
      - {xyz: [0.45, -0.10, 0.20], rpy_deg: [0, -25, -30]}
      - {xyz: [0.50, 0.00, 0.30], rpy_deg: [15, -15, 90]}
