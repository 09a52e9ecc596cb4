//! The examples are built by `cargo test` (as cargo builds every example
//! for it) and run here: `cartesian_impedance`, a law of the user's own
//! against the public `Controller` trait, run offline by the runner on the
//! UR5 and (when example-robot-data is installed) on the Panda, settles on
//! its target.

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
    text.lines()
        .filter_map(|l| l.split_once("final ").map(|(_, r)| r.trim_end_matches(" mm").parse::<f64>().unwrap().abs()))
        .collect()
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
