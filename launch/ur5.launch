<?xml version="1.0"?>
<!--
  The UR5 under task-space control: simulator, controller,
  robot_state_publisher and RViz.

    roslaunch task_space_control ur5.launch exercise:=1.1 mode:=realtime rviz:=false

  Arguments
    exercise    the lab exercise preset to run
    controller  the controller to use; empty: the exercise's own
    sim         standalone: sim_node runs the arm and the nodes talk over
                /joint_states and /command; in_process: controller_node
                simulates the arm itself and no sim_node is started
    mode        lockstep: each simulation step waits for the command answering
                the state it published; realtime: steps follow the 1 kHz wall clock
    rviz        start RViz with rviz/ur5.rviz

  exercise, controller, sim and mode reach the nodes as private parameters
  (~exercise, ~controller, ~sim, ~mode), always as strings.
-->
<launch>
  <arg name="exercise" default="1.1"/>
  <arg name="controller" default=""/>
  <arg name="sim" default="standalone"/>
  <arg name="mode" default="lockstep"/>
  <arg name="rviz" default="true"/>
  <arg name="rviz_conf" default="$(find task_space_control)/rviz/ur5.rviz"/>

  <param name="robot_description" textfile="$(find task_space_control)/urdf/ur5.urdf"/>

  <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher"/>

  <node if="$(eval sim == 'standalone')" pkg="task_space_control" type="sim_node"
        name="sim_node" output="screen" required="true">
    <param name="exercise" type="str" value="$(arg exercise)"/>
    <param name="controller" type="str" value="$(arg controller)"/>
    <param name="mode" type="str" value="$(arg mode)"/>
  </node>

  <node pkg="task_space_control" type="controller_node" name="controller_node"
        output="screen" required="true">
    <param name="exercise" type="str" value="$(arg exercise)"/>
    <param name="controller" type="str" value="$(arg controller)"/>
    <param name="sim" type="str" value="$(arg sim)"/>
    <param name="mode" type="str" value="$(arg mode)"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(arg rviz_conf)"/>
</launch>
