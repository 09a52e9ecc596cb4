<?xml version="1.0"?>
<!--
  The UR5 under task-space control: simulator, controller,
  robot_state_publisher and RViz.

    roslaunch task_space_control ur5.launch exercise:=2.1
    roslaunch task_space_control ur5.launch exercise:=1.4 mode:=realtime rviz:=false
    roslaunch task_space_control ur5.launch exercise:=3.1 sim:=in_process
    roslaunch task_space_control ur5.launch exercise:=2.3 engine:=mujoco
    roslaunch task_space_control ur5.launch exercise:=2.4   (press on a table, on MuJoCo)

  Arguments
    exercise          the lab exercise preset to run (1.3 ... 3.6)
    controller        the controller to use; empty: the exercise's own
    sim               standalone: sim_node simulates the arm and the nodes talk
                      over /joint_states and /command; in_process:
                      controller_node simulates the arm itself, no sim_node
    mode              lockstep: each simulation step waits for the command
                      answering the state it published (deterministic, equal
                      to the offline runner); realtime: steps follow the 1 kHz
                      wall clock, the last command held, a watchdog holding
                      the arm when commands stop
    engine            sim_node's engine (sim:=standalone): lab, or mujoco
                      (MuJoCo on the same URDF; the nodes built with the
                      cargo feature mujoco, see docs/mujoco.md); empty (the
                      default): the exercise's, mujoco for the contact
                      exercises 2.4, 2.5, 3.7, lab for the others
    real_time_factor  lockstep only: at most this many simulated seconds per
                      wall-clock second (0: as fast as the loop goes)
    realtime_priority both nodes' ~realtime_priority: SCHED_FIFO at this
                      priority for their loop threads, memory locked; default
                      50 with mode:=realtime (measured better:
                      docs/benchmarks.md#real-time-scheduling), 0 (off) in
                      lockstep, whose loops run as fast as they go
    use_sim_time      nodes (RViz, robot_state_publisher) follow /clock
    rviz              start RViz with rviz/ur5.rviz
    meshes            draw the UR5 with ur_description's meshes
                      (urdf/ur5_meshes.urdf, needs example-robot-data) or
                      with primitives (urdf/ur5.urdf); default $TSC_MESHES,
                      which setup.bash sets (launch/description.launch)

  exercise, controller, sim and mode reach the nodes as private parameters
  (~exercise, ~controller, ~sim, ~mode), always as strings. While it runs,
  rosparam set /controller_node/NAME VALUE changes the controller (NAME as
  the runner's set names: controller, kx, dx, kq, ...), and a
  geometry_msgs/PoseStamped on /controller_node/target moves the reference,
  as does dragging the target handle in RViz (an interactive marker on
  /controller_node/target_handle; release it to move).
-->
<launch>
  <arg name="exercise" default="2.1"/>
  <arg name="controller" default=""/>
  <arg name="sim" default="standalone"/>
  <arg name="mode" default="lockstep"/>
  <arg name="engine" default=""/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="realtime_priority" default="$(eval 50 if mode == 'realtime' else 0)"/>
  <arg name="use_sim_time" default="true"/>
  <arg name="rviz" default="true"/>
  <arg name="rviz_conf" default="$(find task_space_control)/rviz/ur5.rviz"/>
  <arg name="meshes" default="$(optenv TSC_MESHES false)"/>

  <param name="use_sim_time" value="$(arg use_sim_time)"/>
  <include file="$(find task_space_control)/launch/description.launch">
    <arg name="robot_name" value="ur5"/>
    <arg name="meshes" value="$(arg meshes)"/>
  </include>

  <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher"/>

  <node if="$(eval sim == 'standalone')" pkg="task_space_control" type="sim_node"
        name="sim_node" output="screen" required="true">
    <param name="exercise" type="str" value="$(arg exercise)"/>
    <param name="mode" type="str" value="$(arg mode)"/>
    <param if="$(eval engine != '')" name="engine" type="str" value="$(arg engine)"/>
    <param name="real_time_factor" type="str" value="$(arg real_time_factor)"/>
    <param name="realtime_priority" type="str" value="$(arg realtime_priority)"/>
  </node>

  <node pkg="task_space_control" type="controller_node" name="controller_node"
        output="screen" required="true">
    <param name="exercise" type="str" value="$(arg exercise)"/>
    <param name="controller" type="str" value="$(arg controller)"/>
    <param name="sim" type="str" value="$(arg sim)"/>
    <param name="mode" type="str" value="$(arg mode)"/>
    <param name="real_time_factor" type="str" value="$(arg real_time_factor)"/>
    <param name="realtime_priority" type="str" value="$(arg realtime_priority)"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(arg rviz_conf)"/>
</launch>
