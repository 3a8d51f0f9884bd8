name: ur5-like-6r
description: >-
  Universal Robots UR5 geometry as standard Denavit-Hartenberg rows (the published UR5
  parameters), joint limits of +-360 degrees (elbow +-180). Non-redundant for a full
  pose; held at a fixed downward tool orientation for workspace studies.
spatial:
  dh: standard
  joints:
    - { name: shoulder_pan, dh: { d: 0.089159, alpha_deg: 90 }, limits: { lower_deg: -360, upper_deg: 360, velocity: 3.15, effort: 150 }, radius: 0.06 }
    - { name: shoulder_lift, dh: { a: -0.425 }, limits: { lower_deg: -360, upper_deg: 360, velocity: 3.15, effort: 150 }, radius: 0.05 }
    - { name: elbow, dh: { a: -0.39225 }, limits: { lower_deg: -180, upper_deg: 180, velocity: 3.15, effort: 150 }, radius: 0.04 }
    - { name: wrist_1, dh: { d: 0.10915, alpha_deg: 90 }, limits: { lower_deg: -360, upper_deg: 360, velocity: 3.2, effort: 28 }, radius: 0.04 }
    - { name: wrist_2, dh: { d: 0.09465, alpha_deg: -90 }, limits: { lower_deg: -360, upper_deg: 360, velocity: 3.2, effort: 28 }, radius: 0.04 }
    - { name: wrist_3, dh: { d: 0.0823 }, limits: { lower_deg: -360, upper_deg: 360, velocity: 3.2, effort: 28 }, radius: 0.04 }
home_deg: [0, -90, 90, -90, -90, 0]
# The capsules lie along the Denavit-Hartenberg segments, not the links: they give the
# clearance to obstacles, but the real wrist is offset from the forearm, so checked
# against each other they would call free postures colliding. Its URDF's meshes
# (tests/data/robots/ur5.urdf) are the model for self-collision.
self_collision: { enabled: false }
task:
  type: position_orientation
  rpy_deg: [180, 0, 0]
