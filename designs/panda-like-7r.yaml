name: panda-like-7r
description: >-
  Franka Panda geometry as modified (Craig) Denavit-Hartenberg rows, limits and link
  inertials (links 1-7, without the hand) from the Panda URDF; the tool is the hand's
  TCP. Held at a fixed downward tool orientation for workspace studies.
spatial:
  dh: modified
  joints:
    - name: panda_joint1
      dh: { a: 0, d: 0.333, alpha_deg: 0 }
      limits: { lower: -2.8973, upper: 2.8973, velocity: 2.175, effort: 87.0 }
      radius: 0.06
      inertial:
        mass: 4.970684
        com: [0.003875, 0.002081, -0.04762]
        inertia: { ixx: 0.70337, ixy: -0.000139, ixz: 0.006772, iyy: 0.70661, iyz: 0.019169, izz: 0.009117 }
    - name: panda_joint2
      dh: { a: 0, d: 0, alpha_deg: -90 }
      limits: { lower: -1.7628, upper: 1.7628, velocity: 2.175, effort: 87.0 }
      radius: 0.06
      inertial:
        mass: 0.646926
        com: [-0.003141, -0.02872, 0.003495]
        inertia: { ixx: 0.007962, ixy: -0.003925, ixz: 0.010254, iyy: 0.02811, iyz: 0.000704, izz: 0.025995 }
    - name: panda_joint3
      dh: { a: 0, d: 0.316, alpha_deg: 90 }
      limits: { lower: -2.8973, upper: 2.8973, velocity: 2.175, effort: 87.0 }
      radius: 0.06
      inertial:
        mass: 3.228604
        com: [0.027518, 0.039252, -0.066502]
        inertia: { ixx: 0.037242, ixy: -0.004761, ixz: -0.011396, iyy: 0.036155, iyz: -0.012805, izz: 0.01083 }
    - name: panda_joint4
      dh: { a: 0.0825, d: 0, alpha_deg: 90 }
      limits: { lower: -3.0718, upper: -0.0698, velocity: 2.175, effort: 87.0 }
      radius: 0.06
      inertial:
        mass: 3.587895
        com: [-0.05317, 0.104419, 0.027454]
        inertia: { ixx: 0.025853, ixy: 0.007796, ixz: -0.001332, iyy: 0.019552, iyz: 0.008641, izz: 0.028323 }
    - name: panda_joint5
      dh: { a: -0.0825, d: 0.384, alpha_deg: -90 }
      limits: { lower: -2.8973, upper: 2.8973, velocity: 2.61, effort: 12.0 }
      radius: 0.06
      inertial:
        mass: 1.225946
        com: [-0.011953, 0.041065, -0.038437]
        inertia: { ixx: 0.035549, ixy: -0.002117, ixz: -0.004037, iyy: 0.029474, iyz: 0.000229, izz: 0.008627 }
    - name: panda_joint6
      dh: { a: 0, d: 0, alpha_deg: 90 }
      limits: { lower: -0.0175, upper: 3.7525, velocity: 2.61, effort: 12.0 }
      radius: 0.06
      inertial:
        mass: 1.666555
        com: [0.060149, -0.014117, -0.010517]
        inertia: { ixx: 0.001964, ixy: 0.000109, ixz: -0.001158, iyy: 0.004354, iyz: 0.000341, izz: 0.005433 }
    - name: panda_joint7
      dh: { a: 0.088, d: 0, alpha_deg: 90 }
      limits: { lower: -2.8973, upper: 2.8973, velocity: 2.61, effort: 12.0 }
      radius: 0.06
      inertial:
        mass: 0.735522
        com: [0.010517, -0.004252, 0.061597]
        inertia: { ixx: 0.012516, ixy: -0.000428, ixz: -0.001196, iyy: 0.010027, iyz: -0.000741, izz: 0.004815 }
  # Flange (d = 0.107), hand turned -45 deg about z, TCP 0.1034 further along z.
  tool: { xyz: [0, 0, 0.2104], rpy_deg: [0, 0, -45] }
home: [0, -0.785398, 0, -2.356194, 0, 1.570796, 0.785398]
task:
  type: position_orientation
  rpy_deg: [180, 0, 0]
requirements:
  scenes: [../obstacles/table.yaml]
  resolution: 17
  figures:
    - { figure: w_free, min: 1.6 }
    - { figure: excluded, max: 0.5 }
    - { figure: sigma_min_median, min: 0.1 }
