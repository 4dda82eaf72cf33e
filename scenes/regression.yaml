# The regression family for campaigns: a mix of everything the cell meets. Sizes, yaws,
# clusters, distractors, lights, shadows, jitter and noise all drawn per seed.
name: regression
family: regression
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
  jitter_position: 0.004
  jitter_angle_deg: 0.4
  noise_sigma: [0, 3]
lights:
  count: [1, 3]
  intensity: [0.35, 0.85]
  elevation_deg: [35, 88]
  azimuth_deg: [0, 360]
  temperature_k: [3000, 7000]
  ambient: [0.2, 0.4]
shadows: {pole: true, forearm_probability: 0.25}
bricks:
  region: {x: [0.3, 0.62], y: [-0.2, 0.3]}
  min_gap: 0.02
  groups:
    - {colour: red, count: [2, 5], sizes: [1x2, 2x2, 1x4, 2x3, 2x4, 2x6]}
    - {colour: blue, count: [2, 5], sizes: [1x2, 2x2, 1x4, 2x3, 2x4, 2x6]}
  clusters: {count: [0, 2], size: [2, 2], same_colour: true}
distractors:
  brick_colours: [green, yellow, orange, white, black, magenta]
  bricks: [0, 4]
  cylinders: [0, 2]
  tools: [0, 1]
  shapes: [0, 1]
