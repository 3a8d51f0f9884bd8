name: planar-4r
description: >-
  Planar 4R arm with decreasing links (0.5, 0.4, 0.35, 0.25 m) and joint limits of
  +-150 degrees on the outer joints: redundancy r = 2 for a position task.
planar:
  joints:
    - { name: j1, length: 0.5, limits: { lower_deg: -180, upper_deg: 180 }, radius: 0.03 }
    - { name: j2, length: 0.4, limits: { lower_deg: -150, upper_deg: 150 }, radius: 0.025 }
    - { name: j3, length: 0.35, limits: { lower_deg: -150, upper_deg: 150 }, radius: 0.02 }
    - { name: j4, length: 0.25, limits: { lower_deg: -150, upper_deg: 150 }, radius: 0.015 }
home_deg: [0, 45, 45, 45]
task: { type: position }
