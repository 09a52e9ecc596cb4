#![allow(non_snake_case)]
//! Every claim the lab text ("Task Space Motion Control") makes about its
//! exercises, as a test named after it.
//!
//! Each test runs the exercise preset(s) in-process (5000 steps at 1 ms) and
//! checks the claim against a threshold measured on this implementation;
//! the measured value is written next to each threshold (`// measured …`).
//! The thresholds keep a margin but are tight enough to catch a wrong law:
//! the claims are written as functions returning `Err(reason)`, and the
//! `wrong_*` tests at the end run them with a wrong controller (a missing
//! gravity term, a PD in place of inverse dynamics, …) and check that they
//! do fail, for the expected reason.
//!
//! Conventions: "error" is `p_des − p` (the log's `*_des` minus actual),
//! "deflection" is `p − p_des`; the steady state is the mean over the last
//! 0.5 s (t ∈ [4.5, 5)); `|e|` is the Euclidean norm of the position error,
//! `|eo|` of the world-frame angle-axis orientation error (`eo_*` columns).
//! Runs with `release` take a few seconds in all:
//! `cargo test --release --test integration lab_claims::`.

use std::f64::consts::PI;

use nalgebra::{DMatrix, Vector3};
use task_space_control::control::{ControllerConfig, ControllerKind, PseudoInverseKind};
use task_space_control::experiment::log::LogBuffer;
use task_space_control::experiment::metrics::compute_default;
use task_space_control::experiment::{run_preset, Experiment, ExperimentConfig, RunOutcome, PRESETS};
use task_space_control::model::load_model;
use task_space_control::orientation::{orientation_error, quaternion_error_world};
use task_space_control::trajectory::{OrientationReferenceConfig, PositionReferenceConfig};
use task_space_control::Model;

/// The lab text's q0 (eq. 23's Jacobian, rank 5; the presets use it).
const LAB_Q0: &str = "q0=0,-1,1,0.5,0,0.5";
/// The current locosim lab's q0 (wrist_2 = 0.4: the 6D Jacobian has rank 6).
const LOCOSIM_Q0: &str = "q0=0,-1,1,0.5,0.4,0.5";

type Claim = Result<(), String>;

/// `ensure!(cond, "reason {}", x)`: return `Err(reason)` unless `cond`.
macro_rules! ensure {
    ($cond:expr, $($fmt:tt)+) => {
        let holds: bool = $cond;
        if !holds {
            return Err(format!($($fmt)+));
        }
    };
}

// ---------------------------------------------------------------- helpers

fn model() -> Model {
    load_model(None).expect("built-in UR5")
}

/// A finished run: its log and how it ended.
struct Run {
    name: String,
    log: LogBuffer,
    outcome: RunOutcome,
}

/// Runs preset `name` with `--set`-style overrides.
fn run(name: &str, sets: &[&str]) -> Run {
    let owned: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let (_, log, outcome) = run_preset(name, &owned, model()).unwrap_or_else(|e| panic!("{name} {sets:?}: {e}"));
    let r = Run { name: format!("{name} {sets:?}"), log, outcome };
    println!("{}: {} steps, diverged {:?}", r.name, r.outcome.steps, r.outcome.diverged);
    r
}

/// Runs a configuration built by hand.
fn run_config(label: &str, cfg: ExperimentConfig) -> Run {
    let mut exp = Experiment::new(model(), cfg).unwrap_or_else(|e| panic!("{label}: {e}"));
    let mut log = exp.new_log().unwrap();
    let outcome = exp.run(&mut log, |_, _| {});
    Run { name: label.to_string(), log, outcome }
}

/// A preset with overrides, as a configuration.
fn config(name: &str, sets: &[&str]) -> ExperimentConfig {
    let mut cfg = ExperimentConfig::preset(name).unwrap();
    for s in sets {
        cfg.set(s).unwrap();
    }
    cfg
}

fn rms(v: &[f64]) -> f64 {
    (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| if x.is_nan() { f64::NAN } else { m.max(x.abs()) })
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// Largest |v[k+1] − v[k]|.
fn max_step(v: &[f64]) -> f64 {
    v.windows(2).map(|w| (w[1] - w[0]).abs()).fold(0.0, f64::max)
}

impl Run {
    fn col(&self, name: &str) -> &[f64] {
        self.log.column(name).unwrap_or_else(|| panic!("no column `{name}`"))
    }

    /// Index of the first sample with t ≥ t0.
    fn at(&self, t0: f64) -> usize {
        self.col("t").iter().position(|&t| t >= t0 - 1e-9).unwrap_or(self.log.len())
    }

    /// The rows with t in [t0, t1).
    fn window(&self, t0: f64, t1: f64) -> std::ops::Range<usize> {
        self.at(t0)..self.at(t1)
    }

    /// Position error `axis_des − axis` along the run (axis = x, y, z).
    fn err(&self, axis: &str) -> Vec<f64> {
        let a = self.col(axis);
        let d = self.col(&format!("{axis}_des"));
        a.iter().zip(d).map(|(a, d)| d - a).collect()
    }

    /// max |error| per axis over t in [t0, t1).
    fn max_err(&self, t0: f64, t1: f64) -> [f64; 3] {
        let w = self.window(t0, t1);
        ["x", "y", "z"].map(|a| max_abs(&self.err(a)[w.clone()]))
    }

    /// rms error per axis over the whole run.
    fn rms_err(&self) -> [f64; 3] {
        ["x", "y", "z"].map(|a| rms(&self.err(a)))
    }

    /// Mean deflection `p − p_des` per axis over [4.5, 5) (steady state).
    fn steady_deflection(&self) -> [f64; 3] {
        let w = self.window(4.5, 5.0);
        ["x", "y", "z"].map(|a| -mean(&self.err(a)[w.clone()]))
    }

    /// Mean |error| per axis over [4.5, 5).
    fn steady_abs_err(&self) -> [f64; 3] {
        let w = self.window(4.5, 5.0);
        ["x", "y", "z"].map(|a| mean(&self.err(a)[w.clone()].iter().map(|e| e.abs()).collect::<Vec<_>>()))
    }

    /// max |e| (norm of the position error) over [t0, t1).
    fn max_norm_err(&self, t0: f64, t1: f64) -> f64 {
        let (x, y, z) = (self.err("x"), self.err("y"), self.err("z"));
        self.window(t0, t1).map(|k| (x[k] * x[k] + y[k] * y[k] + z[k] * z[k]).sqrt()).fold(0.0, f64::max)
    }

    /// |eo| along the run.
    fn eo_norm(&self) -> Vec<f64> {
        let (x, y, z) = (self.col("eo_x"), self.col("eo_y"), self.col("eo_z"));
        (0..self.log.len()).map(|k| (x[k] * x[k] + y[k] * y[k] + z[k] * z[k]).sqrt()).collect()
    }

    /// max |eo| over [t0, t1).
    fn max_eo(&self, t0: f64, t1: f64) -> f64 {
        max_abs(&self.eo_norm()[self.window(t0, t1)])
    }

    fn final_eo(&self) -> f64 {
        *self.eo_norm().last().unwrap()
    }

    /// max over joints of max_t |q_i(t) − q0_i|.
    fn max_joint_deviation(&self, q0: &[f64]) -> f64 {
        (0..q0.len()).map(|i| max_abs(&self.col(&format!("q{}", i + 1)).iter().map(|q| q - q0[i]).collect::<Vec<_>>())).fold(0.0, f64::max)
    }

    /// Relative RMS difference of the torque histories of two runs:
    /// ‖τ_a − τ_b‖ / ‖τ_a‖ over all joints and samples.
    fn torque_rel_rms_diff(&self, other: &Run) -> f64 {
        let (mut num, mut den) = (0.0, 0.0);
        for i in 1..=6 {
            let (a, b) = (self.col(&format!("tau{i}")), other.col(&format!("tau{i}")));
            for k in 0..a.len().min(b.len()) {
                num += (a[k] - b[k]).powi(2);
                den += a[k].powi(2);
            }
        }
        (num / den).sqrt()
    }

    /// max over the run and the axes of |p_a − p_b|.
    fn max_position_diff(&self, other: &Run) -> f64 {
        ["x", "y", "z"]
            .iter()
            .map(|a| self.col(a).iter().zip(other.col(a)).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max))
            .fold(0.0, f64::max)
    }

    fn completed(&self) -> Claim {
        ensure!(self.outcome.diverged.is_none(), "{} diverged: {:?}", self.name, self.outcome.diverged);
        ensure!(self.outcome.steps == 5000, "{} ran {} steps, not 5000", self.name, self.outcome.steps);
        Ok(())
    }
}

