<?xml version="1.0"?>
<robot name="r">
  <link name="base_footprint"/> <link name="l1"/> <link name="arm_tool_link"/>
  <joint name="j1" type="revolute"><parent link="base_footprint"/><child link="l1"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1"/></joint>
  <joint name="j2" type="fixed"><parent link="l1"/><child link="arm_tool_link"/>
    <origin xyz="0 0 0.1"/></joint>
  <link name="fl"><collision><geometry><cylinder radius="0.1" length="0.05"/></geometry></collision></link>
  <joint name="fl_joint" type="continuous"><parent link="base_footprint"/><child link="fl"/>
    <origin xyz="1.7e+308 1.7e+308 0.1"/><axis xyz="0 1 0"/><limit velocity="10"/></joint>
  <link name="fr"><collision><geometry><cylinder radius="0.1" length="0.05"/></geometry></collision></link>
  <joint name="fr_joint" type="continuous"><parent link="base_footprint"/><child link="fr"/>
    <origin xyz="1.7e+308 -1.7e+308 0.1"/><axis xyz="0 1 0"/><limit velocity="10"/></joint>
  <link name="rl"><collision><geometry><cylinder radius="0.1" length="0.05"/></geometry></collision></link>
  <joint name="rl_joint" type="continuous"><parent link="base_footprint"/><child link="rl"/>
    <origin xyz="-1.7e+308 1.7e+308 0.1"/><axis xyz="0 1 0"/><limit velocity="10"/></joint>
  <link name="rr"><collision><geometry><cylinder radius="0.1" length="0.05"/></geometry></collision></link>
  <joint name="rr_joint" type="continuous"><parent link="base_footprint"/><child link="rr"/>
    <origin xyz="-1.7e+308 -1.7e+308 0.1"/><axis xyz="0 1 0"/><limit velocity="10"/></joint>
</robot>
