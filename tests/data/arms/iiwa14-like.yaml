name: iiwa14-like
description: >-
  KUKA LBR iiwa 14 R820 as standard Denavit-Hartenberg rows (d = 0.36, 0.42, 0.4 and
  0.126 m to the flange, alternating +-90 deg twists: a spherical shoulder and wrist),
  with the axis ranges of KUKA's data sheet (+-170, +-120, +-170, +-120, +-170, +-120,
  +-175 deg). For the arm-angle and held-joint IK tests.
spatial:
  dh: standard
  joints:
    - { name: a1, dh: { d: 0.36, alpha_deg: -90 }, limits: { lower_deg: -170, upper_deg: 170, velocity: 1.48, effort: 320 } }
    - { name: a2, dh: { alpha_deg: 90 }, limits: { lower_deg: -120, upper_deg: 120, velocity: 1.48, effort: 320 } }
    - { name: a3, dh: { d: 0.42, alpha_deg: 90 }, limits: { lower_deg: -170, upper_deg: 170, velocity: 1.75, effort: 176 } }
    - { name: a4, dh: { alpha_deg: -90 }, limits: { lower_deg: -120, upper_deg: 120, velocity: 1.31, effort: 176 } }
    - { name: a5, dh: { d: 0.4, alpha_deg: -90 }, limits: { lower_deg: -170, upper_deg: 170, velocity: 2.27, effort: 110 } }
    - { name: a6, dh: { alpha_deg: 90 }, limits: { lower_deg: -120, upper_deg: 120, velocity: 2.36, effort: 40 } }
    - { name: a7, dh: { d: 0.126 }, limits: { lower_deg: -175, upper_deg: 175, velocity: 2.36, effort: 40 } }
home_deg: [0, 30, 0, -60, 0, 90, 0]
task: { type: position_orientation, rpy_deg: [180, 0, 0] }