fn q0_of(name: &str, sets: &[&str]) -> Vec<f64> {
    config(name, sets).q0
}

const MM: f64 = 1e-3;

// ------------------------------------------------------- the presets

/// The presets carry the lab's numbers (L3_conf and the lab text).
#[test]
fn presets_use_the_lab_numbers() {
    use task_space_control::trajectory::{SineConfig, StepConfig};
    let lab_q0 = vec![0.0, -1.0, 1.0, 0.5, 0.0, 0.5];
    let kinds = [
        ("1.3", ControllerKind::IkJointPd),
        ("1.4", ControllerKind::CartesianPd),
        ("1.5", ControllerKind::CartesianPdPostural),
        ("1.6", ControllerKind::CartesianPdGravity),
        ("1.7", ControllerKind::CartesianPdFeedforward),
        ("2.1", ControllerKind::CartesianId),
        ("2.2", ControllerKind::CartesianIdSimplified),
        ("2.3", ControllerKind::CartesianIdSimplified),
        ("3.1", ControllerKind::Pd6d),
        ("3.2", ControllerKind::Pd6d),
        ("3.2-random", ControllerKind::Pd6d),
        ("3.3", ControllerKind::Pd6d),
        ("3.4", ControllerKind::Pd6d),
        ("3.5", ControllerKind::Pd6dQuaternion),
        ("3.6", ControllerKind::Id6d),
    ];
    assert_eq!(PRESETS.len(), kinds.len());
    for (name, kind) in kinds {
        let c = ExperimentConfig::preset(name).unwrap();
        assert_eq!(c.controller.kind, kind, "{name}: controller");
        let g = &c.controller.gains;
        assert_eq!(g.kx, [1000.0; 3], "{name}: Kx");
        assert_eq!(g.dx, [300.0; 3], "{name}: Dx");
        assert_eq!(g.ko, [800.0; 3], "{name}: Ko");
        assert_eq!(g.do_, [30.0; 3], "{name}: Do");
        assert!(g.kq.iter().all(|&k| k == 50.0), "{name}: Kq {:?}", g.kq);
        assert!(g.dq.iter().all(|&k| k == 10.0), "{name}: Dq {:?}", g.dq);
        assert_eq!(c.sim.dt, 0.001, "{name}: dt");
        assert_eq!(c.duration, 5.0, "{name}: duration");
        assert_eq!(c.steps(), 5000, "{name}: steps");
        assert_eq!(c.q0, lab_q0, "{name}: q0");
        assert_eq!(c.frame, "ee_link", "{name}: frame");
        if name == "2.3" {
            assert_eq!(c.sim.ext_force, [0.0, 0.0, 200.0], "2.3: force");
            assert_eq!(c.sim.ext_force_start, 1.0, "2.3: force start");
            assert!(matches!(c.position, PositionReferenceConfig::Constant(_)), "2.3: constant reference");
        } else {
            assert_eq!(c.sim.ext_force, [0.0; 3], "{name}: no force");
        }
        match name {
            "1.6" => assert_eq!(c.position, PositionReferenceConfig::Step(StepConfig { offset: [0.0, 0.0, 0.1], time: 2.0 }), "1.6: step"),
            "2.3" => {}
            _ => assert_eq!(
                c.position,
                PositionReferenceConfig::Sine(SineConfig {
                    amplitude: [0.1, 0.0, 0.0],
                    frequency: [1.5, 0.0, 0.0],
                    phase: [0.0; 3],
                    stop_time: 4.0
                }),
                "{name}: sine"
            ),
        }
        match name {
            "3.1" | "3.5" => match &c.orientation {
                OrientationReferenceConfig::FixedRotation(r) => {
                    assert_eq!(r.rotation, [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]], "{name}: wR_d")
                }
                o => panic!("{name}: orientation {o:?}"),
            },
            "3.2" | "3.2-random" => match &c.orientation {
                OrientationReferenceConfig::EulerSetpoint(e) => {
                    let want = if name == "3.2" { [0.8, PI / 2.0, 0.0] } else { [0.2, 0.4, 0.8] };
                    assert_eq!(e.rpy, want, "{name}: Euler set-point")
                }
                o => panic!("{name}: orientation {o:?}"),
            },
            "3.3" | "3.4" | "3.6" => match &c.orientation {
                OrientationReferenceConfig::RollSine(s) => {
                    assert!(s.rpy0.is_none(), "{name}: about rpy0 = rot2eul(R0)");
                    assert!(
                        (s.amplitude[0] - 2.2 * PI).abs() < 1e-12 && s.amplitude[1] == 0.0 && s.amplitude[2] == 0.0,
                        "{name}: 2.2π sin(t) roll"
                    );
                    assert_eq!(s.angular_frequency, [1.0, 0.0, 0.0], "{name}: sin(t)");
                }
                o => panic!("{name}: orientation {o:?}"),
            },
            _ => {}
        }
    }
    let c = ExperimentConfig::preset("3.6").unwrap();
    assert_eq!(c.controller.rho, 1e-4, "3.6: rho of the text");
    assert_eq!(c.controller.pseudo_inverse, PseudoInverseKind::Damped, "3.6: damped (eq. 24, 29)");
    // 1.3's joint PD: locosim's UR5 gains.
    let c = ExperimentConfig::preset("1.3").unwrap();
    assert!(c.controller.gains.kp.iter().all(|&k| k == 400.0) && c.controller.gains.kd.iter().all(|&k| k == 26.0));
}

