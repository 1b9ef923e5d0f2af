# Hard scene: a Panda-like 7-joint arm (Franka Emika Panda's published modified DH table and
# joint limits, links as capsules of 4 cm radius, the hand as a fixed 21 cm frame) reaches a
# part inside a closed box. The lid is on; the only way in is a 16 x 16 cm opening in the
# box's right-hand side wall (-y). The arm starts in Panda's "ready" posture above the box:
# the greedy walk lowers the hand straight onto the lid.
name: panda-lidded-box
description: "Panda-like 7-DOF MDH arm: a part inside a lidded box, reached through an opening in its side"
units: {length: cm, angle: deg}
robot:
  preset: mdh
  radius: 4
  mdh:
    - {j: 1, sigma: 0, alpha: 0,   d: 0,     theta: 0, r: 33.3, min: -166, max: 166, name: panda_joint1}
    - {j: 2, sigma: 0, alpha: -90, d: 0,     theta: 0, r: 0,    min: -101, max: 101, name: panda_joint2}
    - {j: 3, sigma: 0, alpha: 90,  d: 0,     theta: 0, r: 31.6, min: -166, max: 166, name: panda_joint3}
    - {j: 4, sigma: 0, alpha: 90,  d: 8.25,  theta: 0, r: 0,    min: -176, max: -4,  name: panda_joint4}
    - {j: 5, sigma: 0, alpha: -90, d: -8.25, theta: 0, r: 38.4, min: -166, max: 166, name: panda_joint5}
    - {j: 6, sigma: 0, alpha: 90,  d: 0,     theta: 0, r: 0,    min: -1,   max: 215, name: panda_joint6}
    - {j: 7, sigma: 0, alpha: 90,  d: 8.8,   theta: 0, r: 0,    min: -166, max: 166, name: panda_joint7}
    - {j: 8, sigma: 2, alpha: 0,   d: 0,     theta: 0, r: 21.0, name: panda_hand}
  end_effector: panda_hand
# Panda's "ready" posture
start: [0, -45, 0, -135, 0, 90, 45]
target: [55, -5, 11]
tolerance: 1
obstacles:
  - {type: box, name: table, center: [40, 0, -7], size: [140, 120, 4]}
  # the box: outside x 41..69, y -16..16, z -5..29 on the table, walls 1 cm
  - {type: box, name: box_bottom, center: [55, 0, -4.5], size: [28, 32, 1]}
  - {type: box, name: lid, center: [55, 0, 28.5], size: [30, 34, 1]}
  - {type: box, name: wall_near, center: [41.5, 0, 12], size: [1, 32, 32]}
  - {type: box, name: wall_far, center: [68.5, 0, 12], size: [1, 32, 32]}
  - {type: box, name: wall_left, center: [55, 15.5, 12], size: [26, 1, 32]}
  # the right-hand wall (y = -15.5) with the opening x 47..63, z 3..19
  - {type: box, name: wall_right_near, center: [44, -15.5, 12], size: [6, 1, 32]}
  - {type: box, name: wall_right_far, center: [66, -15.5, 12], size: [6, 1, 32]}
  - {type: box, name: wall_right_top, center: [55, -15.5, 23.5], size: [16, 1, 9]}
  - {type: box, name: wall_right_bottom, center: [55, -15.5, -0.5], size: [16, 1, 7]}
planner: {algorithm: soo, step: 2, resolution: 0.5, escape: {time_limit: 2.0}}
