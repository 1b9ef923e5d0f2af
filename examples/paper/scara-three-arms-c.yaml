# The design paper's first planar case: one scene with two triangles and a block between the
# start and the target, solved by three SCARAs of different link lengths. This is arm (c):
# links 20, 20, 40 cm. Arms (a) and (b) use the same scene (docs/paper-cases.md).
name: scara-three-arms-c
description: SCARA 20-20-40 cm, two triangles and a block between start and target
units: {length: cm, angle: deg}
robot: {preset: scara3r, links: [20, 20, 40], width: 2, thickness: 2}
start: [-120, 60, 60]
target: [20, 33, 0]
tolerance: 2
obstacles:
  - {type: box, name: block, center: [26, 2, 0], size: [5, 6, 4]}
  - {type: triangle, name: triangle_a, vertices: [[20, 7], [26, 9], [20, 15]], thickness: 4}
  - {type: triangle, name: triangle_b, vertices: [[31, -17], [39, -18], [36, -8]], thickness: 4}
planner: {algorithm: soo, objective: distance, step: 0.1 rad, resolution: 0.2}
