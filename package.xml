<?xml version="1.0"?>
<package format="3">
  <name>task_space_control</name>
  <version>0.1.0</version>
  <description>
    Task-space motion control of a UR5 arm (Rust, rosrust): a simulator node
    and a task-space controller node speaking the interface of locosim's
    ros_impedance_controller, with launch files, an RViz configuration and
    rostests. Built with Cargo (scripts/build_ros.sh), not catkin.
  </description>
  <maintainer email="maintainers@example.com">task_space_control maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <!-- Message definitions: read by rosrust_msg when building, used at run time. -->
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>rosgraph_msgs</depend>

  <exec_depend>roslaunch</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>joint_state_publisher_gui</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>rosunit</test_depend>
  <test_depend>rospy</test_depend>
  <test_depend>tf2_msgs</test_depend>

  <export>
    <!-- Not a catkin package: Cargo builds it. -->
    <build_type>cargo</build_type>
  </export>
</package>
