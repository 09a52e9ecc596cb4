//! The checks a node applies to what it receives: joint states matched by
//! name ([`JointMap`]), refused by class ([`InputKind`], [`InputError`]) and
//! counted for `~status` ([`Refusals`]); the sanity bounds on a state
//! ([`StateBounds`]) and on a simulator step ([`StepGuard`]); the bound on
//! an external force from `/wrench` ([`check_wrench`]).

use std::collections::BTreeMap;

use crate::error::{Error, Result};
use crate::sim::{SimState, StepOutcome};

/// The class of a refused input, for the nodes' counters in `~status`
/// (each refusal also carries a message naming the problem).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum InputKind {
    /// No names and no values at all.
    Empty,
    /// A model joint absent from the message.
    MissingJoint,
    /// A name given twice.
    DuplicateJoint,
    /// A name the model does not have, where a model joint is missing.
    UnknownJoint,
    /// A field whose length is not the name list's.
    ShortField,
    /// A NaN or infinite value.
    NonFinite,
    /// A joint position or velocity beyond the sanity bounds.
    BeyondBound,
    /// The controller failed on an otherwise good state.
    ControllerFailed,
}

impl InputKind {
    /// The name used in `~status` counters and logs.
    pub fn as_str(self) -> &'static str {
        match self {
            InputKind::Empty => "empty_message",
            InputKind::MissingJoint => "missing_joint",
            InputKind::DuplicateJoint => "duplicate_joint",
            InputKind::UnknownJoint => "unknown_joint",
            InputKind::ShortField => "short_field",
            InputKind::NonFinite => "non_finite",
            InputKind::BeyondBound => "beyond_sanity_bound",
            InputKind::ControllerFailed => "controller_failed",
        }
    }
}

/// A refused message: its class and what was wrong, by name.
#[derive(Debug, Clone, PartialEq)]
pub struct InputError {
    /// The class (a `~status` counter).
    pub kind: InputKind,
    /// What was wrong, naming the joint, field or value.
    pub detail: String,
}

impl InputError {
    pub(crate) fn new(kind: InputKind, detail: String) -> Self {
        Self { kind, detail }
    }
}

impl std::fmt::Display for InputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} ({})", self.detail, self.kind.as_str())
    }
}

impl std::error::Error for InputError {}

impl From<InputError> for Error {
    fn from(e: InputError) -> Self {
        Error::InvalidInput(e.to_string())
    }
}

/// Where each model joint sits in a message's name list.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct JointMap {
    names: Vec<String>,
    index: Vec<usize>,
}

impl JointMap {
    /// Matches `model_names` (coordinate order) in `msg_names`. Refused:
    /// an empty name list, a name given twice, an absent model joint (the
    /// error names it, and the names the model does not know, if any).
    /// Extra names beside all the model's joints are ignored (a gripper).
    pub fn new(model_names: &[String], msg_names: &[String]) -> Result<Self, InputError> {
        if msg_names.is_empty() {
            return Err(InputError::new(InputKind::Empty, "joint state has no joint names".into()));
        }
        for (i, n) in msg_names.iter().enumerate() {
            if msg_names[..i].contains(n) {
                return Err(InputError::new(InputKind::DuplicateJoint, format!("joint state names `{n}` twice")));
            }
        }
        let mut index = Vec::with_capacity(model_names.len());
        for n in model_names {
            match msg_names.iter().position(|m| m == n) {
                Some(i) => index.push(i),
                None => {
                    let unknown: Vec<&String> = msg_names.iter().filter(|m| !model_names.contains(m)).collect();
                    return Err(if unknown.is_empty() {
                        InputError::new(InputKind::MissingJoint, format!("joint state has no joint `{n}` (names: {msg_names:?})"))
                    } else {
                        InputError::new(InputKind::UnknownJoint, format!("joint state has no joint `{n}` and unknown joint(s) {unknown:?}"))
                    });
                }
            }
        }
        Ok(Self { names: msg_names.to_vec(), index })
    }

    /// Whether a message with `msg_names` can reuse this map.
    pub fn matches(&self, msg_names: &[String]) -> bool {
        self.names == msg_names
    }

