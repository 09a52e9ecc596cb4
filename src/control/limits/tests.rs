//! Tests of `limits`.

use super::*;

fn ur5() -> Model {
    crate::model::load_model(None).unwrap()
}

fn limiter(torque_limits: TorqueLimits, rate: Option<f64>) -> TorqueLimiter {
    TorqueLimiter::new(&ur5(), &LimitsConfig { torque_limits, torque_rate_limit: rate }, 1e-3).unwrap()
}

#[test]
fn urdf_saturation_clamps_to_the_ur5_efforts_and_counts_per_joint() {
    let mut l = limiter(TorqueLimits::Urdf, None);
    assert_eq!(l.limits(), &[150.0, 150.0, 150.0, 28.0, 28.0, 28.0]);
    let mut tau = [200.0, -300.0, 100.0, 30.0, -28.0, 10.0];
    let tick = l.apply(&mut tau).unwrap();
    assert_eq!(tau, [150.0, -150.0, 100.0, 28.0, -28.0, 10.0]);
    assert_eq!(tick, LimitTick { saturated: true, rate_limited: false, over_effort: true });
    let mut tau = [0.0, 0.0, 0.0, 0.0, 0.0, -56.0];
    l.apply(&mut tau).unwrap();
    assert_eq!(tau[5], -28.0);
    let s = l.stats();
    assert_eq!(s.ticks, 2);
    assert_eq!(s.saturated_steps, vec![1, 1, 0, 1, 0, 1]);
    assert_eq!(s.steps_over_effort, vec![1, 1, 0, 1, 0, 1]);
    assert_eq!(s.worst_effort_ratio, vec![200.0 / 150.0, 2.0, 100.0 / 150.0, 30.0 / 28.0, 1.0, 2.0]);
    assert_eq!(s.rate_limited_steps, 0);
    l.clear_stats();
    assert_eq!(l.stats().saturated_steps, vec![0; 6]);
}

#[test]
fn without_limits_the_torque_is_untouched_but_still_measured_against_the_urdf() {
    let mut l = limiter(TorqueLimits::None, None);
    let raw = [22_000.0, -0.1, 1e-300, 28.000001, 0.0, -27.9];
    let mut tau = raw;
    let tick = l.apply(&mut tau).unwrap();
    assert_eq!(tau.map(f64::to_bits), raw.map(f64::to_bits));
    assert!(!tick.saturated && tick.over_effort);
    let s = l.stats();
    assert_eq!(s.saturated_steps, vec![0; 6]);
    assert_eq!(s.steps_over_effort, vec![1, 0, 0, 1, 0, 0]);
    assert!((s.worst_effort_ratio[0] - 22_000.0 / 150.0).abs() < 1e-12);
    assert!((s.worst_effort_ratio[5] - 27.9 / 28.0).abs() < 1e-15);
    // A list of limits: its own values.
    let mut l = limiter(TorqueLimits::Values(vec![10.0, 20.0, 30.0, 1.0, 2.0, 3.0]), None);
    let mut tau = [-11.0, 19.0, 31.0, 1.5, -2.5, 0.0];
    l.apply(&mut tau).unwrap();
    assert_eq!(tau, [-10.0, 19.0, 30.0, 1.0, -2.0, 0.0]);
    assert_eq!(l.stats().steps_over_effort, vec![0; 6], "all within the URDF efforts");
}

