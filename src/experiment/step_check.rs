//! Gains checked against the integration step before a run.
//!
//! The simulator's step (the lab's, [`crate::sim`]) computes the torque
//! from the state at the start of the step and integrates
//!
//! ```text
//! v' = v + a dt,   q' = q + v' dt + ½ a dt²,   a = M⁻¹ τ(q, v)
//! ```
//!
//! For one degree of freedom of inertia m under a PD, m ẍ = −k x − d ẋ,
//! write α = k dt²/m, β = d dt/m and w = v dt. One step is the linear map
//!
//! ```text
//! [x']   [1 − 3α/2   1 − 3β/2] [x]
//! [w'] = [  −α        1 − β  ] [w]
//! ```
//!
//! with trace T = 2 − 3α/2 − β and determinant D = 1 − β − α/2. Both
//! eigenvalues lie inside the unit circle (Jury) iff 1 − T + D = α > 0,
//! 1 + T + D = 4 − 2α − 2β > 0 and |D| < 1; for gains ≥ 0 this is
//!
//! ```text
//! k dt² + d dt < 2 m          (the step condition)
//! ```
//!
//! (with k = 0 the position is only marginally held, and the condition on d
//! is the same). So the largest stable damping is d = (2m − k dt²)/dt and
//! the largest stable stiffness k = (2m − d dt)/dt². A damping gain that is
//! harmless in continuous time (d > 0 always damps) makes the discrete step
//! blow up once it exceeds 2m/dt: the velocity overshoots zero by more than
//! it had, and grows by the factor |1 − β| every step.
//!
//! Which m:
//!
//! * **joint space** (the postural Kq, Dq; the joint PD Kp, Kd of 1.3): the
//!   inertia the joint's own torque meets while the other joints are free,
//!   m_i = 1 / (M⁻¹(q₀))_ii. For a gain on one joint alone this is exact:
//!   M q̈ = e_i τ_i gives q̈_i = (M⁻¹)_ii τ_i.
//! * **task space**, Cartesian and orientation PD laws (1.4–1.7, 3.1–3.5,
//!   F = K e + D ė through Jᵀ): the reflected inertia of the axis,
//!   m_j = 1 / (J M⁻¹ Jᵀ)_jj = 1 / (Λ⁻¹)_jj, exact for one axis alone
//!   (ë_j = (Λ⁻¹)_jj F_j), finite even where Λ itself is singular.
//! * **task space**, inverse-dynamics laws (2.1, 2.2, 3.6, W = Λ(K e + D ė)
//!   + ...): Λ cancels and the error obeys ë = −K e − D ė, so m = 1.
//!
//! With gains on several joints or axes at once the coupled condition is
//! the spectral radius of the whole step map, which can only be stricter;
//! the per-joint and per-axis condition here is the necessary one, and the
//! one that names the culprit. The control loop of the nodes runs at the
//! same dt (1 kHz by default), so what holds here holds there.

use std::fmt;

use nalgebra::Matrix6xX;

use super::config::ExperimentConfig;
use crate::algorithms::{compute_all_terms, frame_jacobian, ReferenceFrame};
use crate::control::{ControllerKind, Gains};
use crate::error::{Error, Result};
use crate::model::{Data, Model};

/// Where a gain acts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GainSpace {
    /// On a joint (postural or joint PD gains).
    Joint,
    /// On an axis of the controlled frame (Cartesian or orientation gains).
    Task,
}

/// A gain beyond what the step holds.
#[derive(Debug, Clone, PartialEq)]
pub struct GainWarning {
    /// The setting's name (`dq`, `kq`, `kp`, `kd`, `kx`, `dx`, `ko`, `do`).
    pub gain: &'static str,
    /// Joint or task space.
    pub space: GainSpace,
    /// The joint's name, or the axis (`x`, `y`, `z`, `rx`, `ry`, `rz`).
    pub target: String,
    /// The gain as set.
    pub value: f64,
    /// The largest value the step holds, the other gain of the pair as set.
    pub max_stable: f64,
    /// The inertia m of the condition (kg·m², kg, or 1 for the
    /// inverse-dynamics laws).
    pub inertia: f64,
    /// The step (s).
    pub dt: f64,
}

impl fmt::Display for GainWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let on = match self.space {
            GainSpace::Joint => format!("joint `{}`", self.target),
            GainSpace::Task => format!("task axis {}", self.target),
        };
        write!(
            f,
            "gain `{}` = {} on {on} is beyond what the step holds at dt = {} s: largest stable value {:.4} (inertia {:.4e}; stable iff k·dt² + d·dt < 2·inertia)",
            self.gain,
            self.value,
            self.dt,
            self.max_stable,
            self.inertia
        )
    }
}

/// Whether a stiffness k and damping d on inertia m are held by the step
/// dt: k dt² + d dt < 2m (the module's derivation).
///
/// ```
/// use task_space_control::experiment::step_check::{largest_stable, step_is_stable};
/// // A wrist of 1e-4 kg·m² at 1 ms holds a damping up to 0.2 N·m·s/rad:
/// // the lab's Dq = 10 is fifty times too much, Dq = 0.1 is fine.
/// assert!(!step_is_stable(1e-4, 0.0, 10.0, 1e-3));
/// assert!(step_is_stable(1e-4, 1.0, 0.1, 1e-3));
/// let (d_max, k_max) = largest_stable(1e-4, 0.0, 0.0, 1e-3);
/// assert!((d_max - 0.2).abs() < 1e-12 && (k_max - 200.0).abs() < 1e-9);
/// ```
pub fn step_is_stable(m: f64, k: f64, d: f64, dt: f64) -> bool {
    k * dt * dt + d * dt < 2.0 * m
}

