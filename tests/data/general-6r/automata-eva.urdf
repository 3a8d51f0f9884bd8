<?xml version="1.0"?>
<!-- automata-eva: written by generate.py from robotkinematicscatalogue (SaltworkerMLU), Automata_EVA (modified DH). -->
<robot name="automata-eva">
  <link name="base"/>
  <link name="link1"/>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 -0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.12413936" upper="3.12413936" effort="100" velocity="3"/>
  </joint>
  <link name="link2"/>
  <joint name="j2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.056 0 0.283" rpy="-1.5707963267948966 -1.5707963267948966 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.70526034" upper="1.22173048" effort="100" velocity="3"/>
  </joint>
  <link name="link3"/>
  <joint name="j3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.205 0 0" rpy="0 -0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.7925268" upper="0.785398163" effort="100" velocity="3"/>
  </joint>
  <link name="link4"/>
  <joint name="j4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.056 0 0" rpy="-1.5707963267948966 -0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.12413936" upper="3.12413936" effort="100" velocity="3"/>
  </joint>
  <link name="link5"/>
  <joint name="j5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 0.291" rpy="1.5707963267948966 -0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.70526034" upper="0.174532925" effort="100" velocity="3"/>
  </joint>
  <link name="link6"/>
  <joint name="j6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0.065 0 0" rpy="1.5707963267948966 1.2246467991473532e-16 3.1415926535897931"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.12413936" upper="3.12413936" effort="100" velocity="3"/>
  </joint>
  <link name="tool"/>
  <joint name="tool_joint" type="fixed">
    <parent link="link6"/>
    <child link="tool"/>
    <origin xyz="0 0 0.104" rpy="0 0 0"/>
  </joint>
</robot>
