//! A real arm's imperfections, which the controller's model does not know:
//! the simulator's own model and its sensors.
//!
//! The arm (the simulator's own model and joints):
//!
//! * `payload` m (kg) at `payload_com` c (m, in the controlled frame): a
//!   point mass added to the body that carries the frame, in a second
//!   [`Model`] the simulator steps (the controller's model stays as it is);
//! * `joint_damping` d (N·m·s/rad) and `joint_friction` f (Coulomb, N·m),
//!   smoothed as f·tanh(q̇/ε) with ε = [`FRICTION_SMOOTHING_VELOCITY`];
//! * `armature` a (kg·m²), the motors' rotor inertia on M's diagonal.
//!
//! Damping and friction act at the end-of-step velocity (linearly implicit
//! Euler): friction is written as a velocity-dependent damping
//! b(q̇) = f·tanh(q̇/ε)/q̇ (f/ε at rest), c = d + b(q̇ₖ), and the step solves
//! (M + diag(a))(q̇ₖ₊₁ − q̇ₖ)/dt = τ − h − c·q̇ₖ₊₁, that is
//! q̈ = (M + diag(a + dt·c))⁻¹(τ − h − c·q̇ₖ): ABA with a diagonal
//! ([`crate::algorithms::aba_with_armature`]). So no damping makes the step
//! unstable, however light the joint (an explicit step holds d < 2 M_ii/dt,
//! 34 N·m·s/rad on the UR5's last joint, M₆₆ = 0.0171 kg·m²): the kinetic
//! energy the joints' damping and friction take never exceeds what the arm
//! has.
//!
//! The sensors ([`Sensors`]): what the controller measures is the state
//! `delay_steps` steps ago (the initial state until then) plus Gaussian
//! noise of standard deviations `noise_q` (rad) and `noise_qd` (rad/s),
//! drawn from a ChaCha8 generator seeded with `seed`: the same seed, the same
//! run, bit for bit.
//!
//! With none of these set, the simulator steps the controller's model and
//! the controller measures the state itself: the lab's runs, bit for bit.

use nalgebra::{DVector, Matrix3, Vector3};
use rand_chacha::rand_core::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::model::{FrameId, Model};
use crate::spatial::Inertia;

/// ε of the friction's smoothing f·tanh(q̇/ε) (rad/s): below it friction
/// acts as a damping f/ε.
pub const FRICTION_SMOOTHING_VELOCITY: f64 = 1e-3;

/// The longest measurement delay (steps): 100 s at 1 kHz.
pub const MAX_DELAY_STEPS: u64 = 100_000;

/// One value for every joint, or one per joint (a preset's `1.5` or
/// `[1, 1, 1, 0.2, 0.2, 0.2]`, `--set NAME=1.5` or `NAME=1,1,1,0.2,0.2,0.2`).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum PerJoint {
    /// The same value on every joint.
    All(f64),
    /// One value per joint, joint 1 first.
    Each(Vec<f64>),
}

impl Default for PerJoint {
    fn default() -> Self {
        Self::All(0.0)
    }
}

impl<'de> Deserialize<'de> for PerJoint {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = PerJoint;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("one number, or a list of one number per joint")
            }
            fn visit_f64<E>(self, v: f64) -> std::result::Result<PerJoint, E> {
                Ok(PerJoint::All(v))
            }
            fn visit_i64<E>(self, v: i64) -> std::result::Result<PerJoint, E> {
                Ok(PerJoint::All(v as f64))
            }
            fn visit_u64<E>(self, v: u64) -> std::result::Result<PerJoint, E> {
                Ok(PerJoint::All(v as f64))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> std::result::Result<PerJoint, A::Error> {
                let mut out = Vec::new();
                while let Some(x) = seq.next_element::<f64>()? {
                    out.push(x);
                }
                Ok(PerJoint::Each(out))
            }
        }
        d.deserialize_any(V)
    }
}

