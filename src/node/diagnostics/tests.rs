use super::*;
use crate::node::cycle_stats::CycleStats;

fn joints() -> Vec<String> {
    ["a", "b", "c"].iter().map(|s| s.to_string()).collect()
}

fn torque(ticks: u64, saturated: [u64; 3], over: [u64; 3], rate: u64) -> TorqueLimitStats {
    TorqueLimitStats {
        ticks,
        saturated_steps: saturated.to_vec(),
        steps_over_effort: over.to_vec(),
        worst_effort_ratio: vec![0.5; 3],
        rate_limited_steps: rate,
    }
}

fn joint_stats(ticks: u64, pos: [u64; 3], vel: [u64; 3]) -> JointLimitStats {
    JointLimitStats {
        ticks,
        position_limit_steps: pos.to_vec(),
        worst_position_excess: vec![0.0; 3],
        velocity_limit_steps: vel.to_vec(),
        worst_velocity_excess: vec![0.0; 3],
    }
}

fn summary(cycles: u64, missed: u64, p99: f64) -> LoopSummary {
    LoopSummary { cycles, missed, late: 0, timed: cycles, p50_us: Some(p99 / 2.0), p99_us: Some(p99), max_us: Some(p99) }
}

#[test]
fn the_loop_warns_above_the_missed_share_and_the_latency_and_errs_above_the_error_share() {
    let d = Diagnostics::new(Thresholds::default());
    let level = |missed, p99| d.loop_status(&summary(1000, missed, p99), 1.0, "x").level;
    // missed_cycles_warn 1 %, missed_cycles_error 10 %, latency_warn 500 µs.
    assert_eq!(level(0, 100.0), Level::Ok);
    assert_eq!(level(10, 100.0), Level::Ok, "1 % is not above 1 %");
    assert_eq!(level(11, 100.0), Level::Warn);
    assert_eq!(level(100, 100.0), Level::Warn, "10 % is not above 10 %");
    assert_eq!(level(101, 100.0), Level::Error);
    assert_eq!(level(0, 500.0), Level::Ok);
    assert_eq!(level(0, 500.001), Level::Warn);
    let s = d.loop_status(&summary(1000, 11, 100.0), 1.0, "state to command");
    assert_eq!((s.value("missed cycles"), s.value("missed cycles [%]"), s.value("cycles")), (Some("11"), Some("1.100"), Some("1000")));
    assert!(s.message.contains("11 of 1000") && s.message.contains("missed_cycles_warn"), "{}", s.message);
    // An idle window: nothing missed.
    let idle = d.loop_status(&LoopSummary::default(), 1.0, "x");
    assert_eq!((idle.level, idle.value("latency p99 [us]")), (Level::Ok, Some("n/a")));
    assert!(idle.message.contains("no cycle"), "{}", idle.message);
}

#[test]
fn the_loop_says_what_realtime_priority_gave_and_warns_when_it_was_refused() {
    use crate::node::realtime::{Realtime, SysError};
    let mut d = Diagnostics::new(Thresholds::default());
    let good = summary(1000, 0, 100.0);
    let s = d.loop_status(&good, 1.0, "x");
    assert_eq!(
        (s.level, s.value("realtime_priority"), s.value("memory_locked")),
        (Level::Ok, Some("off"), Some("no (realtime_priority off)"))
    );

    d.set_realtime(Realtime::Applied { priority: 50, scheduling: Ok(()), memory_lock: Ok(()) });
    let s = d.loop_status(&good, 1.0, "x");
    assert_eq!((s.level, s.value("realtime_priority"), s.value("memory_locked")), (Level::Ok, Some("granted 50"), Some("yes")));
    assert!(!s.message.contains("refused"), "{}", s.message);

    let eperm = SysError { call: "sched_setscheduler", name: "EPERM".into(), text: "Operation not permitted".into() };
    d.set_realtime(Realtime::Applied { priority: 50, scheduling: Err(eperm), memory_lock: Ok(()) });
    let s = d.loop_status(&good, 1.0, "x");
    assert_eq!(s.level, Level::Warn, "a refused priority warns on a loop that misses nothing");
    assert_eq!(s.value("realtime_priority"), Some("refused: Operation not permitted (EPERM)"));
    assert!(s.message.contains("realtime_priority 50 refused by sched_setscheduler"), "{}", s.message);
    // An ERROR of the loop stays an ERROR.
    assert_eq!(d.loop_status(&summary(1000, 200, 100.0), 1.0, "x").level, Level::Error);
}