/// Every preset runs its 5 s to the end without diverging.
#[test]
fn every_preset_runs_to_the_end_without_diverging() {
    for (name, _) in PRESETS {
        let r = run(name, &[]);
        r.completed().unwrap();
        assert_eq!(r.log.len(), 5000, "{name}: logged rows");
        let m = compute_default(&r.log).unwrap();
        assert!(!m.diverged, "{name}: metrics say diverged: {:?}", m.divergence_reason);
        // The worst presets: 3.6 at the lab's singular q0 (measured ≈ 30 kN·m,
        // see lab_3_6_*), then 3.2-random (1891 N·m).
        assert!(m.max_abs_torque_overall.is_finite() && m.max_abs_torque_overall < 1e5, "{name}: max |τ| {}", m.max_abs_torque_overall);
    }
}

// ---------------------------------------------------------------- 1.4

/// 1.4: Cartesian PD without gravity compensation: a large steady-state z
/// error; the x command couples into y; the joints wander (no null-space
/// control).
fn claim_1_4(sets: &[&str]) -> Claim {
    let r = run("1.4", sets);
    r.completed()?;
    let ss = r.steady_abs_err();
    // measured 82.4 mm (mean |ez| over [4.5, 5)); 1.6 has 0.004 mm
    ensure!(ss[2] > 40.0 * MM, "steady-state z error (gravity) only {:.3} mm", ss[2] / MM);
    let rms = r.rms_err();
    let max_y = r.max_err(0.0, 5.0)[1];
    // measured rms ey 9.6 mm, max 21.5 mm, although y_des is constant (2.1: 0.13 / 0.23 mm)
    ensure!(rms[1] > 3.0 * MM && max_y > 8.0 * MM, "no x→y coupling: rms ey {:.3} mm, max {:.3} mm", rms[1] / MM, max_y / MM);
    let dev = r.max_joint_deviation(&q0_of("1.4", sets));
    // measured 8.87 rad (wrist_2); with the postural task (1.5) 0.47 rad
    ensure!(dev > 2.0, "joints do not wander: max |q − q0| {dev:.3} rad");
    Ok(())
}

#[test]
fn lab_1_4_gravity_leaves_steady_state_z_error_x_couples_into_y_and_joints_wander() {
    claim_1_4(&[]).unwrap();
}

/// 1.4: raising Kx in x and y improves the x, y tracking.
#[test]
fn lab_1_4_raising_kx_in_x_y_improves_x_y_tracking() {
    let base = run("1.4", &[]);
    let stiff = run("1.4", &["kx=3000,3000,1000"]);
    stiff.completed().unwrap();
    let (a, b) = (base.rms_err(), stiff.rms_err());
    println!("rms x {:.3} → {:.3} mm, y {:.3} → {:.3} mm", a[0] / MM, b[0] / MM, a[1] / MM, b[1] / MM);
    // measured x 26.1 → 14.0 mm (0.53), y 9.6 → 4.9 mm (0.51)
    assert!(b[0] < 0.75 * a[0], "x: {:.3} → {:.3} mm", a[0] / MM, b[0] / MM);
    assert!(b[1] < 0.75 * a[1], "y: {:.3} → {:.3} mm", a[1] / MM, b[1] / MM);
    // z (Kz unchanged) keeps its gravity error: measured 82.4 → 82.6 mm
    assert!(stiff.steady_abs_err()[2] > 40.0 * MM);
}

// ---------------------------------------------------------------- 1.5

/// 1.5: the postural task stops the joint wander of 1.4, the steady-state
/// z error (gravity) remains.
fn claim_1_5(sets: &[&str]) -> Claim {
    let r = run("1.5", sets);
    r.completed()?;
    let plain = run("1.4", &[]);
    let q0 = q0_of("1.5", sets);
    let (dev, dev_14) = (r.max_joint_deviation(&q0), plain.max_joint_deviation(&q0));
    // measured 0.47 rad vs 8.87 rad in 1.4
    ensure!(dev < 1.0 && dev < 0.2 * dev_14, "joints still wander: max |q − q0| {dev:.3} rad (1.4: {dev_14:.3})");
    let ss = r.steady_abs_err();
    // measured 61.3 mm
    ensure!(ss[2] > 30.0 * MM, "steady-state z error gone: {:.3} mm", ss[2] / MM);
    Ok(())
}

#[test]
fn lab_1_5_postural_task_stops_joint_wander_but_z_error_remains() {
    claim_1_5(&[]).unwrap();
}

// ---------------------------------------------------------------- 1.6

/// 1.6 (step reference): no steady-state error any more, but an error
/// during the transient.
fn claim_1_6(sets: &[&str]) -> Claim {
    let r = run("1.6", sets);
    r.completed()?;
    let ss = r.steady_abs_err();
    // measured 0.004 mm in z, ≤ 0.001 mm in x, y (1.5 on the step: ~60 mm)
    ensure!(ss.iter().all(|&e| e < 0.05 * MM), "steady-state error remains: {:?} mm", ss.map(|e| e / MM));
    let ez = r.err("z");
    let transient = ez[r.at(2.5)].abs();
    // measured 17.7 mm 0.5 s after the 100 mm step (77 mm at 2.1 s, 2.7 mm at 3 s)
    ensure!(transient > 5.0 * MM, "no transient error: |ez(2.5 s)| = {:.3} mm", transient / MM);
    // before the step the arm holds p0: measured max 1.3 mm
    let before = r.max_err(0.0, 2.0);
    ensure!(before.iter().all(|&e| e < 3.0 * MM), "error before the step {:?} mm", before.map(|e| e / MM));
    Ok(())
}

