//! The examples are built by `cargo test` (as cargo builds every example
//! for it) and run here: `cartesian_impedance`, a law of the user's own
//! against the public `Controller` trait, run offline by the runner on the
//! UR5 and (when example-robot-data is installed) on the Panda, settles on
//! its target; with `--csv FILE` it writes the runner's log (which the
//! rostest user_law compares with the same law run as a ROS node,
//! `examples/ros_cartesian_impedance`, built by `scripts/build_ros.sh`).

#[path = "common/robot_data.rs"]
mod robot_data;

use std::process::Command;

fn example(name: &str) -> Command {
    // <target>/<profile>/deps/<this test> -> <target>/<profile>/examples/<name>
    let exe = std::env::current_exe().unwrap();
    let dir = exe.parent().and_then(|d| d.parent()).unwrap().join("examples");
    let mut cmd = Command::new(dir.join(name));
    cmd.current_dir(env!("CARGO_MANIFEST_DIR"));
    cmd
}

/// Runs the example and returns the final |error| per axis (mm) it printed.
fn final_errors(args: &[&str]) -> Vec<f64> {
    let out = example("cartesian_impedance").args(args).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{args:?}: {text}{}", String::from_utf8_lossy(&out.stderr));
    assert!(text.contains(": 5000 steps"), "{text}");
    text.lines().filter_map(|l| l.split_once("final ").map(|(_, r)| r.trim_end_matches(" mm").parse::<f64>().unwrap().abs())).collect()
}

#[test]
fn the_example_writes_its_log_with_csv() {
    // tests/ros/user_law.test compares the ROS run of the same law with this log.
    let dir = std::env::temp_dir().join(format!("tsc_example_csv_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("log.csv");
    let out = example("cartesian_impedance").args(["3.1", "--csv", path.to_str().unwrap()]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert!(["t", "q1", "q6", "qd1", "tau6"].iter().all(|c| header.contains(c)), "{header:?}");
    assert!(!header.contains(&"q7"));
    assert_eq!(lines.count(), 5000);
    let bad = example("cartesian_impedance").args(["3.1", "--csv"]).output().unwrap();
    assert!(!bad.status.success() && String::from_utf8_lossy(&bad.stderr).contains("--csv needs a FILE"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_users_impedance_law_settles_on_the_ur5_and_the_panda() {
    let e = final_errors(&[]);
    assert_eq!(e.len(), 3);
    assert!(e.iter().all(|e| *e < 1.0), "UR5 final errors {e:?} mm");
    if robot_data::panda_urdf("the example on the Panda").is_some() {
        robot_data::export_robot_data();
        let e = final_errors(&["config/exercises/panda/3.1.yaml"]);
        assert!(e.iter().all(|e| *e < 1.0), "Panda final errors {e:?} mm");
    }
}
