name: shelf-mesh
description: >-
  The shelf of shelf.yaml as a CAD cell would give it: its two boards and back panel
  as one STL file (metres; three closed boxes, each its own convex piece, so the
  default `parts` mode is exact), and the round post beside it as a primitive.
spatial:
  - name: shelf
    shape: { type: mesh, file: shelf.stl }
  - name: post
    shape: { type: cylinder, radius: 0.04, length: 1.0 }
    pose: { xyz: [0.3, -0.55, 0.5] }
    margin: 0.01
