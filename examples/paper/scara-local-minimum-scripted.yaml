# The paper's manual intervention on Fig 11, as a guide: when the walk stalls in front of the
# obstacles at step 0.08 rad, the operator leads the hand through two points on the inner side
# of the triangle, and the planner carries on from there to the target. (Changing the step to
# 0.1 rad from the trapped posture is not enough here: it stalls again. The 0.1 rad step
# passes when it is used from the start: `--step 0.1`.)
name: scara-local-minimum-scripted
description: Fig 11 with the operator's intervention (on the first stall, a two-point guide)
units: {length: cm, angle: deg}
robot: {preset: scara3r, links: [20, 20, 25], width: 2, thickness: 2}
start: [-20, 30, 30]
target: [40, 41, 0]
tolerance: 2
obstacles:
  - {type: box, name: block, center: [55, 25, 0], size: [5, 4, 4], rotation: [0, 0, -140]}
  - {type: triangle, name: triangle, vertices: [[43, 27], [54, 25], [50, 32]], thickness: 4}
planner: {algorithm: soo, step: 0.08 rad, resolution: 0.2}
interventions:
  - {on_stall: 1, follow_guide: {points: [[40, 22, 0], [38, 35, 0]]}}
