//! `controller_node` — first version: a stand-in for the task-space
//! controller.
//!
//! Answers every `/joint_states` message with one `/command`
//! (sensor_msgs/JointState, the interface of locosim's
//! ros_impedance_controller): the six UR5 joint names, position = the
//! measured q (hold), velocity = 0, effort = 0, and the state's stamp, so a
//! lockstep simulator can match the answer to the state. Messages that do
//! not carry six positions are skipped with a warning.

use std::process::ExitCode;

use rosrust_msg::sensor_msgs::JointState;

const JOINT_NAMES: [&str; 6] = [
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
];

/// The command answering `state`, or why there is none.
fn command_for(state: &JointState) -> Result<JointState, String> {
    let n = JOINT_NAMES.len();
    if state.position.len() != n {
        return Err(format!(
            "/joint_states has {} positions, expected {n}",
            state.position.len()
        ));
    }
    let mut cmd = JointState::default();
    cmd.header.stamp = state.header.stamp;
    cmd.name = JOINT_NAMES.iter().map(|s| s.to_string()).collect();
    cmd.position = state.position.clone();
    cmd.velocity = vec![0.0; n];
    cmd.effort = vec![0.0; n];
    Ok(cmd)
}

fn run() -> Result<(), String> {
    let command = rosrust::publish::<JointState>("/command", 10)
        .map_err(|e| format!("cannot advertise /command: {e}"))?;
    let _state_sub = rosrust::subscribe("/joint_states", 10, move |state: JointState| {
        match command_for(&state) {
            Ok(cmd) => {
                if let Err(e) = command.send(cmd) {
                    rosrust::ros_warn_throttle!(1.0, "controller_node: cannot publish /command: {}", e);
                }
            }
            // rosrust's log macros expand to statements: keep the braces.
            Err(e) => {
                rosrust::ros_warn_throttle!(1.0, "controller_node: {}", e);
            }
        }
    })
    .map_err(|e| format!("cannot subscribe to /joint_states: {e}"))?;
    rosrust::spin();
    Ok(())
}

fn main() -> ExitCode {
    if let Err(e) = rosrust::try_init("controller_node") {
        eprintln!("controller_node: cannot start the ROS node: {e}");
        return ExitCode::FAILURE;
    }
    let result = run();
    if let Err(e) = &result {
        rosrust::ros_err!("controller_node: {}", e);
    }
    rosrust::shutdown();
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(_) => ExitCode::FAILURE,
    }
}