#[test]
fn the_loop_window_keeps_nearest_rank_percentiles_and_starts_again_after_a_report() {
    let mut w = LoopWindow::new(100);
    for k in 1..=100u64 {
        w.latency(k * 1000);
        w.cycle(false, k > 98);
    }
    w.skipped(2);
    w.latency(5);
    let s = w.take();
    assert_eq!((s.cycles, s.missed, s.late, s.timed), (102, 4, 2, 101));
    assert_eq!((s.p50_us, s.p99_us, s.max_us), (Some(50.0), Some(99.0), Some(100.0)));
    assert_eq!(w.take(), LoopSummary { timed: 0, ..Default::default() });
    // The simulator's cycle statistics read as a window.
    let mut c = CycleStats::new(1e-3, 10);
    for k in 0..4u64 {
        c.sent(k, k * 1_000_000);
        if k != 2 {
            c.answered(k, k * 1_000_000 + 200_000);
        }
        c.step_starts(k, if k == 3 { 2_000_000 } else { 0 });
    }
    let s = LoopSummary::from_cycles(&c.summary());
    assert_eq!((s.cycles, s.missed, s.late, s.timed, s.p99_us), (4, 2, 1, 3, Some(200.0)));
    // The controller's answers: steps skipped are missed, a slow answer late.
    let mut w = LoopWindow::new(10);
    for (k, ns) in [(5, 100_000), (6, 100_000), (9, 1_000_000), (10, 1_000_001), (0, 100_000)] {
        w.answered(k, ns, 1_000_000);
    }
    let s = w.take();
    assert_eq!((s.cycles, s.missed, s.late, s.max_us), (7, 3, 1, Some(1000.001)));
}

#[test]
fn torque_saturation_warns_above_its_share_and_errs_above_the_error_share_of_the_window() {
    let limits = [150.0, 150.0, 28.0];
    let mut d = Diagnostics::new(Thresholds::default());
    // saturation_warn 0 %: one saturated tick warns; saturation_error 50 %.
    let s = d.torque_status(&torque(1000, [0, 0, 0], [0, 0, 0], 0), &limits, "urdf", &joints());
    assert_eq!(s.level, Level::Ok, "{}", s.message);
    let s = d.torque_status(&torque(2000, [0, 0, 1], [0, 0, 1], 0), &limits, "urdf", &joints());
    assert_eq!(s.level, Level::Warn);
    assert!(s.message.contains("c (0.1000 %)"), "{}", s.message);
    assert_eq!(s.value("saturated ticks per joint"), Some("0, 0, 1"));
    // The next window: the 500 saturated ticks of 1000 are 50 %, not above.
    let s = d.torque_status(&torque(3000, [0, 500, 1], [0, 500, 1], 0), &limits, "urdf", &joints());
    assert_eq!((s.level, s.value("ticks")), (Level::Warn, Some("1000")));
    let s = d.torque_status(&torque(4000, [0, 1001, 1], [0, 1001, 1], 0), &limits, "urdf", &joints());
    assert_eq!(s.level, Level::Error, "{}", s.message);
    // Nothing new in a window: OK again, the totals kept.
    let s = d.torque_status(&torque(5000, [0, 1001, 1], [0, 1001, 1], 0), &limits, "urdf", &joints());
    assert_eq!((s.level, s.value("saturated ticks since start")), (Level::Ok, Some("0, 1001, 1")));
    // The rate limit acting warns.
    let s = d.torque_status(&torque(6000, [0, 1001, 1], [0, 1001, 1], 3), &limits, "urdf", &joints());
    assert_eq!(s.level, Level::Warn);
    assert!(s.message.contains("rate limited"), "{}", s.message);
    // With no limit, τ beyond the URDF effort warns (it goes out as computed).
    let mut d = Diagnostics::new(Thresholds { saturation_warn: 1.0, ..Thresholds::default() });
    let none = [f64::INFINITY; 3];
    let s = d.torque_status(&torque(1000, [0; 3], [10, 0, 0], 0), &none, "none", &joints());
    assert_eq!(s.level, Level::Ok, "1 % is not above 1 %: {}", s.message);
    let s = d.torque_status(&torque(2000, [0; 3], [21, 0, 0], 0), &none, "none", &joints());
    assert_eq!(s.level, Level::Warn);
    assert!(s.message.contains("beyond the URDF effort, not limited: a"), "{}", s.message);
    assert_eq!(s.value("limits [N·m]"), Some("none, none, none"));
}

