//! Recursive Newton–Euler: inverse dynamics τ = M(q)q̈ + C(q, q̇)q̇ + g(q)
//! (Featherstone 2008, §5.3, in body coordinates).
//!
//! Gravity enters as a fictitious base acceleration −g (`data.a_gf`).
//! Joint-to-parent transforms use the joints' fast paths (rotations about
//! coordinate axes mix two components), body inertias are taken about the
//! joint origin ([`OriginInertia`](crate::spatial::OriginInertia)), and the
//! joint motion S·q̇ is a single component.
//! Writes `data.jsc`, `data.v`, `data.a_gf`, `data.f` and the result
//! (`data.tau` or `data.nle`). Placements are left to
//! [`forward_kinematics`](super::forward_kinematics): `data.oMi` is not
//! written (nor is it by Pinocchio's `rnea` and `nonLinearEffects`), and
//! `data.liMi` only in part (the translations, and the rotations of joints
//! without a revolute fast path; the others go through `data.jsc`).

use super::joint_ops::{act_force, inv_motion, with_joint, JointOps};
use super::kinematics::{fk_with_joint, Joints, Kin, FK_LOCAL};
use crate::error::Result;
use crate::model::{Data, Model};
use crate::spatial::Motion;

/// Forward pass: velocities, accelerations with gravity and body forces.
/// `a = None` means q̈ = 0.
#[inline(always)]
fn forward_pass(model: &Model, data: &mut Data, q: &[f64], v: &[f64], a: Option<&[f64]>) {
    let n = model.njoints;
    let Data { oMi, liMi, jsc, v: vs, a_gf, f: fs, .. } = data;
    let mut k = Kin::new(oMi, liMi, jsc, n);
    let (vs, a_gf, fs) = (&mut vs[..n], &mut a_gf[..n], &mut fs[..n]);
    let (parents, body) = (&model.parents[..n], &model.body[..n]);
    let (q, v) = (&q[..n - 1], &v[..n - 1]);
    vs[0] = Motion::zero();
    a_gf[0] = Motion::new(-model.gravity, nalgebra::Vector3::zeros());
    for i in 1..n {
        let p = parents[i];
        let qd = v[i - 1];
        let qdd = match a {
            Some(a) => a[i - 1],
            None => 0.0,
        };
        fk_with_joint!(model, k, i, q[i - 1], FK_LOCAL, |j| {
            let t = k.liMi[i].translation;
            let mut vi = inv_motion(&j, &t, &vs[p]);
            j.add_motion(&mut vi, qd);
            let mut ai = inv_motion(&j, &t, &a_gf[p]) + j.cross_motion(&vi, qd);
            if a.is_some() {
                j.add_motion(&mut ai, qdd);
            }
            let Y = &body[i];
            fs[i] = Y.rnea_force(&ai, &vi);
            vs[i] = vi;
            a_gf[i] = ai;
        });
    }
}

/// Backward pass: joint torques into `nle` or `tau`, forces accumulated to
/// parents.
#[inline(always)]
fn backward_pass(model: &Model, data: &mut Data, nle: bool) {
    let n = model.njoints;
    let Data { liMi, jsc, f: fs, nle: h, tau, .. } = data;
    let (liMi, jsc, fs) = (&liMi[..n], &jsc[..n], &mut fs[..n]);
    let out = if nle { h.as_mut_slice() } else { tau.as_mut_slice() };
    let out = &mut out[..n - 1];
    let parents = &model.parents[..n];
    let k = Joints { liMi, jsc };
    for i in (1..n).rev() {
        let p = parents[i];
        let t = liMi[i].translation;
        with_joint!(model, k, i, |j| {
            let fi = fs[i];
            out[i - 1] = j.project(&fi);
            if p > 0 {
                fs[p] += act_force(&j, &t, &fi);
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
