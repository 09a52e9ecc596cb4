//! Torque limits and the URDF limit monitor on whole runs of the lab's
//! exercises: with `torque_limits=urdf` every logged command is within the
//! UR5's efforts; the rate limit holds between logged steps; with limits
//! off a run is exactly the unwrapped law's; the metrics agree with the log
//! they came from; and they say how far the lab's 3.6 and 3.2-random are
//! from a real UR5 (issue 8's figures).

use task_space_control::control::{TaskState, TorqueLimits};
use task_space_control::experiment::log::LogBuffer;
use task_space_control::experiment::metrics::LimitMetrics;
use task_space_control::experiment::{run_preset, Experiment, ExperimentConfig, RunOutcome};
use task_space_control::model::load_model;
use task_space_control::sim::{SimState, Simulator};

const UR5_EFFORT: [f64; 6] = [150.0, 150.0, 150.0, 28.0, 28.0, 28.0];

fn run(name: &str, sets: &[&str]) -> (Experiment, LogBuffer, RunOutcome) {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    run_preset(name, &sets, load_model(None).unwrap()).unwrap()
}

fn col<'a>(log: &'a LogBuffer, name: &str) -> &'a [f64] {
    log.require(name).unwrap()
}

#[test]
fn with_urdf_limits_every_command_of_3_6_is_within_the_ur5_efforts() {
    let (exp, log, out) = run("3.6", &["torque_limits=urdf"]);
    assert_eq!((out.steps, out.diverged.as_deref()), (5000, None));
    let mut at_limit = [0usize; 6];
    for (j, lim) in UR5_EFFORT.iter().enumerate() {
        for (k, t) in col(&log, &format!("tau{}", j + 1)).iter().enumerate() {
            assert!(t.abs() <= *lim, "step {k}: tau{} = {t} beyond {lim}", j + 1);
            if t.abs() == *lim {
                at_limit[j] += 1;
            }
        }
    }
    // The steps the log shows at the limit are the ones counted saturated.
    let s = &out.limits.torque;
    assert_eq!(s.saturated_steps.iter().map(|&x| x as usize).collect::<Vec<_>>(), at_limit.to_vec());
    assert!(s.saturated_steps[1] > 100 && s.saturated_steps[3] > 100, "{:?}", s.saturated_steps);
    assert_eq!(s.saturated_steps, s.steps_over_effort, "limits applied = the URDF's");
    assert_eq!(out.limits.torque_limits, TorqueLimits::Urdf);
    // The arm's actuators (the simulator, same setting) never had to clip.
    assert_eq!(out.limits.torque.ticks, 5000);
    assert_eq!(exp.sim.actuators().limits(), &UR5_EFFORT);
    assert_eq!(exp.sim.actuators().stats().saturated_steps, vec![0; 6]);
}

#[test]
fn the_rate_limit_holds_between_every_two_logged_commands() {
    // 1000 N·m/s at dt = 1 ms: at most 1 N·m per step, from the first one.
    let (exp, log, out) = run("3.6", &["torque_limits=urdf", "torque_rate_limit=1000"]);
    assert_eq!(out.limits.torque_rate_limit, Some(1000.0));
    let mut worst = 0.0_f64;
    for (j, lim) in UR5_EFFORT.iter().enumerate() {
        let tau = col(&log, &format!("tau{}", j + 1));
        for k in 1..tau.len() {
            let d = (tau[k] - tau[k - 1]).abs();
            assert!(d <= 1.0 + 1e-9, "tau{} step {k}: {d} N·m", j + 1);
            assert!(tau[k].abs() <= *lim);
            worst = worst.max(d);
        }
    }
    assert!(worst > 0.999, "the limit acted ({worst})");
    assert!(out.limits.torque.rate_limited_steps > 100, "{}", out.limits.torque.rate_limited_steps);
    assert_eq!(exp.session.torque_limiter().last_sent().unwrap(), exp.session.torque().as_slice());
}

/// The lab's closed loop written out with the bare law (no wrapper, no
/// monitor): what every run was before the limits existed.
fn bare_run(name: &str) -> Vec<Vec<f64>> {
    let model = load_model(None).unwrap();
    let cfg = ExperimentConfig::preset(name).unwrap();
    let frame = model.frame_id(&cfg.frame).unwrap();
    let mut task = TaskState::new(&model, frame);
    task.update(&model, &cfg.q0, &vec![0.0; model.nv]).unwrap();
    let position = cfg.position.build(task.p).unwrap();
    let orientation = cfg.orientation.build(task.R).unwrap();
    let mut law = cfg.controller.build(&model, &cfg.q0).unwrap();
    law.start(&model, &task).unwrap();
    let mut sim = Simulator::new(&model, frame, cfg.sim.clone()).unwrap();
    let mut state = SimState::at_rest(&cfg.q0);
    let mut tau = vec![0.0; model.nv];
    let mut rows = Vec::new();
    for _ in 0..cfg.steps() {
        task.update(&model, state.q.as_slice(), state.v.as_slice()).unwrap();
        let r = task_space_control::control::TaskReference {
            t: state.t,
            position: position.sample(state.t),
            orientation: orientation.sample(state.t),
        };
        law.compute(&model, &task, &r, &mut tau).unwrap();
        rows.push(state.q.iter().chain(state.v.iter()).chain(tau.iter()).copied().collect());
        sim.step(&model, &mut state, &tau).unwrap();
    }
    rows
}

