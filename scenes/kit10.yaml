# A ten-brick kit: six red and six blue 2x4 bricks spread over the table, each clear of the
# others, for timing a full kit (`--red 5 --blue 5`) end to end.
name: kit10
family: kit10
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
lights:
  count: 1
  intensity: [0.6, 0.8]
  elevation_deg: [60, 80]
  azimuth_deg: [0, 360]
  temperature_k: 5500
  ambient: 0.35
  shadows: true
shadows: {pole: true, forearm_probability: 0}
bricks:
  region: {x: [0.32, 0.62], y: [-0.2, 0.3]}
  min_gap: 0.03
  groups:
    - {colour: red, count: 6, sizes: [2x4]}
    - {colour: blue, count: 6, sizes: [2x4]}
