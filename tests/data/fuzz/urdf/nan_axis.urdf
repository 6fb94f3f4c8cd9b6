<?xml version="1.0"?>
<!-- A planar two-segment arm for myoinverse: shoulder and elbow flexion in the sagittal plane.
     Frames: x forward, y left, z up (URDF convention); gravity (0, 0, -9.80665) m/s^2.
     At q = 0 the arm hangs straight down; flexion (positive q) lifts the segment forward,
     i.e. rotates -z towards +x, which is a rotation about -y.
     Upper arm 0.30 m, 2.0 kg; forearm 0.30 m, 1.5 kg. Centres of mass at 43.6 % and
     43.0 % of the segment length from the proximal joint, radii of gyration about the centre of
     mass 0.322 L and 0.303 L in flexion (Winter, Biomechanics and Motor Control of Human
     Movement, table 4.1); the long-axis inertia is taken as 1/8 of the transverse one. -->
<robot name="planar_arm">
  <link name="thorax"/>
  <link name="humerus">
    <inertial>
      <origin xyz="0 0 -0.1308" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.018662" ixy="0" ixz="0" iyy="0.018662" iyz="0" izz="0.002333"/>
    </inertial>
  </link>
  <link name="forearm">
    <inertial>
      <origin xyz="0 0 -0.129" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.012395" ixy="0" ixz="0" iyy="0.012395" iyz="0" izz="0.001549"/>
    </inertial>
  </link>
  <joint name="shoulder_flexion" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="thorax"/>
    <child link="humerus"/>
    <axis xyz="0 NaN 0"/>
    <limit lower="-1.0" upper="3.0" effort="100" velocity="20"/>
  </joint>
  <joint name="elbow_flexion" type="revolute">
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <parent link="humerus"/>
    <child link="forearm"/>
    <axis xyz="0 NaN 0"/>
    <limit lower="0.0" upper="2.6" effort="100" velocity="20"/>
  </joint>
</robot>
