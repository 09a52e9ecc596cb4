//! `sim_node`: the simulated arm on ROS. The node is the library's
//! [`task_space_control::ros::sim_node`] (topics, parameters, modes there).

fn main() -> std::process::ExitCode {
    task_space_control::ros::sim_node::main()
}
