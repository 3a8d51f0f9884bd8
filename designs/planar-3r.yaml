name: planar-3r
description: >-
  Planar 3R arm with three unit links and no joint limits: redundant (r = 1) for a
  position task. Uniform slender links of 1 kg (inertia m l^2 / 12 about the centre),
  moving in a horizontal plane.
planar:
  joints:
    - name: j1
      length: 1.0
      limits: { velocity: 3.0, effort: 100 }
      inertial: { mass: 1.0, com: [0.5, 0, 0], inertia: { ixx: 0.0001, iyy: 0.08333333333333333, izz: 0.08333333333333333 } }
    - name: j2
      length: 1.0
      limits: { velocity: 3.0, effort: 60 }
      inertial: { mass: 1.0, com: [0.5, 0, 0], inertia: { ixx: 0.0001, iyy: 0.08333333333333333, izz: 0.08333333333333333 } }
    - name: j3
      length: 1.0
      limits: { velocity: 3.0, effort: 30 }
      inertial: { mass: 1.0, com: [0.5, 0, 0], inertia: { ixx: 0.0001, iyy: 0.08333333333333333, izz: 0.08333333333333333 } }
home_deg: [0, 90, -90]
task: { type: position }
requirements:
  scenes: [../obstacles/wall.yaml]
  figures:
    - { figure: w_free, min: 25.0 }
    - { figure: reach_behind_area, obstacle: wall, min: 1.4 }
    - { figure: reach_behind_depth, obstacle: wall, min: 0.9 }
    - { figure: singular_interior, max: 0.005 }
