# brickkit hardware backend (--backend franka). Units: SI (m, rad, s, N, Nm).
robot_ip: 172.16.0.2          # FCI address of the Panda (the hand is reached at the same one)
realtime: enforce             # enforce | ignore (libfranka's RealtimeConfig)

# franka::Robot::setCollisionBehavior, the same for acceleration and nominal phases.
# Above lower: contact is reported; above upper: the robot stops (a collision reflex).
collision:
  lower_torque: [20, 20, 18, 18, 16, 14, 12]   # Nm, J1..J7
  upper_torque: [20, 20, 18, 18, 16, 14, 12]   # Nm, J1..J7
  lower_force: [20, 20, 20, 25, 25, 25]        # N (x, y, z), Nm (about x, y, z)
  upper_force: [20, 20, 20, 25, 25, 25]        # N (x, y, z), Nm (about x, y, z)

gripper:
  grasp_force: 20        # N, the default for bricks
  max_force: 70          # N, the largest force a grasp may ask for
  speed: 0.1             # m/s
  epsilon_inner: 0.005   # m
  epsilon_outer: 0.005   # m

motion:
  timeout_margin: 1.0             # s beyond a trajectory's duration before it fails
  start_tolerance: 0.005          # rad, trajectory start vs the robot's joints
  limit_rate: false               # brickkit's streamer keeps the commands within limits
  cutoff_frequency: 1000          # Hz; 1000 turns libfranka's command filter off
  automatic_error_recovery: true  # once per command, never after a collision

camera:
  source: "0"                     # device index, stream URL, video file or image folder
  camera_file: CAMERA.yaml        # intrinsics and X_BC (brickkit render --camera-out writes one)
