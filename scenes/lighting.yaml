# The lighting and shadow family: one to three lights of random direction, strength and
# colour temperature, dim to bright ambient, the camera pole's and a person's forearm's
# shadows, camera mounting jitter and sensor noise.
name: lighting
family: lighting
physics: {timestep: 0.002, settle_s: 0.4}
table: {centre: [0.45, 0.0], size: [1.1, 1.3], thickness: 0.04, colour: white}
robot:
  model: models/panda/panda.xml
  q: [0.0, -1.7, 0.0, -3.0, 0.0, 1.4, 0.785]   # folded back, out of the camera's view
bin: {centre: [0.45, -0.37], size: [0.20, 0.22, 0.06], wall: 0.006, colour: light_grey}
camera:
  position: [0.45, 0.0, 0.95]
  look_at: [0.45, 0.0, 0.0]
  fovy_deg: 42
  width: 640
  height: 480
  jitter_position: 0.005
  jitter_angle_deg: 0.5
  noise_sigma: [0, 4]
lights:
  count: [1, 3]
  intensity: [0.25, 0.9]
  elevation_deg: [25, 88]
  azimuth_deg: [0, 360]
  temperature_k: [2700, 7500]
  ambient: [0.12, 0.45]
  shadows: true
shadows: {pole: true, forearm_probability: 0.5}
bricks:
  region: {x: [0.3, 0.62], y: [-0.2, 0.3]}
  min_gap: 0.03
  groups:
    - {colour: red, count: [3, 5], sizes: [2x2, 2x3, 2x4, 2x6]}
    - {colour: blue, count: [3, 5], sizes: [2x2, 2x3, 2x4, 2x6]}
