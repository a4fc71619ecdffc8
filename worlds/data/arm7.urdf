<?xml version="1.0"?>
<!-- arm7: a 7-joint arm with the published kinematics, joint limits and identified
     dynamics of the Franka Emika Panda (link frames identical to franka_description's
     panda_link0..panda_link7 and panda_hand).

     Kinematics: franka_description panda_arm URDF joint origins, checked against the
     modified (Craig) Denavit-Hartenberg table of the Franka documentation
     ("Robot and interface specifications", frankaemika.github.io/docs/control_parameters.html):
       a     = [0, 0, 0, 0.0825, -0.0825, 0, 0.088]          m
       d     = [0.333, 0, 0.316, 0, 0.384, 0, 0]             m
       alpha = [0, -pi/2, pi/2, pi/2, -pi/2, pi/2, pi/2]     rad
       flange: d = 0.107 m; hand frame = flange rotated -pi/4 about z (Franka Hand mounting).
     Joint limits: Franka datasheet (same page): position, velocity (rad/s), torque (N m).
       Acceleration limits [15, 7.5, 10, 12.5, 15, 20, 20] rad/s^2 are given in the world file.

     Inertial parameters of arm7_link1..arm7_link7: C. Gaz, M. Cognetti, A. Oliva,
       P. Robuffo Giordano, A. De Luca, "Dynamic Identification of the Franka Emika Panda
       Robot With Retrieval of Feasible Parameters Using Penalty-Based Optimization",
       IEEE Robotics and Automation Letters 4(4):4147-4154, 2019
       (values as distributed in franka_description robots/common/inertial.yaml and
       github.com/marcocognetti/FrankaEmikaPandaDynModel): centre of mass in the link frame,
       mass, inertia about the centre of mass in link-frame axes.
       On a fixed base only link1's inertia about the joint-1 axis matters; its other
       parameters (ixx, iyy ~ 0.70 kg m^2, centre-of-mass z) are not identifiable and are
       kept as published (they are a valid inertia, so forward dynamics is unaffected).
     arm7_link0 (fixed base, no effect on the dynamics) and arm7_hand (Franka Hand, 0.73 kg,
       simple inertia, fingers lumped in) also follow franka_description's inertial.yaml.

     Collision geometry: capsules (zenplan URDF extension, FCL convention: `length` is the
     cylindrical part along the local z axis, hemispherical caps excluded) and boxes,
     fitted to enclose franka_description's collision meshes (link0 is clipped to
     z >= 0.005 m, above the table it is bolted to). No fingers. -->
