//! A control law of your own as a ROS controller node: the Cartesian
//! impedance of `examples/cartesian_impedance.rs` (the law in
//! `examples/laws/cartesian_impedance.rs`) run by the library's controller
//! node, `task_space_control::ros::controller_node::run_with`. It takes the
//! same parameters and topics as `controller_node` (`~exercise` for the
//! gains, references, q0 and frame; `/joint_states` in, `/command` out;
//! `~status`, `~target`, `rosparam set` of a gain rebuilds the law), so it
//! replaces `controller_node` next to `sim_node`:
//!
//! ```text
//! cargo build --release --features ros --example ros_cartesian_impedance
//! rosrun task_space_control sim_node _exercise:=3.1 &
//! build/release/examples/ros_cartesian_impedance __name:=controller_node _exercise:=3.1
//! ```
//!
//! (`scripts/build_ros.sh` builds it and links it for roslaunch as type
//! `ros_cartesian_impedance`; `tests/ros/user_law.test` runs it against
//! `sim_node` and compares every step with the offline example.)

#[path = "laws/cartesian_impedance.rs"]
mod law;

fn main() -> std::process::ExitCode {
    task_space_control::ros::controller_node::run_with(|model, config| Ok(Box::new(law::CartesianImpedance::new(model, config))))
}