#[test]
fn the_rate_limit_moves_at_most_rate_times_dt_per_tick() {
    // 1000 N·m/s at 1 ms: 1 N·m per tick (franka_ros's kDeltaTauMax).
    let mut l = limiter(TorqueLimits::Urdf, Some(1000.0));
    let mut tau = [0.0; 6];
    l.apply(&mut tau).unwrap();
    let mut seen = Vec::new();
    for _ in 0..12 {
        let mut tau = [10.0, -10.0, 0.5, 0.0, 0.0, 100.0];
        l.apply(&mut tau).unwrap();
        seen.push(tau);
    }
    assert_eq!(seen[0], [1.0, -1.0, 0.5, 0.0, 0.0, 1.0]);
    assert_eq!(seen[8], [9.0, -9.0, 0.5, 0.0, 0.0, 9.0]);
    assert_eq!(seen[9], [10.0, -10.0, 0.5, 0.0, 0.0, 10.0]);
    // Joint 6 is saturated at 28 first, then ramps to it.
    assert_eq!(seen[11][5], 12.0);
    assert_eq!(l.stats().rate_limited_steps, 12);
    assert_eq!(l.stats().saturated_steps[5], 12);
    assert_eq!(l.last_sent(), Some(&seen[11][..]));
    // A rate of 500 N·m/s at 2 ms is also 1 N·m per tick.
    let mut l =
        TorqueLimiter::new(&ur5(), &LimitsConfig { torque_limits: TorqueLimits::None, torque_rate_limit: Some(500.0) }, 2e-3).unwrap();
    l.reset(Some(&[0.0; 6])).unwrap();
    let mut tau = [5.0; 6];
    assert!(l.apply(&mut tau).unwrap().rate_limited);
    assert_eq!(tau, [1.0; 6]);
}

#[test]
fn a_reset_seeds_the_rate_limiter_bumplessly_and_never_past_the_limits() {
    let mut l = limiter(TorqueLimits::Urdf, Some(1000.0));
    // No history: the first tick is only saturated.
    let mut tau = [40.0, 0.0, 0.0, 40.0, 0.0, 0.0];
    assert!(!l.apply(&mut tau).unwrap().rate_limited);
    assert_eq!(tau, [40.0, 0.0, 0.0, 28.0, 0.0, 0.0]);
    // Seeded with the torque the arm measures: the next command starts there.
    l.reset(Some(&[-39.0, 0.0, 0.0, 0.0, 0.0, 0.0])).unwrap();
    let mut tau = [0.0; 6];
    l.apply(&mut tau).unwrap();
    assert_eq!(tau[0], -38.0);
    // Seeded beyond a limit: the command is still within it.
    l.reset(Some(&[0.0, 0.0, 0.0, 200.0, 0.0, 0.0])).unwrap();
    let mut tau = [0.0; 6];
    l.apply(&mut tau).unwrap();
    assert_eq!(tau[3], 28.0);
    // No history again; bad seeds are refused and change nothing.
    assert!(l.reset(Some(&[f64::NAN; 6])).is_err());
    assert!(l.reset(Some(&[0.0; 5])).is_err());
    assert_eq!(l.last_sent().unwrap()[3], 28.0);
    l.reset(None).unwrap();
    assert_eq!(l.last_sent(), None);
    let mut tau = [100.0; 6];
    l.apply(&mut tau).unwrap();
    assert_eq!(tau, [100.0, 100.0, 100.0, 28.0, 28.0, 28.0]);
}

#[test]
fn bad_torques_and_configs_are_refused_naming_them() {
    let mut l = limiter(TorqueLimits::Urdf, None);
    let mut tau = [0.0, 0.0, f64::INFINITY, 0.0, 0.0, 0.0];
    let e = l.apply(&mut tau).unwrap_err().to_string();
    assert!(e.contains("joint 3"), "{e}");
    assert_eq!(l.stats().ticks, 0);
    assert!(l.apply(&mut [0.0; 7]).is_err());
    let model = ur5();
    let bad = |torque_limits, rate| {
        TorqueLimiter::new(&model, &LimitsConfig { torque_limits, torque_rate_limit: rate }, 1e-3).unwrap_err().to_string()
    };
    assert!(bad(TorqueLimits::Values(vec![1.0; 5]), None).contains("5 values"));
    assert!(bad(TorqueLimits::Values(vec![1.0, 1.0, 1.0, 1.0, 1.0, -1.0]), None).contains("> 0"));
    assert!(bad(TorqueLimits::None, Some(0.0)).contains("torque_rate_limit"));
    assert!(bad(TorqueLimits::None, Some(f64::NAN)).contains("torque_rate_limit"));
    assert!(TorqueLimiter::new(&model, &LimitsConfig::default(), 0.0).is_err());
    // A reconfigure that fails leaves the limits in force.
    let cfg = LimitsConfig { torque_limits: TorqueLimits::Values(vec![1.0; 3]), torque_rate_limit: None };
    assert!(l.reconfigure(&model, &cfg, 1e-3).is_err());
    assert_eq!(l.limits()[0], 150.0);
}

