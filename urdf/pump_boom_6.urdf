<?xml version="1.0"?>
<!--
pump_boom_6: the 6-section truck-mounted concrete pump boom of
Liu et al., "Trajectory planning of large redundant manipulator considering
kinematic constraints and energy efficiency", Robotica 41 (2023) 3524-3540.

The paper's Table 1 (link parameters) is lost; these values are a
reconstruction that puts the tip of the pose theta = [75, 140, 150, 150, 130, 90] deg
at (28.048, 0, 3.685) m, the one position the paper gives, and are realistic
for a ~60 m class boom.

Frames: z up (REP 103). The world origin is the centre of joint boom1, on the
slew axis. At slew = 0 the boom folds in the world XZ plane; the paper's frame
(y up) maps as paper (x, y, z) = world (x, z, y).
Joint values are the paper's angles in radians: boom1 is the angle of link 1
to the horizontal, boomi (i >= 2) the angle between link i and link i-1
(pi = straight on), so that the tip is the paper's eq. (1).

 joint   limits (deg)    link   length (m)  mass (kg)  inertia about joint m*l^2/3 (kg*m^2)
 slew    -270 ... 270    turret   -          3000       izz 5000
 boom1      0 ...  90    link1   12.0        4800       230400
 boom2      0 ... 180    link2   10.8        3240       125971.2
 boom3      0 ... 180    link3   10.7        2354        89836.5
 boom4      0 ... 240    link4   10.0        1500        50000
 boom5      0 ... 240    link5    9.5         950        28579.2
 boom6      0 ... 110    link6    6.3         410         5424.3

Each link is a uniform slender rod: centre of mass at l/2 on the link axis,
iyy = izz = m*l^2/12 about the centre, ixx = 1e-3*m. The tip frame is "tip".
-->
<robot name="pump_boom_6">
  <link name="base_link"/>
  <link name="turret">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="3000"/>
      <inertia ixx="2500" ixy="0" ixz="0" iyy="2500" iyz="0" izz="5000"/>
    </inertial>
  </link>
  <joint name="slew" type="revolute">
    <parent link="base_link"/>
    <child link="turret"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.7123889803846897" upper="4.7123889803846897" effort="1e6" velocity="0.2"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="6 0 0" rpy="0 0 0"/>
      <mass value="4800"/>
      <inertia ixx="4.8" ixy="0" ixz="0" iyy="57600" iyz="0" izz="57600"/>
    </inertial>
    <visual>
      <origin xyz="6 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.3" length="12"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="6 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.3" length="12"/>
      </geometry>
    </collision>
  </link>
  <joint name="boom1" type="revolute">
    <parent link="turret"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.5707963267948966" effort="5000000" velocity="0.2"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="5.4 0 0" rpy="0 0 0"/>
      <mass value="3240"/>
      <inertia ixx="3.24" ixy="0" ixz="0" iyy="31492.8" iyz="0" izz="31492.8"/>
    </inertial>
    <visual>
      <origin xyz="5.4 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.3" length="10.8"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="5.4 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.3" length="10.8"/>
      </geometry>
    </collision>
  </link>
  <joint name="boom2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="12 0 0" rpy="0 3.1415926535897931 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="3.1415926535897931" effort="5000000" velocity="0.2"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="5.35 0 0" rpy="0 0 0"/>
      <mass value="2354"/>
      <inertia ixx="2.354" ixy="0" ixz="0" iyy="22459.1216667" iyz="0" izz="22459.1216667"/>
    </inertial>
    <visual>
      <origin xyz="5.35 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.3" length="10.7"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="5.35 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.3" length="10.7"/>
      </geometry>
    </collision>
  </link>
  <joint name="boom3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="10.8 0 0" rpy="0 3.1415926535897931 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="3.1415926535897931" effort="5000000" velocity="0.2"/>
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="5 0 0" rpy="0 0 0"/>
      <mass value="1500"/>
      <inertia ixx="1.5" ixy="0" ixz="0" iyy="12500" iyz="0" izz="12500"/>
    </inertial>
    <visual>
      <origin xyz="5 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.3" length="10"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="5 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.3" length="10"/>
      </geometry>
    </collision>
  </link>
  <joint name="boom4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="10.7 0 0" rpy="0 3.1415926535897931 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="4.1887902047863905" effort="5000000" velocity="0.2"/>
  </joint>
  <link name="link5">
    <inertial>
      <origin xyz="4.75 0 0" rpy="0 0 0"/>
      <mass value="950"/>
      <inertia ixx="0.95" ixy="0" ixz="0" iyy="7144.79166667" iyz="0" izz="7144.79166667"/>
    </inertial>
    <visual>
      <origin xyz="4.75 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.3" length="9.5"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="4.75 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.3" length="9.5"/>
      </geometry>
    </collision>
  </link>
  <joint name="boom5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="10 0 0" rpy="0 3.1415926535897931 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="4.1887902047863905" effort="5000000" velocity="0.2"/>
  </joint>
  <link name="link6">
    <inertial>
      <origin xyz="3.15 0 0" rpy="0 0 0"/>
      <mass value="410"/>
      <inertia ixx="0.41" ixy="0" ixz="0" iyy="1356.075" iyz="0" izz="1356.075"/>
    </inertial>
    <visual>
      <origin xyz="3.15 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.3" length="6.3"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="3.15 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.3" length="6.3"/>
      </geometry>
    </collision>
  </link>
  <joint name="boom6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="9.5 0 0" rpy="0 3.1415926535897931 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.9198621771937625" effort="5000000" velocity="0.2"/>
  </joint>
  <link name="tip"/>
  <joint name="tip_joint" type="fixed">
    <parent link="link6"/>
    <child link="tip"/>
    <origin xyz="6.3 0 0" rpy="0 0 0"/>
  </joint>
</robot>
