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
use super::jacobian::{fill_joint_jacobians, fill_world_subspaces};
use crate::error::Result;
use crate::model::{Data, Model};
use super::kinematics::{act_force, fk_step, inv_motion, with_joint, JointOps};
use crate::spatial::{cross, Force, Motion};

/// All terms for (q, v).
pub fn compute_all_terms(model: &Model, data: &mut Data, q: &[f64], v: &[f64]) -> Result<()> {
    model.check_vector("q", q)?;
    model.check_vector("v", v)?;
    let g0 = Motion::new(-model.gravity, Vector3::zeros());
    data.v[0] = Motion::zero();
    data.a[0] = Motion::zero();
    data.a_gf[0] = g0;
    for i in 1..model.njoints {
        fk_step(model, data, i, q[i - 1]);
        let p = model.parents[i];
        let qd = v[i - 1];
        let t = data.liMi[i].translation;
        with_joint!(model, data, i, |j| {
            let mut vi = inv_motion(&j, &t, &data.v[p]);
            j.add_motion(&mut vi, qd);
            let ai = inv_motion(&j, &t, &data.a[p]) + j.cross_motion(&vi, qd);
            // Gravity alone, as a pure translation of −g.
            let ag = j.rot_t(&data.a_gf[p].v);
            let Y = &model.body[i];
            let fg = Force { f: ag * Y.m, n: cross(&Y.h, &ag) };
            data.f[i] = Y.mul_motion(&ai) + fg + vi.cross_force(&Y.mul_motion(&vi));
            data.f_g[i] = fg;
            data.a_gf[i] = Motion::new(ag, Vector3::zeros());
            data.a[i] = ai;
            data.v[i] = vi;
        });
    }
    for i in (1..model.njoints).rev() {
        let p = model.parents[i];
        let t = data.liMi[i].translation;
        with_joint!(model, data, i, |j| {
            let (fi, gi) = (data.f[i], data.f_g[i]);
            data.nle[i - 1] = j.project(&fi);
            data.g[i - 1] = j.project(&gi);
            if p > 0 {
                data.f[p] += act_force(&j, &t, &fi);
                data.f_g[p] += act_force(&j, &t, &gi);
            }
        });
    }
    fill_world_subspaces(model, data);
    crba_from_placements(model, data);
    fill_joint_jacobians(model, data);
    Ok(())
}
