//! Any serial arm from its URDF: the Franka Panda of example-robot-data
//! tracks the lab's sine, settings are sized by the model and refused by
//! name, presets can name their URDF, and the gains are checked against the
//! integration step (the bound of `experiment::step_check`, verified here
//! against the simulator itself: just below it a run settles, just above it
//! diverges).

#[path = "common/robot_data.rs"]
mod robot_data;

use std::path::Path;
use std::process::Command;

use task_space_control::control::TaskState;
use task_space_control::experiment::metrics::compute_default;
use task_space_control::experiment::{check_gains, Experiment, ExperimentConfig, GainSpace, GainWarning, PRESETS};
use task_space_control::model::{load_model, load_model_locked};
use task_space_control::sim::{SimConfig, SimState, Simulator};
use task_space_control::Model;

const PANDA_FINGERS: [&str; 2] = ["panda_finger_joint1", "panda_finger_joint2"];

fn panda_preset(name: &str) -> Option<(Model, ExperimentConfig)> {
    robot_data::panda_urdf(name)?;
    robot_data::export_robot_data()?;
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("config/exercises/panda/{name}.yaml"));
    let cfg = ExperimentConfig::preset(path.to_str().unwrap()).unwrap();
    let model = load_model_locked(cfg.urdf.as_deref(), &cfg.lock_joints).unwrap();
    Some((model, cfg))
}

fn run(model: &Model, cfg: &ExperimentConfig) -> (task_space_control::experiment::log::LogBuffer, Option<String>) {
    let mut exp = Experiment::new(model.clone(), cfg.clone()).unwrap();
    let mut log = exp.new_log().unwrap();
    let outcome = exp.run(&mut log, |_, _| {});
    (log, outcome.diverged)
}

/// The largest stable value of `gain` on `target` that `check_gains`
/// reports when the gain is set to `huge`.
fn bound(model: &Model, cfg: &ExperimentConfig, gain: &str, target: &str, huge: &str) -> f64 {
    let mut c = cfg.clone();
    c.set_value(gain, huge).unwrap();
    let w: Vec<GainWarning> = check_gains(model, &c).unwrap();
    let hit = w.iter().find(|w| w.gain == gain && w.target == target).unwrap_or_else(|| panic!("no warning for {gain} on {target}: {w:?}"));
    assert!(hit.to_string().contains(&format!("`{gain}`")) && hit.to_string().contains(target), "{hit}");
    hit.max_stable
}

#[test]
fn no_lab_preset_on_the_ur5_warns() {
    let model = load_model(None).unwrap();
    for (name, _) in PRESETS {
        let cfg = ExperimentConfig::preset(name).unwrap();
        let w = check_gains(&model, &cfg).unwrap();
        assert!(w.is_empty(), "preset {name} warns: {:?}", w.iter().map(|w| w.to_string()).collect::<Vec<_>>());
    }
    // The README's unstable example does: Do = 300 about the UR5 wrist.
    let mut cfg = ExperimentConfig::preset("3.1").unwrap();
    cfg.set("do=300").unwrap();
    let w = check_gains(&model, &cfg).unwrap();
    assert!(w.iter().any(|w| w.gain == "do" && w.space == GainSpace::Task && w.max_stable > 30.0 && w.max_stable < 40.0), "{w:?}");
}