impl PerJoint {
    /// From `--set` text: one number or one per joint (a list's length is
    /// checked against the model later).
    pub fn parse(name: &str, text: &str) -> Result<Self> {
        let v = crate::parse::parse_vector(name, text).map_err(|e| Error::Config(e.to_string()))?;
        Ok(if v.len() == 1 { Self::All(v[0]) } else { Self::Each(v) })
    }

    /// Whether every value is 0.
    pub fn is_zero(&self) -> bool {
        match self {
            Self::All(x) => *x == 0.0,
            Self::Each(v) => v.iter().all(|x| *x == 0.0),
        }
    }

    /// Checks the values (each finite and ≥ 0, a list not empty) and, with
    /// `nv`, a list's length; `name` and `unit` in the error.
    pub fn check(&self, name: &str, unit: &str, nv: Option<usize>) -> Result<()> {
        let bad = |x: f64| !(x.is_finite() && x >= 0.0);
        match self {
            Self::All(x) if bad(*x) => Err(Error::Config(format!("`{name}` = {x} must be finite and ≥ 0 ({unit})"))),
            Self::Each(v) if v.is_empty() => Err(Error::Config(format!("`{name}` is an empty list"))),
            Self::Each(v) if v.iter().any(|x| bad(*x)) => {
                Err(Error::Config(format!("`{name}` = {v:?}: each value must be finite and ≥ 0 ({unit})")))
            }
            Self::Each(v) => match nv {
                Some(n) if v.len() != n && v.len() != 1 => {
                    Err(Error::Config(format!("`{name}` has {} values, expected 1 or {n} (one per joint of the model)", v.len())))
                }
                _ => Ok(()),
            },
            Self::All(_) => Ok(()),
        }
    }

    /// The value of each of `nv` joints (checked first).
    pub fn resolve(&self, name: &str, unit: &str, nv: usize) -> Result<Vec<f64>> {
        self.check(name, unit, Some(nv))?;
        Ok(match self {
            Self::All(x) => vec![*x; nv],
            Self::Each(v) if v.len() == 1 => vec![v[0]; nv],
            Self::Each(v) => v.clone(),
        })
    }
}

impl std::fmt::Display for PerJoint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::All(x) => write!(f, "{x}"),
            Self::Each(v) => {
                let s: Vec<String> = v.iter().map(|x| x.to_string()).collect();
                f.write_str(&s.join(","))
            }
        }
    }
}

/// serde's reader of `delay_steps`: a whole number of steps ≥ 0 (an integral
/// float such as `2.0` is taken as 2), anything else refused by name.
pub(crate) fn whole_steps<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<u64, D::Error> {
    struct V;
    impl serde::de::Visitor<'_> for V {
        type Value = u64;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("`delay_steps`, a whole number of steps ≥ 0")
        }
        fn visit_u64<E>(self, v: u64) -> std::result::Result<u64, E> {
            Ok(v)
        }
        fn visit_i64<E: serde::de::Error>(self, v: i64) -> std::result::Result<u64, E> {
            u64::try_from(v).map_err(|_| E::custom(format!("`delay_steps` = {v} must be a whole number of steps ≥ 0")))
        }
        fn visit_f64<E: serde::de::Error>(self, v: f64) -> std::result::Result<u64, E> {
            whole_number(v).ok_or_else(|| E::custom(format!("`delay_steps` = {v} must be a whole number of steps ≥ 0")))
        }
    }
    d.deserialize_any(V)
}

/// `v` as a whole number ≥ 0, if it is one.
fn whole_number(v: f64) -> Option<u64> {
    (v.is_finite() && v >= 0.0 && v.fract() == 0.0 && v <= u64::MAX as f64).then_some(v as u64)
}

/// `--set delay_steps=TEXT`: a whole number of steps ≥ 0.
pub fn parse_delay_steps(text: &str) -> Result<u64> {
    let t = text.trim();
    t.parse::<u64>()
        .ok()
        .or_else(|| t.parse::<f64>().ok().and_then(whole_number))
        .ok_or_else(|| Error::Config(format!("`delay_steps` takes a whole number of steps ≥ 0, got `{t}`")))
}