#[test]
fn refusals_warn_in_their_window_and_for_the_hold_after_it() {
    let mut d = Diagnostics::new(Thresholds::default());
    let mut states = Refusals::default();
    let inputs = Refusals::default();
    let s = d.refusals_status(0.0, &[("states refused", &states), ("inputs refused", &inputs)], 0, None);
    assert_eq!((s.level, s.message.as_str()), (Level::Ok, "nothing refused"));
    states.record("non_finite", "joint state `position` of `a` is NaN");
    let s = d.refusals_status(1.0, &[("states refused", &states), ("inputs refused", &inputs)], 0, None);
    assert_eq!((s.level, s.value("states refused: non_finite"), s.value("in the window")), (Level::Warn, Some("1"), Some("1")));
    assert!(s.message.contains("(states refused 1); last: joint state `position` of `a` is NaN"), "{}", s.message);
    // refusal_hold 10 s: still WARN 9.999 s after, OK at 10 s.
    let level = |d: &mut Diagnostics, now| d.refusals_status(now, &[("states refused", &states)], 0, None).level;
    assert_eq!(level(&mut d, 10.999), Level::Warn);
    assert_eq!(level(&mut d, 11.0), Level::Ok);
    // A parameter refused counts too; with a hold of 0, only its window warns.
    let mut d = Diagnostics::new(Thresholds { refusal_hold: 0.0, ..Thresholds::default() });
    assert_eq!(d.refusals_status(0.0, &[], 0, None).level, Level::Ok);
    let s = d.refusals_status(1.0, &[("states refused", &states)], 1, Some("`kx` = `nan` refused"));
    assert_eq!((s.level, s.value("last param refused")), (Level::Warn, Some("`kx` = `nan` refused")));
    assert!(s.message.contains("(states refused 1, params refused 1)"), "{}", s.message);
    // The window's message is the source that refused in it, not an older one.
    states.record("empty_message", "joint state has no names and no values");
    let s = d.refusals_status(1.5, &[("states refused", &states)], 1, Some("`kx` = `nan` refused"));
    assert!(s.message.ends_with("(states refused 1); last: joint state has no names and no values"), "{}", s.message);
    assert_eq!(d.refusals_status(2.0, &[("states refused", &states)], 1, Some("`kx` = `nan` refused")).level, Level::Ok);
}

