<?xml version="1.0"?>
<!-- Generated from the robot's configuration by stoch-robot's describe subcommand (urdf flag; a comment may not hold two hyphens in a row). The knee joints are the flexion (shank relative to thigh); the knee servo drives the shank's absolute angle. -->
<robot name="stoch">
  <link name="trunk">
    <visual><origin xyz="0 0 -0.035"/><geometry><box size="0.4 0.2 0.08"/></geometry></visual>
    <inertial><origin xyz="0 0 -0.035"/><mass value="3.1"/><inertia ixx="0.011986666666666668" ixy="0" ixz="0" iyy="0.04298666666666667" iyz="0" izz="0.05166666666666667"/></inertial>
  </link>
  <link name="fl_hip"/>
  <joint name="fl_mount" type="fixed"><parent link="trunk"/><child link="fl_hip"/><origin xyz="0.125 0.12 0"/></joint>
  <link name="fl_thigh">
    <visual><origin xyz="0 0 -0.06"/><geometry><cylinder radius="0.008" length="0.12"/></geometry></visual>
    <inertial><origin xyz="0 0 -0.06"/><mass value="0.047"/><inertia ixx="0.000056399999999999995" ixy="0" ixz="0" iyy="0.000056399999999999995" iyz="0" izz="0.000001"/></inertial>
  </link>
  <link name="fl_shank">
    <visual><origin xyz="0 0 -0.06"/><geometry><cylinder radius="0.006" length="0.12"/></geometry></visual>
    <inertial><origin xyz="0 0 -0.06"/><mass value="0.047"/><inertia ixx="0.000056399999999999995" ixy="0" ixz="0" iyy="0.000056399999999999995" iyz="0" izz="0.000001"/></inertial>
    <collision><origin xyz="0 0 -0.11"/><geometry><sphere radius="0.01"/></geometry></collision>
  </link>
  <link name="fl_foot"/>
  <joint name="fl_hip_joint" type="revolute"><parent link="fl_hip"/><child link="fl_thigh"/><origin xyz="0 0 0"/><axis xyz="0 -1 0"/><limit lower="-1.3710837068545991" upper="0.19971261994029743" effort="2.84" velocity="8.04596785169386"/></joint>
  <joint name="fl_knee_joint" type="revolute"><parent link="fl_thigh"/><child link="fl_shank"/><origin xyz="0 0 -0.12"/><axis xyz="0 -1 0"/><limit lower="0" upper="3.1784997267077806" effort="3.43" velocity="8.04596785169386"/></joint>
  <joint name="fl_foot_point" type="fixed"><parent link="fl_shank"/><child link="fl_foot"/><origin xyz="0 0 -0.12"/></joint>
  <link name="fr_hip"/>
  <joint name="fr_mount" type="fixed"><parent link="trunk"/><child link="fr_hip"/><origin xyz="0.125 -0.12 0"/></joint>
  <link name="fr_thigh">
    <visual><origin xyz="0 0 -0.06"/><geometry><cylinder radius="0.008" length="0.12"/></geometry></visual>
    <inertial><origin xyz="0 0 -0.06"/><mass value="0.047"/><inertia ixx="0.000056399999999999995" ixy="0" ixz="0" iyy="0.000056399999999999995" iyz="0" izz="0.000001"/></inertial>
  </link>
  <link name="fr_shank">
    <visual><origin xyz="0 0 -0.06"/><geometry><cylinder radius="0.006" length="0.12"/></geometry></visual>
    <inertial><origin xyz="0 0 -0.06"/><mass value="0.047"/><inertia ixx="0.000056399999999999995" ixy="0" ixz="0" iyy="0.000056399999999999995" iyz="0" izz="0.000001"/></inertial>
    <collision><origin xyz="0 0 -0.11"/><geometry><sphere radius="0.01"/></geometry></collision>
  </link>
  <link name="fr_foot"/>
  <joint name="fr_hip_joint" type="revolute"><parent link="fr_hip"/><child link="fr_thigh"/><origin xyz="0 0 0"/><axis xyz="0 -1 0"/><limit lower="-1.3710837068545991" upper="0.19971261994029743" effort="2.84" velocity="8.04596785169386"/></joint>
  <joint name="fr_knee_joint" type="revolute"><parent link="fr_thigh"/><child link="fr_shank"/><origin xyz="0 0 -0.12"/><axis xyz="0 -1 0"/><limit lower="0" upper="3.1784997267077806" effort="3.43" velocity="8.04596785169386"/></joint>
  <joint name="fr_foot_point" type="fixed"><parent link="fr_shank"/><child link="fr_foot"/><origin xyz="0 0 -0.12"/></joint>
  <link name="hl_hip"/>
  <joint name="hl_mount" type="fixed"><parent link="trunk"/><child link="hl_hip"/><origin xyz="-0.125 0.12 0"/></joint>
  <link name="hl_thigh">
    <visual><origin xyz="0 0 -0.06"/><geometry><cylinder radius="0.008" length="0.12"/></geometry></visual>
    <inertial><origin xyz="0 0 -0.06"/><mass value="0.047"/><inertia ixx="0.000056399999999999995" ixy="0" ixz="0" iyy="0.000056399999999999995" iyz="0" izz="0.000001"/></inertial>
  </link>
  <link name="hl_shank">
    <visual><origin xyz="0 0 -0.06"/><geometry><cylinder radius="0.006" length="0.12"/></geometry></visual>
    <inertial><origin xyz="0 0 -0.06"/><mass value="0.047"/><inertia ixx="0.000056399999999999995" ixy="0" ixz="0" iyy="0.000056399999999999995" iyz="0" izz="0.000001"/></inertial>
    <collision><origin xyz="0 0 -0.11"/><geometry><sphere radius="0.01"/></geometry></collision>
  </link>
  <link name="hl_foot"/>
  <joint name="hl_hip_joint" type="revolute"><parent link="hl_hip"/><child link="hl_thigh"/><origin xyz="0 0 0"/><axis xyz="0 -1 0"/><limit lower="-1.3710837068545991" upper="0.19971261994029743" effort="2.84" velocity="8.04596785169386"/></joint>
  <joint name="hl_knee_joint" type="revolute"><parent link="hl_thigh"/><child link="hl_shank"/><origin xyz="0 0 -0.12"/><axis xyz="0 -1 0"/><limit lower="0" upper="3.1784997267077806" effort="3.43" velocity="8.04596785169386"/></joint>
  <joint name="hl_foot_point" type="fixed"><parent link="hl_shank"/><child link="hl_foot"/><origin xyz="0 0 -0.12"/></joint>
  <link name="hr_hip"/>
  <joint name="hr_mount" type="fixed"><parent link="trunk"/><child link="hr_hip"/><origin xyz="-0.125 -0.12 0"/></joint>
  <link name="hr_thigh">
    <visual><origin xyz="0 0 -0.06"/><geometry><cylinder radius="0.008" length="0.12"/></geometry></visual>
    <inertial><origin xyz="0 0 -0.06"/><mass value="0.047"/><inertia ixx="0.000056399999999999995" ixy="0" ixz="0" iyy="0.000056399999999999995" iyz="0" izz="0.000001"/></inertial>
  </link>
  <link name="hr_shank">
    <visual><origin xyz="0 0 -0.06"/><geometry><cylinder radius="0.006" length="0.12"/></geometry></visual>
    <inertial><origin xyz="0 0 -0.06"/><mass value="0.047"/><inertia ixx="0.000056399999999999995" ixy="0" ixz="0" iyy="0.000056399999999999995" iyz="0" izz="0.000001"/></inertial>
    <collision><origin xyz="0 0 -0.11"/><geometry><sphere radius="0.01"/></geometry></collision>
  </link>
  <link name="hr_foot"/>
  <joint name="hr_hip_joint" type="revolute"><parent link="hr_hip"/><child link="hr_thigh"/><origin xyz="0 0 0"/><axis xyz="0 -1 0"/><limit lower="-1.3710837068545991" upper="0.19971261994029743" effort="2.84" velocity="8.04596785169386"/></joint>
  <joint name="hr_knee_joint" type="revolute"><parent link="hr_thigh"/><child link="hr_shank"/><origin xyz="0 0 -0.12"/><axis xyz="0 -1 0"/><limit lower="0" upper="3.1784997267077806" effort="3.43" velocity="8.04596785169386"/></joint>
  <joint name="hr_foot_point" type="fixed"><parent link="hr_shank"/><child link="hr_foot"/><origin xyz="0 0 -0.12"/></joint>
</robot>
