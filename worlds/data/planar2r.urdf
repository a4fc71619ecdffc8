<?xml version="1.0"?>
<!-- Planar 2R open chain of the course notes (000_a1c59bd876c9973a.txt, "Example"):
     L1 = L2 = 1 m, point masses m1 = m2 = 1 kg at the link ends, moving in the
     vertical x-z plane. Joint axes are -y so that q1 is measured from the
     horizontal +x axis towards +z (up) and q2 is relative to link 1, which makes
     g(q) = [(m1+m2) g L1 cos q1 + m2 g L2 cos(q1+q2), m2 g L2 cos(q1+q2)]
     with gravity along -z. Collision shapes are capsules of radius 0.05 m along each link
     (capsule is a zenplan extension of URDF collision geometry: radius, length along z). -->
<robot name="planar2r">
  <link name="base">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.1 0.1 0.1"/></geometry>
    </collision>
  </link>
  <link name="link1">
    <inertial>
      <origin xyz="1 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
    <collision>
      <origin xyz="0.5 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><capsule radius="0.05" length="1.0"/></geometry>
    </collision>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="1 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
    <collision>
      <origin xyz="0.5 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><capsule radius="0.05" length="1.0"/></geometry>
    </collision>
  </link>
  <link name="tip"/>
  <joint name="joint1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="80.0" velocity="2.0"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="1 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.8" upper="2.8" effort="40.0" velocity="2.0"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="link2"/>
    <child link="tip"/>
    <origin xyz="1 0 0" rpy="0 0 0"/>
  </joint>
</robot>