#[test]
fn with_limits_off_a_run_is_bit_for_bit_the_bare_law() {
    for name in ["2.3", "3.6"] {
        let bare = bare_run(name);
        for sets in [&[][..], &["torque_limits=none"][..], &["torque_limits=false", "torque_rate_limit=none"][..]] {
            let (_, log, _) = run(name, sets);
            assert_eq!(log.len(), bare.len());
            let cols: Vec<&[f64]> =
                ["q", "qd", "tau"].iter().flat_map(|p| (1..=6).map(move |i| format!("{p}{i}"))).map(|c| col(&log, &c)).collect();
            for (k, row) in bare.iter().enumerate() {
                for (c, v) in cols.iter().zip(row) {
                    assert_eq!(c[k].to_bits(), v.to_bits(), "{name} {sets:?} step {k}");
                }
            }
        }
    }
}

/// The same figures recomputed from the log's q, qd and tau columns.
fn from_log(log: &LogBuffer, m: &LimitMetrics) {
    let model = load_model(None).unwrap();
    for j in 0..6 {
        let (q, v, tau) = (col(log, &format!("q{}", j + 1)), col(log, &format!("qd{}", j + 1)), col(log, &format!("tau{}", j + 1)));
        let (lo, hi, vmax, eff) = (model.limits.lower[j], model.limits.upper[j], model.limits.velocity[j], model.limits.effort[j]);
        let excess: Vec<f64> = q.iter().map(|x| (x - hi).max(lo - x).max(0.0)).collect();
        assert_eq!(m.joints.position_limit_steps[j], excess.iter().filter(|e| **e > 0.0).count() as u64, "joint {}", j + 1);
        assert_eq!(m.joints.worst_position_excess[j], excess.iter().copied().fold(0.0, f64::max));
        let over: Vec<f64> = v.iter().map(|x| (x.abs() - vmax).max(0.0)).collect();
        assert_eq!(m.joints.velocity_limit_steps[j], over.iter().filter(|e| **e > 0.0).count() as u64);
        assert_eq!(m.joints.worst_velocity_excess[j], over.iter().copied().fold(0.0, f64::max));
        assert_eq!(m.torque.steps_over_effort[j], tau.iter().filter(|t| t.abs() > eff).count() as u64);
        assert_eq!(m.torque.worst_effort_ratio[j], tau.iter().map(|t| t.abs() / eff).fold(0.0, f64::max));
        assert_eq!(m.torque.saturated_steps[j], 0);
    }
    assert_eq!(m.torque.rate_limited_steps, 0);
}

#[test]
fn the_lab_3_6_commands_22_kilonewton_metres_and_turns_a_joint_19_radians() {
    let (_, log, out) = run("3.6", &[]);
    let m = &out.limits;
    from_log(&log, m);
    assert_eq!(m.torque_limits, TorqueLimits::None);
    assert_eq!(m.effort_limit, UR5_EFFORT.to_vec());
    // Issue 8: "about 22 kN·m where a UR5 joint takes 150"; the wrist
    // joint 4 goes beyond 450 times its 28 N·m.
    let peak2 = m.torque.worst_effort_ratio[1] * 150.0;
    assert!((22_000.0..23_500.0).contains(&peak2), "{peak2}");
    assert!(m.torque.worst_effort_ratio[3] > 450.0, "{:?}", m.torque.worst_effort_ratio);
    assert!(m.torque.worst_effort_ratio[4] < 1.0 && m.torque.worst_effort_ratio[5] < 1.0);
    // Joint 6 turns about 19 rad (limit ±π).
    let q6 = m.joints.worst_position_excess[5] + std::f64::consts::PI;
    assert!((18.5..19.5).contains(&q6), "{q6}");
    assert!(m.joints.position_limit_steps[5] > 1000);
}

#[test]
fn the_lab_3_2_random_reaches_108_radians_per_second_against_3_2() {
    let (_, log, out) = run("3.2-random", &[]);
    from_log(&log, &out.limits);
    let v6 = out.limits.joints.worst_velocity_excess[5] + 3.2;
    assert!((107.0..109.0).contains(&v6), "{v6}");
    assert_eq!(out.limits.joints.position_limit_steps, vec![0; 6]);
}

