# Maintenance: reach a part inside a housing through a 20 x 20 cm access opening, behind a
# bracket. The P50 man stands in front of the housing and uses his right arm alone.
# SOO alone stalls (housing-male-p50.yaml: the hand wedged under the front wall, 33 cm short).
# Here a motion-capture demonstration is the co-operating agent, as in the design paper: at
# the stall the recording, retargeted onto the member, takes the arm from the recorded
# posture nearest the trapped one through the opening, and SOO finishes the reach.
# housing-demo.trc is NOT a person's recording: tools/gen_mocap_demo.cpp made it from a known
# collision-free motion (the plan of housing-male-p50-guide.yaml) with 1 mm of marker noise,
# 13 markers at 25 Hz (the upper_body_13 mapping, in the scene's frame).
name: housing-male-p50-mocap
description: "SOO with a motion-capture demonstration at the stall."
units: {length: cm, angle: deg}
robot: {preset: manikin, member: male P50}
# standing, arms hanging with the elbows bent 20 deg (the default start)
# the part: behind the bracket, 17 cm inside the front wall, below the opening's middle
target: [46, -20, 109]
tolerance: 1.5
obstacles:
  # the housing: x 27..62 cm (front wall 27..29), y -45..5, z 85..135, walls 2 cm thick, on a
  # stand 84 cm high; the access opening in the front wall is 20 x 20 cm at y -30..-10,
  # z 102..122
  - {type: box, name: front_top, center: [28, -20, 128.5], size: [2, 50, 13]}
  - {type: box, name: front_bottom, center: [28, -20, 93.5], size: [2, 50, 17]}
  - {type: box, name: front_right, center: [28, -37.5, 112], size: [2, 15, 20]}
  - {type: box, name: front_left, center: [28, -2.5, 112], size: [2, 15, 20]}
  - {type: box, name: back, center: [61, -20, 110], size: [2, 50, 50]}
  - {type: box, name: top, center: [44.5, -20, 134], size: [35, 50, 2]}
  - {type: box, name: bottom, center: [44.5, -20, 86], size: [35, 50, 2]}
  - {type: box, name: side_right, center: [44.5, -44, 110], size: [35, 2, 50]}
  - {type: box, name: side_left, center: [44.5, 4, 110], size: [35, 2, 50]}
  # a bracket hanging from the housing's top 8 cm behind the opening, over the part: the way
  # in is the lower 14 cm of the opening
  - {type: box, name: bracket, center: [37, -20, 124.5], size: [2, 30, 17]}
  - {type: box, name: stand, center: [44.5, -20, 42], size: [35, 50, 84]}
planner: {algorithm: soo, step: 3, active: [right_arm], self_collision: true, resolution: 0.5}
interventions:
  # on the first stall: follow the demonstration (the demonstrator is a P50 man; another
  # member gets the demonstrator's joint angles on their own body)
  - {on_stall: 1, mocap: housing-demo.trc, mapping: upper_body_13, subject: male P50}
evaluation:
  members: [male P50, female P5]
