# The paper's manual intervention on Fig 11, as a guide: when the walk stalls in front of the
# block at step 0.08 rad, the operator leads the hand through two points under the block, and
# the planner carries on from there to the target. (Changing the step to
# 0.1 rad from the trapped posture is not enough here: it stalls again. The 0.1 rad step
# passes when it is used from the start: `--step 0.1`.)
name: scara-local-minimum-scripted
description: Fig 11 with the operator's intervention (on the first stall, a two-point guide)
units: {length: cm, angle: deg}
robot: {preset: scara3r, links: [20, 20, 25], width: 2, thickness: 2}
start: [-20, 30, 30]
target: [16, 49, 0]
tolerance: 2
obstacles:
  - {type: box, name: block, center: [32, 39, 0], size: [10, 5, 4], rotation: [0, 0, -145]}
  - {type: triangle, name: triangle, vertices: [[39, 35], [49, 32], [44, 42]], thickness: 4}
planner: {algorithm: soo, objective: distance, step: 0.08 rad, resolution: 0.2}
interventions:
  - {on_stall: 1, follow_guide: {points: [[25, 30, 0], [14, 38, 0]]}}
