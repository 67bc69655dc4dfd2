<?xml version="1.0"?>
<robot name="arm">
  <link name="base">
    <collision><origin xyz="0 0 0.1"/><geometry><sphere radius="0.05"/></geometry></collision>
  </link>
  <link name="l1">
    <visual><geometry><mesh filename="package://nowhere/l1.stl"/></geometry></visual>
    <collision name="c1"><origin xyz="0 0 0.2"/><geometry><cylinder radius="0.03" length="0.4"/></geometry></collision>
    <collision><geometry><mesh filename="meshes/missing.stl"/></geometry></collision>
  </link>
  <link name="l2"/>
  <link name="l3">
    <collision><origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/><geometry><box size="0.1 0.2 0.6"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute">
    <origin xyz="0 0 0.3" rpy="0.1 0.2 0.3"/>
    <parent link="base"/><child link="l1"/>
    <axis xyz="0 2 0"/>
    <limit lower="-1" upper="1.5" effort="1" velocity="1"/>
  </joint>
  <joint name="jf" type="fixed">
    <origin xyz="0 0 0.4" rpy="0 0 1.5707963267948966"/>
    <parent link="l1"/><child link="l2"/>
  </joint>
  <joint name="j3" type="continuous">
    <origin xyz="0.1 0 0"/>
    <parent link="l2"/><child link="l3"/>
    <axis xyz="1 0 0"/>
  </joint>
</robot>
