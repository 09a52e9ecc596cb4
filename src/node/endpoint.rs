//! The controller node's work for one joint-state message
//! ([`ControlEndpoint`]): match, check, time, tick the [`ControlSession`];
//! a repeat of the last state is answered with the same torques without
//! ticking again, and [`ControlEndpoint::restart_on_next_state`] resumes
//! bumplessly from the state that comes back after a stale period.

use nalgebra::{Matrix3, Vector3};

use crate::error::{Error, Result};
use crate::experiment::{ControlSession, ExperimentConfig};
use crate::node::clock::StepClock;
use crate::node::input::{InputError, InputKind, JointMap, StateBounds};

/// Whether a tick was computed or the last one repeated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tick {
    /// A new state: the session ticked.
    New,
    /// The same stamp, q and q̇ as the last tick (a resent state): the
    /// torques are the last ones.
    Repeat,
}

/// The controller side of the `/joint_states` → `/command` loop: joint
/// states matched by name, checked, their stamps turned into the
/// simulator's time, and the [`ControlSession`] ticked.
pub struct ControlEndpoint {
    /// The controller, references and task state.
    pub session: ControlSession,
    clock: StepClock,
    map: Option<JointMap>,
    q: Vec<f64>,
    v: Vec<f64>,
    last_stamp: Option<i64>,
    last_q: Vec<f64>,
    last_v: Vec<f64>,
    t: f64,
    bounds: StateBounds,
    restart: bool,
}

impl ControlEndpoint {
    /// Serves `session`; stamps are read on the grid of its `dt`. States
    /// are checked against [`StateBounds::DEFAULT`].
    pub fn new(session: ControlSession) -> Result<Self> {
        let clock = StepClock::new(session.config.sim.dt)?;
        let n = session.model.nv;
        Ok(Self {
            session,
            clock,
            map: None,
            q: vec![0.0; n],
            v: vec![0.0; n],
            last_stamp: None,
            last_q: vec![0.0; n],
            last_v: vec![0.0; n],
            t: 0.0,
            bounds: StateBounds::DEFAULT,
            restart: false,
        })
    }

    /// The sanity bounds states are checked against.
    pub fn set_bounds(&mut self, bounds: StateBounds) {
        self.bounds = bounds;
    }

    /// The next accepted state restarts the controller from itself, as a
    /// switch does ([`ControlSession::reconfigure`] with the configuration
    /// in force): IK joint references and other internal states start from
    /// that state, so a controller whose states stopped (a simulator
    /// restarted, a link down) resumes without a jump.
    pub fn restart_on_next_state(&mut self) {
        self.restart = true;
    }

    /// One joint state (stamp in ns since 0, names, positions, velocities):
    /// the torques are then [`ControlEndpoint::torque`]. A message with a
    /// missing, unknown or repeated joint, a field of the wrong length, a
    /// non-finite value or a value beyond the sanity bounds is refused
    /// (nothing ticks); so is a failed tick.
    pub fn on_state(&mut self, stamp_nanos: i64, names: &[String], position: &[f64], velocity: &[f64]) -> Result<Tick, InputError> {
        if names.is_empty() && position.is_empty() && velocity.is_empty() {
            return Err(InputError::new(InputKind::Empty, "joint state has no names and no values".into()));
        }
        if !self.map.as_ref().is_some_and(|m| m.matches(names)) {
            self.map = None;
            self.map = Some(JointMap::new(self.session.model.joint_names(), names)?);
        }
        let map = self.map.as_ref().ok_or_else(|| InputError::new(InputKind::MissingJoint, "no joint map".into()))?;
        map.gather("position", position, &mut self.q)?;
        map.gather("velocity", velocity, &mut self.v)?;
        self.bounds.check(self.session.model.joint_names(), &self.q, &self.v)?;
        if self.last_stamp == Some(stamp_nanos) && self.last_q == self.q && self.last_v == self.v && !self.restart {
            return Ok(Tick::Repeat);
        }
        let failed = |e: Error| InputError::new(InputKind::ControllerFailed, format!("the controller failed on this state: {e}"));
        if self.restart {
            let config = self.session.config.clone();
            self.session.task.update(&self.session.model, &self.q, &self.v).map_err(failed)?;
            self.session.reconfigure(config).map_err(failed)?;
            self.restart = false;
        }
        let t = self.clock.time_of_stamp(stamp_nanos);
        self.last_stamp = None;
        self.session.tick(t, &self.q, &self.v).map_err(failed)?;
        self.t = t;
        self.last_stamp = Some(stamp_nanos);
        self.last_q.copy_from_slice(&self.q);
        self.last_v.copy_from_slice(&self.v);
        Ok(Tick::New)
    }