/// `--set seed=TEXT`: a whole number ≥ 0.
pub fn parse_seed(text: &str) -> Result<u64> {
    let t = text.trim();
    t.parse::<u64>().map_err(|_| Error::Config(format!("`seed` takes a whole number ≥ 0, got `{t}`")))
}

/// The settings of a real arm's imperfections, as `--set`, a preset's
/// `sim:` keys and `sim_node`'s private parameters name them.
pub const IMPERFECTION_SETTINGS: &[&str] =
    &["payload", "payload_com", "joint_damping", "joint_friction", "armature", "noise_q", "noise_qd", "seed", "delay_steps"];

impl super::SimConfig {
    /// Applies one of [`IMPERFECTION_SETTINGS`] given as text (the values
    /// are checked by [`super::SimConfig::validate`], a list's length by
    /// the model); nothing changes on error.
    pub fn set_imperfection(&mut self, name: &str, value: &str) -> Result<()> {
        let nums = || crate::parse::parse_vector(name, value).map_err(|e| Error::Config(e.to_string()));
        let scalar = || -> Result<f64> {
            match nums()?.as_slice() {
                [x] => Ok(*x),
                v => Err(Error::Config(format!("`{name}` takes one number, got {}", v.len()))),
            }
        };
        match name {
            "payload" => self.payload = scalar()?,
            "payload_com" => match nums()?.as_slice() {
                [x, y, z] => self.payload_com = [*x, *y, *z],
                v => return Err(Error::Config(format!("`payload_com` takes 3 numbers (x, y, z), got {}", v.len()))),
            },
            "joint_damping" => self.joint_damping = PerJoint::parse(name, value)?,
            "joint_friction" => self.joint_friction = PerJoint::parse(name, value)?,
            "armature" => self.armature = PerJoint::parse(name, value)?,
            "noise_q" => self.noise_q = scalar()?,
            "noise_qd" => self.noise_qd = scalar()?,
            "seed" => self.seed = parse_seed(value)?,
            "delay_steps" => self.delay_steps = parse_delay_steps(value)?,
            _ => return Err(Error::Config(format!("unknown imperfection `{name}` (known: {})", IMPERFECTION_SETTINGS.join(" ")))),
        }
        Ok(())
    }
}

/// The imperfections a run had, resolved per joint (joint 1 first): the
/// `imperfections` object of `metrics.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Imperfections {
    /// Payload at the controlled frame (kg).
    pub payload: f64,
    /// Its centre of mass in the controlled frame (m).
    pub payload_com: [f64; 3],
    /// Viscous joint damping (N·m·s/rad).
    pub joint_damping: Vec<f64>,
    /// Coulomb joint friction (N·m).
    pub joint_friction: Vec<f64>,
    /// Rotor inertia on M's diagonal (kg·m²).
    pub armature: Vec<f64>,
    /// Standard deviation of the measured positions' noise (rad).
    pub noise_q: f64,
    /// Standard deviation of the measured velocities' noise (rad/s).
    pub noise_qd: f64,
    /// The noise generator's seed.
    pub seed: u64,
    /// The measurement delay (steps).
    pub delay_steps: u64,
    /// The same delay in seconds (steps · dt).
    pub delay: f64,
}

/// The model the simulator steps when the arm carries `mass` kg at `com`
/// (in frame `frame`): `model` with a point mass added to the inertia of the
/// body that carries the frame. A frame fixed to the world carries nothing.
pub fn payload_model(model: &Model, frame: FrameId, mass: f64, com: [f64; 3]) -> Result<Model> {
    let f = model.frames.get(frame).ok_or_else(|| Error::UnknownFrame { name: format!("#{frame}") })?;
    if !(mass.is_finite() && mass >= 0.0) || com.iter().any(|c| !c.is_finite()) {
        return Err(Error::Config(format!("`payload` = {mass} kg at {com:?} must be finite, the mass ≥ 0")));
    }
    let mut arm = model.clone();
    if f.parent == 0 || mass == 0.0 {
        return Ok(arm);
    }
    let at = f.placement.act_point(&Vector3::from(com));
    let j = f.parent;
    arm.inertias[j] = arm.inertias[j].add(&Inertia::new(mass, at, Matrix3::zeros()));
    arm.update_derived();
    Ok(arm)
}

