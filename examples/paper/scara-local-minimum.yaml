# The design paper's Figs 11 and 12: the obstacles sit between the end effector and the
# target. With step 0.08 rad the greedy walk is trapped in front of them (a posture comes
# back: a local minimum); with step 0.1 rad it passes.
#   manikin plan examples/paper/scara-local-minimum.yaml              -> stalled (Fig 11)
#   manikin plan examples/paper/scara-local-minimum.yaml --step 0.1   -> reached (Fig 12)
name: scara-local-minimum
description: SCARA 20-20-25 cm; step 0.08 rad stalls in a local minimum, 0.1 rad passes
units: {length: cm, angle: deg}
robot: {preset: scara3r, links: [20, 20, 25], width: 2, thickness: 2}
start: [-20, 30, 30]
target: [16, 49, 0]
tolerance: 2
obstacles:
  - {type: box, name: block, center: [32, 39, 0], size: [10, 5, 4], rotation: [0, 0, -145]}
  - {type: triangle, name: triangle, vertices: [[39, 35], [49, 32], [44, 42]], thickness: 4}
planner: {algorithm: soo, objective: distance, step: 0.08 rad, resolution: 0.2}
