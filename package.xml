<?xml version="1.0"?>
<package format="3">
  <name>task_space_control</name>
  <version>0.1.0</version>
  <description>
    Task-space motion control of a UR5 arm (Rust, rosrust): a simulator node
    and a task-space controller node speaking the interface of locosim's
    ros_impedance_controller, with launch files, an RViz configuration and
    rostests. Built with Cargo: scripts/build_ros.sh, or catkin_make in a
    catkin workspace (CMakeLists.txt runs cargo).
  </description>
  <maintainer email="maintainers@example.com">task_space_control maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <!-- catkin_make in a workspace (CMakeLists.txt runs cargo and puts the
       nodes in the package's lib folder of the devel space). -->
  <buildtool_depend>catkin</buildtool_depend>

  <!-- scripts/install_ros_deps.sh installs every package named here (its
       table gives the Debian 12 packages of each) and refuses to run when
       the two disagree. -->

  <!-- Message and service definitions: read by rosrust_msg when the nodes
       are built, spoken on the wire at run time. dynamic_reconfigure: the
       nodes' ~set_parameters servers; its Python client and dynparam in
       the rostests. diagnostic_msgs: both nodes' /diagnostics. -->
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>rosgraph_msgs</depend>
  <depend>dynamic_reconfigure</depend>
  <depend>diagnostic_msgs</depend>

  <!-- The launch files. -->
  <exec_depend>roslaunch</exec_depend>
  <!-- rosrun task_space_control sim_node -->
  <exec_depend>rosbash</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <!-- panda.launch: the locked fingers' states. -->
  <exec_depend>joint_state_publisher</exec_depend>
  <!-- scripts/world_frame.py (panda.launch) and scripts/jsp_gui_compat.py
       (visualize.launch test_joints:=true) are rospy nodes; world_frame.py
       publishes a tf2_msgs/TFMessage, jsp_gui_compat.py finds
       joint_state_publisher_gui with roslib and patches its Qt slider. -->
  <exec_depend>rospy</exec_depend>
  <exec_depend>roslib</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <!-- rviz:=true (the default of ur5.launch, panda.launch, visualize.launch)
       and test_joints:=true; installed when install_ros_deps.sh is given
       the rviz option. -->
  <exec_depend>rviz</exec_depend>
  <exec_depend>joint_state_publisher_gui</exec_depend>
  <exec_depend>python_qt_binding</exec_depend>
  <!-- The UR5's meshes (urdf/ur5_meshes.urdf, package://) and the Panda
       (panda.launch, the Panda presets and tests): example-robot-data, whose
       package.xml names it example_robot_descriptions. Not a Debian
       package: scripts/install_robot_data.sh installs it with pip. -->
  <exec_depend>example_robot_descriptions</exec_depend>

  <!-- The rostests (tests/ros): rostest and its unittest runner; rosgraph
       (master API), rospkg and PyYAML (meshes_check.py), rosmaster
       (master_restart_check.py starts its own), rosservice (`dynparam
       list`), rosdiagnostic (diagnostics_check.py reads /diagnostics with
       it; scripts/rosdiagnostic is its command). -->
  <test_depend>rostest</test_depend>
  <test_depend>rosunit</test_depend>
  <test_depend>rosgraph</test_depend>
  <test_depend>rosmaster</test_depend>
  <test_depend>rosservice</test_depend>
  <!-- the command-line tools the rostests run as a user would -->
  <test_depend>rostopic</test_depend>
  <test_depend>rosparam</test_depend>
  <test_depend>rosnode</test_depend>
  <test_depend>rosdiagnostic</test_depend>
  <test_depend>python3-rospkg</test_depend>
  <test_depend>python3-yaml</test_depend>

  <export>
    <!-- A catkin package whose CMakeLists.txt builds the nodes with Cargo. -->
    <build_type>catkin</build_type>
  </export>
</package>
