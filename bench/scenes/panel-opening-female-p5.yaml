# Hard scene: a narrow opening in a panel. The P5 woman stands 30 cm from a large upright
# panel with a slit 10 cm wide and 25 cm high in front of her right shoulder; the target is
# 15 cm behind the panel and 12 cm to the left of the slit's edge, so the straight way from
# the hand is through the panel. Right arm and torso.
name: panel-opening-female-p5
description: "P5 woman, standing, right arm + torso: through a 10 x 25 cm slit in a panel to a point behind it"
units: {length: cm, angle: deg}
robot: {preset: manikin, member: female P5}
start: standing
target: [45, -5, 110]
tolerance: 1
obstacles:
  # the panel, 2 cm thick (x 30..32), y -70..70, z 40..180; the slit y -22..-12, z 100..125
  - {type: box, name: panel_left, center: [31, 29, 110], size: [2, 82, 140]}
  - {type: box, name: panel_right, center: [31, -46, 110], size: [2, 48, 140]}
  - {type: box, name: panel_bottom, center: [31, -17, 70], size: [2, 10, 60]}
  - {type: box, name: panel_top, center: [31, -17, 152.5], size: [2, 10, 55]}
planner: {algorithm: soo, step: 3, active: [right_arm, torso], self_collision: true, resolution: 0.5, escape: {time_limit: 2.0}}
