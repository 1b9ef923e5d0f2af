# Hard scene: the seated P5 woman takes the carrying handle on the back of a monitor standing
# on her desk. The screen (50 x 30 cm) stands between her and the handle; the hand must go
# round the screen's right-hand edge and come back behind it, in the 7 cm between the
# screen's back and the handle bar. The greedy walk drives the hand into the screen's face.
# Right arm and torso.
name: monitor-handle-female-p5-sitting
description: "Seated P5 woman, right arm + torso: the handle behind a monitor on the desk"
units: {length: cm, angle: deg}
robot: {preset: manikin, member: female P5, stance: sitting, seat_height: 42}
# Seated, the right forearm raised above the desk's edge.
start: {posture: sitting, r_shoulder_flexion: 30, r_elbow_flexion: 70}
target: [51.5, -19, 95]
tolerance: 1.5
obstacles:
  - {type: box, name: seat, center: [0, 0, 40], size: [45, 45, 4]}
  - {type: box, name: desk, center: [60, 0, 68], size: [60, 140, 4]}
  # the monitor: screen x 45..48, y -25..25, z 80..110, on a neck and a foot
  - {type: box, name: screen, center: [46.5, 0, 95], size: [3, 50, 30]}
  - {type: box, name: monitor_neck, center: [51, 0, 75], size: [3, 8, 10]}
  - {type: box, name: monitor_foot, center: [51, 0, 70.75], size: [18, 24, 1.5]}
  # the handle: a vertical bar 7 cm behind the screen, on two standoffs
  - {type: box, name: handle_bar, center: [56, -19, 95], size: [2, 2.5, 28]}
  - {type: box, name: standoff_top, center: [51.5, -19, 108], size: [7, 2.5, 2]}
  - {type: box, name: standoff_bottom, center: [51.5, -19, 82], size: [7, 2.5, 2]}
planner: {algorithm: soo, step: 3, active: [right_arm, torso], self_collision: true, resolution: 0.5, escape: {time_limit: 2.0}}
