//! Everything a task-space inverse-dynamics controller needs each tick, in
//! one forward and one backward pass (like Pinocchio's `computeAllTerms`):
//! placements, body velocities, bias accelerations at q̈ = 0 (for J̇q̇), the
//! world joint Jacobian, M (CRBA), h = C(q, q̇)q̇ + g (RNEA at q̈ = 0) and g.
//!
//! Writes `data.liMi`, `data.oMi`, `data.v`, `data.a` (q̈ = 0, no gravity),
//! `data.a_gf`, `data.f`, `data.f_g`, `data.J`, `data.Ycrb`, `data.M`,
//! `data.nle`, `data.g`. Frame quantities then come from
//! [`frame_jacobian`](super::frame_jacobian),
//! [`frame_classical_acceleration`](super::frame_classical_acceleration) (J̇q̇)
//! and [`frame_velocity`](super::frame_velocity) without more passes.

use nalgebra::Vector3;

use super::crba::crba_from_placements;
use super::jacobian::fill_joint_jacobians;
use crate::error::Result;
use crate::model::{Data, Model};
use crate::spatial::Motion;

/// All terms for (q, v).
pub fn compute_all_terms(model: &Model, data: &mut Data, q: &[f64], v: &[f64]) -> Result<()> {
    model.check_vector("q", q)?;
    model.check_vector("v", v)?;
    let g0 = Motion::new(-model.gravity, Vector3::zeros());
    data.v[0] = Motion::zero();
    data.a[0] = Motion::zero();
    data.a_gf[0] = g0;
    for i in 1..model.njoints {
        let jm = &model.joints[i];
        let liMi = jm.placement(&model.jointPlacements[i], q[i - 1]);
        let p = model.parents[i];
        data.oMi[i] = if p == 0 { liMi } else { data.oMi[p].compose(&liMi) };
        let vj = jm.motion(v[i - 1]);
        let vi = liMi.act_inv_motion(&data.v[p]) + vj;
        let c = vi.cross(&vj);
        let ai = liMi.act_inv_motion(&data.a[p]) + c;
        // Gravity alone, as a pure translation of −g.
        let ag = Motion::new(liMi.rotation.tr_mul(&data.a_gf[p].v), Vector3::zeros());
        let I = &model.inertias[i];
        data.f[i] = I.mul_motion(&(ai + ag)) + I.vxiv(&vi);
        data.f_g[i] = I.mul_motion(&ag);
        data.a_gf[i] = ag;
        data.a[i] = ai;
        data.v[i] = vi;
        data.liMi[i] = liMi;
    }
    for i in (1..model.njoints).rev() {
        let jm = &model.joints[i];
        data.nle[i - 1] = jm.project(&data.f[i]);
        data.g[i - 1] = jm.project(&data.f_g[i]);
        let p = model.parents[i];
        if p > 0 {
            let fp = data.liMi[i].act_force(&data.f[i]);
            data.f[p] += fp;
            let gp = data.liMi[i].act_force(&data.f_g[i]);
            data.f_g[p] += gp;
        }
    }
    crba_from_placements(model, data);
    fill_joint_jacobians(model, data);
    Ok(())
}
