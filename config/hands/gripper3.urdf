<?xml version="1.0"?>
<!-- A three-finger gripper written for handsim: fingers at 120 degrees on a palm 8.5 cm in radius, each a knuckle turning about the palm's normal and two flexing links (a 5 cm box, a 4.2 cm rod), then its tip link. Metres, kilograms, radians. -->
<robot name="gripper3">
  <link name="palm"><!-- the back of the hand: a plate above the fingers --><visual><origin xyz="0 0 0.035"/><geometry><cylinder radius="0.075" length="0.01"/></geometry></visual><collision><origin xyz="0 0 0.035"/><geometry><cylinder radius="0.075" length="0.01"/></geometry></collision></link>
  <joint name="f1_abduct" type="revolute"><parent link="palm"/><child link="f1_knuckle"/>
    <origin xyz="0.085 0.0 0.0" rpy="0.0 0.0 3.141592653589793"/><axis xyz="0 0 1"/>
    <limit lower="-1.047197551196598" upper="1.047197551196598" effort="0.6" velocity="8"/></joint>
  <link name="f1_knuckle"><inertial><origin xyz="0.0 0.0 0.0"/><mass value="0.01"/><inertia ixx="2.56e-07" iyy="2.56e-07" izz="2.56e-07" ixy="0" ixz="0" iyz="0"/></inertial><collision><geometry><sphere radius="0.008"/></geometry></collision></link>
  <joint name="f1_flex1" type="revolute"><parent link="f1_knuckle"/><child link="f1_link1"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/><axis xyz="0 1 0"/>
    <limit lower="-1.570796326794897" upper="2.094395102393195" effort="0.6" velocity="8"/></joint>
  <link name="f1_link1"><inertial><origin xyz="0.025 0.0 0.0"/><mass value="0.025"/><inertia ixx="8.16666667e-07" iyy="5.616666667e-06" izz="5.616666667e-06" ixy="0" ixz="0" iyz="0"/></inertial><collision><origin xyz="0.025 0 0"/><geometry><box size="0.05 0.014 0.014"/></geometry></collision></link>
  <joint name="f1_flex2" type="revolute"><parent link="f1_link1"/><child link="f1_link2"/>
    <origin xyz="0.05 0.0 0.0" rpy="0.0 0.0 0.0"/><axis xyz="0 1 0"/>
    <limit lower="-0.174532925199433" upper="2.96705972839036" effort="0.6" velocity="8"/></joint>
  <link name="f1_link2"><inertial><origin xyz="0.021 0.0 0.0"/><mass value="0.015"/><inertia ixx="3.675e-07" iyy="2.38875e-06" izz="2.38875e-06" ixy="0" ixz="0" iyz="0"/></inertial><collision><origin xyz="0.021 0 0" rpy="0 1.570796326794897 0"/><geometry><cylinder radius="0.007" length="0.042"/></geometry></collision><collision><origin xyz="0.042 0 0"/><geometry><sphere radius="0.007"/></geometry></collision></link>
  <joint name="f1_tip_joint" type="fixed"><parent link="f1_link2"/><child link="f1_tip"/><origin xyz="0.042 0 0"/></joint>
  <link name="f1_tip"/>
  <joint name="f2_abduct" type="revolute"><parent link="palm"/><child link="f2_knuckle"/>
    <origin xyz="-0.0425 0.073612159321677 0.0" rpy="0.0 0.0 5.235987755982988"/><axis xyz="0 0 1"/>
    <limit lower="-1.047197551196598" upper="1.047197551196598" effort="0.6" velocity="8"/></joint>
  <link name="f2_knuckle"><inertial><origin xyz="0.0 0.0 0.0"/><mass value="0.01"/><inertia ixx="2.56e-07" iyy="2.56e-07" izz="2.56e-07" ixy="0" ixz="0" iyz="0"/></inertial><collision><geometry><sphere radius="0.008"/></geometry></collision></link>
  <joint name="f2_flex1" type="revolute"><parent link="f2_knuckle"/><child link="f2_link1"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/><axis xyz="0 1 0"/>
    <limit lower="-1.570796326794897" upper="2.094395102393195" effort="0.6" velocity="8"/></joint>
  <link name="f2_link1"><inertial><origin xyz="0.025 0.0 0.0"/><mass value="0.025"/><inertia ixx="8.16666667e-07" iyy="5.616666667e-06" izz="5.616666667e-06" ixy="0" ixz="0" iyz="0"/></inertial><collision><origin xyz="0.025 0 0"/><geometry><box size="0.05 0.014 0.014"/></geometry></collision></link>
  <joint name="f2_flex2" type="revolute"><parent link="f2_link1"/><child link="f2_link2"/>
    <origin xyz="0.05 0.0 0.0" rpy="0.0 0.0 0.0"/><axis xyz="0 1 0"/>
    <limit lower="-0.174532925199433" upper="2.96705972839036" effort="0.6" velocity="8"/></joint>
  <link name="f2_link2"><inertial><origin xyz="0.021 0.0 0.0"/><mass value="0.015"/><inertia ixx="3.675e-07" iyy="2.38875e-06" izz="2.38875e-06" ixy="0" ixz="0" iyz="0"/></inertial><collision><origin xyz="0.021 0 0" rpy="0 1.570796326794897 0"/><geometry><cylinder radius="0.007" length="0.042"/></geometry></collision><collision><origin xyz="0.042 0 0"/><geometry><sphere radius="0.007"/></geometry></collision></link>
  <joint name="f2_tip_joint" type="fixed"><parent link="f2_link2"/><child link="f2_tip"/><origin xyz="0.042 0 0"/></joint>
  <link name="f2_tip"/>
  <joint name="f3_abduct" type="revolute"><parent link="palm"/><child link="f3_knuckle"/>
    <origin xyz="-0.0425 -0.073612159321677 0.0" rpy="0.0 0.0 7.330382858376184"/><axis xyz="0 0 1"/>
    <limit lower="-1.047197551196598" upper="1.047197551196598" effort="0.6" velocity="8"/></joint>
  <link name="f3_knuckle"><inertial><origin xyz="0.0 0.0 0.0"/><mass value="0.01"/><inertia ixx="2.56e-07" iyy="2.56e-07" izz="2.56e-07" ixy="0" ixz="0" iyz="0"/></inertial><collision><geometry><sphere radius="0.008"/></geometry></collision></link>
  <joint name="f3_flex1" type="revolute"><parent link="f3_knuckle"/><child link="f3_link1"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/><axis xyz="0 1 0"/>
    <limit lower="-1.570796326794897" upper="2.094395102393195" effort="0.6" velocity="8"/></joint>
  <link name="f3_link1"><inertial><origin xyz="0.025 0.0 0.0"/><mass value="0.025"/><inertia ixx="8.16666667e-07" iyy="5.616666667e-06" izz="5.616666667e-06" ixy="0" ixz="0" iyz="0"/></inertial><collision><origin xyz="0.025 0 0"/><geometry><box size="0.05 0.014 0.014"/></geometry></collision></link>
  <joint name="f3_flex2" type="revolute"><parent link="f3_link1"/><child link="f3_link2"/>
    <origin xyz="0.05 0.0 0.0" rpy="0.0 0.0 0.0"/><axis xyz="0 1 0"/>
    <limit lower="-0.174532925199433" upper="2.96705972839036" effort="0.6" velocity="8"/></joint>
  <link name="f3_link2"><inertial><origin xyz="0.021 0.0 0.0"/><mass value="0.015"/><inertia ixx="3.675e-07" iyy="2.38875e-06" izz="2.38875e-06" ixy="0" ixz="0" iyz="0"/></inertial><collision><origin xyz="0.021 0 0" rpy="0 1.570796326794897 0"/><geometry><cylinder radius="0.007" length="0.042"/></geometry></collision><collision><origin xyz="0.042 0 0"/><geometry><sphere radius="0.007"/></geometry></collision></link>
  <joint name="f3_tip_joint" type="fixed"><parent link="f3_link2"/><child link="f3_tip"/><origin xyz="0.042 0 0"/></joint>
  <link name="f3_tip"/>
</robot>