#[test]
fn the_watchdog_is_ok_with_fresh_input_warns_while_holding_or_waiting_and_errs_when_stale() {
    let d = Diagnostics::new(Thresholds::default());
    let level = |w: Watch| d.watchdog_status(&w).level;
    assert_eq!(level(Watch::NotUsed), Level::Ok);
    assert_eq!(level(Watch::NoStateYet { timeout: 0.05 }), Level::Warn);
    assert_eq!(level(Watch::States { age: 0.001, timeout: 0.05, stale: false, stale_periods: 0 }), Level::Ok);
    let stale = d.watchdog_status(&Watch::States { age: 0.2, timeout: 0.05, stale: true, stale_periods: 1 });
    assert_eq!((stale.level, stale.value("stale periods")), (Level::Error, Some("1")));
    assert!(stale.message.contains("200.0 ms"), "{}", stale.message);
    assert_eq!(level(Watch::Commands { age: None, timeout: 0.1, holding: true }), Level::Warn);
    assert_eq!(level(Watch::Commands { age: Some(0.001), timeout: 0.1, holding: false }), Level::Ok);
    assert_eq!(level(Watch::Lockstep { waiting: 0.25, resend_timeout: 0.25, starting: false }), Level::Ok);
    assert_eq!(level(Watch::Lockstep { waiting: 0.2501, resend_timeout: 0.25, starting: false }), Level::Warn);
    assert_eq!(level(Watch::Lockstep { waiting: 0.0, resend_timeout: 0.25, starting: true }), Level::Warn);
    // The controller's watch, read from its StaleWatch.
    let mut w = StaleWatch::new(0.05).unwrap();
    assert_eq!(Watch::of_states(&w, 1.0), Watch::NoStateYet { timeout: 0.05 });
    w.fed(1.0);
    assert_eq!(level(Watch::of_states(&w, 1.01)), Level::Ok);
    assert!(w.poll(1.2));
    let Watch::States { age, stale, stale_periods, .. } = Watch::of_states(&w, 1.2) else { panic!("a state was fed") };
    assert!((age - 0.2).abs() < 1e-12 && stale && stale_periods == 1);
    assert_eq!(level(Watch::of_states(&w, 1.2)), Level::Error);
}

#[test]
fn joint_limits_warn_above_their_share_of_the_window() {
    let mut d = Diagnostics::new(Thresholds { joint_limits_warn: 10.0, ..Thresholds::default() });
    let s = d.joint_limits_status(&joint_stats(1000, [0, 100, 0], [0; 3]), &joints());
    assert_eq!(s.level, Level::Ok, "10 % is not above 10 %: {}", s.message);
    let s = d.joint_limits_status(&joint_stats(2000, [0, 100, 0], [0, 0, 101]), &joints());
    assert_eq!((s.level, s.value("beyond velocity limit per joint")), (Level::Warn, Some("0, 0, 101")));
    assert!(s.message.contains("velocity limit: c (10.10 %)"), "{}", s.message);
    // The default, 0 %: one state beyond warns.
    let mut d = Diagnostics::new(Thresholds::default());
    assert_eq!(d.joint_limits_status(&joint_stats(10, [0; 3], [0; 3]), &joints()).level, Level::Ok);
    assert_eq!(d.joint_limits_status(&joint_stats(20, [1, 0, 0], [0; 3]), &joints()).level, Level::Warn);
}

#[test]
fn the_singularity_warns_below_its_thresholds_in_the_window() {
    let th = Thresholds::default();
    let m =
        |sigma_min: f64, euler_rcond: f64| Singularity { task_rows: 6, sigma_min, sigma_max: 1.0, manipulability: sigma_min, euler_rcond };
    let mut d = Diagnostics::new(th);
    assert_eq!(d.singularity_status(true).message, "no state yet");
    // singularity_warn 0.02: equal is OK, below WARN (the window's lowest).
    d.observe_singularity(&m(0.5, 1.0));
    d.observe_singularity(&m(0.02, 1.0));
    d.observe_singularity(&m(0.4, 1.0));
    let s = d.singularity_status(true);
    assert_eq!((s.level, s.value("sigma_min lowest in window"), s.value("sigma_min")), (Level::Ok, Some("0.02000"), Some("0.4000")));
    d.observe_singularity(&m(0.0199, 1.0));
    d.observe_singularity(&m(0.4, 1.0));
    let s = d.singularity_status(false);
    assert_eq!(s.level, Level::Warn);
    assert!(s.message.contains("singularity_warn"), "{}", s.message);
    // A window without ticks: the last measure.
    assert_eq!(d.singularity_status(false).level, Level::Ok);
    // euler_singularity_warn 0.05, judged only for Euler-angle references.
    d.observe_singularity(&m(0.4, 0.05));
    assert_eq!(d.singularity_status(true).level, Level::Ok);
    d.observe_singularity(&m(0.4, 0.0499));
    assert_eq!(d.singularity_status(false).level, Level::Ok);
    d.observe_singularity(&m(0.4, 0.0499));
    let s = d.singularity_status(true);
    assert_eq!(s.level, Level::Warn);
    assert!(s.message.contains("Euler") && s.message.contains("euler_singularity_warn"), "{}", s.message);
}

