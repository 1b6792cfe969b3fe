<?xml version="1.0"?>
<robot name="r">
  <link name="base_footprint"/> <link name="l1"/> <link name="arm_tool_link"/>
  <joint name="j1" type="revolute"><parent link="base_footprint"/><child link="l1"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1"/></joint>
  <joint name="j2" type="fixed"><parent link="l1"/><child link="arm_tool_link"/>
    <origin xyz="0 0 0.1"/></joint>
  <link name="a"/> <link name="b"/>
  <joint name="fa" type="fixed"><parent link="base_footprint"/><child link="a"/><origin xyz="1.7e308 0 0"/></joint>
  <joint name="fb" type="fixed"><parent link="a"/><child link="b"/><origin xyz="1.7e308 0 0"/></joint>
</robot>
