name: planar-2r
description: >-
  Non-redundant planar 2R arm, 1.5 m of reach, for comparison with the 3R of the same
  reach. No joint limits.
planar:
  joints:
    - { name: shoulder, length: 0.75 }
    - { name: elbow, length: 0.75 }
home_deg: [0, 90]
task: { type: position }
