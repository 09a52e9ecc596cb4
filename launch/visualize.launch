<?xml version="1.0"?>
<!--
  The robot in RViz, as locosim's ros_impedance_controller visualize.launch:
  robot_description, robot_state_publisher and RViz, plus
  joint_state_publisher_gui (sliders for the joints) when test_joints:=true.
  Without it, whatever publishes /joint_states (sim_node) moves the arm.
  meshes:=true|false picks urdf/ROBOT_NAME_meshes.urdf (the UR5 with
  ur_description's meshes) or urdf/ROBOT_NAME.urdf (primitives); the
  default is $TSC_MESHES, which setup.bash sets (launch/description.launch).

    roslaunch task_space_control visualize.launch test_joints:=true
    roslaunch task_space_control visualize.launch test_joints:=true meshes:=false
-->
<launch>
  <arg name="robot_name" default="ur5"/>
  <arg name="test_joints" default="false"/>
  <arg name="rviz" default="true"/>
  <arg name="rviz_conf" default="$(find task_space_control)/rviz/$(arg robot_name).rviz"/>
  <arg name="meshes" default="$(optenv TSC_MESHES false)"/>

  <include file="$(find task_space_control)/launch/description.launch">
    <arg name="robot_name" value="$(arg robot_name)"/>
    <arg name="meshes" value="$(arg meshes)"/>
  </include>

  <!-- Debian 12's joint_state_publisher_gui dies at start (floats passed to
       QSlider.setValue) and its "#!/usr/bin/env python3" may find a python3
       without rospy (pyenv): scripts/jsp_gui_compat.py runs it with Debian's
       python3 and a rounding QSlider.setValue. -->
  <node if="$(arg test_joints)" pkg="task_space_control" type="jsp_gui_compat.py"
        name="joint_state_publisher_gui"/>

  <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher"/>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" required="true"
        args="-d $(arg rviz_conf)"/>
</launch>
