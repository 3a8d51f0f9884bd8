name: clutter
description: >-
  Spatial shapes of every kind around a Panda-sized arm: a ball, a capsule, and a
  wedge given as the convex hull of its corners.
spatial:
  - name: ball
    shape: { type: sphere, radius: 0.12 }
    pose: { xyz: [0.45, 0.35, 0.45] }
  - name: bar
    shape: { type: capsule, length: 0.6, radius: 0.03 }
    pose: { xyz: [-0.4, 0.3, 0.5], rpy_deg: [90, 0, 0] }
  - name: wedge
    shape: { type: convex_hull, points: [[0, 0, 0], [0.3, 0, 0], [0, 0.3, 0], [0, 0, 0.2], [0.3, 0, 0.2], [0, 0.3, 0.2]] }
    pose: { xyz: [0.3, -0.5, 0.0] }
    margin: 0.01
