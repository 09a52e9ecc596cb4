//! `sim_node` — first version: a stand-in for the UR5 simulator.
//!
//! Publishes the arm at rest on `/joint_states` (sensor_msgs/JointState: the
//! six UR5 joint names, zero position, velocity and effort) and the simulated
//! time on `/clock`, at `~rate` Hz of wall-clock time. It proves the ROS
//! plumbing (messages, launch files, rostest) before the real simulator is
//! wired in.
//!
//! Private parameters: `~rate` (Hz, default 100), and `~exercise`,
//! `~controller`, `~mode`, which this version only reports.

use std::process::ExitCode;
use std::time::{Duration, Instant};

use rosrust_msg::rosgraph_msgs::Clock;
use rosrust_msg::sensor_msgs::JointState;

const JOINT_NAMES: [&str; 6] = [
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
];

fn param_f64(name: &str, default: f64) -> f64 {
    rosrust::param(name)
        .and_then(|p| p.get::<f64>().ok())
        .unwrap_or(default)
}

fn param_string(name: &str, default: &str) -> String {
    rosrust::param(name)
        .and_then(|p| p.get::<String>().ok())
        .unwrap_or_else(|| default.to_owned())
}

fn run() -> Result<(), String> {
    let rate = param_f64("~rate", 100.0);
    if !(rate.is_finite() && rate > 0.0) {
        return Err(format!("~rate must be a positive number of Hz, got {rate}"));
    }
    let period = Duration::from_secs_f64(1.0 / rate);
    rosrust::ros_info!(
        "sim_node: exercise={} controller={} mode={} rate={} Hz",
        param_string("~exercise", ""),
        param_string("~controller", ""),
        param_string("~mode", "lockstep"),
        rate
    );

    let joint_states = rosrust::publish::<JointState>("/joint_states", 10)
        .map_err(|e| format!("cannot advertise /joint_states: {e}"))?;
    let clock = rosrust::publish::<Clock>("/clock", 10)
        .map_err(|e| format!("cannot advertise /clock: {e}"))?;

    let n = JOINT_NAMES.len();
    let start = Instant::now();
    let mut step: u64 = 0;
    while rosrust::is_ok() {
        // Simulated time: step · period, starting at zero.
        let t = rosrust::Time::from_nanos((step as f64 * period.as_secs_f64() * 1e9) as i64);
        clock
            .send(Clock { clock: t })
            .map_err(|e| format!("cannot publish /clock: {e}"))?;

        let mut msg = JointState::default();
        msg.header.stamp = t;
        msg.name = JOINT_NAMES.iter().map(|s| s.to_string()).collect();
        msg.position = vec![0.0; n];
        msg.velocity = vec![0.0; n];
        msg.effort = vec![0.0; n];
        joint_states
            .send(msg)
            .map_err(|e| format!("cannot publish /joint_states: {e}"))?;

        // Wall-clock pacing against a fixed schedule, so rounding in the
        // sleeps does not accumulate.
        step += 1;
        let deadline = start + period.mul_f64(step as f64);
        if let Some(wait) = deadline.checked_duration_since(Instant::now()) {
            std::thread::sleep(wait);
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    if let Err(e) = rosrust::try_init("sim_node") {
        eprintln!("sim_node: cannot start the ROS node: {e}");
        return ExitCode::FAILURE;
    }
    let result = run();
    if let Err(e) = &result {
        rosrust::ros_err!("sim_node: {}", e);
    }
    rosrust::shutdown();
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(_) => ExitCode::FAILURE,
    }
}
