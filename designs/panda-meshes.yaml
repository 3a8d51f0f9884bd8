name: panda-meshes
description: >-
  The Panda from its URDF to the TCP, colliding with its own collision meshes (the STL
  files of example-robot-data, each link's convex hull per piece) and checked against
  itself; held at a fixed downward tool orientation for workspace studies.
urdf:
  file: ../tests/data/robots/panda.urdf
  tip: panda_hand_tcp
collision: urdf
task:
  type: position_orientation
  rpy_deg: [180, 0, 0]
