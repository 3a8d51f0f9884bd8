name: wall
description: >-
  A wall in front of a planar arm of reach 3 m: 0.2 m thick, 2 m long, its near face
  1.5 m from the base. Reaching behind it takes a bent elbow.
planar:
  - name: wall
    shape: { type: box, size: [0.2, 2.0] }
    pose: { xy: [1.6, 0.0] }
