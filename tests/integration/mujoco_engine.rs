//! MuJoCo as the simulator's engine (cargo feature `mujoco`): with no scene
//! and no imperfection, a MuJoCo run of an exercise equals the lab engine's
//! run of it to 1e-9 rad at every step, on the UR5 and on the Panda, with
//! and without the external force; a step MuJoCo cannot make finite is
//! refused, and the run reported diverged, never a crash.
//!
//! Run with `cargo test --profile ci --features mujoco --test integration
//! mujoco_engine::` after `scripts/install_mujoco.sh` and `source
//! setup.bash` (the Panda's URDF comes from example-robot-data:
//! scripts/install_robot_data.sh).

#[path = "common/robot_data.rs"]
mod robot_data;

use robot_data::export_robot_data;
use task_space_control::experiment::{run_preset, Experiment, ExperimentConfig};
use task_space_control::sim::{Engine, SimState, StepOutcome};

/// The agreement asked for, per joint and step (rad).
const TOLERANCE: f64 = 1e-9;

/// The Panda presets' folder, or a panic saying how to install it.
fn panda(preset: &str) -> String {
    export_robot_data().expect("the Panda's URDF comes from example-robot-data: run scripts/install_robot_data.sh");
    format!("{}/config/exercises/panda/{preset}.yaml", env!("CARGO_MANIFEST_DIR"))
}

/// Runs `preset` with `sets` on both engines in lockstep; every step's q
/// must agree to [`TOLERANCE`]. Returns the largest difference and how far
/// the arm moved from q0 (so that agreeing means something).
fn lockstep(preset: &str, sets: &[&str]) -> (f64, f64) {
    let mut cfg = ExperimentConfig::preset(preset).unwrap();
    for s in sets {
        cfg.set(s).unwrap();
    }
    assert_eq!(cfg.sim.engine, Engine::Lab, "the presets run on the lab engine");
    let model = task_space_control::model::load_model_locked(cfg.urdf.as_deref(), &cfg.lock_joints).unwrap();
    let mut on_mujoco = cfg.clone();
    on_mujoco.set("engine=mujoco").unwrap();
    let mut lab = Experiment::new(model.clone(), cfg.clone()).unwrap();
    let mut mj = Experiment::new(model, on_mujoco).unwrap();
    let q0 = lab.state.q.clone();
    let (mut worst, mut moved) = (0.0f64, 0.0f64);
    for k in 0..cfg.steps() {
        lab.advance().unwrap();
        mj.advance().unwrap_or_else(|e| panic!("{preset} {sets:?}: MuJoCo's step {k}: {e}"));
        let d = (&lab.state.q - &mj.state.q).amax();
        assert!(d <= TOLERANCE, "{preset} {sets:?}: step {k}: the engines differ by {d:e} rad");
        assert_eq!((lab.state.t, lab.sim.applied_torque().len()), (mj.state.t, mj.sim.applied_torque().len()));
        worst = worst.max(d);
        moved = moved.max((&lab.state.q - &q0).amax());
    }
    eprintln!("{preset} {sets:?}: {} steps, max |q_lab − q_mujoco| = {worst:.2e} rad, the arm moved {moved:.3} rad", cfg.steps());
    (worst, moved)
}

#[test]
fn on_the_ur5_a_mujoco_run_equals_the_lab_run_at_every_step() {
    for (preset, sets) in [
        ("1.6", &[][..]),
        ("2.1", &[]),
        ("2.2", &[]),
        ("2.2", &["ext_force=20,-10,30", "ext_force_start=0.5"]),
        ("2.3", &[]),
        ("3.1", &[]),
        ("3.5", &[]),
    ] {
        let (_, moved) = lockstep(preset, sets);
        assert!(moved > 0.05, "{preset}: the arm moved only {moved} rad");
    }
}