#[test]
fn the_setting_takes_urdf_none_the_old_bools_and_lists() {
    let p = |v: &str| TorqueLimits::parse("torque_limits", v);
    assert_eq!(p("urdf").unwrap(), TorqueLimits::Urdf);
    assert_eq!(p("true").unwrap(), TorqueLimits::Urdf);
    assert_eq!(p(" 1 ").unwrap(), TorqueLimits::Urdf);
    assert_eq!(p("none").unwrap(), TorqueLimits::None);
    assert_eq!(p("false").unwrap(), TorqueLimits::None);
    assert_eq!(p("0").unwrap(), TorqueLimits::None);
    assert_eq!(p("100, 100,100,20,20,20").unwrap(), TorqueLimits::Values(vec![100.0, 100.0, 100.0, 20.0, 20.0, 20.0]));
    for bad in ["fast", "1,-2", "nan", "1,,2", "", "inf"] {
        let e = p(bad).unwrap_err().to_string();
        assert!(e.contains("`torque_limits`"), "{bad}: {e}");
    }
    let mut c = LimitsConfig::default();
    c.set_value("torque_rate_limit", "1000").unwrap();
    assert_eq!(c.torque_rate_limit, Some(1000.0));
    c.set_value("torque_limits", "urdf").unwrap();
    assert!(c.set_value("torque_rate_limit", "-5").is_err());
    assert!(c.set_value("torque_rate_limit", "inf").is_err());
    assert!(c.set_value("speed", "1").is_err());
    assert_eq!(c, LimitsConfig { torque_limits: TorqueLimits::Urdf, torque_rate_limit: Some(1000.0) });
    c.set_value("torque_rate_limit", "none").unwrap();
    assert_eq!(c.torque_rate_limit, None);
    assert_eq!(TorqueLimits::Values(vec![1.5, 2.0]).to_string(), "1.5,2");
}

#[test]
fn yaml_takes_names_bools_and_lists_and_writes_them_back() {
    let y = |t: &str| serde_yaml::from_str::<LimitsConfig>(t);
    assert_eq!(y("torque_limits: true").unwrap().torque_limits, TorqueLimits::Urdf);
    assert_eq!(y("torque_limits: false").unwrap().torque_limits, TorqueLimits::None);
    assert_eq!(
        y("torque_limits: urdf\ntorque_rate_limit: 1000").unwrap(),
        LimitsConfig { torque_limits: TorqueLimits::Urdf, torque_rate_limit: Some(1000.0) }
    );
    assert_eq!(y("torque_limits: [1, 2, 3]").unwrap().torque_limits, TorqueLimits::Values(vec![1.0, 2.0, 3.0]));
    assert_eq!(y("{}").unwrap(), LimitsConfig::default());
    assert!(y("torque_limits: fast").is_err());
    assert!(y("torque_limits: [1, -2]").is_err());
    assert!(y("torque_limit: urdf").is_err(), "unknown keys are refused");
    for c in [LimitsConfig::default(), LimitsConfig { torque_limits: TorqueLimits::Values(vec![3.5, 4.0]), torque_rate_limit: Some(10.0) }]
    {
        let text = serde_yaml::to_string(&c).unwrap();
        assert_eq!(y(&text).unwrap(), c, "{text}");
    }
    assert_eq!(serde_json::to_string(&TorqueLimits::Urdf).unwrap(), "\"urdf\"");
}

/// A law that commands a fixed torque.
struct Constant(f64);

