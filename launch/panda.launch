<?xml version="1.0"?>
<!--
  The Franka Emika Panda under task-space control, as ur5.launch for the
  UR5: simulator, controller, robot_state_publisher and RViz. The robot is
  example-robot-data's panda.urdf (scripts/install_robot_data.sh installs
  it; setup.bash finds it, puts it on ROS_PACKAGE_PATH as
  example_robot_descriptions and sets EXAMPLE_ROBOT_DATA). The presets are
  config/exercises/panda/EXERCISE.yaml: 7 arm joints, the two finger joints
  locked closed by the preset's lock_joints.

    roslaunch task_space_control panda.launch                    # panda 2.1
    roslaunch task_space_control panda.launch exercise:=3.1 mode:=realtime
    roslaunch task_space_control panda.launch exercise:=1.5 sim:=in_process rviz:=false

  Arguments
    exercise          a Panda preset: 1.5, 2.1, 3.1 or 3.6 (config/exercises/panda/)
    controller        the controller to use; empty: the exercise's own
    sim               standalone (sim_node + controller_node) or in_process
                      (controller_node simulates the arm itself)
    mode              lockstep (deterministic, equal to the offline runner) or
                      realtime (1 kHz wall clock, watchdog)
    real_time_factor  lockstep only: at most this many simulated seconds per
                      wall-clock second (0: as fast as the loop goes)
    use_sim_time      nodes (RViz, robot_state_publisher) follow /clock
    rviz              start RViz with rviz/panda.rviz

  The nodes take the robot from /robot_description and lock the joints the
  preset names; their /joint_states carry the 7 arm joints only, so for the
  display joint_state_publisher adds the locked fingers at 0 on
  /display_joint_states, which robot_state_publisher reads. The URDF has no
  `world` link: scripts/world_frame.py publishes world = panda_link0 for the
  markers (frame world). robot_description is panda.urdf with its mesh URIs
  (package://example-robot-data/...) pointed at the ROS package name
  (package://example_robot_descriptions/...), so RViz finds the meshes.
-->
<launch>
  <arg name="exercise" default="2.1"/>
  <arg name="controller" default=""/>
  <arg name="sim" default="standalone"/>
  <arg name="mode" default="lockstep"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="use_sim_time" default="true"/>
  <arg name="rviz" default="true"/>
  <arg name="rviz_conf" default="$(find task_space_control)/rviz/panda.rviz"/>
  <arg name="preset" value="$(find task_space_control)/config/exercises/panda/$(arg exercise).yaml"/>
  <arg name="urdf" value="$(find example_robot_descriptions)/robots/panda_description/urdf/panda.urdf"/>

  <param name="use_sim_time" value="$(arg use_sim_time)"/>
  <param name="robot_description"
         command="sed -e s|package://example-robot-data/|package://example_robot_descriptions/|g $(arg urdf)"/>

  <node pkg="joint_state_publisher" type="joint_state_publisher" name="finger_states"
        launch-prefix="/usr/bin/python3">
    <rosparam param="source_list">[/joint_states]</rosparam>
    <param name="rate" value="30"/>
    <remap from="joint_states" to="/display_joint_states"/>
  </node>
  <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher">
    <remap from="joint_states" to="/display_joint_states"/>
  </node>
  <node pkg="task_space_control" type="world_frame.py" name="world_frame">
    <param name="child" value="panda_link0"/>
  </node>

  <node if="$(eval sim == 'standalone')" pkg="task_space_control" type="sim_node"
        name="sim_node" output="screen" required="true">
    <param name="exercise" type="str" value="$(arg preset)"/>
    <param name="mode" type="str" value="$(arg mode)"/>
    <param name="real_time_factor" type="str" value="$(arg real_time_factor)"/>
  </node>

  <node pkg="task_space_control" type="controller_node" name="controller_node"
        output="screen" required="true">
    <param name="exercise" type="str" value="$(arg preset)"/>
    <param name="controller" type="str" value="$(arg controller)"/>
    <param name="sim" type="str" value="$(arg sim)"/>
    <param name="mode" type="str" value="$(arg mode)"/>
    <param name="real_time_factor" type="str" value="$(arg real_time_factor)"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(arg rviz_conf)"/>
</launch>