#[test]
#[allow(clippy::approx_constant)] // the Panda's ready posture as written to 6 digits
fn a_joint_damping_just_above_the_step_bound_diverges_in_the_simulator_and_just_below_settles() {
    // The scalar loop of the bound on the real arm: gravity compensation
    // and a damping on the wrist joint alone, the other joints free.
    let mut arms = vec![(load_model(None).unwrap(), vec![0.0, -1.0, 1.0, 0.5, 0.0, 0.5], "wrist_3_joint".to_string())];
    if let Some(urdf) = robot_data::panda_urdf("the step bound on the Panda") {
        let fingers: Vec<String> = PANDA_FINGERS.iter().map(|s| s.to_string()).collect();
        arms.push((
            load_model_locked(urdf.to_str(), &fingers).unwrap(),
            vec![0.0, -0.785398, 0.0, -2.356194, 0.0, 1.570796, 0.785398],
            "panda_joint7".into(),
        ));
    }
    for (model, q0, joint) in arms {
        let i = model.joint_names().iter().position(|n| *n == joint).unwrap();
        let mut cfg = ExperimentConfig::preset("2.1").unwrap();
        cfg.q0 = q0.clone();
        cfg.frame = model.frames.last().unwrap().name.clone();
        cfg.set("kq=0").unwrap();
        let d_max = bound(&model, &cfg, "dq", &joint, "1e6");
        let settle = |d: f64| -> Option<f64> {
            let mut sim = Simulator::new(&model, 0, SimConfig::default()).unwrap();
            let mut state = SimState::at_rest(&q0);
            state.v[i] = 1.0;
            let mut tau = vec![0.0; model.nv];
            for _ in 0..2000 {
                sim.hold_torque(&model, &state, 0.0, &mut tau).unwrap();
                tau[i] -= d * state.v[i];
                if sim.step(&model, &mut state, &tau).is_err() || state.v.amax() > 1e3 {
                    return None;
                }
            }
            Some(state.v[i].abs())
        };
        let below = settle(0.99 * d_max);
        assert!(below.is_some_and(|v| v < 1e-3), "{joint}: d = 0.99 * {d_max} should settle: {below:?}");
        assert_eq!(settle(1.01 * d_max), None, "{joint}: d = 1.01 * {d_max} should diverge");
    }
}

#[test]
fn a_task_damping_just_above_the_step_bound_diverges_in_the_runner_and_just_below_does_not() {
    let model = load_model(None).unwrap();
    // Inverse dynamics (2.1): Λ cancels, the error loop has unit mass.
    // PD with orientation (3.1): the reflected inertia about the wrist axis.
    for (preset, gain, axis) in [("2.1", "dx", "x"), ("3.1", "do", "ry")] {
        let mut cfg = ExperimentConfig::preset(preset).unwrap();
        cfg.set("duration=1").unwrap();
        let b = bound(&model, &cfg, gain, axis, "1e6");
        for (factor, diverges) in [(0.99, false), (1.01, true)] {
            let mut c = cfg.clone();
            c.set_value(gain, &(factor * b).to_string()).unwrap();
            assert_eq!(check_gains(&model, &c).unwrap().is_empty(), !diverges);
            let (_, diverged) = run(&model, &c);
            assert_eq!(diverged.is_some(), diverges, "{preset} {gain} = {factor} * {b}: {diverged:?}");
        }
    }
}

#[test]
fn the_panda_tracks_the_lab_sine_under_2_mm_after_the_transient() {
    let Some((model, cfg)) = panda_preset("2.1") else { return };
    assert_eq!(model.nv, 7, "the fingers are locked");
    assert!(check_gains(&model, &cfg).unwrap().is_empty());
    let (log, diverged) = run(&model, &cfg);
    assert_eq!(diverged, None);
    let t = log.require("t").unwrap();
    // The largest |e| component while the sine runs (after the start-up
    // transient: the sine starts at full speed) and once the stop at 4 s
    // (a second velocity step) has settled.
    let worst = |from: f64, to: f64| {
        let mut w = 0.0_f64;
        for axis in ["x", "y", "z"] {
            let (p, d) = (log.require(axis).unwrap(), log.require(&format!("{axis}_des")).unwrap());
            for k in (0..t.len()).filter(|&k| t[k] >= from && t[k] < to) {
                w = w.max((p[k] - d[k]).abs());
            }
        }
        w
    };
    assert!(worst(1.0, 4.0) < 2e-3, "max |e| on 1 s..4 s = {} m", worst(1.0, 4.0));
    assert!(worst(4.8, 5.0) < 1e-3, "max |e| on 4.8 s..5 s = {} m", worst(4.8, 5.0));
    // The sine is really there: the hand moved 0.1 m along x.
    let x = log.require("x").unwrap();
    let span = x.iter().cloned().fold(f64::MIN, f64::max) - x.iter().cloned().fold(f64::MAX, f64::min);
    assert!(span > 0.19, "x span {span}");
}

