# Hard scene: a deep slot behind a pipe. The P50 man stands in front of a machine and reaches
# 20 cm into a horizontal slot (33 cm wide, 14 cm high, 30 cm deep) in its front face. A pipe
# (8 cm across) runs along the machine 10 cm in front of it, at the height of the slot's
# lower edge: the only way in is over the pipe, the forearm level in the upper part of the
# slot. From the hanging arm the greedy walk lifts the hand straight at the target and meets
# the pipe from below. Right arm and torso.
name: slot-behind-pipe-male-p50
description: "P50 man, standing, right arm + torso: 20 cm into a slot behind a pipe"
units: {length: cm, angle: deg}
robot: {preset: manikin, member: male P50}
start: standing
target: [55, -20, 117]
tolerance: 1
obstacles:
  # the machine, front face at x = 35, slot y -38..-5, z 110..124, x 35..65
  - {type: box, name: below_slot, center: [57.5, -15, 90], size: [45, 90, 40]}
  - {type: box, name: above_slot, center: [57.5, -15, 142], size: [45, 90, 36]}
  - {type: box, name: slot_left, center: [57.5, 12.5, 117], size: [45, 35, 14]}
  - {type: box, name: slot_right, center: [57.5, -49, 117], size: [45, 22, 14]}
  - {type: box, name: slot_back, center: [72.5, -21.5, 117], size: [15, 33, 14]}
  - {type: box, name: base, center: [57.5, -15, 35], size: [45, 90, 70]}
  # the pipe, an octagonal prism 8 cm across along y, axis at x = 25, z = 108
  - type: mesh
    name: pipe
    vertices: [[4.0, -70.0, 1.66], [1.66, -70.0, 4.0], [-1.66, -70.0, 4.0], [-4.0, -70.0, 1.66], [-4.0, -70.0, -1.66], [-1.66, -70.0, -4.0], [1.66, -70.0, -4.0], [4.0, -70.0, -1.66], [4.0, 70.0, 1.66], [1.66, 70.0, 4.0], [-1.66, 70.0, 4.0], [-4.0, 70.0, 1.66], [-4.0, 70.0, -1.66], [-1.66, 70.0, -4.0], [1.66, 70.0, -4.0], [4.0, 70.0, -1.66]]
    triangles: [[0, 1, 8], [1, 9, 8], [1, 2, 9], [2, 10, 9], [2, 3, 10], [3, 11, 10], [3, 4, 11], [4, 12, 11], [4, 5, 12], [5, 13, 12], [5, 6, 13], [6, 14, 13], [6, 7, 14], [7, 15, 14], [7, 0, 15], [0, 8, 15], [0, 2, 1], [8, 9, 10], [0, 3, 2], [8, 10, 11], [0, 4, 3], [8, 11, 12], [0, 5, 4], [8, 12, 13], [0, 6, 5], [8, 13, 14], [0, 7, 6], [8, 14, 15]]
    position: [25, -20, 108]
planner: {algorithm: soo, step: 3, active: [right_arm, torso], self_collision: true, resolution: 0.5, escape: {time_limit: 2.0}}