#[test]
fn lab_1_6_gravity_compensation_removes_steady_state_error_but_not_transient() {
    claim_1_6(&[]).unwrap();
}

// ---------------------------------------------------------------- 1.7

/// 1.6 run with the sine of 1.1 (its preset has the step).
fn run_1_6_on_sine() -> Run {
    let mut cfg = ExperimentConfig::preset("1.6").unwrap();
    cfg.position = PositionReferenceConfig::Sine(Default::default());
    run_config("1.6 on the sine", cfg)
}

/// 1.7: the feed-forward Λ p̈_d lowers the x tracking error of 1.6 on the
/// sine; y and z errors (inertial coupling) remain.
fn claim_1_7(sets: &[&str]) -> Claim {
    let r = run("1.7", sets);
    r.completed()?;
    let pd = run_1_6_on_sine();
    let (a, b) = (r.rms_err()[0], pd.rms_err()[0]);
    // measured 6.32 mm vs 16.91 mm (ratio 0.37)
    ensure!(a < 0.5 * b, "feed-forward does not lower the x error: rms ex {:.3} mm vs 1.6's {:.3} mm", a / MM, b / MM);
    let id = run("2.1", &[]);
    let (y, y_id) = (r.rms_err()[1], id.rms_err()[1]);
    // measured rms ey 1.13 mm vs 0.13 mm with inverse dynamics
    ensure!(y > 3.0 * y_id, "no y coupling left: rms ey {:.3} mm (2.1: {:.3} mm)", y / MM, y_id / MM);
    Ok(())
}

#[test]
fn lab_1_7_feedforward_lowers_x_tracking_error_of_1_6_on_sine() {
    claim_1_7(&[]).unwrap();
}

// ---------------------------------------------------------------- 2.1

/// 2.1: Cartesian inverse dynamics tracks almost perfectly, errors ≪
/// 1.7's, and no coupling into y.
fn claim_2_1(sets: &[&str]) -> Claim {
    let r = run("2.1", sets);
    r.completed()?;
    let ff = run("1.7", &[]);
    let (e, e_ff) = (r.rms_err(), ff.rms_err());
    // measured rms ex 0.94 mm vs 1.7's 6.32 mm (0.15)
    ensure!(e[0] < 2.0 * MM && e[0] < 0.3 * e_ff[0], "x not almost perfect: rms ex {:.3} mm (1.7: {:.3} mm)", e[0] / MM, e_ff[0] / MM);
    let max_y = r.max_err(0.0, 5.0)[1];
    // measured rms ey 0.13 mm, max 0.23 mm (1.7: 1.13 / 2.94 mm)
    ensure!(e[1] < 0.3 * MM && max_y < 0.5 * MM, "x couples into y: rms ey {:.3} mm, max {:.3} mm", e[1] / MM, max_y / MM);
    // measured rms ez 1.08 mm (1.7: 2.58 mm)
    ensure!(e[2] < 2.0 * MM && e[2] < e_ff[2], "z error {:.3} mm (1.7: {:.3} mm)", e[2] / MM, e_ff[2] / MM);
    Ok(())
}

#[test]
fn lab_2_1_inverse_dynamics_tracks_almost_perfectly_without_coupling_into_y() {
    claim_2_1(&[]).unwrap();
}

/// 2.1 with lower gains: tracking stays good during the sine, the error
/// shows at its discontinuity (t = 4 s: the velocity reference jumps from
/// 0.94 m/s to 0).
///
/// Note: with these gains the z error during the sine reaches 8.9 mm
/// (1.7 mm at Kx = 1000): the lab's 2.1 is not fully decoupled, because
/// μ = Jᵀ# h with the Moore–Penrose Jᵀ# and the projector N = I − Jᵀ Jᵀ#
/// are not dynamically consistent, so (I − Jᵀ Jᵀ#)h and N τ₀ accelerate the
/// task while the arm moves (they cancel only at rest).
#[test]
fn lab_2_1_lower_gains_track_well_except_at_the_end_of_the_sine() {
    let r = run("2.1", &["kx=200", "dx=30"]);
    r.completed().unwrap();
    let during = r.max_err(1.0, 4.0);
    let after = r.max_err(4.0, 4.5);
    let (n_during, n_after) = (r.max_norm_err(1.0, 4.0), r.max_norm_err(4.0, 4.5));
    println!(
        "max |ex| [1, 4) {:.3} mm, [4, 4.5) {:.3} mm; max |e| {:.3} / {:.3} mm",
        during[0] / MM,
        after[0] / MM,
        n_during / MM,
        n_after / MM
    );
    // measured 1.22 mm during the sine
    assert!(during[0] < 3.0 * MM, "x error during the sine {:.3} mm", during[0] / MM);
    // measured 23.9 mm after the discontinuity
    assert!(after[0] > 15.0 * MM, "x error after the sine's end {:.3} mm", after[0] / MM);
    // measured 24.4 mm vs 8.9 mm (ratio 2.7)
    assert!(n_after > 2.0 * n_during, "|e| after t = 4 s {:.3} mm vs during {:.3} mm", n_after / MM, n_during / MM);
}

// ---------------------------------------------------------------- 2.2

/// 2.2: compensating h in joint space gives the same result as 2.1:
/// torques and tracking close. `sets` are applied to the 2.2 run.
fn claim_2_2(sets: &[&str]) -> Claim {
    let full = run("2.1", &[]);
    let simple = run("2.2", sets);
    simple.completed()?;
    let d = full.torque_rel_rms_diff(&simple);
    // measured 0.052 (the two laws differ by Jᵀ Λ J̇q̇ and by (I − JᵀJᵀ#)h)
    ensure!(d < 0.1, "torques differ: relative rms difference {d:.4}");
    let dp = full.max_position_diff(&simple);
    // measured 0.72 mm
    ensure!(dp < 2.0 * MM, "trajectories differ by up to {:.3} mm", dp / MM);
    let (a, b) = (full.rms_err(), simple.rms_err());
    // measured rms ex 0.94 vs 0.91 mm, ey 0.13 vs 0.11 mm
    ensure!((a[0] - b[0]).abs() < 0.5 * MM && b[1] < 0.3 * MM, "tracking differs: 2.1 {a:?} vs 2.2 {b:?}");
    Ok(())
}

#[test]
fn lab_2_2_simplified_inverse_dynamics_gives_the_same_result_as_2_1() {
    claim_2_2(&[]).unwrap();
}

