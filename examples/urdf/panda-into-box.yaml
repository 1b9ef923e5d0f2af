# A URDF robot as the planned robot: a Franka Panda-like arm (panda.urdf) reaches into an
# open box on the table in front of it, past its near wall. docs/urdf.md.
name: panda-into-box
description: "A URDF arm reaching into an open box"
units: {length: cm, angle: deg}
robot: {urdf: panda.urdf, end_effector: panda_link8}
start: {panda_joint2: -30, panda_joint4: -120, panda_joint6: 90}
target: [55, 0, 12]
tolerance: 1
obstacles:
  - {type: box, name: table, center: [50, 0, -2], size: [80, 80, 4]}
  - {type: box, name: box_near, center: [40, 0, 7], size: [2, 30, 14]}
  - {type: box, name: box_far, center: [70, 0, 7], size: [2, 30, 14]}
  - {type: box, name: box_left, center: [55, 15, 7], size: [30, 2, 14]}
  - {type: box, name: box_right, center: [55, -15, 7], size: [30, 2, 14]}
planner: {algorithm: soo-auto, step: 2}