#[test]
fn thresholds_that_are_negative_or_not_finite_are_refused_by_name() {
    let p = |pairs: &[(&str, Result<&str, &str>)]| -> BTreeMap<String, Result<String, String>> {
        pairs.iter().map(|(k, v)| (k.to_string(), v.map(str::to_string).map_err(str::to_string))).collect()
    };
    let (t, refused) = Thresholds::from_params(&p(&[("singularity_warn", Ok("0.1")), ("saturation_warn", Ok("0")), ("kx", Ok("-1"))]));
    assert!(refused.is_empty(), "{refused:?}");
    assert_eq!((t.singularity_warn, t.saturation_warn), (0.1, 0.0));
    for bad in ["-0.5", "nan", ".nan", "inf", "-inf", "abc"] {
        let (t, refused) = Thresholds::from_params(&p(&[("singularity_warn", Ok(bad)), ("latency_warn", Ok("250"))]));
        assert_eq!(refused.len(), 1, "{bad}: {refused:?}");
        assert!(refused[0].contains("`singularity_warn`") && refused[0].contains(bad), "{}", refused[0]);
        assert_eq!((t.singularity_warn, t.latency_warn), (0.02, 250.0), "the default kept, the others taken");
    }
    let (t, refused) = Thresholds::from_params(&p(&[("diagnostics_period", Ok("0")), ("refusal_hold", Err("a dictionary"))]));
    assert_eq!(refused.len(), 2, "{refused:?}");
    assert!(refused[0].contains("`diagnostics_period`") && refused[0].contains("> 0"));
    assert!(refused[1].contains("`refusal_hold`") && refused[1].contains("a dictionary"));
    assert_eq!(t, Thresholds::default());
    assert!(THRESHOLDS.iter().all(|s| is_threshold(s.name)) && !is_threshold("kx"));
    // Every spec is a field (a name that is not would keep its default).
    let mut all = Thresholds::default();
    assert!(THRESHOLDS.iter().all(|s| all.field(s.name).is_some()));
}

#[test]
fn the_master_status_follows_the_master_gone_and_back() {
    use crate::node::master_watch::MasterWatch;
    let st = master_status(None);
    assert_eq!((st.concern, st.level), (MASTER, Level::Ok));
    let mut w = MasterWatch::new("http://localhost:11311");
    w.on_poll(0.0, Ok(41));
    let st = master_status(Some(w.status()));
    assert_eq!(st.level, Level::Ok, "{st:?}");
    assert_eq!((st.value("connected"), st.value("master_pid"), st.value("outages")), (Some("true"), Some("41"), Some("0")));
    // Two failed polls: lost; the node goes on, WARN, for how long.
    w.on_poll(0.2, Err("connection refused".into()));
    w.on_poll(0.4, Err("connection refused".into()));
    w.on_poll(1.4, Err("connection refused".into()));
    let st = master_status(Some(w.status()));
    assert_eq!(st.level, Level::Warn, "{st:?}");
    assert!(st.message.contains("no answer from the ROS master at http://localhost:11311 for 1.2 s"), "{}", st.message);
    assert!(st.message.contains("connection refused"), "{}", st.message);
    assert_eq!((st.value("connected"), st.value("unanswered_for_s"), st.value("outages")), (Some("false"), Some("1.2"), Some("1")));
    // A new master: connected again, counted.
    w.on_poll(1.6, Ok(77));
    let st = master_status(Some(w.status()));
    assert_eq!(st.level, Level::Ok, "{st:?}");
    assert_eq!((st.value("master_pid"), st.value("new_masters"), st.value("unanswered_for_s")), (Some("77"), Some("1"), Some("")));
}
