# Hard scene: the planar SCARA (links 20/20/15 cm) in a maze. The target sits in a pocket
# walled on the base side, on top and on the right; the only way in is from below (-y). The
# arm starts pointing up (+y), on the far side of a baffle: the greedy walk swings the hand
# straight at the target and is caught by the baffle or the pocket's walls.
name: scara-maze
description: "SCARA 20/20/15 cm: target in a pocket open only at the bottom, behind a baffle"
units: {length: cm, angle: deg}
robot: {preset: scara3r, links: [20, 20, 15], width: 2, thickness: 2}
start: [90, 0, 0]
target: [38, -10, 0]
tolerance: 1
obstacles:
  - {type: box, name: pocket_left, center: [30, -7.5, 0], size: [2, 25, 4]}
  - {type: box, name: pocket_top, center: [39, 5, 0], size: [20, 2, 4]}
  - {type: box, name: pocket_right, center: [48, -7.5, 0], size: [2, 25, 4]}
  - {type: box, name: baffle, center: [24, 18, 0], size: [22, 2, 4]}
  - {type: box, name: post, center: [-15, 25, 0], size: [6, 6, 4]}
planner: {algorithm: soo, step: 0.05 rad, resolution: 0.2, escape: {time_limit: 1.0}}
