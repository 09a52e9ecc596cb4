//! Recursive Newton–Euler: inverse dynamics τ = M(q)q̈ + C(q, q̇)q̇ + g(q)
//! (Featherstone 2008, §5.3, in body coordinates).
//!
//! Gravity enters as a fictitious base acceleration −g (`data.a_gf`).
//! Joint-to-parent transforms use the joints' fast paths (rotations about
//! coordinate axes mix two components), body inertias are taken about the
//! joint origin ([`OriginInertia`](crate::spatial::OriginInertia)), and the
//! joint motion S·q̇ is a single component.
//! Writes `data.liMi`, `data.oMi`, `data.jsc`, `data.v`, `data.a_gf`,
//! `data.f` and the result (`data.tau` or `data.nle`).

use super::kinematics::{act_force, fk_step, inv_motion, with_joint, JointOps};
use crate::error::Result;
use crate::model::{Data, Model};
use crate::spatial::Motion;

/// Forward pass: velocities, accelerations with gravity and body forces.
/// `a = None` means q̈ = 0.
#[inline(always)]
fn forward_pass(model: &Model, data: &mut Data, q: &[f64], v: &[f64], a: Option<&[f64]>) {
    data.v[0] = Motion::zero();
    data.a_gf[0] = Motion::new(-model.gravity, nalgebra::Vector3::zeros());
    for i in 1..model.njoints {
        fk_step(model, data, i, q[i - 1]);
        let p = model.parents[i];
        let qd = v[i - 1];
        let qdd = match a {
            Some(a) => a[i - 1],
            None => 0.0,
        };
        let t = data.liMi[i].translation;
        with_joint!(model, data, i, |j| {
            let mut vi = inv_motion(&j, &t, &data.v[p]);
            j.add_motion(&mut vi, qd);
            let mut ai = inv_motion(&j, &t, &data.a_gf[p]) + j.cross_motion(&vi, qd);
            if a.is_some() {
                j.add_motion(&mut ai, qdd);
            }
            let Y = &model.body[i];
            data.f[i] = Y.mul_motion(&ai) + vi.cross_force(&Y.mul_motion(&vi));
            data.v[i] = vi;
            data.a_gf[i] = ai;
        });
    }
}

/// Backward pass: joint torques into `nle` or `tau`, forces accumulated to
/// parents.
#[inline(always)]
fn backward_pass(model: &Model, data: &mut Data, nle: bool) {
    for i in (1..model.njoints).rev() {
        let p = model.parents[i];
        let t = data.liMi[i].translation;
        with_joint!(model, data, i, |j| {
            let fi = data.f[i];
            let tq = j.project(&fi);
            if nle {
                data.nle[i - 1] = tq;
            } else {
                data.tau[i - 1] = tq;
            }
            if p > 0 {
                data.f[p] += act_force(&j, &t, &fi);
            }
        });
    }
}

/// Inverse dynamics: the torques τ(q, q̇, q̈) into `data.tau`.
pub fn rnea(model: &Model, data: &mut Data, q: &[f64], v: &[f64], a: &[f64]) -> Result<()> {
    model.check_vector("q", q)?;
    model.check_vector("v", v)?;
    model.check_vector("a", a)?;
    forward_pass(model, data, q, v, Some(a));
    backward_pass(model, data, false);
    Ok(())
}

/// Nonlinear effects h(q, q̇) = C(q, q̇)q̇ + g(q) into `data.nle`
/// (RNEA with q̈ = 0).
pub fn nonlinear_effects(model: &Model, data: &mut Data, q: &[f64], v: &[f64]) -> Result<()> {
    model.check_vector("q", q)?;
    model.check_vector("v", v)?;
    forward_pass(model, data, q, v, None);
    backward_pass(model, data, true);
    Ok(())
}