// ---------------------------------------------------------------- 2.3

/// Kx⁻¹ (J M⁻¹ Jᵀ) F: the deflection the feedback-linearised arm should
/// settle at (ë + Dx ė + Kx e = Λ⁻¹ F_ext), at the final state of `cfg`.
fn predicted_deflection(cfg: ExperimentConfig) -> (Vector3<f64>, Run) {
    let kx = cfg.controller.gains.kx;
    let f = Vector3::from(cfg.sim.ext_force);
    let mut exp = Experiment::new(model(), cfg).unwrap();
    let mut log = exp.new_log().unwrap();
    let outcome = exp.run(&mut log, |_, _| {});
    let s = exp.task();
    let n = s.J.ncols();
    let j = DMatrix::from_fn(3, n, |r, c| s.J3[(r, c)]);
    let mut minv_jt = j.transpose();
    for c in 0..3 {
        let mut v = minv_jt.column(c).clone_owned();
        s.M_chol.solve_vector(&mut v);
        minv_jt.set_column(c, &v);
    }
    let lambda_inv = &j * minv_jt;
    let a = &lambda_inv * nalgebra::DVector::from_column_slice(f.as_slice());
    let pred = Vector3::new(a[0] / kx[0], a[1] / kx[1], a[2] / kx[2]);
    (pred, Run { name: "2.3".into(), log, outcome })
}

/// 2.3: with the constant reference, the force (0, 0, 200) N moves mostly z,
/// by the deflection of the linearised system Kx⁻¹ Λ⁻¹ F.
///
/// Note: the lab says x and y are *not* affected; they are, a little: the
/// linearised closed loop is ë + Dx ė + Kx e = Λ⁻¹F and Λ⁻¹ = J M⁻¹ Jᵀ is
/// not diagonal, so F_z also pushes x by (Λ⁻¹)_xz F_z / Kx = 8.0 mm (and
/// y by 1.1 mm) against 52.9 mm in z. (A PD with gravity compensation,
/// 1.6's law, would deflect by exactly F/Kx = 200 mm in z only.)
fn claim_2_3(sets: &[&str]) -> Claim {
    let (pred, r) = predicted_deflection(config("2.3", sets));
    r.completed()?;
    let d = r.steady_deflection();
    println!("deflection {:?} mm, predicted {:?} mm", d.map(|e| e / MM), (pred / MM).as_slice());
    // measured (−7.975, −1.132, 52.926) mm
    ensure!(d[2] > 30.0 * MM, "z deflection {:.3} mm", d[2] / MM);
    ensure!(d[2].abs() > 4.0 * d[0].abs() && d[2].abs() > 20.0 * d[1].abs(), "force does not move mostly z: {:?} mm", d.map(|e| e / MM));
    // measured: equal to 1e-3 mm
    let miss = (Vector3::from(d) - pred).norm();
    ensure!(miss < 0.02 * pred.norm(), "deflection {:?} mm is not Kx⁻¹Λ⁻¹F = {:?} mm", d.map(|e| e / MM), (pred / MM).as_slice());
    let before = r.max_err(0.0, 1.0);
    // measured 0 (exactly at rest before the force)
    ensure!(before.iter().all(|&e| e < 0.1 * MM), "moves before the force: {:?} mm", before.map(|e| e / MM));
    Ok(())
}

#[test]
fn lab_2_3_external_force_moves_mostly_z_by_the_linearised_deflection() {
    claim_2_3(&[]).unwrap();
}

/// 2.3: halving Kx about doubles the deflection.
#[test]
fn lab_2_3_halving_kx_doubles_the_deflection() {
    let full = run("2.3", &[]);
    let half = run("2.3", &["kx=500"]);
    half.completed().unwrap();
    let (a, b) = (full.steady_deflection(), half.steady_deflection());
    let ratio = b[2] / a[2];
    let norm = |v: [f64; 3]| Vector3::from(v).norm();
    let ratio_norm = norm(b) / norm(a);
    println!("z deflection {:.3} → {:.3} mm: ratio {ratio:.3}; |deflection| ratio {ratio_norm:.3}", a[2] / MM, b[2] / MM);
    // measured 52.93 → 101.27 mm: 1.913 (not exactly 2: Λ⁻¹ changes as the arm deflects by 10 cm)
    assert!((1.8..2.2).contains(&ratio), "z deflection ratio {ratio:.3}");
    // measured 1.934
    assert!((1.8..2.2).contains(&ratio_norm), "|deflection| ratio {ratio_norm:.3}");
}

// ---------------------------------------------------------------- 3.1

/// 3.1: the PD on position and angle-axis orientation drives the
/// orientation error to zero; with Do above 30 it becomes unstable.
/// `sets` apply to every run (the Do runs add `do=…`).
fn claim_3_1(sets: &[&str]) -> Claim {
    let r = run("3.1", sets);
    r.completed()?;
    // measured 1.80 rad at the start, 7.7e-3 rad at 0.5 s, 3.8e-6 rad at the end
    ensure!(r.eo_norm()[0] > 1.0, "starts at the set-point? |eo(0)| = {:.3}", r.eo_norm()[0]);
    ensure!(r.eo_norm()[r.at(0.5)] < 0.05, "|eo(0.5 s)| = {:.3e}", r.eo_norm()[r.at(0.5)]);
    ensure!(r.final_eo() < 1e-4, "orientation error does not go to zero: final |eo| {:.3e}", r.final_eo());
    // Stable up to Do = 33, diverges from Do = 34 (measured: joint speed
    // above 1000 rad/s at t = 0.139 s; Do = 40 at 0.014 s; Do = 300 at 0.003 s).
    for d in ["do=40", "do=300"] {
        let mut s = sets.to_vec();
        s.push(d);
        let u = run("3.1", &s);
        let m = compute_default(&u.log).unwrap();
        let blown = u.outcome.diverged.is_some() || m.diverged || u.final_eo() > 0.5;
        ensure!(blown, "unstable: {d} stays stable (final |eo| {:.3e})", u.final_eo());
    }
    Ok(())
}

#[test]
fn lab_3_1_orientation_error_goes_to_zero_and_do_above_30_is_unstable() {
    claim_3_1(&[]).unwrap();
}

// ---------------------------------------------------------------- 3.2