    /// `dst[i] = src[index[i]]`: the message's values in model order. A
    /// message field shorter than the name list is an error naming it.
    pub fn gather(&self, what: &str, src: &[f64], dst: &mut [f64]) -> Result<(), InputError> {
        if src.len() != self.names.len() {
            return Err(InputError::new(
                InputKind::ShortField,
                format!("joint state `{what}` has {} entries for {} names", src.len(), self.names.len()),
            ));
        }
        for (d, &i) in dst.iter_mut().zip(&self.index) {
            let v = src[i];
            if !v.is_finite() {
                return Err(InputError::new(InputKind::NonFinite, format!("joint state `{what}` of `{}` is {v}", self.names[i])));
            }
            *d = v;
        }
        Ok(())
    }
}

/// Sanity bounds on a joint state, far beyond any arm: a state beyond them
/// is a broken publisher, not a pose, and is refused (not clamped).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateBounds {
    /// |q| limit (rad or m).
    pub max_joint_position: f64,
    /// |q̇| limit (rad/s or m/s).
    pub max_joint_velocity: f64,
}

impl StateBounds {
    /// 100 rad (16 turns; the UR5 turns ±2π, the lab's 3.6 winds a joint
    /// 19 rad) and 1000 rad/s (the UR5 does 3.2; the lab's 3.2-random
    /// reaches 108).
    pub const DEFAULT: StateBounds = StateBounds { max_joint_position: 100.0, max_joint_velocity: 1000.0 };

    /// Bounds, each finite and > 0 (the error names the bad one).
    pub fn new(max_joint_position: f64, max_joint_velocity: f64) -> Result<Self> {
        for (name, x) in [("max_joint_position", max_joint_position), ("max_joint_velocity", max_joint_velocity)] {
            if !(x.is_finite() && x > 0.0) {
                return Err(Error::Config(format!("`{name}` = {x} must be finite and > 0")));
            }
        }
        Ok(Self { max_joint_position, max_joint_velocity })
    }

    /// Checks q and q̇ (model order, names for the message).
    pub fn check(&self, names: &[String], q: &[f64], v: &[f64]) -> Result<(), InputError> {
        for (what, xs, max) in [("position", q, self.max_joint_position), ("velocity", v, self.max_joint_velocity)] {
            for (i, &x) in xs.iter().enumerate() {
                if x.abs() > max {
                    let name = names.get(i).map_or("?", |s| s.as_str());
                    return Err(InputError::new(
                        InputKind::BeyondBound,
                        format!("joint state `{what}` of `{name}` = {x:e} is beyond the sanity bound ±{max} (~max_joint_{what})"),
                    ));
                }
            }
        }
        Ok(())
    }
}

impl Default for StateBounds {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// A node's simulator step, guarded: the simulator refuses a step that
/// would not be finite ([`StepOutcome::Refused`]), and this refuses one that
/// would leave the sanity bounds, putting q and q̇ back to where the step
/// started. Either way the node reports the refusal and goes on. The
/// buffers are allocated once, in [`StepGuard::new`].
#[derive(Debug, Clone)]
pub struct StepGuard {
    bounds: StateBounds,
    names: Vec<String>,
    q: Vec<f64>,
    v: Vec<f64>,
}

impl StepGuard {
    /// A guard for an arm with joints `names` (model order).
    pub fn new(bounds: StateBounds, names: &[String]) -> Self {
        Self { bounds, names: names.to_vec(), q: vec![0.0; names.len()], v: vec![0.0; names.len()] }
    }

    /// Before the step: remembers q and q̇.
    pub fn before(&mut self, state: &SimState) {
        self.q.copy_from_slice(state.q.as_slice());
        self.v.copy_from_slice(state.v.as_slice());
    }

