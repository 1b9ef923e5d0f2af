# The paper's manual intervention on Fig 14: when the hand is locked in the concavity, the
# operator sets the step to 0.06 rad and the planner escapes to the target (Fig 15).
name: arm3dof-concave-scripted
description: Fig 14 with the operator's intervention (on the first stall, step 0.06 rad)
units: {length: cm, angle: deg}
robot: {preset: arm3dof, links: [40, 30], radius: 2.5}
start: [25, 20, 105]
target: [50, -18, 28]
tolerance: 2
obstacles:
  - {type: triangle, name: wing_left, vertices: [[35, -5, 40], [32, -3, 27], [18, -2, 37]], thickness: 1}
  - {type: triangle, name: wing_right, vertices: [[35, -5, 40], [32, -3, 27], [29, 10, 37]], thickness: 1}
planner: {algorithm: soo, objective: distance, step: 0.1 rad, resolution: 0.2}
interventions:
  - {on_stall: 1, set_step: 0.06 rad}
