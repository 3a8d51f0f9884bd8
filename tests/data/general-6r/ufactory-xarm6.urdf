<?xml version="1.0"?>
<!-- ufactory-xarm6: written by generate.py from UFactory xArm developer documentation, xArm6 kinematic parameters (standard DH; a2 = sqrt(284.5^2 + 53.5^2), T2_offset = -atan(284.5 / 53.5)). -->
<robot name="ufactory-xarm6">
  <link name="base"/>
  <link name="link1"/>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 -0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318531" upper="6.28318531" effort="100" velocity="3"/>
  </joint>
  <link name="link2"/>
  <joint name="j2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.267" rpy="-1.5707963267948963 -1.3849178728701894 -3.2561870500693649e-16"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.059" upper="2.0944" effort="100" velocity="3"/>
  </joint>
  <link name="link3"/>
  <joint name="j3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.289486615 0 0" rpy="0 -0 1.3849178728701894"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.927" upper="0.19198" effort="100" velocity="3"/>
  </joint>
  <link name="link4"/>
  <joint name="j4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.0775 0 0" rpy="-1.5707963267948966 -0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318531" upper="6.28318531" effort="100" velocity="3"/>
  </joint>
  <link name="link5"/>
  <joint name="j5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 0.3425" rpy="1.5707963267948966 -0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.69297" upper="3.14159265" effort="100" velocity="3"/>
  </joint>
  <link name="link6"/>
  <joint name="j6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0.076 0 0" rpy="-1.5707963267948966 -0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318531" upper="6.28318531" effort="100" velocity="3"/>
  </joint>
  <link name="tool"/>
  <joint name="tool_joint" type="fixed">
    <parent link="link6"/>
    <child link="tool"/>
    <origin xyz="0 0 0.097" rpy="0 -0 0"/>
  </joint>
</robot>
