<?xml version="1.0"?>
<!--
  arm7: a 7-joint serial test arm for task_space_control's dynamics tests.
  Written by hand for the test-suite; it is not a real robot. It exercises:
    * joint origins with non-zero xyz and rpy,
    * a non-coordinate unit joint axis (0 0.6 0.8) and negative axes (0 0 -1, -1 0 0),
    * link inertias with CoM offsets, non-zero inertial rpy and non-zero
      off-diagonal terms (all positive definite and physically consistent),
    * a fixed `tool` frame at the end, with a massive `payload` link behind a
      second fixed joint, so inertia lumping across fixed joints is tested.
  Reference values: tests/fixtures/arm7_pinocchio.json.
-->
<robot name="arm7">
  <link name="base">
    <inertial>
      <mass value="5.0"/>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.04"/>
    </inertial>
  </link>

  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0.12" rpy="0 0 0.3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="80" velocity="2.5"/>
  </joint>

  <link name="link1">
    <inertial>
      <mass value="3.2"/>
      <origin xyz="0.01 -0.02 0.08" rpy="0.1 -0.2 0.3"/>
      <inertia ixx="0.021" ixy="0.0012" ixz="-0.0008" iyy="0.019" iyz="0.0005" izz="0.011"/>
    </inertial>
  </link>

  <joint name="j2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.03 0.0 0.16" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-2.0" upper="2.0" effort="80" velocity="2.5"/>
  </joint>

  <link name="link2">
    <inertial>
      <mass value="2.7"/>
      <origin xyz="0.0 0.12 0.015" rpy="-0.25 0.15 0.05"/>
      <inertia ixx="0.032" ixy="-0.0021" ixz="0.0007" iyy="0.009" iyz="0.0013" izz="0.030"/>
    </inertial>
  </link>

  <joint name="j3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.0 0.28 0.02" rpy="-1.2 0.1 0.05"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="-2.9" upper="2.9" effort="60" velocity="3.0"/>
  </joint>

  <link name="link3">
    <inertial>
      <mass value="2.1"/>
      <origin xyz="0.02 0.01 0.11" rpy="0.3 0.2 -0.1"/>
      <inertia ixx="0.018" ixy="0.0009" ixz="0.0011" iyy="0.017" iyz="-0.0006" izz="0.006"/>
    </inertial>
  </link>

  <joint name="j4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.05 -0.01 0.24" rpy="0.2 1.1 -0.4"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="2.6" effort="60" velocity="3.0"/>
  </joint>

  <link name="link4">
    <inertial>
      <mass value="1.6"/>
      <origin xyz="-0.015 0.02 0.09" rpy="-0.15 0.35 0.25"/>
      <inertia ixx="0.011" ixy="-0.0007" ixz="0.0004" iyy="0.010" iyz="0.0009" izz="0.004"/>
    </inertial>
  </link>

  <joint name="j5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0.0 0.02 0.21" rpy="0 -0.5 0.7"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-2.9" upper="2.9" effort="30" velocity="3.5"/>
  </joint>

  <link name="link5">
    <inertial>
      <mass value="1.1"/>
      <origin xyz="0.03 0.0 0.04" rpy="0.4 0 0.2"/>
      <inertia ixx="0.0042" ixy="0.0003" ixz="-0.0004" iyy="0.0051" iyz="0.0002" izz="0.0035"/>
    </inertial>
  </link>

  <joint name="j6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0.07 0.01 0.05" rpy="-0.6 0.25 1.3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="30" velocity="3.5"/>
  </joint>

  <link name="link6">
    <inertial>
      <mass value="0.8"/>
      <origin xyz="0.0 -0.01 0.03" rpy="-0.2 -0.3 0.6"/>
      <inertia ixx="0.0021" ixy="-0.0002" ixz="0.0001" iyy="0.0019" iyz="-0.0003" izz="0.0014"/>
    </inertial>
  </link>

  <joint name="j7" type="revolute">
    <parent link="link6"/>
    <child link="link7"/>
    <origin xyz="0.01 0.0 0.08" rpy="0.9 0 -0.3"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.0" upper="3.0" effort="15" velocity="4.0"/>
  </joint>

  <link name="link7">
    <inertial>
      <mass value="0.45"/>
      <origin xyz="0.005 0.02 0.01" rpy="0.5 0.1 -0.7"/>
      <inertia ixx="0.0009" ixy="0.0001" ixz="-0.00005" iyy="0.0011" iyz="0.00008" izz="0.0008"/>
    </inertial>
  </link>

  <joint name="tool_joint" type="fixed">
    <parent link="link7"/>
    <child link="tool"/>
    <origin xyz="0.0 0.06 0.02" rpy="-1.5707963267948966 0.2 0.1"/>
  </joint>

  <!-- Tool frame: no inertia of its own. -->
  <link name="tool"/>

  <joint name="payload_joint" type="fixed">
    <parent link="tool"/>
    <child link="payload"/>
    <origin xyz="0.02 -0.01 0.09" rpy="0.3 -0.4 0.8"/>
  </joint>

  <!-- Massive payload behind two fixed joints: must be lumped into link7. -->
  <link name="payload">
    <inertial>
      <mass value="2.5"/>
      <origin xyz="0.01 0.03 0.05" rpy="-0.35 0.45 0.15"/>
      <inertia ixx="0.012" ixy="0.0015" ixz="-0.0011" iyy="0.015" iyz="0.0009" izz="0.009"/>
    </inertial>
  </link>
</robot>
