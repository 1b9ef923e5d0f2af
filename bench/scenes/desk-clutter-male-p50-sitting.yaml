# Hard scene: a cluttered desk. The seated P50 man takes a small item at the back of his desk,
# walled in by clutter: a stack of files in front of it (18 cm high), a desk lamp's arm on
# the right, a storage box on the left (the shared data's table.obj, a 1 m cube, scaled to
# 22 cm), a mug and a pen holder. The hand has to rise over the files and come down behind
# them; the greedy walk pushes it into the files' front. Right arm and torso.
name: desk-clutter-male-p50-sitting
description: "Seated P50 man, right arm + torso: an item behind a stack of files on a cluttered desk"
units: {length: cm, angle: deg}
robot: {preset: manikin, member: male P50, stance: sitting, seat_height: 45}
# Seated, both forearms raised above the desk's edge (at 80 deg they would rest in it).
start: {posture: sitting, r_shoulder_flexion: 30, r_elbow_flexion: 70, l_shoulder_flexion: 30, l_elbow_flexion: 70}
target: [78, -18, 82]
tolerance: 1
obstacles:
  - {type: box, name: seat, center: [0, 0, 43], size: [45, 45, 4]}
  - {type: box, name: desk, center: [70, 0, 70], size: [80, 150, 4]}
  # the files, x 66..74, y -35..0, 18 cm high
  - {type: box, name: files, center: [70, -17.5, 81], size: [8, 35, 18]}
  # the desk lamp: a foot, a post and an arm reaching over the right side of the item
  - {type: box, name: lamp_foot, center: [88, -42, 73], size: [14, 14, 2]}
  - {type: box, name: lamp_post, center: [88, -42, 94], size: [3, 3, 40]}
  - {type: box, name: lamp_arm, center: [82, -32, 112], size: [16, 24, 3], rotation: [0, 0, 30]}
  # the storage box left of the item: the 1 m cube of table.obj scaled to 22 cm
  - {type: mesh, name: storage_box, file: ../../../shared/data/scenes/table.obj, units: m, scale: 0.22, position: [83, 8, 83]}
  # a mug and a pen holder behind the item
  - {type: sphere, name: mug, center: [92, -12, 77], radius: 5}
  - {type: box, name: pen_holder, center: [89, -28, 78], size: [6, 6, 12]}
planner: {algorithm: soo, step: 3, active: [right_arm, torso], self_collision: true, resolution: 0.5, escape: {time_limit: 2.0}}
