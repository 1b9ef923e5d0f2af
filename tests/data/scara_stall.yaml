# The target sits behind a wall: plain SOO gets trapped (a posture repeats) and stalls.
name: cli-scara-stall
units: {length: cm, angle: deg}
robot: {preset: scara3r, links: [20, 10, 20]}
start: [0, 0, 0]
target: [-30, 5, 0]
obstacles:
  - {type: box, name: wall, center: [-25, 0, 0], size: [2, 30, 10]}
planner: {algorithm: soo, step: 0.1 rad, max_stalls: 1}
