//! The `task_space_control` binary: the dynamics report and the runner's
//! outputs, and clear one-line errors on bad input.

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_task_space_control"))
}

fn tmpdir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("tsc_cli_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn dynamics_at_the_lab_q0_prints_eq23_rank_5_and_all_fields() {
    let out = bin().args(["dynamics", "--q", "0,-1,1,0.5,0,0.5", "--a", "1,0,0,0,0,0", "--tau", "0,0,0,0,0,0"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in ["position", "rotation", "jacobian", "jdot_qdot", "mass_matrix", "nle", "gravity", "singular_values", "rank", "rnea", "aba"] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["rank"], 5);
    let j = &v["jacobian"];
    assert!((j[1][0].as_f64().unwrap() - 0.5765).abs() < 1e-4);
    assert!((j[5][4].as_f64().unwrap() + 0.87758).abs() < 1e-4);
    let p = v["position"].as_array().unwrap();
    assert!((p[2].as_f64().unwrap() - 0.363721).abs() < 1e-6);
    // aba with zero torque: the arm falls under gravity, the inverse of rnea.
    assert_eq!(v["aba"].as_array().unwrap().len(), 6);
    // Without --a/--tau those fields are absent.
    let out = bin().args(["dynamics", "--q=0,0,0,0,0,0"]).output().unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v.get("rnea").is_none() && v.get("aba").is_none());
}

#[test]
fn dynamics_refuses_bad_input_with_one_line() {
    for (args, needle) in [
        (vec!["dynamics", "--q", "0,1"], "length 2, expected 6"),
        (vec!["dynamics", "--q", "0,x,0,0,0,0"], "`x`"),
        (vec!["dynamics", "--q", "0,0,0,0,0,0", "--frame", "hand"], "unknown frame `hand`"),
        (vec!["dynamics", "--q", "0,0,0,0,0,0", "--v", "1"], "--v has length 1"),
        (vec!["dynamics"], "needs --q"),
        (vec!["dynamics", "--q", "0,0,0,0,0,0", "--urdf", "/no/such.urdf"], "/no/such.urdf"),
    ] {
        let out = bin().args(&args).output().unwrap();
        assert!(!out.status.success(), "{args:?} should fail");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

#[test]
fn run_writes_log_plots_metrics_and_index() {
    let dir = tmpdir("run");
    let out = bin()
        .args(["run", "1.6", "3.1", "--quiet", "--set", "duration=0.3", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(table.contains("| 1.6 |") && table.contains("| 3.1 |"), "{table}");
    let log = std::fs::read_to_string(dir.join("1.6/log.csv")).unwrap();
    let header = log.lines().next().unwrap();
    assert_eq!(
        header,
        "t,x,y,z,x_des,y_des,z_des,vx,vy,vz,vx_des,vy_des,vz_des,roll,pitch,yaw,roll_des,pitch_des,yaw_des,roll_unwrapped,eo_x,eo_y,eo_z,q1,q2,q3,q4,q5,q6,qd1,qd2,qd3,qd4,qd5,qd6,tau1,tau2,tau3,tau4,tau5,tau6"
    );
    assert_eq!(log.lines().count(), 1 + 300, "one row per step");
    for f in ["position.png", "velocity.png", "tracking_error.png", "torques.png", "joints.png", "metrics.json"] {
        assert!(dir.join("1.6").join(f).is_file(), "1.6/{f}");
    }
    for f in ["euler.png", "orientation_error.png"] {
        assert!(dir.join("3.1").join(f).is_file(), "3.1/{f}");
        assert!(!dir.join("1.6").join(f).exists(), "position-only 1.6 has no {f}");
    }
    let m: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("3.1/metrics.json")).unwrap()).unwrap();
    assert_eq!(m["diverged"], false);
    assert_eq!(m["steps"], 300);
    let index = std::fs::read_to_string(dir.join("index.md")).unwrap();
    assert!(index.contains("1.6/position.png") && index.contains("3.1/euler.png"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn run_refuses_unknown_exercise_setting_and_bad_value_naming_them() {
    for (args, needle) in [
        (vec!["run", "9.9"], "unknown exercise `9.9`"),
        (vec!["run", "2.1", "--set", "kz=3"], "unknown setting `kz`"),
        (vec!["run", "2.1", "--set", "kx=1,2"], "`kx` takes 1 or 3 numbers"),
        (vec!["run", "2.1", "--set", "controller=magic"], "unknown controller `magic`"),
        (vec!["run", "2.1", "--set", "q0=1,2,3"], "`q0`"),
        (vec!["run", "2.1", "--set", "kx=-5"], "gain `kx`"),
    ] {
        let out = bin().args(&args).arg("--out").arg(tmpdir("bad")).output().unwrap();
        assert!(!out.status.success(), "{args:?} should fail");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

#[test]
fn set_overrides_reach_the_run() {
    let dir = tmpdir("set");
    let out = bin()
        .args(["run", "2.3", "--quiet", "--set", "duration=0.1", "--set", "q0=0,-1,1,0.5,0.4,0.5", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let log = std::fs::read_to_string(dir.join("2.3/log.csv")).unwrap();
    let first: Vec<f64> = log.lines().nth(1).unwrap().split(',').map(|s| s.parse().unwrap()).collect();
    assert_eq!(first[23 + 4], 0.4, "q5 from --set q0");
    assert_eq!(log.lines().count(), 1 + 100);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_run_stopped_for_divergence_is_reported_as_diverged() {
    // Lab 3.1: Do well above 30 makes the PD unstable; the runner stops it.
    let dir = tmpdir("diverged");
    let out = bin().args(["run", "3.1", "--quiet", "--set", "do=300", "--out"]).arg(&dir).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(table.lines().any(|l| l.starts_with("| 3.1 |") && l.trim_end().ends_with("| yes |")), "{table}");
    let m: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("3.1/metrics.json")).unwrap()).unwrap();
    assert_eq!(m["diverged"], true);
    assert!(m["divergence_reason"].as_str().unwrap().contains("stopped"), "{m}");
    assert!(m["steps"].as_u64().unwrap() < 5000);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn help_after_a_command_prints_the_usage() {
    for args in [vec!["run", "--help"], vec!["dynamics", "-h"], vec!["list", "--help"], vec!["--help"]] {
        let out = bin().args(&args).output().unwrap();
        assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(text.contains("USAGE") && text.contains("task_space_control run"), "{args:?}: {text}");
    }
}