#[test]
fn every_panda_preset_runs_without_warning_or_divergence() {
    for name in ["1.5", "2.1", "3.1", "3.6"] {
        let Some((model, cfg)) = panda_preset(name) else { return };
        assert!(check_gains(&model, &cfg).unwrap().is_empty(), "{name}");
        let (_, diverged) = run(&model, &cfg);
        assert_eq!(diverged, None, "{name}");
    }
    // The lab's Do = 30 about the Panda hand's own axis is beyond the step.
    let (model, mut cfg) = panda_preset("3.1").unwrap();
    cfg.set("do=30").unwrap();
    let w = check_gains(&model, &cfg).unwrap();
    assert!(w.iter().any(|w| w.gain == "do" && w.target == "rz"), "{w:?}");
}

#[test]
fn the_panda_tracks_the_lab_3_6_with_the_postural_task_in_the_null_space() {
    let Some((model, cfg)) = panda_preset("3.6") else { return };
    let (log, diverged) = run(&model, &cfg);
    assert_eq!(diverged, None);
    let m = compute_default(&log).unwrap();
    // Measured: position RMS x/y/z 1.31/0.60/1.25 mm, orientation 0.0135 rad.
    assert!(m.position_error.norm.rms < 3e-3, "position rms {} m", m.position_error.norm.rms);
    assert!(m.orientation_error.norm.rms < 0.03, "orientation rms {} rad", m.orientation_error.norm.rms);
    // The lab's projector lets the postural torque into the task (6.4 mm,
    // 0.72 rad measured); without the postural gains the self-motion is
    // held by nothing and the hand drifts (33 mm in x measured).
    for (set, factor) in [("null_space=lab", 2.0), ("kq=0", 2.0)] {
        let mut c = cfg.clone();
        c.set(set).unwrap();
        if set == "kq=0" {
            c.set("dq=0").unwrap();
        }
        let (log, _) = run(&model, &c);
        let other = compute_default(&log).unwrap();
        assert!(
            other.position_error.norm.rms > factor * m.position_error.norm.rms,
            "{set}: {} vs {}",
            other.position_error.norm.rms,
            m.position_error.norm.rms
        );
    }
}

#[test]
fn the_panda_id_6d_null_space_torque_accelerates_no_task_direction() {
    // Two id_6d laws that differ only in the postural gains: the torques
    // differ by d = N (τ₀ − τ₀'), and with the dynamically consistent N,
    // J M⁻¹ d = 0 (the task's acceleration does not see it).
    let Some((model, cfg)) = panda_preset("3.6") else { return };
    let frame = model.frame_id(&cfg.frame).unwrap();
    let mut soft_cfg = cfg.controller.clone();
    soft_cfg.gains.kq = vec![5.0];
    soft_cfg.gains.dq = vec![0.5];
    let mut stiff = cfg.controller.build(&model, &cfg.q0).unwrap();
    let mut soft = soft_cfg.build(&model, &cfg.q0).unwrap();
    let exp = Experiment::new(model.clone(), cfg.clone()).unwrap();
    let reference = exp.reference(0.3);
    let mut s = TaskState::new(&model, frame);
    let n = model.nv;
    let mut seed = 7_u64;
    let mut uniform = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    for _ in 0..30 {
        let q: Vec<f64> = cfg.q0.iter().map(|q| q + 0.4 * uniform()).collect();
        let v: Vec<f64> = (0..n).map(|_| uniform()).collect();
        s.update(&model, &q, &v).unwrap();
        stiff.start(&model, &s).unwrap();
        soft.start(&model, &s).unwrap();
        let (mut ta, mut tb) = (vec![0.0; n], vec![0.0; n]);
        stiff.compute(&model, &s, &reference, &mut ta).unwrap();
        soft.compute(&model, &s, &reference, &mut tb).unwrap();
        let mut y: Vec<f64> = ta.iter().zip(&tb).map(|(a, b)| a - b).collect();
        let d_norm = y.iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!(d_norm > 1e-2, "the postural term is there: |d| = {d_norm}");
        s.M_chol.solve_in_place(&mut y);
        let y_norm = y.iter().map(|x| x * x).sum::<f64>().sqrt();
        let jy = &s.J * nalgebra::DVector::from_column_slice(&y);
        assert!(jy.norm() < 1e-9 * y_norm.max(1.0), "|J M⁻¹ d| = {} for |M⁻¹ d| = {y_norm}", jy.norm());
    }
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_task_space_control"))
}