    /// After the step: None if it stands; else why it was refused (what
    /// would not be finite, or which joint would leave the bounds, by
    /// name), with a state beyond the bounds put back to the one
    /// [`StepGuard::before`] remembered (the clock is left as the step set
    /// it).
    pub fn after(&self, outcome: &StepOutcome, state: &mut SimState) -> Option<String> {
        match outcome {
            StepOutcome::Refused(why) => Some(format!("its {why} would not be finite")),
            StepOutcome::Stepped => match self.bounds.check(&self.names, state.q.as_slice(), state.v.as_slice()) {
                Ok(()) => None,
                Err(e) => {
                    state.q.as_mut_slice().copy_from_slice(&self.q);
                    state.v.as_mut_slice().copy_from_slice(&self.v);
                    Some(format!("it would give {}", e.detail.trim_start_matches("joint state ")))
                }
            },
        }
    }
}

/// Checks an external force from `/wrench` (N): finite, and |F| at most
/// `max_wrench`. The error names the value and the bound.
pub fn check_wrench(force: &[f64; 3], max_wrench: f64) -> Result<(), String> {
    if force.iter().any(|x| !x.is_finite()) {
        return Err(format!("/wrench force {force:?} is not finite"));
    }
    // Scaled, so that 1e300 N reads 1e300, not inf.
    let big = force.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let norm = if big > 0.0 { big * force.iter().map(|x| (x / big) * (x / big)).sum::<f64>().sqrt() } else { 0.0 };
    if !(norm <= max_wrench) {
        return Err(format!("/wrench force {force:?} (|F| = {norm:e} N) is above ~max_wrench = {max_wrench} N"));
    }
    Ok(())
}
/// Refused inputs, counted by class for a node's `~status`, with the last
/// message (each refusal is logged by the node too).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct Refusals {
    /// All refusals.
    pub total: u64,
    /// By class (`non_finite`, `missing_joint`, `wrench_too_large`, …).
    pub by_class: BTreeMap<&'static str, u64>,
    /// The last refusal, naming what was wrong.
    pub last: Option<String>,
}

