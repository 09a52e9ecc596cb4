//! A closed-loop step (measurement, task state update, reference, control
//! law, log row, simulator step) allocates nothing: once an `Experiment` and its log
//! (`new_log()`, which reserves the whole run) exist, a counting global
//! allocator sees zero allocations across every `step` of the run.
//!
//! The counter is per thread, so tests running in parallel do not count
//! each other's allocations. On failure the message shows where the first
//! allocation of the run came from (the frames in this crate's `src/`).

use std::alloc::{GlobalAlloc, Layout, System};
use std::backtrace::Backtrace;
use std::cell::{Cell, RefCell};

use task_space_control::experiment::{Experiment, ExperimentConfig, PRESETS};
use task_space_control::model::load_model;

struct Counting;

thread_local! {
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
    /// Capture the backtrace of the next allocation (set while stepping).
    static ARMED: Cell<bool> = const { Cell::new(false) };
    /// Inside the capture: its own allocations are not counted.
    static BUSY: Cell<bool> = const { Cell::new(false) };
    static FIRST: RefCell<Option<Backtrace>> = const { RefCell::new(None) };
}

fn bump() {
    // `try_with`: the slots may be gone while the thread is torn down.
    if BUSY.try_with(|b| b.get()).unwrap_or(true) {
        return;
    }
    let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
    if ARMED.try_with(|a| a.replace(false)).unwrap_or(false) {
        BUSY.with(|b| b.set(true));
        let bt = Backtrace::force_capture();
        FIRST.with(|f| *f.borrow_mut() = Some(bt));
        BUSY.with(|b| b.set(false));
    }
}

/// The frames of the captured backtrace that are in this crate's `src/`.
fn first_allocation_site() -> String {
    let Some(bt) = FIRST.with(|f| f.borrow_mut().take()) else { return "no backtrace".into() };
    let text = bt.to_string();
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        if l.contains("/src/") && !l.contains("/rustc/") && !l.contains(".cargo/registry") {
            if i > 0 {
                out.push(lines[i - 1].trim().to_string());
            }
            out.push(format!("    {}", l.trim()));
        }
    }
    if out.is_empty() {
        text
    } else {
        out.join("\n")
    }
}

fn allocations() -> usize {
    ALLOCS.with(|c| c.get())
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        bump();
        unsafe { System.alloc(l) }
    }
    unsafe fn alloc_zeroed(&self, l: Layout) -> *mut u8 {
        bump();
        unsafe { System.alloc_zeroed(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        bump();
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations during `steps` steps of preset `name` (with overrides),
/// counted from the very first step.
fn allocations_per_run(name: &str, sets: &[&str], steps: usize) -> usize {
    let mut cfg = ExperimentConfig::preset(name).unwrap();
    for s in sets {
        cfg.set(s).unwrap();
    }
    let mut exp = Experiment::new(load_model(None).unwrap(), cfg).unwrap();
    let mut log = exp.new_log().unwrap();
    assert!(steps <= exp.config().steps(), "the log reserves {} rows", exp.config().steps() + 1);
    let before = allocations();
    ARMED.with(|a| a.set(true));
    for k in 0..steps {
        exp.step(&mut log).unwrap_or_else(|e| panic!("{name}: step {k}: {e}"));
    }
    ARMED.with(|a| a.set(false));
    let n = allocations() - before;
    assert_eq!(log.len(), steps);
    n
}

fn assert_no_allocation(name: &str, sets: &[&str]) {
    // The whole run (5000 steps): covers the sine's end at 4 s and 2.3's
    // force switching on at 1 s.
    let n = allocations_per_run(name, sets, 5000);
    assert_eq!(n, 0, "{name} {sets:?}: {n} allocations in 5000 steps; the first from:\n{}", first_allocation_site());
}

#[test]
fn counter_counts() {
    let before = allocations();
    let v: Vec<u8> = Vec::with_capacity(16);
    assert!(allocations() > before);
    drop(v);
}

#[test]
fn step_1_3_ik_joint_pd_does_not_allocate() {
    assert_no_allocation("1.3", &[]);
}

#[test]
fn step_2_1_cartesian_inverse_dynamics_does_not_allocate() {
    assert_no_allocation("2.1", &[]);
}

#[test]
fn step_3_6_full_inverse_dynamics_does_not_allocate() {
    assert_no_allocation("3.6", &[]);
    assert_no_allocation("3.6", &["pseudo_inverse=svd"]);
    assert_no_allocation("3.6", &["q0=0,-1,1,0.5,0.4,0.5"]);
}

#[test]
fn step_with_torque_limits_and_rate_limit_does_not_allocate() {
    assert_no_allocation("3.6", &["torque_limits=urdf"]);
    assert_no_allocation("3.6", &["torque_limits=urdf", "torque_rate_limit=1000"]);
    assert_no_allocation("2.3", &["torque_limits=100,100,100,20,20,20", "torque_rate_limit=500"]);
}

#[test]
fn step_with_a_real_arms_imperfections_does_not_allocate() {
    // The simulator's own model with a payload, the implicit damping and
    // friction, the armature; the sensors' delay line and noise, and the
    // true state logged apart from the measured one.
    assert_no_allocation("2.1", &["payload=1", "payload_com=0,0,0.05", "joint_damping=0.5", "joint_friction=2", "armature=0.1"]);
    assert_no_allocation("3.1", &["noise_q=1e-4", "noise_qd=1e-2", "seed=3"]);
    assert_no_allocation("1.6", &["delay_steps=2", "noise_qd=1e-2", "joint_friction=1,1,1,0.2,0.2,0.2"]);
}

#[test]
fn step_of_every_preset_does_not_allocate() {
    let mut failures = Vec::new();
    for (name, _) in PRESETS {
        let n = allocations_per_run(name, &[], 5000);
        if n != 0 {
            failures.push(format!("{name}: {n}, the first from:\n{}", first_allocation_site()));
        }
    }
    // The postural task's other projector.
    for name in ["1.5", "2.1", "2.2"] {
        let n = allocations_per_run(name, &["null_space=dynamically_consistent"], 5000);
        if n != 0 {
            failures.push(format!("{name} (dynamically consistent N): {n}, the first from:\n{}", first_allocation_site()));
        }
    }
    assert!(failures.is_empty(), "allocations in 5000 steps:\n{}", failures.join("\n"));
}
