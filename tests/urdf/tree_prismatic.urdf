<?xml version="1.0"?>
<!--
  tree_prismatic: a branching test robot for task_space_control's dynamics
  tests. Written by hand for the test-suite; it is not a real robot.
  A prismatic torso lift carries a torso with a fixed head and two branches:
    left:  shoulder (revolute) - elbow (revolute, negative axis) - fixed wrist - left_tip
    right: shoulder (revolute) - slide (prismatic, non-coordinate axis)
           - wrist (revolute, non-coordinate axis) - fixed joint - right_tip
  6 movable joints. Every link behind a fixed joint has an inertia, so it must
  be lumped into its moving parent.
  Joint order: Pinocchio visits the children of a link in the alphabetical
  order of their joint names (urdfdom keeps joints in a std::map); this file
  lists them in that same order, so file order == Pinocchio order:
    torso_lift_joint, left_shoulder_joint, left_elbow_joint,
    right_shoulder_joint, right_slide_joint, right_wrist_joint.
  Reference values: tests/fixtures/tree_prismatic_pinocchio.json.
-->
<robot name="tree_prismatic">
  <link name="base">
    <inertial>
      <mass value="10.0"/>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.15"/>
    </inertial>
  </link>

  <joint name="torso_lift_joint" type="prismatic">
    <parent link="base"/>
    <child link="torso"/>
    <origin xyz="0.02 -0.01 0.3" rpy="0 0 0.2"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.0" upper="0.35" effort="300" velocity="0.3"/>
  </joint>

  <link name="torso">
    <inertial>
      <mass value="6.5"/>
      <origin xyz="0.01 0.0 0.25" rpy="0.05 -0.1 0.2"/>
      <inertia ixx="0.21" ixy="0.004" ixz="-0.006" iyy="0.18" iyz="0.003" izz="0.07"/>
    </inertial>
  </link>

  <joint name="head_joint" type="fixed">
    <parent link="torso"/>
    <child link="head"/>
    <origin xyz="0.0 0.0 0.55" rpy="0 0.15 -0.1"/>
  </joint>

  <!-- Fixed to the torso: lumped into it. -->
  <link name="head">
    <inertial>
      <mass value="1.8"/>
      <origin xyz="0.03 0.0 0.08" rpy="0.2 0.1 0"/>
      <inertia ixx="0.009" ixy="0.0004" ixz="0.0006" iyy="0.010" iyz="-0.0003" izz="0.008"/>
    </inertial>
  </link>

  <!-- Left branch -->
  <joint name="left_shoulder_joint" type="revolute">
    <parent link="torso"/>
    <child link="left_upper_arm"/>
    <origin xyz="0.0 0.22 0.45" rpy="-0.3 0 0.1"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="60" velocity="2.0"/>
  </joint>

  <link name="left_upper_arm">
    <inertial>
      <mass value="1.9"/>
      <origin xyz="0.02 0.01 -0.14" rpy="0.1 0.2 -0.3"/>
      <inertia ixx="0.016" ixy="0.0006" ixz="-0.0009" iyy="0.017" iyz="0.0004" izz="0.004"/>
    </inertial>
  </link>

  <joint name="left_elbow_joint" type="revolute">
    <parent link="left_upper_arm"/>
    <child link="left_forearm"/>
    <origin xyz="0.01 0.0 -0.3" rpy="0 0.4 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-2.2" upper="2.2" effort="40" velocity="2.5"/>
  </joint>

  <link name="left_forearm">
    <inertial>
      <mass value="1.2"/>
      <origin xyz="0.12 0.0 0.01" rpy="-0.2 0.0 0.35"/>
      <inertia ixx="0.002" ixy="-0.0003" ixz="0.0002" iyy="0.009" iyz="0.0001" izz="0.0085"/>
    </inertial>
  </link>

  <joint name="left_wrist_fixed_joint" type="fixed">
    <parent link="left_forearm"/>
    <child link="left_tip"/>
    <origin xyz="0.26 0.01 -0.02" rpy="0.5 -0.2 0.3"/>
  </joint>

  <!-- Fixed to the left forearm: lumped into it. -->
  <link name="left_tip">
    <inertial>
      <mass value="0.7"/>
      <origin xyz="0.02 -0.01 0.01" rpy="0.3 0.2 0.1"/>
      <inertia ixx="0.0011" ixy="0.0001" ixz="-0.00007" iyy="0.0013" iyz="0.00005" izz="0.0009"/>
    </inertial>
  </link>

  <!-- Right branch -->
  <joint name="right_shoulder_joint" type="revolute">
    <parent link="torso"/>
    <child link="right_upper_arm"/>
    <origin xyz="0.0 -0.22 0.45" rpy="0.3 0.1 -0.1"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.5" upper="2.5" effort="60" velocity="2.0"/>
  </joint>

  <link name="right_upper_arm">
    <inertial>
      <mass value="1.7"/>
      <origin xyz="-0.01 -0.02 -0.12" rpy="-0.15 0.1 0.25"/>
      <inertia ixx="0.014" ixy="-0.0005" ixz="0.0007" iyy="0.015" iyz="-0.0006" izz="0.0035"/>
    </inertial>
  </link>

  <joint name="right_slide_joint" type="prismatic">
    <parent link="right_upper_arm"/>
    <child link="right_forearm"/>
    <origin xyz="0.0 -0.02 -0.28" rpy="0.2 -0.3 0.1"/>
    <axis xyz="0.8 0 -0.6"/>
    <limit lower="-0.1" upper="0.2" effort="100" velocity="0.5"/>
  </joint>

  <link name="right_forearm">
    <inertial>
      <mass value="1.1"/>
      <origin xyz="0.1 0.0 -0.05" rpy="0.25 -0.15 0.05"/>
      <inertia ixx="0.0025" ixy="0.0002" ixz="-0.0004" iyy="0.008" iyz="0.0003" izz="0.0072"/>
    </inertial>
  </link>

  <joint name="right_wrist_joint" type="revolute">
    <parent link="right_forearm"/>
    <child link="right_hand"/>
    <origin xyz="0.22 0.0 -0.08" rpy="-0.4 0.6 0.2"/>
    <axis xyz="0.48 0.6 0.64"/>
    <limit lower="-2.8" upper="2.8" effort="20" velocity="3.0"/>
  </joint>

  <link name="right_hand">
    <inertial>
      <mass value="0.6"/>
      <origin xyz="0.03 0.01 0.0" rpy="0.1 -0.4 0.2"/>
      <inertia ixx="0.0008" ixy="-0.00006" ixz="0.00004" iyy="0.0010" iyz="0.00007" izz="0.0007"/>
    </inertial>
  </link>

  <joint name="right_tip_joint" type="fixed">
    <parent link="right_hand"/>
    <child link="right_tip"/>
    <origin xyz="0.09 0.0 0.01" rpy="0 0 -0.6"/>
  </joint>

  <!-- Fixed to the right hand: lumped into it. -->
  <link name="right_tip">
    <inertial>
      <mass value="0.9"/>
      <origin xyz="0.015 0.0 0.02" rpy="-0.3 0.2 0.4"/>
      <inertia ixx="0.0014" ixy="0.00012" ixz="0.0001" iyy="0.0012" iyz="-0.00009" izz="0.0016"/>
    </inertial>
  </link>
</robot>
