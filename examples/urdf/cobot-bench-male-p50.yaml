# A person and a cobot sharing a workstation: the P50 man reaches for a part on the bench while
# a UR5-like cobot (ur5.urdf) stands at the bench's far corner with its arm raised over the
# bench. The cobot is an obstacle at that configuration (docs/urdf.md, "A cobot beside the
# manikin"): its links become obstacles cobot/<link>.
name: cobot-bench-male-p50
description: "Reaching beside a cobot that holds its arm over the bench"
units: {length: cm, angle: deg}
robot: {preset: manikin, member: male P50}
target: [50, -10, 100]
tolerance: 1.5
obstacles:
  - {type: box, name: bench, center: [60, 0, 45], size: [60, 120, 90]}
  - type: robot
    name: cobot
    urdf: ur5.urdf
    base: {position: [85, 50, 90], rotation: [0, 0, 180]}
    joints: {shoulder_pan_joint: -20, shoulder_lift_joint: -70, elbow_joint: 70, wrist_1_joint: -90}
planner: {algorithm: soo-auto, active: [right_arm], step: 3}