/// The largest stable damping with stiffness k, and the largest stable
/// stiffness with damping d, on inertia m at step dt.
pub fn largest_stable(m: f64, k: f64, d: f64, dt: f64) -> (f64, f64) {
    ((2.0 * m - k * dt * dt) / dt, (2.0 * m - d * dt) / (dt * dt))
}

/// One (stiffness, damping) pair on one inertia: a warning per gain beyond
/// its bound.
fn check_pair(
    out: &mut Vec<GainWarning>,
    space: GainSpace,
    target: &str,
    m: f64,
    dt: f64,
    (kname, k): (&'static str, f64),
    (dname, d): (&'static str, f64),
) {
    if step_is_stable(m, k, d, dt) {
        return;
    }
    let (d_max, k_max) = largest_stable(m, k, d, dt);
    let w = |gain, value, max_stable| GainWarning { gain, space, target: target.to_string(), value, max_stable, inertia: m, dt };
    // Name the gain that is too large on its own; if neither is, both
    // together are, and each is named with its bound given the other.
    let (d_alone, k_alone) = (d * dt >= 2.0 * m, k * dt * dt >= 2.0 * m);
    if d_alone || !k_alone {
        out.push(w(dname, d, d_max));
    }
    if k_alone || !d_alone {
        out.push(w(kname, k, k_max));
    }
}

const AXES: [&str; 6] = ["x", "y", "z", "rx", "ry", "rz"];

/// The gains of `config` checked against its step dt at M(q₀) and Λ(q₀) of
/// `model` (see the module docs for the condition): one warning per gain,
/// joint or axis beyond it. The configuration must fit the model
/// ([`ExperimentConfig::check_model`]).
pub fn check_gains(model: &Model, config: &ExperimentConfig) -> Result<Vec<GainWarning>> {
    config.check_model(model)?;
    let n = model.nv;
    let dt = config.sim.dt;
    let mut data = Data::new(model);
    compute_all_terms(model, &mut data, &config.q0, &vec![0.0; n])?;
    let m_inv = data.M.clone().cholesky().ok_or_else(|| Error::Singular { what: "M(q0)".into() })?.inverse();
    let mut out = Vec::new();

    let kind = config.controller.kind;
    let g = &config.controller.gains;
    let joint_pair = match kind {
        ControllerKind::IkJointPd => Some((("kp", &g.kp), ("kd", &g.kd))),
        ControllerKind::CartesianPd | ControllerKind::Pd6d | ControllerKind::Pd6dQuaternion | ControllerKind::Id6d => None,
        _ => Some((("kq", &g.kq), ("dq", &g.dq))),
    };
    if let Some(((kname, k), (dname, d))) = joint_pair {
        let (k, d) = (Gains::joint(k, n), Gains::joint(d, n));
        for (i, name) in model.joint_names().iter().enumerate() {
            check_pair(&mut out, GainSpace::Joint, name, 1.0 / m_inv[(i, i)], dt, (kname, k[i]), (dname, d[i]));
        }
    }

    if kind == ControllerKind::IkJointPd {
        return Ok(out);
    }
    let frame = model.frame_id(&config.frame)?;
    let mut J = Matrix6xX::zeros(n);
    frame_jacobian(model, &data, frame, ReferenceFrame::LocalWorldAligned, &mut J)?;
    let a = &J * &m_inv * J.transpose();
    let inverse_dynamics = matches!(kind, ControllerKind::CartesianId | ControllerKind::CartesianIdSimplified | ControllerKind::Id6d);
    let axes = if kind.is_6d() { 6 } else { 3 };
    for (j, axis) in AXES.iter().enumerate().take(axes) {
        let m = if inverse_dynamics { 1.0 } else { 1.0 / a[(j, j)] };
        let (k, d) = if j < 3 { (("kx", g.kx[j]), ("dx", g.dx[j])) } else { (("ko", g.ko[j - 3]), ("do", g.do_[j - 3])) };
        check_pair(&mut out, GainSpace::Task, axis, m, dt, k, d);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The scalar loop m ẍ = −k x − d ẋ stepped exactly as the simulator
    /// steps it, from x = 1, v dt = 1; returns |v dt| after `steps`, plus
    /// |x| when k > 0 (with k = 0 any x is an equilibrium).
    fn scalar_run(m: f64, k: f64, d: f64, dt: f64, steps: usize) -> f64 {
        let (mut x, mut v) = (1.0_f64, 1.0 / dt);
        for _ in 0..steps {
            let a = (-k * x - d * v) / m;
            v += a * dt;
            x += v * dt + 0.5 * dt * dt * a;
        }
        (v * dt).abs() + if k > 0.0 { x.abs() } else { 0.0 }
    }

    #[test]
    fn the_step_condition_separates_decay_from_growth_in_the_scalar_loop() {
        let dt = 1e-3;
        for &(m, k) in &[(1e-4, 0.0), (1e-4, 1.0), (0.0066, 50.0), (2.0, 1e5)] {
            let (d_max, _) = largest_stable(m, k, 0.0, dt);
            assert!(scalar_run(m, k, 0.99 * d_max, dt, 20_000) < 1.0, "m {m} k {k}: below the bound decays");
            assert!(scalar_run(m, k, 1.01 * d_max, dt, 20_000) > 1e6, "m {m} k {k}: above the bound grows");
            let (_, k_max) = largest_stable(m, 0.0, 0.1 * d_max, dt);
            assert!(scalar_run(m, 0.99 * k_max, 0.1 * d_max, dt, 20_000) < 1.0);
            assert!(scalar_run(m, 1.01 * k_max, 0.1 * d_max, dt, 20_000) > 1e6);
        }
        assert!(step_is_stable(1.0, 1000.0, 300.0, 1e-3) && !step_is_stable(1e-4, 0.0, 10.0, 1e-3));
    }
}
