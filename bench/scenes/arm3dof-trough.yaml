# Hard scene: the paper's 3-DOF arm (upper arm 40 cm, forearm 30 cm) reaches into a trough,
# an open-topped box on the floor in front of it (inside 18 x 50 cm, walls 22 cm high). The
# arm starts low on the other side; the greedy walk swings the hand round at the height of
# the trough's floor and runs into its outer wall.
name: arm3dof-trough
description: "3-DOF arm 40/30 cm: target on the floor of an open trough, the hand starts low behind the arm"
units: {length: cm, angle: deg}
robot: {preset: arm3dof, links: [40, 30], radius: 2.5}
start: [-120, -30, 40]
target: [47, 8, -36]
tolerance: 1
obstacles:
  - {type: box, name: floor, center: [0, 0, -47], size: [200, 200, 4]}
  - {type: box, name: trough_bottom, center: [47, 0, -43], size: [22, 54, 2]}
  - {type: box, name: trough_near, center: [37, 0, -32], size: [2, 54, 22]}
  - {type: box, name: trough_far, center: [57, 0, -32], size: [2, 54, 22]}
  - {type: box, name: trough_left, center: [47, 26, -32], size: [18, 2, 22]}
  - {type: box, name: trough_right, center: [47, -26, -32], size: [18, 2, 22]}
planner: {algorithm: soo, step: 0.05 rad, resolution: 0.2, escape: {time_limit: 1.0}}
