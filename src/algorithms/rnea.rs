//! Recursive Newton–Euler: inverse dynamics τ = M(q)q̈ + C(q, q̇)q̇ + g(q)
//! (Featherstone 2008, §5.3, in body coordinates).
//!
//! Gravity enters as a fictitious base acceleration −g (`data.a_gf`).
//! Writes `data.liMi`, `data.oMi`, `data.v`, `data.a_gf`, `data.f` and the
//! result (`data.tau` or `data.nle`).

use crate::error::Result;
use crate::model::{Data, Model};
use crate::spatial::Motion;

/// Forward pass: velocities, accelerations with gravity and body forces.
/// `a = None` means q̈ = 0.
fn forward_pass(model: &Model, data: &mut Data, q: &[f64], v: &[f64], a: Option<&[f64]>) {
    data.v[0] = Motion::zero();
    data.a_gf[0] = Motion::new(-model.gravity, nalgebra::Vector3::zeros());
    for i in 1..model.njoints {
        let jm = &model.joints[i];
        let liMi = jm.placement(&model.jointPlacements[i], q[i - 1]);
        let p = model.parents[i];
        data.oMi[i] = if p == 0 { liMi } else { data.oMi[p].compose(&liMi) };
        let vj = jm.motion(v[i - 1]);
        let vi = liMi.act_inv_motion(&data.v[p]) + vj;
        let mut ai = liMi.act_inv_motion(&data.a_gf[p]) + vi.cross(&vj);
        if let Some(a) = a {
            ai += jm.motion(a[i - 1]);
        }
        let I = &model.inertias[i];
        data.f[i] = I.mul_motion(&ai) + I.vxiv(&vi);
        data.v[i] = vi;
        data.a_gf[i] = ai;
        data.liMi[i] = liMi;
    }
}

/// Backward pass: joint torques into `out`, forces accumulated to parents.
fn backward_pass(model: &Model, data: &mut Data, nle: bool) {
    for i in (1..model.njoints).rev() {
        let t = model.joints[i].project(&data.f[i]);
        if nle {
            data.nle[i - 1] = t;
        } else {
            data.tau[i - 1] = t;
        }
        let p = model.parents[i];
        if p > 0 {
            let fp = data.liMi[i].act_force(&data.f[i]);
            data.f[p] += fp;
        }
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