/// 3.2: at the singular Euler set-point (pitch = π/2) the logged Euler
/// angles jump while the angle-axis error stays continuous.
fn claim_3_2(name: &str) -> Claim {
    let r = run(name, &[]);
    r.completed()?;
    let late = r.at(0.2);
    let euler_jump = max_step(&r.col("roll")[late..]).max(max_step(&r.col("yaw")[late..]));
    // measured roll 6.23 rad, yaw 6.28 rad (after 0.2 s); 3.2-random: 0.16 rad
    ensure!(euler_jump > 3.0, "Euler angles do not jump: max step {euler_jump:.3} rad");
    let eo_step = ["eo_x", "eo_y", "eo_z"].iter().map(|c| max_step(r.col(c))).fold(0.0, f64::max);
    let eo_step_late = ["eo_x", "eo_y", "eo_z"].iter().map(|c| max_step(&r.col(c)[late..])).fold(0.0, f64::max);
    // measured 0.072 rad (first step: the arm starts 2.2 rad away and turns at up to 63 rad/s); 5e-4 rad after 0.2 s
    ensure!(eo_step < 0.15 && eo_step_late < 5e-3, "angle-axis error jumps: max step {eo_step:.3e} rad ({eo_step_late:.3e} after 0.2 s)");
    // measured 2.7e-6 rad
    ensure!(r.final_eo() < 1e-4, "final |eo| {:.3e}", r.final_eo());
    Ok(())
}

#[test]
fn lab_3_2_euler_angles_jump_at_the_singular_set_point_while_angle_axis_error_is_continuous() {
    claim_3_2("3.2").unwrap();
}

// ---------------------------------------------------------------- 3.4

/// 3.4: on the 2.2π sin(t) roll reference the wrapped roll jumps by 2π,
/// the unwrapped roll is continuous and follows the reference.
fn claim_3_4(name: &str) -> Claim {
    let r = run(name, &[]);
    r.completed()?;
    let wrapped = max_step(r.col("roll"));
    // measured 6.2787 rad (2π − 0.005)
    ensure!((wrapped - 2.0 * PI).abs() < 0.1, "wrapped roll does not jump by 2π: max step {wrapped:.4}");
    let unwrapped = max_step(r.col("roll_unwrapped"));
    // measured 0.018 rad
    ensure!(unwrapped < 0.05, "unwrapped roll jumps: max step {unwrapped:.4}");
    let span = max_abs(r.col("roll_unwrapped"));
    // measured 9.05 rad = |rpy0 + 2.2π| (past ±π: the wrapped roll cannot show it)
    ensure!(span > 2.0 * PI, "unwrapped roll stays within {span:.3} rad");
    let off = max_abs(&r.col("roll_unwrapped").iter().zip(r.col("roll_des")).map(|(a, b)| a - b).collect::<Vec<_>>());
    // measured 0.011 rad
    ensure!(off < 0.05, "unwrapped roll off the reference by {off:.4} rad");
    Ok(())
}

#[test]
fn lab_3_4_unwrapped_roll_has_no_jump_while_wrapped_roll_jumps_by_2pi() {
    claim_3_4("3.4").unwrap();
}

// ---------------------------------------------------------------- 3.5

/// 3.5: along the 3.5 run the quaternion error (vector part, world frame)
/// points exactly as the angle-axis error, with norm sin(Δθ/2).
#[test]
fn lab_3_5_quaternion_error_points_like_the_angle_axis_error() {
    let mut exp = Experiment::new(model(), ExperimentConfig::preset("3.5").unwrap()).unwrap();
    let mut log = exp.new_log().unwrap();
    let (mut min_cos, mut worst_norm, mut counted) = (1.0f64, 0.0f64, 0);
    for _ in 0..exp.config().steps() {
        exp.step(&mut log).unwrap();
        let t = *log.column("t").unwrap().last().unwrap();
        let Rd = exp.reference(t).orientation.R;
        let R = exp.task().R;
        let a = orientation_error(&R, &Rd);
        let q = quaternion_error_world(&R, &Rd);
        if a.norm() > 1e-6 {
            counted += 1;
            min_cos = min_cos.min(a.dot(&q) / (a.norm() * q.norm()));
            worst_norm = worst_norm.max((q.norm() - (a.norm() / 2.0).sin()).abs());
        }
    }
    println!("{counted} samples: min cos {min_cos:.15}, max |‖q‖ − sin(Δθ/2)| {worst_norm:.2e}");
    // measured 4998 samples above 1e-6 rad
    assert!(counted > 4000, "only {counted} samples with an error");
    // measured 1 − 1e-15
    assert!(min_cos > 0.999, "quaternion and angle-axis errors point apart: min cos {min_cos}");
    // measured 2.2e-16
    assert!(worst_norm < 1e-9, "‖q‖ ≠ sin(Δθ/2) by {worst_norm:.2e}");
}

/// 3.5: closing the loop on the quaternion error converges like 3.1; with
/// Ko doubled (sin(Δθ/2) ≈ Δθ/2 halves the stiffness) it gives 3.1's result.
fn claim_3_5(sets: &[&str]) -> Claim {
    let q = run("3.5", sets);
    q.completed()?;
    let aa = run("3.1", &[]);
    // measured final |eo| 9.0e-6 rad (3.1: 3.8e-6), 9.8e-3 at 0.5 s
    ensure!(q.final_eo() < 1e-4, "3.5 does not converge: final |eo| {:.3e}", q.final_eo());
    ensure!(q.eo_norm()[q.at(0.5)] < 0.05, "3.5 slow: |eo(0.5 s)| {:.3e}", q.eo_norm()[q.at(0.5)]);
    let (eq, ea) = (q.max_eo(0.5, 4.0), aa.max_eo(0.5, 4.0));
    // measured max |eo| during the sine 0.0225 rad vs 3.1's 0.0129 (half the stiffness)
    ensure!(eq < 3.0 * ea, "3.5 tracks orientation worse than 2·3.1: {eq:.3e} vs {ea:.3e}");
    let mut s = sets.to_vec();
    s.push("ko=1600");
    let q2 = run("3.5", &s);
    let e2 = q2.max_eo(0.5, 4.0);
    // measured 0.01286 vs 0.01286
    ensure!((e2 - ea).abs() < 0.05 * ea, "3.5 with Ko = 1600: max |eo| {e2:.4e} vs 3.1's {ea:.4e}");
    let dp = q2.max_position_diff(&aa);
    println!("3.5 (Ko = 1600) vs 3.1: max position difference {:.3} mm", dp / MM);
    Ok(())
}

#[test]
fn lab_3_5_quaternion_error_converges_like_the_angle_axis_error() {
    claim_3_5(&[]).unwrap();
}

// ---------------------------------------------------------------- 3.6