    /// The torques of the last tick, in model order.
    pub fn torque(&self) -> &[f64] {
        self.session.torque().as_slice()
    }

    /// The time of the last tick (s).
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Joint positions of the last accepted state, model order.
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// Joint velocities of the last accepted state, model order.
    pub fn v(&self) -> &[f64] {
        &self.v
    }

    /// [`ControlSession::reconfigure`], and the stamp grid follows a new dt.
    pub fn reconfigure(&mut self, config: ExperimentConfig) -> Result<()> {
        self.switch_to(config, None)
    }

    /// [`ControlSession::reconfigure_with`] (a law of the caller's own), and
    /// the stamp grid follows a new dt.
    pub fn reconfigure_with(&mut self, config: ExperimentConfig, controller: Box<dyn crate::control::Controller>) -> Result<()> {
        self.switch_to(config, Some(controller))
    }

    fn switch_to(&mut self, config: ExperimentConfig, controller: Option<Box<dyn crate::control::Controller>>) -> Result<()> {
        let clock = if config.sim.dt != self.clock.dt() { Some(StepClock::new(config.sim.dt)?) } else { None };
        match controller {
            Some(c) => self.session.reconfigure_with(config, c)?,
            None => self.session.reconfigure(config)?,
        }
        if let Some(c) = clock {
            self.clock = c;
        }
        self.last_stamp = None;
        Ok(())
    }

