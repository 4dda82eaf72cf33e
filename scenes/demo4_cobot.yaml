# Demonstration 4 of the course project: working beside a person. The table starts with a
# few bricks; a person drops more onto it while the robot runs (the events below).
name: demo4_cobot
family: demo4
physics: {timestep: 0.002, settle_s: 0.4}
table: {centre: [0.45, 0.0], size: [1.1, 1.3], thickness: 0.04, colour: white}
robot:
  model: models/panda/panda.xml
  q: [0.0, -1.7, 0.0, -3.0, 0.0, 1.4, 0.785]   # folded back, out of the camera's view
bin: {centre: [0.45, -0.37], size: [0.20, 0.22, 0.06], wall: 0.006, colour: light_grey}
camera: {position: [0.45, 0.0, 0.95], look_at: [0.45, 0.0, 0.0], fovy_deg: 42, width: 640, height: 480}
lights: {count: 1, intensity: [0.6, 0.8], elevation_deg: [60, 80], temperature_k: 5500, ambient: 0.35}
shadows: {pole: true, forearm_probability: 0}
bricks:
  region: {x: [0.3, 0.62], y: [-0.2, 0.3]}
  min_gap: 0.05
  groups:
    - {colour: red, count: [1, 2], sizes: [2x4]}
    - {colour: blue, count: [1, 2], sizes: [2x4]}
events:   # a person drops bricks onto the table at these times (s after the start)
  - {time_s: 4.0, colour: red, size: 2x4, xy: [0.52, 0.18], yaw_deg: 30}
  - {time_s: 8.0, colour: blue, size: 2x4, xy: [0.40, 0.05], yaw_deg: 110}
  - {time_s: 12.0, colour: red, size: 2x4, xy: [0.58, -0.05], yaw_deg: 75}
  - {time_s: 16.0, colour: blue, size: 2x4, xy: [0.36, 0.24], yaw_deg: 160}
