//! `controller_node`: the lab's task-space controllers on ROS. The node is
//! the library's [`task_space_control::ros::controller_node`] (topics,
//! parameters there; `run_with` runs a law of your own the same way).

fn main() -> std::process::ExitCode {
    task_space_control::ros::controller_node::main()
}
