name: planar-3r-tight
description: >-
  designs/planar-3r.yaml with tight position, speed and torque limits, for the test that
  the torque QP keeps within them.
planar:
  joints:
    - name: j1
      length: 1.0
      limits: { velocity: 2.0, effort: 14, lower_deg: -60, upper_deg: 60 }
      inertial: { mass: 1.0, com: [0.5, 0, 0], inertia: { ixx: 0.0001, iyy: 0.08333333333333333, izz: 0.08333333333333333 } }
    - name: j2
      length: 1.0
      limits: { velocity: 2.0, effort: 8, lower_deg: -150, upper_deg: 150 }
      inertial: { mass: 1.0, com: [0.5, 0, 0], inertia: { ixx: 0.0001, iyy: 0.08333333333333333, izz: 0.08333333333333333 } }
    - name: j3
      length: 1.0
      limits: { velocity: 2.0, effort: 4, lower_deg: -150, upper_deg: 150 }
      inertial: { mass: 1.0, com: [0.5, 0, 0], inertia: { ixx: 0.0001, iyy: 0.08333333333333333, izz: 0.08333333333333333 } }
home_deg: [0, 90, -90]
task: { type: position }
