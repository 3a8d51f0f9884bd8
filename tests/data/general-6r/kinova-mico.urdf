<?xml version="1.0"?>
<!-- kinova-mico: written by generate.py from Kinova, DH Parameters of Mico v1.0.1 (2013), as in Corke's mdl_mico: aa = pi / 6. -->
<robot name="kinova-mico">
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
    <origin xyz="0 0 0.2755" rpy="1.5707963267948966 -0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318531" upper="6.28318531" effort="100" velocity="3"/>
  </joint>
  <link name="link3"/>
  <joint name="j3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.29 0 0" rpy="3.1415926535897931 -0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318531" upper="6.28318531" effort="100" velocity="3"/>
  </joint>
  <link name="link4"/>
  <joint name="j4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0 0 -0.007" rpy="1.5707963267948966 -0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318531" upper="6.28318531" effort="100" velocity="3"/>
  </joint>
  <link name="link5"/>
  <joint name="j5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 -0.166081655" rpy="1.0471975511965976 -0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318531" upper="6.28318531" effort="100" velocity="3"/>
  </joint>
  <link name="link6"/>
  <joint name="j6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 -0.0855633099" rpy="1.0471975511965976 -0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318531" upper="6.28318531" effort="100" velocity="3"/>
  </joint>
  <link name="tool"/>
  <joint name="tool_joint" type="fixed">
    <parent link="link6"/>
    <child link="tool"/>
    <origin xyz="0 0 -0.202781655" rpy="3.1415926535897931 -0 0"/>
  </joint>
</robot>