/// The simulated arm's own model and joint imperfections, resolved for a
/// model.
#[derive(Debug, Clone)]
pub(crate) struct Arm {
    /// The model with the payload (None: the controller's model).
    pub model: Option<Model>,
    /// Damping, friction, armature.
    pub joints: JointTerms,
}

impl Arm {
    /// Resolves `config`'s arm imperfections for `model` (frame: where the
    /// payload is).
    pub fn new(model: &Model, frame: FrameId, config: &super::SimConfig) -> Result<Self> {
        let joints = JointTerms::new(model.nv, config)?;
        let with_payload =
            if config.payload != 0.0 { Some(payload_model(model, frame, config.payload, config.payload_com)?) } else { None };
        Ok(Self { model: with_payload, joints })
    }
}

/// The joints' damping, friction and armature, with the per-step buffers.
#[derive(Debug, Clone)]
pub(crate) struct JointTerms {
    damping: DVector<f64>,
    friction: DVector<f64>,
    armature: DVector<f64>,
    /// Damping or friction on some joint.
    dissipative: bool,
    /// Armature on some joint.
    inertial: bool,
    /// The diagonal added to M in a step: armature + dt·c.
    diag: DVector<f64>,
    /// c·q̇ of the step (N·m).
    dissipation: DVector<f64>,
}

impl JointTerms {
    pub(crate) fn new(n: usize, config: &super::SimConfig) -> Result<Self> {
        let damping = config.joint_damping.resolve("joint_damping", "N·m·s/rad", n)?;
        let friction = config.joint_friction.resolve("joint_friction", "N·m", n)?;
        let armature = config.armature.resolve("armature", "kg·m²", n)?;
        Ok(Self {
            dissipative: damping.iter().chain(&friction).any(|x| *x != 0.0),
            inertial: armature.iter().any(|x| *x != 0.0),
            damping: DVector::from_vec(damping),
            friction: DVector::from_vec(friction),
            armature: DVector::from_vec(armature),
            diag: DVector::zeros(n),
            dissipation: DVector::zeros(n),
        })
    }

    /// Whether the step needs ABA with a diagonal.
    pub fn has_diagonal(&self) -> bool {
        self.dissipative || self.inertial
    }

    /// For velocities `v` and step `dt`: the diagonal a + dt·c and the
    /// torque c·v, c = d + b(v) (see the module docs). Allocation-free.
    pub fn prepare(&mut self, v: &[f64], dt: f64) -> (&[f64], &[f64]) {
        for (i, &vi) in v.iter().enumerate() {
            let c = if self.dissipative { self.damping[i] + friction_damping(self.friction[i], vi) } else { 0.0 };
            self.diag[i] = self.armature[i] + dt * c;
            self.dissipation[i] = c * vi;
        }
        (self.diag.as_slice(), self.dissipation.as_slice())
    }
}

/// b(v) = f·tanh(v/ε)/v, the damping that gives the smoothed Coulomb
/// friction f·tanh(v/ε) at velocity v (f/ε at rest).
pub fn friction_damping(f: f64, v: f64) -> f64 {
    if f == 0.0 {
        return 0.0;
    }
    let x = v / FRICTION_SMOOTHING_VELOCITY;
    if x.abs() < 1e-6 {
        // tanh(x)/x = 1 − x²/3 + …
        f / FRICTION_SMOOTHING_VELOCITY * (1.0 - x * x / 3.0)
    } else {
        f * x.tanh() / v
    }
}

/// What the controller measures: the state `delay` steps ago plus noise.
#[derive(Debug, Clone)]
pub struct Sensors {
    noise_q: f64,
    noise_qd: f64,
    delay: usize,
    rng: ChaCha8Rng,
    /// The last `delay + 1` states, q then v, `n` each.
    ring_q: Vec<f64>,
    ring_v: Vec<f64>,
    /// The slot the next state goes into.
    head: usize,
    started: bool,
    n: usize,
    q: DVector<f64>,
    v: DVector<f64>,
}

