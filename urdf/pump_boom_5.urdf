<?xml version="1.0"?>
<!--
pump_boom_5: a second, deliberately different boom, bundled to show that
boomplan plans any boom given as URDF without a code change.
It is not from the paper: a 5-section, 42 m class boom.

Differences from pump_boom_6: five sections instead of six; joint boom1 sits
on the turret 0.9 m ahead of and 2.1 m above the slew axis (a real turret
offset), so the world origin (on the slew axis, at the turret base) is not at
joint boom1; its own limits, masses and inertias; slew limited to +-200 deg.

Same joint convention as pump_boom_6: z up, boom joints turn about -y,
boomi (i >= 2) is the angle between link i and link i-1 (pi = straight on).

 joint   limits (deg)    link   length (m)  mass (kg)  inertia about joint m*l^2/3 (kg*m^2)
 slew    -200 ... 200    turret   -          2200       izz 3500
 boom1     -5 ...  88    link1   10.0        3600       120000
 boom2      0 ... 185    link2    9.0        2300        62100
 boom3      0 ... 245    link3    8.6        1500        36980
 boom4      0 ... 245    link4    8.2         900        20172
 boom5      0 ... 120    link5    6.2         380         4869.1

Each link is a uniform slender rod: centre of mass at l/2 on the link axis,
iyy = izz = m*l^2/12 about the centre, ixx = 1e-3*m. The tip frame is "tip".
-->
<robot name="pump_boom_5">
  <link name="base_link"/>
  <link name="turret">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2200"/>
      <inertia ixx="1750" ixy="0" ixz="0" iyy="1750" iyz="0" izz="3500"/>
    </inertial>
  </link>
  <joint name="slew" type="revolute">
    <parent link="base_link"/>
    <child link="turret"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.4906585039886591" upper="3.4906585039886591" effort="1e6" velocity="0.2"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="5 0 0" rpy="0 0 0"/>
      <mass value="3600"/>
      <inertia ixx="3.6" ixy="0" ixz="0" iyy="30000" iyz="0" izz="30000"/>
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
  <joint name="boom1" type="revolute">
    <parent link="turret"/>
    <child link="link1"/>
    <origin xyz="0.9 0 2.1" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.087266462599716474" upper="1.5358897417550099" effort="5000000" velocity="0.2"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="4.5 0 0" rpy="0 0 0"/>
      <mass value="2300"/>
      <inertia ixx="2.3" ixy="0" ixz="0" iyy="15525" iyz="0" izz="15525"/>
    </inertial>
    <visual>
      <origin xyz="4.5 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.3" length="9"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="4.5 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.3" length="9"/>
      </geometry>
    </collision>
  </link>
  <joint name="boom2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="10 0 0" rpy="0 3.1415926535897931 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="3.2288591161895095" effort="5000000" velocity="0.2"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="4.3 0 0" rpy="0 0 0"/>
      <mass value="1500"/>
      <inertia ixx="1.5" ixy="0" ixz="0" iyy="9245" iyz="0" izz="9245"/>
    </inertial>
    <visual>
      <origin xyz="4.3 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.3" length="8.6"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="4.3 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.3" length="8.6"/>
      </geometry>
    </collision>
  </link>
  <joint name="boom3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="9 0 0" rpy="0 3.1415926535897931 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="4.2760566673861078" effort="5000000" velocity="0.2"/>
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="4.1 0 0" rpy="0 0 0"/>
      <mass value="900"/>
      <inertia ixx="0.9" ixy="0" ixz="0" iyy="5043" iyz="0" izz="5043"/>
    </inertial>
    <visual>
      <origin xyz="4.1 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.3" length="8.2"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="4.1 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.3" length="8.2"/>
      </geometry>
    </collision>
  </link>
  <joint name="boom4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="8.6 0 0" rpy="0 3.1415926535897931 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="4.2760566673861078" effort="5000000" velocity="0.2"/>
  </joint>
  <link name="link5">
    <inertial>
      <origin xyz="3.1 0 0" rpy="0 0 0"/>
      <mass value="380"/>
      <inertia ixx="0.38" ixy="0" ixz="0" iyy="1217.26666667" iyz="0" izz="1217.26666667"/>
    </inertial>
    <visual>
      <origin xyz="3.1 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.3" length="6.2"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="3.1 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.3" length="6.2"/>
      </geometry>
    </collision>
  </link>
  <joint name="boom5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="8.2 0 0" rpy="0 3.1415926535897931 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="2.0943951023931953" effort="5000000" velocity="0.2"/>
  </joint>
  <link name="tip"/>
  <joint name="tip_joint" type="fixed">
    <parent link="link5"/>
    <child link="tip"/>
    <origin xyz="6.2 0 0" rpy="0 0 0"/>
  </joint>
</robot>
