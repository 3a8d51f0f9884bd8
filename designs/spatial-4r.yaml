name: spatial-4r
description: >-
  A small spatial arm given by joint origins and axes (so a study can vary its axis
  layout): a base turning about z, then a shoulder, an elbow and a wrist about y, links
  of 0.35, 0.30 and 0.20 m. Redundant (r = 1) for a position task.
spatial:
  joints:
    - { name: base, origin: { xyz: [0, 0, 0.3] }, axis: [0, 0, 1], radius: 0.03 }
    - { name: shoulder, axis: [0, 1, 0], radius: 0.03 }
    - { name: elbow, origin: { xyz: [0.35, 0, 0] }, axis: [0, 1, 0], radius: 0.025 }
    - { name: wrist, origin: { xyz: [0.30, 0, 0] }, axis: [0, 1, 0], radius: 0.02 }
  tool: { xyz: [0.20, 0, 0] }
task: { type: position }
