<?xml version="1.0"?>
<!-- The real SSRMS (Canadarm2), from P. K. Nguyen and P. C. Hughes, "Teleoperation: from the
     space shuttle to the space station", Progress in Astronautics and Aeronautics 161 (1994).
     Joint origins relative to the previous joint; all frames parallel at zero angles.
     Bodies B1 (base) .. B8 (end-effector); inertias about each body's joint-side frame with the
     COM there, as the source gives them. The source's product of inertia Ixy is entered as the
     tensor element ixy. Limits ±270°, joint speed 4°/s, torque 2332 N·m. -->
<robot name="canadarm2">
  <link name="B1">
    <inertial><origin xyz="0 0 0"/><mass value="243.66"/>
      <inertia ixx="9.336" iyy="44.413" izz="44.413" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="B2">
    <inertial><origin xyz="0 0 0"/><mass value="105.98"/>
      <inertia ixx="12.19" iyy="12.13" izz="3.061" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="B3">
    <inertial><origin xyz="0 0 0"/><mass value="105.98"/>
      <inertia ixx="8.088" iyy="3.061" izz="8.446" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="B4">
    <inertial><origin xyz="0 0 0"/><mass value="314.88"/>
      <inertia ixx="15.41" iyy="2094.71" izz="2103.19" ixy="49.52" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="B5">
    <inertial><origin xyz="0 0 0"/><mass value="279.2"/>
      <inertia ixx="9.522" iyy="1966.28" izz="1966.28" ixy="-39.95" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="B6">
    <inertial><origin xyz="0 0 0"/><mass value="105.98"/>
      <inertia ixx="8.305" iyy="3.061" izz="8.0386" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="B7">
    <inertial><origin xyz="0 0 0"/><mass value="105.98"/>
      <inertia ixx="12.13" iyy="12.13" izz="3.061" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="B8">
    <inertial><origin xyz="0 0 0"/><mass value="243.66"/>
      <inertia ixx="9.336" iyy="44.41" izz="44.41" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="end_effector"/>
  <joint name="shoulder_roll" type="revolute">
    <parent link="B1"/><child link="B2"/><origin xyz="1.3589 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-4.71238898038469" upper="4.71238898038469" velocity="0.0698131700797732" effort="2332"/>
  </joint>
  <joint name="shoulder_yaw" type="revolute">
    <parent link="B2"/><child link="B3"/><origin xyz="0 0 0.7026"/><axis xyz="0 0 1"/>
    <limit lower="-4.71238898038469" upper="4.71238898038469" velocity="0.0698131700797732" effort="2332"/>
  </joint>
  <joint name="shoulder_pitch" type="revolute">
    <parent link="B3"/><child link="B4"/><origin xyz="0 -0.5692 0"/><axis xyz="0 1 0"/>
    <limit lower="-4.71238898038469" upper="4.71238898038469" velocity="0.0698131700797732" effort="2332"/>
  </joint>
  <joint name="elbow_pitch" type="revolute">
    <parent link="B4"/><child link="B5"/><origin xyz="7.11 -0.475 0"/><axis xyz="0 1 0"/>
    <limit lower="-4.71238898038469" upper="4.71238898038469" velocity="0.0698131700797732" effort="2332"/>
  </joint>
  <joint name="wrist_pitch" type="revolute">
    <parent link="B5"/><child link="B6"/><origin xyz="7.11 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-4.71238898038469" upper="4.71238898038469" velocity="0.0698131700797732" effort="2332"/>
  </joint>
  <joint name="wrist_yaw" type="revolute">
    <parent link="B6"/><child link="B7"/><origin xyz="0 -0.5692 0"/><axis xyz="0 0 1"/>
    <limit lower="-4.71238898038469" upper="4.71238898038469" velocity="0.0698131700797732" effort="2332"/>
  </joint>
  <joint name="wrist_roll" type="revolute">
    <parent link="B7"/><child link="B8"/><origin xyz="0 0 -0.7026"/><axis xyz="1 0 0"/>
    <limit lower="-4.71238898038469" upper="4.71238898038469" velocity="0.0698131700797732" effort="2332"/>
  </joint>
  <joint name="end_effector_fixed" type="fixed">
    <parent link="B8"/><child link="end_effector"/><origin xyz="1.3589 0 0"/>
  </joint>
</robot>