impl Refusals {
    /// Counts one refusal of `class`.
    pub fn record(&mut self, class: &'static str, message: &str) {
        self.total += 1;
        *self.by_class.entry(class).or_insert(0) += 1;
        if self.last.as_deref() != Some(message) {
            self.last = Some(message.to_string());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::node::command::JointCommand;

    fn names(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    fn ur5() -> crate::Model {
        crate::model::load_model(None).unwrap()
    }

    #[test]
    fn joint_states_in_another_order_are_matched_by_name() {
        let model = names(&["a", "b", "c"]);
        let msg = names(&["c", "extra", "a", "b"]);
        let map = JointMap::new(&model, &msg).unwrap();
        let mut q = [0.0; 3];
        map.gather("position", &[3.0, 9.0, 1.0, 2.0], &mut q).unwrap();
        assert_eq!(q, [1.0, 2.0, 3.0]);
        assert!(map.matches(&msg));
        assert!(map.gather("position", &[1.0, 2.0], &mut q).is_err());
        assert!(map.gather("velocity", &[f64::NAN, 0.0, 0.0, 0.0], &mut q).is_err());
        let e = JointMap::new(&model, &names(&["a", "b"])).unwrap_err();
        assert!(e.to_string().contains("`c`"), "{e}");
    }

    #[test]
    fn empty_duplicate_unknown_and_missing_names_are_refused_by_class() {
        let model = names(&["a", "b", "c"]);
        let kind = |msg: &[&str]| JointMap::new(&model, &names(msg)).unwrap_err().kind;
        assert_eq!(kind(&[]), InputKind::Empty);
        assert_eq!(kind(&["a", "b", "c", "a"]), InputKind::DuplicateJoint);
        assert_eq!(kind(&["a", "b"]), InputKind::MissingJoint);
        let e = JointMap::new(&model, &names(&["a", "b", "bogus"])).unwrap_err();
        assert_eq!(e.kind, InputKind::UnknownJoint);
        assert!(e.detail.contains("`c`") && e.detail.contains("bogus"), "{e}");
        let map = JointMap::new(&model, &names(&["a", "b", "c"])).unwrap();
        let mut q = [0.0; 3];
        assert_eq!(map.gather("velocity", &[0.0, 1.0], &mut q).unwrap_err().kind, InputKind::ShortField);
        let e = map.gather("velocity", &[0.0, f64::INFINITY, 0.0], &mut q).unwrap_err();
        assert_eq!(e.kind, InputKind::NonFinite);
        assert!(e.detail.contains("`b`") && e.detail.contains("inf"), "{e}");
        // An empty command is refused and the previous one kept.
        let mut cmd = JointCommand::zeros(3);
        cmd.update(&model, &[], &[], &[], &[1.0, 2.0, 3.0]).unwrap();
        assert_eq!(cmd.update(&model, &[], &[], &[], &[]).unwrap_err().kind, InputKind::Empty);
        assert_eq!(cmd.update(&model, &names(&["a", "a", "c"]), &[], &[], &[0.0; 3]).unwrap_err().kind, InputKind::DuplicateJoint);
        assert_eq!(cmd.tau_ffwd, vec![1.0, 2.0, 3.0]);
    }

    #[test]
    fn wrenches_above_the_bound_or_not_finite_are_refused_naming_the_value() {
        assert!(check_wrench(&[0.0, 0.0, 200.0], 500.0).is_ok());
        assert!(check_wrench(&[300.0, 0.0, 400.0], 500.0).is_ok(), "|F| = 500 exactly");
        let e = check_wrench(&[300.0, 0.0, 400.1], 500.0).unwrap_err();
        assert!(e.contains("max_wrench"), "{e}");
        // 1e300 N: its norm read without overflow.
        let e = check_wrench(&[1e300, 1e300, 0.0], 500.0).unwrap_err();
        assert!(e.contains("1.414") && e.contains("e300"), "{e}");
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert!(check_wrench(&[0.0, bad, 0.0], 500.0).unwrap_err().contains("not finite"));
        }
        assert!(check_wrench(&[0.0; 3], f64::NAN).is_err(), "a NaN bound lets nothing through");
    }

    #[test]
    fn the_step_guard_takes_back_a_step_beyond_the_bounds_and_names_the_joint() {
        use crate::sim::{SimConfig, SimState, Simulator};
        let model = ur5();
        let frame = model.frame_id("ee_link").unwrap();
        let mut sim = Simulator::new(&model, frame, SimConfig::default()).unwrap();
        let mut state = SimState::at_rest(&crate::experiment::LAB_Q0);
        // A tight velocity bound: a hold step stands, a 150 N·m kick on the
        // last joint goes beyond it (the wrist joints couple: which one
        // passes the bound first is the dynamics', the message names it).
        let mut guard = StepGuard::new(StateBounds::new(100.0, 0.5).unwrap(), model.joint_names());
        let mut tau = vec![0.0; 6];
        sim.hold_torque(&model, &state, 5.0, &mut tau).unwrap();
        guard.before(&state);
        let out = sim.try_step(&model, &mut state, &tau).unwrap();
        assert_eq!(guard.after(&out, &mut state), None);
        let (q, v, t) = (state.q.clone(), state.v.clone(), state.t);
        tau[5] += 150.0;
        guard.before(&state);
        let out = sim.try_step(&model, &mut state, &tau).unwrap();
        assert_eq!(out, StepOutcome::Stepped, "the simulator itself takes it");
        let why = guard.after(&out, &mut state).expect("beyond the velocity bound");
        assert!(why.contains("velocity") && model.joint_names().iter().any(|n| why.contains(&format!("`{n}`"))), "{why}");
        assert_eq!((&state.q, &state.v), (&q, &v), "the state put back");
        assert!(state.t > t, "the clock went on");
        // A non-finite command: refused by the simulator, said so.
        tau[2] = f64::NAN;
        guard.before(&state);
        let out = sim.try_step(&model, &mut state, &tau).unwrap();
        let why = guard.after(&out, &mut state).expect("not finite");
        assert!(why.contains("would not be finite"), "{why}");
        assert_eq!((&state.q, &state.v), (&q, &v));
    }

    #[test]
    fn refusals_are_counted_by_class_with_the_last_message() {
        let mut r = Refusals::default();
        r.record("non_finite", "a");
        r.record("non_finite", "b");
        r.record("empty_message", "c");
        assert_eq!((r.total, r.by_class["non_finite"], r.by_class["empty_message"], r.last.as_deref()), (3, 2, 1, Some("c")));
    }
}
