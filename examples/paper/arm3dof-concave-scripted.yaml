# The paper's manual intervention on Fig 14: when the hand is locked in the concavity, the
# operator sets the step to 0.06 rad and the planner escapes to the target (Fig 15).
name: arm3dof-concave-scripted
description: Fig 14 with the operator's intervention (on the first stall, step 0.06 rad)
units: {length: cm, angle: deg}
robot: {preset: arm3dof, links: [40, 30], radius: 2.5}
start: [-10, 5, 110]
target: [5, -36, 14]
tolerance: 2
obstacles:
  - {type: triangle, name: wing_left, vertices: [[12, -26, 28], [16, -21, 13], [11, -14, 23]], thickness: 1}
  - {type: triangle, name: wing_right, vertices: [[12, -26, 28], [16, -21, 13], [23, -23, 23]], thickness: 1}
planner: {algorithm: soo, step: 0.1 rad, resolution: 0.2}
interventions:
  - {on_stall: 1, set_step: 0.06 rad}
