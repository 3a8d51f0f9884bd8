name: planar-2r-long
description: >-
  Planar 2R arm with two 1.5 m links: the non-redundant counterpart of planar-3r (same
  3 m reach) for the seed's design claim. Folded (q2 = +-pi) it is singular at the base.
planar:
  joints:
    - { name: j1, length: 1.5, limits: { velocity: 3.0, effort: 100 } }
    - { name: j2, length: 1.5, limits: { velocity: 3.0, effort: 60 } }
home_deg: [0, 90]
task: { type: position }
# The same requirements as planar-3r: this design fails the reach-behind area (it reaches
# as deep behind the wall as the 3R, but over less area). `redarm check` exits 1 on it.
requirements:
  scenes: [../obstacles/wall.yaml]
  figures:
    - { figure: w_free, min: 25.0 }
    - { figure: reach_behind_area, obstacle: wall, min: 1.4 }
    - { figure: reach_behind_depth, obstacle: wall, min: 0.9 }
    - { figure: singular_interior, max: 0.005 }