impl Controller for Constant {
    fn name(&self) -> &'static str {
        "constant"
    }
    fn start(&mut self, _: &Model, _: &TaskState) -> Result<()> {
        Ok(())
    }
    fn compute(&mut self, _: &Model, _: &TaskState, _: &TaskReference, tau: &mut [f64]) -> Result<()> {
        tau.fill(self.0);
        Ok(())
    }
}

#[test]
fn the_wrapper_limits_any_law_and_a_switch_is_bumpless() {
    let model = ur5();
    let frame = model.frame_id("ee_link").unwrap();
    let task = TaskState::new(&model, frame);
    let (z, I) = (nalgebra::Vector3::zeros(), nalgebra::Matrix3::identity());
    let reference = TaskReference {
        t: 0.0,
        position: crate::trajectory::LinearSample::at_rest(z),
        orientation: crate::trajectory::AngularSample::at_rest(I, z),
    };
    let l = limiter(TorqueLimits::Urdf, Some(1000.0));
    let mut c = TorqueLimited::new(Box::new(Constant(20.0)), l);
    assert_eq!(c.name(), "constant");
    let mut tau = [0.0; 6];
    c.compute(&model, &task, &reference, &mut tau).unwrap();
    assert_eq!(tau, [20.0; 6]);
    // Switch to a law commanding −100: the torque ramps from 20.
    let mut next: Box<dyn Controller> = Box::new(Constant(-100.0));
    next.start(&model, &task).unwrap();
    let old = c.switch(next);
    assert_eq!(old.name(), "constant");
    c.start(&model, &task).unwrap();
    c.compute(&model, &task, &reference, &mut tau).unwrap();
    assert_eq!(tau, [19.0; 6]);
    assert_eq!(c.limiter().stats().ticks, 2);
    assert_eq!(c.limiter().stats().rate_limited_steps, 1);
}

#[test]
#[allow(clippy::approx_constant)] // 3.14159265: the URDF's limit as written, not π
fn the_monitor_counts_steps_beyond_the_urdf_position_and_velocity_limits() {
    let model = ur5();
    let mut m = JointLimitMonitor::new(&model);
    let q_in = [0.0, -1.0, 1.0, 0.5, 0.0, 0.5];
    assert_eq!(m.observe(&q_in, &[3.0; 6]).unwrap(), JointLimitTick::default());
    // Joint 1 at 4 rad (limit π), joint 6 at 3.3 rad/s (limit 3.2), joint 2 at −3.2 rad/s (limit 3.15).
    let tick = m.observe(&[4.0, -1.0, 1.0, 0.5, 0.0, -3.5], &[0.0, -3.2, 0.0, 0.0, 0.0, 3.3]).unwrap();
    assert_eq!(tick, JointLimitTick { position: true, velocity: true });
    m.observe(&[3.5, 0.0, 0.0, 0.0, 0.0, 0.0], &[0.0; 6]).unwrap();
    let s = m.stats();
    assert_eq!(s.ticks, 3);
    assert_eq!(s.position_limit_steps, vec![2, 0, 0, 0, 0, 1]);
    assert!((s.worst_position_excess[0] - (4.0 - 3.14159265)).abs() < 1e-12);
    assert!((s.worst_position_excess[5] - (3.5 - 3.14159265)).abs() < 1e-12);
    assert_eq!(s.velocity_limit_steps, vec![0, 1, 0, 0, 0, 1]);
    assert!((s.worst_velocity_excess[1] - 0.05).abs() < 1e-12);
    assert!((s.worst_velocity_excess[5] - 0.1).abs() < 1e-12);
    // Non-finite values are not counted; wrong lengths are refused.
    m.observe(&[f64::NAN; 6], &[f64::INFINITY; 6]).unwrap();
    assert_eq!(m.stats().position_limit_steps, vec![2, 0, 0, 0, 0, 1]);
    assert!(m.observe(&[0.0; 5], &[0.0; 6]).is_err());
    m.clear_stats();
    assert_eq!(m.stats().ticks, 0);
}