#[test]
fn a_divergent_run_is_still_reported_diverged() {
    // 3.1 with Do = 300 (lab: unstable), as before the simulator refused steps.
    let (_, log, out) = run("3.1", &["do=300"]);
    let why = out.diverged.expect("diverged");
    assert!(why.contains("step 2"), "{why}");
    assert_eq!(log.len(), 3);
    assert_eq!(out.limits.torque.ticks, 3);
}

#[test]
fn a_live_switch_to_rate_limited_gains_is_bumpless() {
    let model = load_model(None).unwrap();
    let cfg = ExperimentConfig::preset("2.1").unwrap();
    let mut exp = Experiment::new(model, cfg.clone()).unwrap();
    for _ in 0..500 {
        exp.advance().unwrap();
    }
    let before = exp.session.torque().clone();
    let mut next = cfg;
    next.set_value("kx", "5000").unwrap();
    next.set_value("torque_limits", "urdf").unwrap();
    next.set_value("torque_rate_limit", "1000").unwrap();
    exp.reconfigure(next).unwrap();
    assert_eq!(exp.sim.config.torque_limits, TorqueLimits::Urdf, "the arm's actuators follow");
    for _ in 0..200 {
        let prev = exp.session.torque().clone();
        exp.advance().unwrap();
        let d = (exp.session.torque() - &prev).amax();
        assert!(d <= 1.0 + 1e-9, "{d}");
    }
    assert!((exp.session.torque() - &before).amax() > 0.0);
    // A bad limit is refused as a whole; the running one stays.
    let mut bad = exp.config().clone();
    bad.limits.torque_limits = TorqueLimits::Values(vec![1.0; 4]);
    assert!(exp.reconfigure(bad).unwrap_err().to_string().contains("torque_limits"));
    assert_eq!(exp.session.torque_limiter().config().torque_rate_limit, Some(1000.0));
}

#[test]
fn the_old_settings_and_yaml_keep_working_beside_the_new_ones() {
    let mut c = ExperimentConfig::preset("2.1").unwrap();
    assert_eq!((&c.limits.torque_limits, &c.sim.torque_limits), (&TorqueLimits::None, &TorqueLimits::None), "off by default");
    c.set("torque_limits=true").unwrap();
    assert_eq!((&c.limits.torque_limits, &c.sim.torque_limits), (&TorqueLimits::Urdf, &TorqueLimits::Urdf));
    c.set("torque_limits=false").unwrap();
    assert_eq!(c.limits.torque_limits, TorqueLimits::None);
    c.set("torque_limits = 10,10,10,5,5,5").unwrap();
    assert_eq!(c.sim.torque_limits, TorqueLimits::Values(vec![10.0, 10.0, 10.0, 5.0, 5.0, 5.0]));
    c.set("torque_rate_limit=1000").unwrap();
    assert_eq!(c.limits.torque_rate_limit, Some(1000.0));
    for bad in ["torque_limits=maybe", "torque_limits=1,2,-3,4,5,6", "torque_rate_limit=0", "torque_rate_limit=x"] {
        let before = c.clone();
        let e = c.set(bad).unwrap_err().to_string();
        assert!(e.contains(bad.split('=').next().unwrap()), "{bad}: {e}");
        assert_eq!(c, before, "{bad} changed nothing");
    }
    // A list of the wrong length is refused when the model is known.
    c.set("torque_limits=1,2,3").unwrap();
    assert!(c.validate(6).unwrap_err().to_string().contains("3 values"));
    // YAML: the old `sim: torque_limits: true` (the arm's actuators only)
    // and the new `limits:` section.
    let base = task_space_control::experiment::PRESETS.iter().find(|(n, _)| *n == "2.1").unwrap().1;
    let old = ExperimentConfig::from_yaml(&format!("{base}\nsim: {{ torque_limits: true }}\n"), "old").unwrap();
    assert_eq!((&old.sim.torque_limits, &old.limits.torque_limits), (&TorqueLimits::Urdf, &TorqueLimits::None));
    let new = ExperimentConfig::from_yaml(&format!("{base}\nlimits: {{ torque_limits: urdf, torque_rate_limit: 1000 }}\n"), "new").unwrap();
    assert_eq!((&new.limits.torque_limits, new.limits.torque_rate_limit), (&TorqueLimits::Urdf, Some(1000.0)));
    let e = ExperimentConfig::from_yaml(&format!("{base}\nlimits: {{ torque_limit: urdf }}\n"), "typo").unwrap_err().to_string();
    assert!(e.contains("torque_limit"), "{e}");
}