#[test]
fn the_runner_refuses_a_wrong_q0_and_an_unknown_frame_by_name_and_strict_refuses_warnings() {
    let Some(urdf) = robot_data::panda_urdf("runner refusals on the Panda") else { return };
    let urdf = urdf.to_str().unwrap();
    let out_dir = std::env::temp_dir().join(format!("tsc_any_arm_{}", std::process::id()));
    let q9 = "q0=0,-0.785398,0,-2.356194,0,1.570796,0.785398,0.02,0.02";
    for (sets, needle) in [
        (vec![], "`q0` has 6 entries, expected 9"),
        (vec!["--set", "q0=0,0,0,0,0,0,0"], "panda_finger_joint2"),
        (vec!["--set", q9, "--set", "frame=hand"], "no frame `hand`"),
        (vec!["--set", q9, "--set", "frame=panda_hand_tcp", "--set", "kq=1,2"], "`kq` has 2 entries, expected 1 or 9"),
        (vec!["--set", q9, "--set", "frame=panda_hand_tcp", "--set", "dq=40", "--strict"], "`dq` = 40 on joint `panda_finger_joint1`"),
    ] {
        let out = bin().args(["run", "2.1", "--quiet", "--urdf", urdf]).args(&sets).arg("--out").arg(&out_dir).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && err.contains(needle), "{sets:?}: {err}");
    }
    let _ = std::fs::remove_dir_all(&out_dir);
}

#[test]
fn a_preset_names_its_urdf_relative_to_itself() {
    let dir = std::env::temp_dir().join(format!("tsc_any_arm_yaml_{}", std::process::id()));
    std::fs::create_dir_all(dir.join("robot")).unwrap();
    std::fs::copy(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/urdf/arm7.urdf"), dir.join("robot/arm7.urdf")).unwrap();
    let yaml = dir.join("mine.yaml");
    std::fs::write(
        &yaml,
        "exercise: mine\ncontroller: { kind: cartesian_id, gains: { kq: [1], dq: [0.1] } }\nurdf: robot/arm7.urdf\nframe: tool\nq0: [0.1, 0.4, -0.2, 1.0, 0.3, 0.5, -0.2]\nduration: 0.2\n",
    )
    .unwrap();
    let cfg = ExperimentConfig::preset(yaml.to_str().unwrap()).unwrap();
    assert_eq!(Path::new(cfg.urdf.as_deref().unwrap()), dir.join("robot/arm7.urdf"));
    let out = bin().args(["run", yaml.to_str().unwrap(), "--quiet", "--out"]).arg(dir.join("out")).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let csv = std::fs::read_to_string(dir.join("out/mine/log.csv")).unwrap();
    assert!(csv.lines().next().unwrap().ends_with(",tau7,sigma_min,manipulability,euler_rcond"));
    // An unset variable in `urdf:` and an unknown locked joint are named.
    std::fs::write(&yaml, "exercise: mine\ncontroller: { kind: cartesian_id }\nurdf: ${TSC_NO_SUCH_VAR}/a.urdf\n").unwrap();
    let e = ExperimentConfig::preset(yaml.to_str().unwrap()).unwrap_err().to_string();
    assert!(e.contains("TSC_NO_SUCH_VAR"), "{e}");
    let e = load_model_locked(None, &["wrist_9_joint".to_string()]).unwrap_err().to_string();
    assert!(e.contains("wrist_9_joint"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}