/// 3.6: the 6D Jacobian at the lab's q0 has rank 5 (eq. 23), at locosim's
/// q0 rank 6.
#[test]
fn lab_3_6_jacobian_rank_drops_to_5_at_the_lab_q0() {
    let exp = Experiment::new(model(), config("3.6", &[LAB_Q0])).unwrap();
    let sv = exp.task().J.clone().svd(false, false).singular_values;
    let mut s: Vec<f64> = sv.iter().copied().collect();
    s.sort_by(|a, b| b.partial_cmp(a).unwrap());
    println!("singular values at the lab q0 {s:?}");
    // the lab's (locosim_interface.md §5): 2.05191 1.44898 0.54632 0.52811 0.18016 0
    for (a, b) in s.iter().zip([2.05191, 1.44898, 0.54632, 0.52811, 0.18016, 0.0]) {
        assert!((a - b).abs() < 1e-4, "σ = {a} vs the lab's {b}");
    }
    let rank = s.iter().filter(|&&x| x > 1e-10 * s[0]).count();
    assert_eq!(rank, 5, "rank at the lab q0");
    let exp = Experiment::new(model(), config("3.6", &[LOCOSIM_Q0])).unwrap();
    let sv = exp.task().J.clone().svd(false, false).singular_values;
    // measured σ_min 0.1448
    assert!(sv.min() > 0.1, "locosim q0: σ_min {}", sv.min());
}

/// Steps 3.6 (with `sets`) and evaluates the damped and the SVD-threshold
/// controllers (same ρ) on the same task state at every step; returns the
/// worst and the rms relative torque difference.
fn damped_vs_svd(sets: &[&str]) -> (f64, f64) {
    let cfg = config("3.6", sets);
    let m = model();
    let mut exp = Experiment::new(m.clone(), cfg.clone()).unwrap();
    // Same law, gains and ρ; only the pseudo-inverse differs.
    let damped = ControllerConfig { pseudo_inverse: PseudoInverseKind::Damped, ..cfg.controller.clone() };
    let svd = ControllerConfig { pseudo_inverse: PseudoInverseKind::Svd, ..cfg.controller.clone() };
    let mut a = damped.build(&m, &cfg.q0).unwrap();
    let mut b = svd.build(&m, &cfg.q0).unwrap();
    a.start(&m, exp.task()).unwrap();
    b.start(&m, exp.task()).unwrap();
    let mut log = exp.new_log().unwrap();
    let (mut ta, mut tb) = ([0.0; 6], [0.0; 6]);
    let (mut worst, mut num, mut den) = (0.0f64, 0.0, 0.0);
    for _ in 0..exp.config().steps() {
        exp.step(&mut log).unwrap();
        let t = *log.column("t").unwrap().last().unwrap();
        let r = exp.reference(t);
        a.compute(&m, exp.task(), &r, &mut ta).unwrap();
        b.compute(&m, exp.task(), &r, &mut tb).unwrap();
        let d: f64 = ta.iter().zip(&tb).map(|(x, y)| (x - y).powi(2)).sum();
        let n: f64 = ta.iter().map(|x| x * x).sum();
        worst = worst.max((d / n).sqrt());
        num += d;
        den += n;
    }
    (worst, (num / den).sqrt())
}

/// 3.6: the damped Jᵀ# (eq. 24) and the SVD threshold ρ give the same
/// output.
///
/// At locosim's q0 the Jacobian stays regular (σ_min ≥ 0.053 along the run)
/// and the torques agree to 2e-7. At the lab's q0 the arm never leaves the
/// singularity (wrist_2 stays within 3e-4 rad of 0, σ_min between 0 and
/// 2.4e-4): where σ_min ≈ ρ the damped inverse keeps σ²/(σ²+ρ²) of that
/// direction and the threshold drops it, so single samples differ by up to
/// 3.3e-2–3.8e-2 (e.g. t = 2.92 s, σ_min = 7e-5); over the run they agree
/// to 3.9e-4 rms. (Runs at the lab q0 hover at the singularity and their
/// details change with rounding: the worst sample moved from 3.8e-2 to
/// 3.3e-2 when the dynamics code was reordered.)
#[test]
fn lab_3_6_damped_inverse_equals_the_svd_threshold_one() {
    let (worst, rms) = damped_vs_svd(&[LOCOSIM_Q0]);
    println!("locosim q0: worst {worst:.3e}, rms {rms:.3e}");
    // measured worst 2.0e-7
    assert!(worst < 1e-5, "locosim q0: damped and SVD torques differ by {worst:.3e}");
    let (worst, rms) = damped_vs_svd(&[LAB_Q0]);
    println!("lab q0: worst {worst:.3e}, rms {rms:.3e}");
    // measured rms 3.9e-4 (worst 3.3e-2–3.8e-2, see above)
    assert!(rms < 1e-2, "lab q0: damped and SVD torques differ by {rms:.3e} rms");
}

/// 3.6: the full 6D inverse dynamics tracks almost perfectly after the
/// initial transient (the sine starts at 0.94 m/s, the arm at rest), both
/// during the motion and at steady state, far better than the PD of 3.3
/// on the same references.
///
/// Holds at **locosim's q0** (wrist_2 = 0.4). At the lab text's q0 it does
/// not: see `lab_3_6_tracks_almost_perfectly_at_the_lab_q0` (ignored).
fn claim_3_6(sets: &[&str], pd_sets: &[&str]) -> Claim {
    let r = run("3.6", sets);
    r.completed()?;
    let pd = run("3.3", pd_sets);
    let (e, e_end) = (r.max_norm_err(0.5, 4.0), r.max_norm_err(4.0, 5.0));
    let eo = r.max_eo(0.5, 5.0);
    let (e_pd, eo_pd) = (pd.max_norm_err(0.5, 4.0), pd.max_eo(0.5, 5.0));
    println!(
        "3.6: max |e| [0.5, 4) {:.3} mm, [4, 5) {:.3} mm, max |eo| {eo:.3e}; 3.3: {:.3} mm, {eo_pd:.3e}",
        e / MM,
        e_end / MM,
        e_pd / MM
    );
    // measured 1.33 mm (3.3: 108 mm)
    ensure!(e < 3.0 * MM && e < 0.05 * e_pd, "position tracking not almost perfect: max |e| {:.3} mm (3.3: {:.3} mm)", e / MM, e_pd / MM);
    // measured 3.8 mm (the sine's end, as in 2.1)
    ensure!(e_end < 6.0 * MM, "after the sine: max |e| {:.3} mm", e_end / MM);
    // measured 2.6e-4 rad (3.3: 0.070 rad)
    ensure!(eo < 2e-3 && eo < 0.05 * eo_pd, "orientation tracking not almost perfect: max |eo| {eo:.3e} (3.3: {eo_pd:.3e})");
    let m = compute_default(&r.log).unwrap();
    // measured 1282 N·m
    ensure!(m.max_abs_torque_overall < 3000.0, "max |τ| {:.1} N·m", m.max_abs_torque_overall);
    Ok(())
}