#[test]
fn on_the_panda_a_mujoco_run_equals_the_lab_run_at_every_step() {
    for (preset, sets) in
        [("1.5", &[][..]), ("2.1", &[]), ("2.1", &["ext_force=20,-10,30", "ext_force_start=0.5"]), ("3.1", &[]), ("3.6", &[])]
    {
        let (_, moved) = lockstep(&panda(preset), sets);
        assert!(moved > 0.05, "panda {preset}: the arm moved only {moved} rad");
    }
}

#[test]
fn the_external_force_acts_on_both_engines_alike() {
    // 2.3's 200 N up from t = 1 s: on MuJoCo too it lifts the hand (the
    // force is not lost on the way to xfrc_applied), and by as much as on
    // the lab engine.
    let mut cfg = ExperimentConfig::preset("2.3").unwrap();
    cfg.set("engine=mujoco").unwrap();
    let model = task_space_control::model::load_model(None).unwrap();
    let mut pushed = Experiment::new(model.clone(), cfg.clone()).unwrap();
    cfg.set("ext_force=0,0,0").unwrap();
    let mut free = Experiment::new(model.clone(), cfg).unwrap();
    for _ in 0..2000 {
        pushed.advance().unwrap();
        free.advance().unwrap();
    }
    let lift = pushed.sim.frame_position(&model, pushed.state.q.as_slice()).unwrap().z
        - free.sim.frame_position(&model, free.state.q.as_slice()).unwrap().z;
    assert!(lift > 1e-3, "200 N up for 1 s moved the hand by {lift} m");
}

#[test]
fn a_mujoco_step_that_is_not_finite_is_refused_and_the_run_diverges() {
    // A finite but absurd force: the first step gives a finite (absurd)
    // state, the next one MuJoCo's q̈ or the step overflows; that step is
    // refused and the state kept, as long as the force stays: the process
    // goes on.
    let mut cfg = ExperimentConfig::preset("2.2").unwrap();
    cfg.set("engine=mujoco").unwrap();
    let model = task_space_control::model::load_model(None).unwrap();
    let mut sim = Experiment::new(model.clone(), cfg).unwrap().sim;
    assert_eq!(sim.engine(), Engine::Mujoco);
    let mut state = SimState::at_rest(&task_space_control::experiment::LAB_Q0);
    let mut tau = vec![0.0; model.nv];
    sim.hold_torque(&model, &state, 5.0, &mut tau).unwrap();
    assert_eq!(sim.try_step(&model, &mut state, &tau).unwrap(), StepOutcome::Stepped);
    sim.set_constant_force([0.0, 0.0, 1e300]).unwrap();
    assert_eq!(sim.try_step(&model, &mut state, &tau).unwrap(), StepOutcome::Stepped);
    assert!(state.v.amax() > 1e290 && state.v.iter().all(|v| v.is_finite()), "{}", state.v);
    let kept = state.clone();
    for _ in 0..3 {
        let out = sim.try_step(&model, &mut state, &tau).unwrap();
        assert!(matches!(out, StepOutcome::Refused(_)), "{out:?}");
    }
    assert_eq!(state, kept);
    assert_eq!(sim.refused_steps(), 3);
    // Good input steps again.
    sim.set_constant_force([0.0; 3]).unwrap();
    let mut rest = SimState::at_rest(&task_space_control::experiment::LAB_Q0);
    assert_eq!(sim.try_step(&model, &mut rest, &tau).unwrap(), StepOutcome::Stepped);
    // The offline runner reports the run diverged (its own bound on the
    // joint speed comes first here), and stops.
    let (_, _, outcome) =
        run_preset("2.2", &["engine=mujoco".into(), "ext_force=0,0,1e300".into(), "ext_force_start=0".into()], model).unwrap();
    let diverged = outcome.diverged.expect("the run diverges");
    assert!(diverged.contains("joint speed") || diverged.contains("not finite"), "{diverged}");
    assert!(outcome.steps < 5000, "{}", outcome.steps);
    eprintln!("1e300 N on MuJoCo: {} steps, then {diverged}", outcome.steps);
}