<robot name="arm7">
  <link name="arm7_link0">
    <inertial>
      <origin xyz="-0.041018 -0.00014 0.049974" rpy="0 0 0"/>
      <mass value="0.629769"/>
      <inertia ixx="0.00315" ixy="8.2904e-07" ixz="0.00015" iyy="0.00388" iyz="8.2299e-06" izz="0.004285"/>
    </inertial>
    <collision name="arm7_link0_base_low">
      <origin xyz="-0.04125 0 0.0275" rpy="0 0 0"/>
      <geometry><box size="0.2267 0.1904 0.045"/></geometry>
    </collision>
    <collision name="arm7_link0_base_mid">
      <origin xyz="-0.03215 -0.00015 0.072" rpy="0 0 0"/>
      <geometry><box size="0.1973 0.1659 0.046"/></geometry>
    </collision>
    <collision name="arm7_link0_base_top">
      <origin xyz="-0.0172 -5e-05 0.11725" rpy="0 0 0"/>
      <geometry><box size="0.1566 0.1403 0.0465"/></geometry>
    </collision>
  </link>
  <link name="arm7_link1">
    <inertial>
      <origin xyz="0.003875 0.002081 -0.04762" rpy="0 0 0"/>
      <mass value="4.970684"/>
      <inertia ixx="0.70337" ixy="-0.000139" ixz="0.006772" iyy="0.70661" iyz="0.019169" izz="0.009117"/>
    </inertial>
    <collision name="arm7_link1_j2_housing">
      <origin xyz="0 -0.0432 -0.0026" rpy="-3.1353 -1.5102 1.5708"/>
      <geometry><capsule radius="0.0634" length="0.0499"/></geometry>
    </collision>
    <collision name="arm7_link1_body">
      <origin xyz="-0.0002 -0.0039 -0.1091" rpy="0.0019 0.0536 -1.5708"/>
      <geometry><capsule radius="0.0595" length="0.1333"/></geometry>
    </collision>
    <collision name="arm7_link1_web">
      <origin xyz="-0.0005 -0.0389 -0.0907" rpy="-0.0203 0.3423 -1.5708"/>
      <geometry><capsule radius="0.0637" length="0.1224"/></geometry>
    </collision>
  </link>
  <joint name="arm7_joint1" type="revolute">
    <parent link="arm7_link0"/>
    <child link="arm7_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
  </joint>
  <link name="arm7_link2">
    <inertial>
      <origin xyz="-0.003141 -0.02872 0.003495" rpy="0 0 0"/>
      <mass value="0.646926"/>
      <inertia ixx="0.007962" ixy="-0.003925" ixz="0.010254" iyy="0.02811" iyz="0.000704" izz="0.025995"/>
    </inertial>
    <collision name="arm7_link2_j2_housing">
      <origin xyz="-0.0011 -0.0043 0.0434" rpy="3.1357 0.0115 1.5708"/>
      <geometry><capsule radius="0.0631" length="0.0582"/></geometry>
    </collision>
    <collision name="arm7_link2_body">
      <origin xyz="0.0001 -0.1104 0.0038" rpy="-0.0038 -1.512 -1.5708"/>
      <geometry><capsule radius="0.0595" length="0.1353"/></geometry>
    </collision>
    <collision name="arm7_link2_web">
      <origin xyz="0.0011 -0.0911 0.039" rpy="0.0102 -1.2648 -1.5708"/>
      <geometry><capsule radius="0.0631" length="0.1128"/></geometry>
    </collision>
  </link>
  <joint name="arm7_joint2" type="revolute">
    <parent link="arm7_link1"/>
    <child link="arm7_link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" effort="87" velocity="2.175"/>
  </joint>
  <link name="arm7_link3">
    <inertial>
      <origin xyz="0.027518 0.039252 -0.066502" rpy="0 0 0"/>
      <mass value="3.228604"/>
      <inertia ixx="0.037242" ixy="-0.004761" ixz="-0.011396" iyy="0.036155" iyz="-0.012805" izz="0.01083"/>
    </inertial>
    <collision name="arm7_link3_body">
      <origin xyz="0.0078 0.0002 -0.0749" rpy="-0.2183 0.0045 -1.5708"/>
      <geometry><capsule radius="0.0616" length="0.0563"/></geometry>
    </collision>
    <collision name="arm7_link3_j4_housing">
      <origin xyz="0.0788 0.0246 -0.0059" rpy="-0.1723 -1.4779 -1.5708"/>
      <geometry><capsule radius="0.0671" length="0.0514"/></geometry>
    </collision>
    <collision name="arm7_link3_web">
      <origin xyz="0.0401 0.0294 -0.0549" rpy="-0.1152 -0.3341 -1.5708"/>
      <geometry><capsule radius="0.0662" length="0.0468"/></geometry>
    </collision>
  </link>
  <joint name="arm7_joint3" type="revolute">
    <parent link="arm7_link2"/>
    <child link="arm7_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
  </joint>
  <link name="arm7_link4">
    <inertial>
      <origin xyz="-0.05317 0.104419 0.027454" rpy="0 0 0"/>
      <mass value="3.587895"/>
      <inertia ixx="0.025853" ixy="0.007796" ixz="-0.001332" iyy="0.019552" iyz="0.008641" izz="0.028323"/>
    </inertial>
    <collision name="arm7_link4_j4_housing">
      <origin xyz="-0.0033 0.0017 0.0286" rpy="-0.1109 -0.1583 -1.5708"/>
      <geometry><capsule radius="0.0578" length="0.0585"/></geometry>
    </collision>
    <collision name="arm7_link4_body_a">
      <origin xyz="-0.0471 0.0446 0.0008" rpy="-2.421 -1.5205 1.5708"/>
      <geometry><capsule radius="0.0683" length="0.1204"/></geometry>
    </collision>
    <collision name="arm7_link4_body_b">
      <origin xyz="-0.044 0.0453 0.0295" rpy="-2.5039 -1.0474 1.5708"/>
      <geometry><capsule radius="0.0633" length="0.1331"/></geometry>
    </collision>
  </link>
  <joint name="arm7_joint4" type="revolute">
    <parent link="arm7_link3"/>
    <child link="arm7_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" effort="87" velocity="2.175"/>
  </joint>
  <link name="arm7_link5">
    <inertial>
      <origin xyz="-0.011953 0.041065 -0.038437" rpy="0 0 0"/>
      <mass value="1.225946"/>
      <inertia ixx="0.035549" ixy="-0.002117" ixz="-0.004037" iyy="0.029474" iyz="0.000229" izz="0.008627"/>
    </inertial>
    <collision name="arm7_link5_j6_side">
      <origin xyz="0.0001 0.0491 -0.0075" rpy="-3.1049 1.3818 1.5708"/>
      <geometry><capsule radius="0.0619" length="0.0536"/></geometry>
    </collision>
    <collision name="arm7_link5_forearm_a">
      <origin xyz="0 0.016 -0.1539" rpy="-0.0003 -0.1849 -1.5708"/>
      <geometry><capsule radius="0.057" length="0.1966"/></geometry>
    </collision>
    <collision name="arm7_link5_forearm_b">
      <origin xyz="-0.0011 0.0481 -0.1431" rpy="-0.0004 -0.2559 -1.5708"/>
      <geometry><capsule radius="0.0583" length="0.2009"/></geometry>
    </collision>
  </link>
  <joint name="arm7_joint5" type="revolute">
    <parent link="arm7_link4"/>
    <child link="arm7_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>
  </joint>
  <link name="arm7_link6">
    <inertial>
      <origin xyz="0.060149 -0.014117 -0.010517" rpy="0 0 0"/>
      <mass value="1.666555"/>
      <inertia ixx="0.001964" ixy="0.000109" ixz="-0.001158" iyy="0.004354" iyz="0.000341" izz="0.005433"/>
    </inertial>
    <collision name="arm7_link6_j6_housing">
      <origin xyz="0.0011 0.0016 0.0079" rpy="0 0 0"/>
      <geometry><capsule radius="0.0558" length="0.002"/></geometry>
    </collision>
    <collision name="arm7_link6_j7_housing">
      <origin xyz="0.0712 0.0152 0.00605" rpy="0 0 0"/>
      <geometry><box size="0.1234 0.134 0.1017"/></geometry>
    </collision>
  </link>
  <joint name="arm7_joint6" type="revolute">
    <parent link="arm7_link5"/>
    <child link="arm7_link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" effort="12" velocity="2.61"/>
  </joint>
  <link name="arm7_link7">
    <inertial>
      <origin xyz="0.010517 -0.004252 0.061597" rpy="0 0 0"/>
      <mass value="0.735522"/>
      <inertia ixx="0.012516" ixy="-0.000428" ixz="-0.001196" iyy="0.010027" iyz="-0.000741" izz="0.004815"/>
    </inertial>
    <collision name="arm7_link7_flange">
      <origin xyz="0.012 0.012 0.0794" rpy="0 0 0.7854"/>
      <geometry><box size="0.1429 0.0889 0.0559"/></geometry>
    </collision>
  </link>
  <joint name="arm7_joint7" type="revolute">
    <parent link="arm7_link6"/>
    <child link="arm7_link7"/>
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>
  </joint>
  <link name="arm7_hand">
    <inertial>
      <origin xyz="-0.01 0 0.03" rpy="0 0 0"/>
      <mass value="0.73"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.0025" iyz="0" izz="0.0017"/>
    </inertial>
    <collision name="arm7_hand_body">
      <origin xyz="0 -0.00175 0.02775" rpy="0 0 0"/>
      <geometry><box size="0.0644 0.2055 0.0775"/></geometry>
    </collision>
    <collision name="arm7_hand_mount">
      <origin xyz="-0.0001 -0.0175 -0.01825" rpy="0 0 0"/>
      <geometry><box size="0.05 0.1736 0.0165"/></geometry>
    </collision>
  </link>
  <joint name="arm7_hand_joint" type="fixed">
    <parent link="arm7_link7"/>
    <child link="arm7_hand"/>
    <origin xyz="0 0 0.107" rpy="0 0 -0.7853981633974483"/>
  </joint>
</robot>