impl Sensors {
    /// Sensors of `n` joints with `config`'s noise, seed and delay.
    pub fn new(n: usize, config: &super::SimConfig) -> Self {
        let delay = usize::try_from(config.delay_steps).unwrap_or(usize::MAX).min(MAX_DELAY_STEPS as usize);
        let slots = if config.delay_steps > 0 { delay + 1 } else { 0 };
        Self {
            noise_q: config.noise_q,
            noise_qd: config.noise_qd,
            delay,
            rng: ChaCha8Rng::seed_from_u64(config.seed),
            ring_q: vec![0.0; slots * n],
            ring_v: vec![0.0; slots * n],
            head: 0,
            started: false,
            n,
            q: DVector::zeros(n),
            v: DVector::zeros(n),
        }
    }

    /// Whether the controller measures the state itself (no delay, no
    /// noise).
    pub fn exact(&self) -> bool {
        self.delay == 0 && self.noise_q == 0.0 && self.noise_qd == 0.0
    }

    /// The measurement of the state (q, q̇) the arm is in now: records it,
    /// returns the delayed, noisy one. Called once per step, in order.
    /// Allocation-free.
    pub fn measure<'a>(&'a mut self, q: &'a [f64], v: &'a [f64]) -> (&'a [f64], &'a [f64]) {
        if self.exact() {
            return (q, v);
        }
        let n = self.n;
        if self.delay > 0 {
            let slots = self.delay + 1;
            if !self.started {
                // Before `delay` steps have passed, the initial state.
                for k in 0..slots {
                    self.ring_q[k * n..(k + 1) * n].copy_from_slice(q);
                    self.ring_v[k * n..(k + 1) * n].copy_from_slice(v);
                }
            }
            let h = self.head;
            self.ring_q[h * n..(h + 1) * n].copy_from_slice(q);
            self.ring_v[h * n..(h + 1) * n].copy_from_slice(v);
            // The oldest slot holds the state `delay` steps ago.
            let old = (h + 1) % slots;
            self.head = old;
            self.q.copy_from_slice(&self.ring_q[old * n..(old + 1) * n]);
            self.v.copy_from_slice(&self.ring_v[old * n..(old + 1) * n]);
        } else {
            self.q.copy_from_slice(q);
            self.v.copy_from_slice(v);
        }
        self.started = true;
        if self.noise_q != 0.0 {
            for x in self.q.iter_mut() {
                let e: f64 = StandardNormal.sample(&mut self.rng);
                *x += self.noise_q * e;
            }
        }
        if self.noise_qd != 0.0 {
            for x in self.v.iter_mut() {
                let e: f64 = StandardNormal.sample(&mut self.rng);
                *x += self.noise_qd * e;
            }
        }
        (self.q.as_slice(), self.v.as_slice())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::SimConfig;

    #[test]
    fn a_delayed_sensor_gives_the_state_k_steps_ago_and_the_initial_one_before() {
        let cfg = SimConfig { delay_steps: 3, ..SimConfig::default() };
        let mut s = Sensors::new(2, &cfg);
        let mut seen = Vec::new();
        for k in 0..8 {
            let x = k as f64;
            let (q, v) = ([x, -x], [10.0 * x, 0.0]);
            let (mq, mv) = s.measure(&q, &v);
            seen.push((mq.to_vec(), mv.to_vec()));
        }
        for (k, (q, v)) in seen.iter().enumerate() {
            let x = k.saturating_sub(3) as f64;
            assert_eq!((q.as_slice(), v.as_slice()), (&[x, -x][..], &[10.0 * x, 0.0][..]), "step {k}");
        }
    }

    #[test]
    fn the_noise_has_its_standard_deviation_and_the_seed_decides_it() {
        let cfg = SimConfig { noise_q: 0.01, noise_qd: 0.5, seed: 7, ..SimConfig::default() };
        let (mut a, mut b) = (Sensors::new(3, &cfg), Sensors::new(3, &cfg));
        let mut c = Sensors::new(3, &SimConfig { seed: 8, ..cfg.clone() });
        let (mut sq, mut sv, mut differs) = (0.0, 0.0, false);
        let n = 20_000;
        let (q, v) = ([1.0, 2.0, 3.0], [0.0; 3]);
        for _ in 0..n {
            let (qa, va) = a.measure(&q, &v);
            let (qa, va) = (qa.to_vec(), va.to_vec());
            let (qb, vb) = b.measure(&q, &v);
            assert_eq!((qa.as_slice(), va.as_slice()), (qb, vb), "the same seed, the same noise");
            differs |= c.measure(&q, &v).0 != qa.as_slice();
            sq += (qa[1] - 2.0).powi(2);
            sv += va[2].powi(2);
        }
        assert!(differs, "another seed, other noise");
        // Sample standard deviations of 20000 draws: within 2 % (≈ 4 σ).
        let (std_q, std_v) = ((sq / n as f64).sqrt(), (sv / n as f64).sqrt());
        assert!((std_q / 0.01 - 1.0).abs() < 0.02 && (std_v / 0.5 - 1.0).abs() < 0.02, "{std_q} {std_v}");
    }

    #[test]
    fn exact_sensors_hand_the_state_through() {
        let mut s = Sensors::new(2, &SimConfig::default());
        assert!(s.exact());
        let (q, v) = ([0.1, -0.0], [f64::MIN_POSITIVE, 3.0]);
        let (mq, mv) = s.measure(&q, &v);
        assert!(std::ptr::eq(mq, &q[..]) && std::ptr::eq(mv, &v[..]));
    }

    #[test]
    fn per_joint_values_resolve_and_bad_ones_are_refused_by_name() {
        assert_eq!(PerJoint::All(2.0).resolve("joint_damping", "N·m·s/rad", 3).unwrap(), vec![2.0; 3]);
        assert_eq!(PerJoint::parse("armature", "1,2,3").unwrap(), PerJoint::Each(vec![1.0, 2.0, 3.0]));
        assert_eq!(PerJoint::parse("armature", "0.5").unwrap(), PerJoint::All(0.5));
        let e = PerJoint::Each(vec![1.0, 2.0]).resolve("joint_friction", "N·m", 6).unwrap_err().to_string();
        assert!(e.contains("`joint_friction` has 2 values, expected 1 or 6"), "{e}");
        let e = PerJoint::All(-1.0).check("joint_damping", "N·m·s/rad", None).unwrap_err().to_string();
        assert!(e.contains("`joint_damping` = -1 must be finite and ≥ 0"), "{e}");
        let e = PerJoint::Each(vec![1.0, f64::NAN]).check("armature", "kg·m²", None).unwrap_err().to_string();
        assert!(e.contains("`armature`"), "{e}");
        assert!(PerJoint::parse("armature", "1,x").is_err());
    }

    #[test]
    fn a_delay_is_a_whole_number_of_steps() {
        assert_eq!(parse_delay_steps("5").unwrap(), 5);
        assert_eq!(parse_delay_steps("2.0").unwrap(), 2);
        for bad in ["1.5", "-1", "nan", "inf", "two", ""] {
            let e = parse_delay_steps(bad).unwrap_err().to_string();
            assert!(e.contains("`delay_steps` takes a whole number of steps"), "{bad}: {e}");
        }
    }

    #[test]
    fn friction_as_damping_is_the_smoothed_coulomb_law() {
        let eps = FRICTION_SMOOTHING_VELOCITY;
        for v in [-0.3, -eps, -1e-9, 0.0, 1e-12, 0.5 * eps, 2.0 * eps, 1.0] {
            let expected = if v == 0.0 { 0.0 } else { 3.0 * (v / eps).tanh() };
            assert!((friction_damping(3.0, v) * v - expected).abs() < 1e-12, "v = {v}");
        }
        assert_eq!(friction_damping(3.0, 0.0), 3.0 / eps);
        assert_eq!(friction_damping(0.0, 0.2), 0.0);
    }
}
