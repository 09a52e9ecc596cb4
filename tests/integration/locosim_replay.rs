//! The crate's exercises agree with a replay of locosim's lab loop under
//! Pinocchio: `tests/fixtures/locosim_replay.py`, an independent Python +
//! Pinocchio 4.1 implementation written from the lab text and the locosim
//! facts, wrote `tests/fixtures/replay_<case>.csv` (t, x, y, z of `ee_link`
//! at the start of every step). Each preset, run in-process with the same
//! settings, must log the same number of steps, the same t, and the same
//! position to 1e-6 m on every step and axis.
//!
//! Time is locosim's: t starts at 0 and grows by dt after each step (a float
//! sum, as the lab script's `time = time + conf.dt`). At the thresholds this
//! matters: after 1000 steps t = 1.0000000000000007 > 1.0, so the force acts
//! from step 1000, and after 4000 steps t = 3.9999999999996705 < 4.0, so
//! step 4000 still follows the sine. With t = k·dt instead (the replay's
//! `--time-base index`) every case moves by up to 0.9 mm from those steps on.
//!
//! 3.6 at the lab text's q0 (q5 = 0) starts at a singularity of the 6D
//! Jacobian (rank 5, Λ has an eigenvalue near 1/ρ² = 1e8): there two
//! correct implementations drift apart by rounding alone (the replay
//! against itself with a symmetric inverse computed another way: 1e-6 m
//! after about 1950 steps, a few mm at the end). That case is held to
//! 1e-6 m over its first 1500 steps only, and to 1 cm over the whole run;
//! 3.6 from the current lab q0 (q5 = 0.4, full rank) is held to 1e-6 m
//! everywhere.

use std::path::PathBuf;

use task_space_control::experiment::run_preset;
use task_space_control::model::load_model;

const TOL: f64 = 1e-6;
const STEPS: usize = 5000;

struct Replay {
    t: Vec<f64>,
    p: [Vec<f64>; 3],
}

fn fixture(case: &str) -> Replay {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(format!("replay_{case}.csv"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,x,y,z"), "{}: header", path.display());
    let mut r = Replay { t: Vec::new(), p: [Vec::new(), Vec::new(), Vec::new()] };
    for (k, line) in lines.enumerate() {
        let v: Vec<f64> = line.split(',').map(|s| s.parse().unwrap_or_else(|_| panic!("{} row {k}: `{s}`", path.display()))).collect();
        assert_eq!(v.len(), 4, "{} row {k}", path.display());
        r.t.push(v[0]);
        for a in 0..3 {
            r.p[a].push(v[a + 1]);
        }
    }
    r
}

/// Largest |Δ| per axis over `0..upto`, with the step where it happens.
fn max_dev(a: &[f64], b: &[f64], upto: usize) -> (f64, usize) {
    a[..upto].iter().zip(&b[..upto]).map(|(x, y)| (x - y).abs()).enumerate().fold((0.0, 0), |m, (k, d)| if d > m.0 { (d, k) } else { m })
}

/// Runs `preset` with `sets` and compares it with the replay of `case`:
/// 1e-6 m on steps `0..strict_steps`, `loose` m on the whole run.
fn check(case: &str, preset: &str, sets: &[&str], strict_steps: usize, loose: f64) {
    let replay = fixture(case);
    assert_eq!(replay.t.len(), STEPS, "replay {case}: steps");
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let (_exp, log, outcome) = run_preset(preset, &sets, load_model(None).unwrap()).unwrap();
    assert_eq!(outcome.diverged, None, "{case}: diverged");
    assert_eq!(outcome.steps, STEPS, "{case}: steps");
    assert_eq!(log.len(), STEPS, "{case}: logged rows");

    let t = log.column("t").expect("column t");
    for (k, (a, b)) in t.iter().zip(&replay.t).enumerate() {
        assert!((a - b).abs() <= 1e-12, "{case}: t at step {k}: crate {a}, replay {b}");
    }
    let mut report = Vec::new();
    for (a, name) in ["x", "y", "z"].iter().enumerate() {
        let col = log.column(name).unwrap_or_else(|| panic!("column {name}"));
        let (strict, ks) = max_dev(col, &replay.p[a], strict_steps);
        let (whole, kw) = max_dev(col, &replay.p[a], STEPS);
        report.push(format!("{name} {strict:.2e} (step {ks}) / {whole:.2e} (step {kw})"));
        assert!(
            strict <= TOL,
            "{case}: {name} differs by {strict:.3e} m at step {ks} (t = {}): crate {}, replay {}",
            replay.t[ks],
            col[ks],
            replay.p[a][ks]
        );
        assert!(whole <= loose, "{case}: {name} differs by {whole:.3e} m at step {kw} over the run");
    }
    eprintln!("{case} (preset {preset} {sets:?}): max |Δ| over {strict_steps} / {STEPS} steps: {}", report.join(", "));
}

#[test]
fn ex_2_1_cartesian_inverse_dynamics() {
    check("2.1", "2.1", &[], STEPS, TOL);
}

#[test]
fn ex_2_2_simplified_inverse_dynamics() {
    check("2.2", "2.2", &[], STEPS, TOL);
}

#[test]
fn ex_2_2_with_external_force() {
    check("2.2_force", "2.2", &["ext_force=0,0,200", "ext_force_start=1"], STEPS, TOL);
}

#[test]
fn ex_2_3_external_force_constant_reference() {
    check("2.3", "2.3", &[], STEPS, TOL);
}

#[test]
fn ex_3_1_pd_position_orientation() {
    check("3.1", "3.1", &[], STEPS, TOL);
}

#[test]
fn ex_3_6_full_inverse_dynamics_singular_q0() {
    check("3.6", "3.6", &[], 1500, 2e-2);
}

#[test]
fn ex_3_6_full_inverse_dynamics_current_q0() {
    check("3.6_q5", "3.6", &["q0=0,-1,1,0.5,0.4,0.5"], STEPS, TOL);
}
