<?xml version="1.0"?>
<!--
  robot_description for a robot of this package, included by ur5.launch and
  visualize.launch:

    urdf/ROBOT_NAME_meshes.urdf  with meshes:=true (the UR5: ur_description's
                                 meshes, from example-robot-data)
    urdf/ROBOT_NAME.urdf         with meshes:=false (primitive visuals)

  Both UR5 files are the same robot (tests/ur5_meshes.rs), so the nodes,
  which build their model from robot_description, behave the same either
  way. meshes defaults to $TSC_MESHES, which setup.bash sets to true when it
  finds example-robot-data (and puts it on ROS_PACKAGE_PATH), false
  otherwise. meshes:=true without example_robot_descriptions on
  ROS_PACKAGE_PATH stops the launch with "resource not found:
  example_robot_descriptions" instead of an arm RViz cannot draw.
-->
<launch>
  <arg name="robot_name" default="ur5"/>
  <arg name="meshes" default="$(optenv TSC_MESHES false)"/>
  <arg name="description" default="$(eval robot_name + ('_meshes' if meshes else ''))"/>
  <arg name="mesh_package" value="$(eval find('example_robot_descriptions') if meshes else '')"/>

  <param name="robot_description" textfile="$(find task_space_control)/urdf/$(arg description).urdf"/>
</launch>
