name: table
description: >-
  A table top in front of a Panda-sized arm (base at the origin, z up): 0.8 x 1.2 m,
  4 cm thick, its upper surface 0.20 m above the base plane, its near edge 0.30 m from
  the base. The arm must reach over it and under it.
spatial:
  - name: table-top
    shape: { type: box, size: [0.8, 1.2, 0.04] }
    pose: { xyz: [0.7, 0.0, 0.18] }
