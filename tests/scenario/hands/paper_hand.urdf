<?xml version="1.0"?>
<!-- The paper's hand (config/hands/paper_hand.yaml) written as a URDF, for a test that
     compares the two: four three-joint fingers on a fixed palm at the world's origin.
     Its links are the YAML hand's capsules as cylinders and spheres, with the capsules'
     mass properties. -->
<robot name="paper_hand">
  <link name="palm"/>
  <joint name="f1_j1" type="revolute"><parent link="palm"/><child link="f1_l1"/>
    <origin xyz="0.09 0 0.1" rpy="0 0 3.141592653589793"/><axis xyz="0 0 1"/>
    <limit lower="-1.0471975511965976" upper="1.0471975511965976" effort="0.5" velocity="10"/></joint>
  <link name="f1_l1"><inertial><mass value="0.01"/><inertia ixx="2.56e-07" iyy="2.56e-07" izz="2.56e-07" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><sphere radius="0.008"/></geometry></collision></link>
  <joint name="f1_j2" type="revolute"><parent link="f1_l1"/><child link="f1_l2"/>
    <origin xyz="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.5707963267948966" upper="2.0943951023931953" effort="0.5" velocity="10"/></joint>
  <link name="f1_l2"><inertial><origin xyz="0.025 0 0"/><mass value="0.02"/><inertia ixx="3.5006896551724137e-07" iyy="5.821333333333335e-06" izz="5.821333333333335e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.025 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.006" length="0.05"/></geometry></collision>
    <collision><geometry><sphere radius="0.006"/></geometry></collision>
    <collision><origin xyz="0.05 0 0"/><geometry><sphere radius="0.006"/></geometry></collision></link>
  <joint name="f1_j3" type="revolute"><parent link="f1_l2"/><child link="f1_l3"/>
    <origin xyz="0.05 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.17453292519943295" upper="2.9670597283903604" effort="0.5" velocity="10"/></joint>
  <link name="f1_l3"><inertial><origin xyz="0.021 0 0"/><mass value="0.015"/><inertia ixx="2.6136e-07" iyy="3.28536e-06" izz="3.28536e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.021 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.006" length="0.042"/></geometry></collision>
    <collision><geometry><sphere radius="0.006"/></geometry></collision>
    <collision><origin xyz="0.042 0 0"/><geometry><sphere radius="0.006"/></geometry></collision></link>
  <joint name="f2_j1" type="revolute"><parent link="palm"/><child link="f2_l1"/>
    <origin xyz="0 0.09 0.1" rpy="0 0 4.71238898038469"/><axis xyz="0 0 1"/>
    <limit lower="-1.0471975511965976" upper="1.0471975511965976" effort="0.5" velocity="10"/></joint>
  <link name="f2_l1"><inertial><mass value="0.01"/><inertia ixx="2.56e-07" iyy="2.56e-07" izz="2.56e-07" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><sphere radius="0.008"/></geometry></collision></link>
  <joint name="f2_j2" type="revolute"><parent link="f2_l1"/><child link="f2_l2"/>
    <origin xyz="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.5707963267948966" upper="2.0943951023931953" effort="0.5" velocity="10"/></joint>
  <link name="f2_l2"><inertial><origin xyz="0.025 0 0"/><mass value="0.02"/><inertia ixx="3.5006896551724137e-07" iyy="5.821333333333335e-06" izz="5.821333333333335e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.025 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.006" length="0.05"/></geometry></collision>
    <collision><geometry><sphere radius="0.006"/></geometry></collision>
    <collision><origin xyz="0.05 0 0"/><geometry><sphere radius="0.006"/></geometry></collision></link>
  <joint name="f2_j3" type="revolute"><parent link="f2_l2"/><child link="f2_l3"/>
    <origin xyz="0.05 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.17453292519943295" upper="2.9670597283903604" effort="0.5" velocity="10"/></joint>
  <link name="f2_l3"><inertial><origin xyz="0.021 0 0"/><mass value="0.015"/><inertia ixx="2.6136e-07" iyy="3.28536e-06" izz="3.28536e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.021 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.006" length="0.042"/></geometry></collision>
    <collision><geometry><sphere radius="0.006"/></geometry></collision>
    <collision><origin xyz="0.042 0 0"/><geometry><sphere radius="0.006"/></geometry></collision></link>
  <joint name="f3_j1" type="revolute"><parent link="palm"/><child link="f3_l1"/>
    <origin xyz="-0.09 0 0.1" rpy="0 0 0.0"/><axis xyz="0 0 1"/>
    <limit lower="-1.0471975511965976" upper="1.0471975511965976" effort="0.5" velocity="10"/></joint>
  <link name="f3_l1"><inertial><mass value="0.01"/><inertia ixx="2.56e-07" iyy="2.56e-07" izz="2.56e-07" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><sphere radius="0.008"/></geometry></collision></link>
  <joint name="f3_j2" type="revolute"><parent link="f3_l1"/><child link="f3_l2"/>
    <origin xyz="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.5707963267948966" upper="2.0943951023931953" effort="0.5" velocity="10"/></joint>
  <link name="f3_l2"><inertial><origin xyz="0.025 0 0"/><mass value="0.02"/><inertia ixx="3.5006896551724137e-07" iyy="5.821333333333335e-06" izz="5.821333333333335e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.025 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.006" length="0.05"/></geometry></collision>
    <collision><geometry><sphere radius="0.006"/></geometry></collision>
    <collision><origin xyz="0.05 0 0"/><geometry><sphere radius="0.006"/></geometry></collision></link>
  <joint name="f3_j3" type="revolute"><parent link="f3_l2"/><child link="f3_l3"/>
    <origin xyz="0.05 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.17453292519943295" upper="2.9670597283903604" effort="0.5" velocity="10"/></joint>
  <link name="f3_l3"><inertial><origin xyz="0.021 0 0"/><mass value="0.015"/><inertia ixx="2.6136e-07" iyy="3.28536e-06" izz="3.28536e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.021 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.006" length="0.042"/></geometry></collision>
    <collision><geometry><sphere radius="0.006"/></geometry></collision>
    <collision><origin xyz="0.042 0 0"/><geometry><sphere radius="0.006"/></geometry></collision></link>
  <joint name="f4_j1" type="revolute"><parent link="palm"/><child link="f4_l1"/>
    <origin xyz="0 -0.09 0.1" rpy="0 0 1.5707963267948966"/><axis xyz="0 0 1"/>
    <limit lower="-1.0471975511965976" upper="1.0471975511965976" effort="0.5" velocity="10"/></joint>
  <link name="f4_l1"><inertial><mass value="0.01"/><inertia ixx="2.56e-07" iyy="2.56e-07" izz="2.56e-07" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><sphere radius="0.008"/></geometry></collision></link>
  <joint name="f4_j2" type="revolute"><parent link="f4_l1"/><child link="f4_l2"/>
    <origin xyz="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.5707963267948966" upper="2.0943951023931953" effort="0.5" velocity="10"/></joint>
  <link name="f4_l2"><inertial><origin xyz="0.025 0 0"/><mass value="0.02"/><inertia ixx="3.5006896551724137e-07" iyy="5.821333333333335e-06" izz="5.821333333333335e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.025 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.006" length="0.05"/></geometry></collision>
    <collision><geometry><sphere radius="0.006"/></geometry></collision>
    <collision><origin xyz="0.05 0 0"/><geometry><sphere radius="0.006"/></geometry></collision></link>
  <joint name="f4_j3" type="revolute"><parent link="f4_l2"/><child link="f4_l3"/>
    <origin xyz="0.05 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.17453292519943295" upper="2.9670597283903604" effort="0.5" velocity="10"/></joint>
  <link name="f4_l3"><inertial><origin xyz="0.021 0 0"/><mass value="0.015"/><inertia ixx="2.6136e-07" iyy="3.28536e-06" izz="3.28536e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.021 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.006" length="0.042"/></geometry></collision>
    <collision><geometry><sphere radius="0.006"/></geometry></collision>
    <collision><origin xyz="0.042 0 0"/><geometry><sphere radius="0.006"/></geometry></collision></link>
</robot>