#[test]
fn lab_3_6_tracks_almost_perfectly_after_the_transient() {
    claim_3_6(&[LOCOSIM_Q0], &[LOCOSIM_Q0]).unwrap();
}

/// The same claim at the lab text's q0, where it does NOT hold: the arm
/// starts at the wrist singularity and stays there (wrist_2 within 3e-4 rad
/// of 0 for the whole run), Λ = (J M⁻¹ Jᵀ + ρ² I)⁻¹ is ~1e8 in the lost
/// direction. Measured: max |e| 7.2–7.3 mm during the sine, 10.4 mm after
/// it, max |eo| 0.47–0.48 rad, max |τ| ≈ 30 kN·m (3.3 at the same q0:
/// 169 mm, 0.035 rad). With Do = 300 it improves (max |eo| 0.076 rad).
#[test]
#[ignore = "the lab's claim fails at the lab q0 (singular wrist): max |eo| 0.47 rad, max |τ| 30 kN·m"]
fn lab_3_6_tracks_almost_perfectly_at_the_lab_q0() {
    claim_3_6(&[LAB_Q0], &[LAB_Q0]).unwrap();
}

/// 3.6: Do can be raised well beyond 30 without instability (3.1 diverges
/// at Do = 34).
#[test]
fn lab_3_6_do_well_above_30_stays_stable() {
    let r = run("3.6", &[LOCOSIM_Q0, "do=300"]);
    r.completed().unwrap();
    let m = compute_default(&r.log).unwrap();
    assert!(!m.diverged, "{:?}", m.divergence_reason);
    let (e, eo) = (r.max_norm_err(0.5, 5.0), r.max_eo(0.5, 5.0));
    println!("locosim q0, Do = 300: max |e| {:.3} mm, max |eo| {eo:.3e}", e / MM);
    // measured 3.8 mm, 3.9e-3 rad (more damping: slower orientation convergence)
    assert!(e < 6.0 * MM && eo < 0.01, "Do = 300: max |e| {:.3} mm, max |eo| {eo:.3e}", e / MM);
    // At the lab q0 it is stable too (measured max |eo| after 0.5 s 0.076 rad,
    // max |τ| 1064 N·m), and so is Do = 1000 at locosim's q0.
    let r = run("3.6", &[LAB_Q0, "do=300"]);
    r.completed().unwrap();
    assert!(!compute_default(&r.log).unwrap().diverged);
    let r = run("3.6", &[LOCOSIM_Q0, "do=1000"]);
    r.completed().unwrap();
    // measured 5.5e-3 rad
    assert!(r.max_eo(0.5, 5.0) < 0.02);
}

// ------------------------------------------- the claims can fail

fn fails_with(claim: Claim, needle: &str) {
    match claim {
        Ok(()) => panic!("the claim holds for a wrong law (expected a failure about `{needle}`)"),
        Err(e) => {
            println!("fails as expected: {e}");
            assert!(e.contains(needle), "failed for another reason than `{needle}`: {e}");
        }
    }
}

/// 1.4's claims fail with gravity compensation and the postural task.
#[test]
fn wrong_law_breaks_1_4_claims() {
    fails_with(claim_1_4(&["controller=cartesian_pd_gravity"]), "steady-state z error");
}

/// 1.5's claims fail without the postural task (1.4's law).
#[test]
fn wrong_law_breaks_1_5_claims() {
    fails_with(claim_1_5(&["controller=cartesian_pd"]), "joints still wander");
}

/// 1.6's claims fail without the gravity term (1.5's law on the step).
#[test]
fn wrong_law_breaks_1_6_claims() {
    fails_with(claim_1_6(&["controller=cartesian_pd_postural"]), "steady-state error remains");
}

/// 1.7's claims fail without the feed-forward (1.6's law on the sine).
#[test]
fn wrong_law_breaks_1_7_claims() {
    fails_with(claim_1_7(&["controller=cartesian_pd_gravity"]), "feed-forward does not lower");
}

/// 2.1's claims fail for 1.7's PD + feed-forward.
#[test]
fn wrong_law_breaks_2_1_claims() {
    fails_with(claim_2_1(&["controller=cartesian_pd_feedforward"]), "not almost perfect");
}

/// 2.2's "same as 2.1" fails for 1.7's PD + feed-forward.
#[test]
fn wrong_law_breaks_2_2_claims() {
    fails_with(claim_2_2(&["controller=cartesian_pd_feedforward"]), "torques differ");
}

/// 2.3's linearised deflection fails for a PD + gravity compensation (1.6's
/// law deflects by F/Kx, not Kx⁻¹Λ⁻¹F).
#[test]
fn wrong_law_breaks_2_3_claims() {
    fails_with(claim_2_3(&["controller=cartesian_pd_gravity"]), "is not Kx⁻¹Λ⁻¹F");
}

/// 3.1's instability at high Do does not happen with inverse dynamics.
#[test]
fn wrong_law_breaks_3_1_claims() {
    fails_with(claim_3_1(&["controller=id_6d", LOCOSIM_Q0]), "unstable");
}

/// 3.2's Euler jumps do not happen at the regular set-point.
#[test]
fn regular_set_point_breaks_3_2_claims() {
    fails_with(claim_3_2("3.2-random"), "Euler angles do not jump");
}

/// 3.4's claims fail on a run without the roll sine (a set-point away from
/// roll = ±π).
#[test]
fn fixed_orientation_breaks_3_4_claims() {
    fails_with(claim_3_4("3.2-random"), "wrapped roll does not jump");
}

/// 3.5's "3.1's result with Ko doubled" fails for the angle-axis law.
#[test]
fn wrong_law_breaks_3_5_claims() {
    fails_with(claim_3_5(&["controller=pd_6d"]), "Ko = 1600");
}

/// 3.6's claims fail for the PD of 3.3.
#[test]
fn wrong_law_breaks_3_6_claims() {
    fails_with(claim_3_6(&[LOCOSIM_Q0, "controller=pd_6d"], &[LOCOSIM_Q0]), "not almost perfect");
}