    /// Moves the reference smoothly to (p, R) over `duration` s from the
    /// time of the last tick.
    pub fn set_target(&mut self, p: Vector3<f64>, R: Matrix3<f64>, duration: f64) -> Result<()> {
        self.session.set_target(self.t, p, R, duration)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::Experiment;

    fn ur5() -> crate::Model {
        crate::model::load_model(None).unwrap()
    }

    #[test]
    fn states_beyond_the_sanity_bounds_are_refused_and_the_last_torques_stay() {
        let cfg = ExperimentConfig::preset("2.1").unwrap();
        let mut ep = ControlEndpoint::new(ControlSession::new(ur5(), cfg.clone()).unwrap()).unwrap();
        let joints = ur5().joint_names().to_vec();
        let q0 = cfg.q0.clone();
        ep.on_state(0, &joints, &q0, &[0.0; 6]).unwrap();
        let tau = ep.torque().to_vec();
        let mut q = q0.clone();
        q[1] = 1e15;
        let e = ep.on_state(1_000_000, &joints, &q, &[0.0; 6]).unwrap_err();
        assert_eq!(e.kind, InputKind::BeyondBound);
        assert!(e.detail.contains("shoulder_lift_joint") && e.detail.contains("max_joint_position"), "{e}");
        let mut v = [0.0; 6];
        v[5] = -1001.0;
        let e = ep.on_state(1_000_000, &joints, &q0, &v).unwrap_err();
        assert!(e.detail.contains("wrist_3_joint") && e.detail.contains("max_joint_velocity"), "{e}");
        assert_eq!(ep.torque(), tau.as_slice());
        // Within the bounds (19 rad, as 3.6 winds a joint; 108 rad/s, as
        // 3.2-random spins one): accepted.
        q[1] = 19.0;
        v[5] = 108.0;
        assert_eq!(ep.on_state(1_000_000, &joints, &q, &v).unwrap(), Tick::New);
        // Tighter bounds refuse it; bad bounds are refused by name.
        ep.set_bounds(StateBounds::new(10.0, 1000.0).unwrap());
        assert_eq!(ep.on_state(2_000_000, &joints, &q, &v).unwrap_err().kind, InputKind::BeyondBound);
        let e = StateBounds::new(f64::NAN, 1.0).unwrap_err().to_string();
        assert!(e.contains("max_joint_position"), "{e}");
        assert!(StateBounds::new(1.0, -1.0).unwrap_err().to_string().contains("max_joint_velocity"));
        // Empty message.
        assert_eq!(ep.on_state(3_000_000, &[], &[], &[]).unwrap_err().kind, InputKind::Empty);
    }

    #[test]
    fn a_restart_on_the_next_state_resumes_as_a_fresh_start_from_that_state() {
        // 1.3 integrates IK joint references: after 2 s they have moved on,
        // so a simulator started again at q0 (t = 0) is a jump unless the
        // controller restarts from the state it gets.
        let cfg = ExperimentConfig::preset("1.3").unwrap();
        let mut exp = Experiment::new(ur5(), cfg.clone()).unwrap();
        let mut log = exp.new_log().unwrap();
        let mut ep = ControlEndpoint::new(ControlSession::new(ur5(), cfg.clone()).unwrap()).unwrap();
        let joints = exp.model().joint_names().to_vec();
        let clock = StepClock::new(1e-3).unwrap();
        for k in 0..2000u64 {
            let (q, v) = (exp.state.q.as_slice().to_vec(), exp.state.v.as_slice().to_vec());
            exp.step(&mut log).unwrap();
            ep.on_state(clock.stamp_nanos(k), &joints, &q, &v).unwrap();
        }
        let zeros = [0.0; 6];
        let mut fresh = ControlEndpoint::new(ControlSession::new(ur5(), cfg.clone()).unwrap()).unwrap();
        fresh.on_state(0, &joints, &cfg.q0, &zeros).unwrap();
        let mut stale = ControlEndpoint::new(ControlSession::new(ur5(), cfg.clone()).unwrap()).unwrap();
        for k in 0..2000u64 {
            stale.on_state(clock.stamp_nanos(k), &joints, ep.q(), ep.v()).unwrap();
        }
        stale.on_state(0, &joints, &cfg.q0, &zeros).unwrap();
        assert_ne!(stale.torque(), fresh.torque(), "without a restart the old IK state shows");
        ep.restart_on_next_state();
        assert_eq!(ep.on_state(0, &joints, &cfg.q0, &zeros).unwrap(), Tick::New);
        assert_eq!(ep.torque(), fresh.torque(), "restarted: the torques of a fresh start, bit for bit");
        // The next ones go on as the fresh endpoint's.
        let q1 = [0.001, -1.0, 1.0, 0.5, 0.0, 0.5];
        ep.on_state(1_000_000, &joints, &q1, &zeros).unwrap();
        fresh.on_state(1_000_000, &joints, &q1, &zeros).unwrap();
        assert_eq!(ep.torque(), fresh.torque());
    }

    #[test]
    fn the_endpoint_computes_the_offline_runners_torques_from_stamped_states() {
        use crate::experiment::{Experiment, ExperimentConfig};
        let cfg = ExperimentConfig::preset("2.1").unwrap();
        let mut exp = Experiment::new(ur5(), cfg.clone()).unwrap();
        let mut log = exp.new_log().unwrap();
        let mut ep = ControlEndpoint::new(ControlSession::new(ur5(), cfg).unwrap()).unwrap();
        let joints = exp.model().joint_names().to_vec();
        // Another order and an extra joint.
        let order = [4usize, 0, 5, 2, 1, 3];
        let mut shuffled: Vec<String> = order.iter().map(|&i| joints[i].clone()).collect();
        shuffled.push("gripper_joint".into());
        let clock = StepClock::new(1e-3).unwrap();
        for k in 0..300u64 {
            let (q, v) = (exp.state.q.clone(), exp.state.v.clone());
            let (ql, vl) = if k % 2 == 0 {
                (q.as_slice().to_vec(), v.as_slice().to_vec())
            } else {
                let mut a: Vec<f64> = order.iter().map(|&i| q[i]).collect();
                let mut b: Vec<f64> = order.iter().map(|&i| v[i]).collect();
                a.push(9.0);
                b.push(9.0);
                (a, b)
            };
            let names = if k % 2 == 0 { &joints } else { &shuffled };
            exp.step(&mut log).unwrap();
            assert_eq!(ep.on_state(clock.stamp_nanos(k), names, &ql, &vl).unwrap(), Tick::New);
            assert_eq!(ep.torque(), exp.session.torque().as_slice(), "step {k}");
            // The same state again is answered without ticking.
            assert_eq!(ep.on_state(clock.stamp_nanos(k), names, &ql, &vl).unwrap(), Tick::Repeat);
            assert_eq!(ep.torque(), exp.session.torque().as_slice());
        }
        assert_eq!(ep.time(), exp.session.last_reference().unwrap().t);
        // Refused: a missing joint, a short field, NaN; the last torques stay.
        let tau = ep.torque().to_vec();
        let q = ep.q().to_vec();
        assert!(ep.on_state(clock.stamp_nanos(300), &joints[..5], &q[..5], &q[..5]).is_err());
        assert!(ep.on_state(clock.stamp_nanos(300), &joints, &q, &q[..5]).is_err());
        let mut bad = q.clone();
        bad[2] = f64::NAN;
        assert!(ep.on_state(clock.stamp_nanos(300), &joints, &bad, &q).is_err());
        assert_eq!(ep.torque(), tau.as_slice());
    }
}
