name: panda-urdf
description: >-
  The reference Panda URDF to its TCP, colliding as capsules of these radii (its
  collision meshes are designs/panda-meshes.yaml).
urdf:
  file: ../tests/data/robots/panda.urdf
  tip: panda_hand_tcp
  joints:
    panda_joint1: { radius: 0.06 }
    panda_joint2: { radius: 0.06 }
    panda_joint3: { radius: 0.06 }
    panda_joint4: { radius: 0.06 }
    panda_joint5: { radius: 0.06 }
    panda_joint6: { radius: 0.05 }
    panda_joint7: { radius: 0.04 }
collision: capsules
task:
  type: position_orientation
  rpy_deg: [180, 0, 0]
