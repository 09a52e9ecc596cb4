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
use super::joint_ops::{act_force, inv_motion, with_joint, JointOps};
use super::kinematics::{fk_with_joint, Joints, Kin, FK_ALL};
use crate::error::Result;
use crate::model::{Data, Model};
use crate::spatial::{cross, Force, Motion};

/// All terms for (q, v).
pub fn compute_all_terms(model: &Model, data: &mut Data, q: &[f64], v: &[f64]) -> Result<()> {
    model.check_vector("q", q)?;
    model.check_vector("v", v)?;
    let g0 = Motion::new(-model.gravity, Vector3::zeros());
    let n = model.njoints;
    {
        let Data { oMi, liMi, jsc, v: vs, a, a_gf, f: fs, f_g, nle, g, .. } = &mut *data;
        let mut k = Kin::new(oMi, liMi, jsc, n);
        let (vs, a, a_gf, fs, f_g) = (&mut vs[..n], &mut a[..n], &mut a_gf[..n], &mut fs[..n], &mut f_g[..n]);
        let (nle, g) = (&mut nle.as_mut_slice()[..n - 1], &mut g.as_mut_slice()[..n - 1]);
        let (parents, body, q, v) = (&model.parents[..n], &model.body[..n], &q[..n - 1], &v[..n - 1]);
        vs[0] = Motion::zero();
        a[0] = Motion::zero();
        a_gf[0] = g0;
        for i in 1..n {
            let p = parents[i];
            let qd = v[i - 1];
            fk_with_joint!(model, k, i, q[i - 1], FK_ALL, |j| {
                let t = k.liMi[i].translation;
                let mut vi = inv_motion(&j, &t, &vs[p]);
                j.add_motion(&mut vi, qd);
                let ai = inv_motion(&j, &t, &a[p]) + j.cross_motion(&vi, qd);
                // Gravity alone, as a pure translation of −g.
                let ag = j.rot_t(&a_gf[p].v);
                let Y = &body[i];
                let fg = Force { f: ag * Y.m, n: cross(&Y.h, &ag) };
                fs[i] = Y.mul_motion(&ai) + fg + vi.cross_force(&Y.mul_motion(&vi));
                f_g[i] = fg;
                a_gf[i] = Motion::new(ag, Vector3::zeros());
                a[i] = ai;
                vs[i] = vi;
            });
        }
        let k = Joints { liMi: k.liMi, jsc: k.jsc };
        for i in (1..n).rev() {
            let p = parents[i];
            let t = k.liMi[i].translation;
            with_joint!(model, k, i, |j| {
                let (fi, gi) = (fs[i], f_g[i]);
                nle[i - 1] = j.project(&fi);
                g[i - 1] = j.project(&gi);
                if p > 0 {
                    fs[p] += act_force(&j, &t, &fi);
                    f_g[p] += act_force(&j, &t, &gi);
                }
            });
        }
    }
    fill_world_subspaces(model, data);
    crba_from_placements(model, data);
    fill_joint_jacobians(model, data);
    Ok(())
}
