<?xml version="1.0"?>
<!-- A hand of four four-joint fingers in the proportions of the Allegro hand's (a knuckle turning about the palm's normal, then links of 5.4, 3.8 and 3.6 cm flexing), set around the object at 90 degrees. Written for handsim. Metres, kilograms, radians. -->
<robot name="allegro_like">
  <link name="palm"><!-- the back of the hand: a plate above the fingers --><visual><origin xyz="0 0 0.035"/><geometry><cylinder radius="0.1" length="0.01"/></geometry></visual><collision><origin xyz="0 0 0.035"/><geometry><cylinder radius="0.1" length="0.01"/></geometry></collision></link>
  <joint name="f1_abduct" type="revolute"><parent link="palm"/><child link="f1_knuckle"/>
    <origin xyz="0.11 0.0 0.0" rpy="0.0 0.0 3.141592653589793"/><axis xyz="0 0 1"/>
    <limit lower="-1.047197551196598" upper="1.047197551196598" effort="0.7" velocity="8"/></joint>
  <link name="f1_knuckle"><inertial><origin xyz="0.0 0.0 0.0"/><mass value="0.01"/><inertia ixx="4e-07" iyy="4e-07" izz="4e-07" ixy="0" ixz="0" iyz="0"/></inertial><collision><geometry><sphere radius="0.01"/></geometry></collision></link>
  <joint name="f1_flex1" type="revolute"><parent link="f1_knuckle"/><child link="f1_link1"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/><axis xyz="0 1 0"/>
    <limit lower="-1.570796326794897" upper="2.094395102393195" effort="0.7" velocity="8"/></joint>
  <link name="f1_link1"><inertial><origin xyz="0.027 0.0 0.0"/><mass value="0.03"/><inertia ixx="1.28e-06" iyy="7.93e-06" izz="7.93e-06" ixy="0" ixz="0" iyz="0"/></inertial><collision><origin xyz="0.027 0 0"/><geometry><box size="0.054 0.016 0.016"/></geometry></collision></link>
  <joint name="f1_flex2" type="revolute"><parent link="f1_link1"/><child link="f1_link2"/>
    <origin xyz="0.054 0.0 0.0" rpy="0.0 0.0 0.0"/><axis xyz="0 1 0"/>
    <limit lower="-0.174532925199433" upper="2.443460952792061" effort="0.7" velocity="8"/></joint>
  <link name="f1_link2"><inertial><origin xyz="0.019 0.0 0.0"/><mass value="0.02"/><inertia ixx="6.4e-07" iyy="2.726666667e-06" izz="2.726666667e-06" ixy="0" ixz="0" iyz="0"/></inertial><collision><origin xyz="0.019 0 0" rpy="0 1.570796326794897 0"/><geometry><cylinder radius="0.008" length="0.038"/></geometry></collision><collision><origin xyz="0.038 0 0"/><geometry><sphere radius="0.008"/></geometry></collision></link>
  <joint name="f1_flex3" type="revolute"><parent link="f1_link2"/><child link="f1_link3"/>
    <origin xyz="0.038 0.0 0.0" rpy="0.0 0.0 0.0"/><axis xyz="0 1 0"/>
    <limit lower="-0.174532925199433" upper="2.443460952792061" effort="0.7" velocity="8"/></joint>
  <link name="f1_link3"><inertial><origin xyz="0.018 0.0 0.0"/><mass value="0.015"/><inertia ixx="4.8e-07" iyy="1.86e-06" izz="1.86e-06" ixy="0" ixz="0" iyz="0"/></inertial><collision><origin xyz="0.018 0 0" rpy="0 1.570796326794897 0"/><geometry><cylinder radius="0.008" length="0.036"/></geometry></collision><collision><origin xyz="0.036 0 0"/><geometry><sphere radius="0.008"/></geometry></collision></link>
  <joint name="f1_tip_joint" type="fixed"><parent link="f1_link3"/><child link="f1_tip"/><origin xyz="0.036 0 0"/></joint>
  <link name="f1_tip"/>
  <joint name="f2_abduct" type="revolute"><parent link="palm"/><child link="f2_knuckle"/>
    <origin xyz="0.0 0.11 0.0" rpy="0.0 0.0 4.71238898038469"/><axis xyz="0 0 1"/>
    <limit lower="-1.047197551196598" upper="1.047197551196598" effort="0.7" velocity="8"/></joint>
  <link name="f2_knuckle"><inertial><origin xyz="0.0 0.0 0.0"/><mass value="0.01"/><inertia ixx="4e-07" iyy="4e-07" izz="4e-07" ixy="0" ixz="0" iyz="0"/></inertial><collision><geometry><sphere radius="0.01"/></geometry></collision></link>
  <joint name="f2_flex1" type="revolute"><parent link="f2_knuckle"/><child link="f2_link1"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/><axis xyz="0 1 0"/>
    <limit lower="-1.570796326794897" upper="2.094395102393195" effort="0.7" velocity="8"/></joint>
  <link name="f2_link1"><inertial><origin xyz="0.027 0.0 0.0"/><mass value="0.03"/><inertia ixx="1.28e-06" iyy="7.93e-06" izz="7.93e-06" ixy="0" ixz="0" iyz="0"/></inertial><collision><origin xyz="0.027 0 0"/><geometry><box size="0.054 0.016 0.016"/></geometry></collision></link>
  <joint name="f2_flex2" type="revolute"><parent link="f2_link1"/><child link="f2_link2"/>
    <origin xyz="0.054 0.0 0.0" rpy="0.0 0.0 0.0"/><axis xyz="0 1 0"/>
    <limit lower="-0.174532925199433" upper="2.443460952792061" effort="0.7" velocity="8"/></joint>
  <link name="f2_link2"><inertial><origin xyz="0.019 0.0 0.0"/><mass value="0.02"/><inertia ixx="6.4e-07" iyy="2.726666667e-06" izz="2.726666667e-06" ixy="0" ixz="0" iyz="0"/></inertial><collision><origin xyz="0.019 0 0" rpy="0 1.570796326794897 0"/><geometry><cylinder radius="0.008" length="0.038"/></geometry></collision><collision><origin xyz="0.038 0 0"/><geometry><sphere radius="0.008"/></geometry></collision></link>
  <joint name="f2_flex3" type="revolute"><parent link="f2_link2"/><child link="f2_link3"/>
    <origin xyz="0.038 0.0 0.0" rpy="0.0 0.0 0.0"/><axis xyz="0 1 0"/>
    <limit lower="-0.174532925199433" upper="2.443460952792061" effort="0.7" velocity="8"/></joint>
  <link name="f2_link3"><inertial><origin xyz="0.018 0.0 0.0"/><mass value="0.015"/><inertia ixx="4.8e-07" iyy="1.86e-06" izz="1.86e-06" ixy="0" ixz="0" iyz="0"/></inertial><collision><origin xyz="0.018 0 0" rpy="0 1.570796326794897 0"/><geometry><cylinder radius="0.008" length="0.036"/></geometry></collision><collision><origin xyz="0.036 0 0"/><geometry><sphere radius="0.008"/></geometry></collision></link>
  <joint name="f2_tip_joint" type="fixed"><parent link="f2_link3"/><child link="f2_tip"/><origin xyz="0.036 0 0"/></joint>
  <link name="f2_tip"/>
  <joint name="f3_abduct" type="revolute"><parent link="palm"/><child link="f3_knuckle"/>
    <origin xyz="-0.11 0.0 0.0" rpy="0.0 0.0 6.283185307179586"/><axis xyz="0 0 1"/>
    <limit lower="-1.047197551196598" upper="1.047197551196598" effort="0.7" velocity="8"/></joint>
  <link name="f3_knuckle"><inertial><origin xyz="0.0 0.0 0.0"/><mass value="0.01"/><inertia ixx="4e-07" iyy="4e-07" izz="4e-07" ixy="0" ixz="0" iyz="0"/></inertial><collision><geometry><sphere radius="0.01"/></geometry></collision></link>
  <joint name="f3_flex1" type="revolute"><parent link="f3_knuckle"/><child link="f3_link1"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/><axis xyz="0 1 0"/>
    <limit lower="-1.570796326794897" upper="2.094395102393195" effort="0.7" velocity="8"/></joint>
  <link name="f3_link1"><inertial><origin xyz="0.027 0.0 0.0"/><mass value="0.03"/><inertia ixx="1.28e-06" iyy="7.93e-06" izz="7.93e-06" ixy="0" ixz="0" iyz="0"/></inertial><collision><origin xyz="0.027 0 0"/><geometry><box size="0.054 0.016 0.016"/></geometry></collision></link>
  <joint name="f3_flex2" type="revolute"><parent link="f3_link1"/><child link="f3_link2"/>
    <origin xyz="0.054 0.0 0.0" rpy="0.0 0.0 0.0"/><axis xyz="0 1 0"/>
    <limit lower="-0.174532925199433" upper="2.443460952792061" effort="0.7" velocity="8"/></joint>
  <link name="f3_link2"><inertial><origin xyz="0.019 0.0 0.0"/><mass value="0.02"/><inertia ixx="6.4e-07" iyy="2.726666667e-06" izz="2.726666667e-06" ixy="0" ixz="0" iyz="0"/></inertial><collision><origin xyz="0.019 0 0" rpy="0 1.570796326794897 0"/><geometry><cylinder radius="0.008" length="0.038"/></geometry></collision><collision><origin xyz="0.038 0 0"/><geometry><sphere radius="0.008"/></geometry></collision></link>
  <joint name="f3_flex3" type="revolute"><parent link="f3_link2"/><child link="f3_link3"/>
    <origin xyz="0.038 0.0 0.0" rpy="0.0 0.0 0.0"/><axis xyz="0 1 0"/>
    <limit lower="-0.174532925199433" upper="2.443460952792061" effort="0.7" velocity="8"/></joint>
  <link name="f3_link3"><inertial><origin xyz="0.018 0.0 0.0"/><mass value="0.015"/><inertia ixx="4.8e-07" iyy="1.86e-06" izz="1.86e-06" ixy="0" ixz="0" iyz="0"/></inertial><collision><origin xyz="0.018 0 0" rpy="0 1.570796326794897 0"/><geometry><cylinder radius="0.008" length="0.036"/></geometry></collision><collision><origin xyz="0.036 0 0"/><geometry><sphere radius="0.008"/></geometry></collision></link>
  <joint name="f3_tip_joint" type="fixed"><parent link="f3_link3"/><child link="f3_tip"/><origin xyz="0.036 0 0"/></joint>
  <link name="f3_tip"/>
  <joint name="f4_abduct" type="revolute"><parent link="palm"/><child link="f4_knuckle"/>
    <origin xyz="-0.0 -0.11 0.0" rpy="0.0 0.0 7.853981633974483"/><axis xyz="0 0 1"/>
    <limit lower="-1.047197551196598" upper="1.047197551196598" effort="0.7" velocity="8"/></joint>
  <link name="f4_knuckle"><inertial><origin xyz="0.0 0.0 0.0"/><mass value="0.01"/><inertia ixx="4e-07" iyy="4e-07" izz="4e-07" ixy="0" ixz="0" iyz="0"/></inertial><collision><geometry><sphere radius="0.01"/></geometry></collision></link>
  <joint name="f4_flex1" type="revolute"><parent link="f4_knuckle"/><child link="f4_link1"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/><axis xyz="0 1 0"/>
    <limit lower="-1.570796326794897" upper="2.094395102393195" effort="0.7" velocity="8"/></joint>
  <link name="f4_link1"><inertial><origin xyz="0.027 0.0 0.0"/><mass value="0.03"/><inertia ixx="1.28e-06" iyy="7.93e-06" izz="7.93e-06" ixy="0" ixz="0" iyz="0"/></inertial><collision><origin xyz="0.027 0 0"/><geometry><box size="0.054 0.016 0.016"/></geometry></collision></link>
  <joint name="f4_flex2" type="revolute"><parent link="f4_link1"/><child link="f4_link2"/>
    <origin xyz="0.054 0.0 0.0" rpy="0.0 0.0 0.0"/><axis xyz="0 1 0"/>
    <limit lower="-0.174532925199433" upper="2.443460952792061" effort="0.7" velocity="8"/></joint>
  <link name="f4_link2"><inertial><origin xyz="0.019 0.0 0.0"/><mass value="0.02"/><inertia ixx="6.4e-07" iyy="2.726666667e-06" izz="2.726666667e-06" ixy="0" ixz="0" iyz="0"/></inertial><collision><origin xyz="0.019 0 0" rpy="0 1.570796326794897 0"/><geometry><cylinder radius="0.008" length="0.038"/></geometry></collision><collision><origin xyz="0.038 0 0"/><geometry><sphere radius="0.008"/></geometry></collision></link>
  <joint name="f4_flex3" type="revolute"><parent link="f4_link2"/><child link="f4_link3"/>
    <origin xyz="0.038 0.0 0.0" rpy="0.0 0.0 0.0"/><axis xyz="0 1 0"/>
    <limit lower="-0.174532925199433" upper="2.443460952792061" effort="0.7" velocity="8"/></joint>
  <link name="f4_link3"><inertial><origin xyz="0.018 0.0 0.0"/><mass value="0.015"/><inertia ixx="4.8e-07" iyy="1.86e-06" izz="1.86e-06" ixy="0" ixz="0" iyz="0"/></inertial><collision><origin xyz="0.018 0 0" rpy="0 1.570796326794897 0"/><geometry><cylinder radius="0.008" length="0.036"/></geometry></collision><collision><origin xyz="0.036 0 0"/><geometry><sphere radius="0.008"/></geometry></collision></link>
  <joint name="f4_tip_joint" type="fixed"><parent link="f4_link3"/><child link="f4_tip"/><origin xyz="0.036 0 0"/></joint>
  <link name="f4_tip"/>
</robot>
