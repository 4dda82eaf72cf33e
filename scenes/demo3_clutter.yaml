# Demonstration 3 of the course project: a tight clutter. Red and blue bricks of several
# sizes, some touching in clusters, among bricks of other colours, cylinders, a tool and
# connected L and T shapes.
name: demo3_clutter
family: demo3
physics: {timestep: 0.002, settle_s: 0.4}
table: {centre: [0.45, 0.0], size: [1.1, 1.3], thickness: 0.04, colour: white}
robot:
  model: models/panda/panda.xml
  q: [0.0, -1.7, 0.0, -3.0, 0.0, 1.4, 0.785]   # folded back, out of the camera's view
bin: {centre: [0.45, -0.37], size: [0.20, 0.22, 0.06], wall: 0.006, colour: light_grey}
camera: {position: [0.45, 0.0, 0.95], look_at: [0.45, 0.0, 0.0], fovy_deg: 42, width: 640, height: 480}
lights: {count: [1, 2], intensity: [0.55, 0.8], elevation_deg: [50, 85], temperature_k: [4500, 6500], ambient: [0.3, 0.4]}
shadows: {pole: true, forearm_probability: 0}
bricks:
  region: {x: [0.32, 0.58], y: [-0.16, 0.24]}
  min_gap: 0.006
  groups:
    - {colour: red, count: [4, 6], sizes: [2x2, 2x3, 2x4, 1x4]}
    - {colour: blue, count: [4, 6], sizes: [2x2, 2x3, 2x4, 1x4]}
  clusters: {count: [1, 3], size: [2, 3], same_colour: true}
distractors:
  brick_colours: [green, yellow, orange, white, black, magenta]
  bricks: [3, 6]
  cylinders: [1, 2]
  tools: [0, 1]
  shapes: [1, 2]
  shape_colours: [red, blue]
