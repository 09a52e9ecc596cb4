//! Generalized gravity g(q): the torques that hold the robot still,
//! RNEA with q̇ = q̈ = 0 (only the linear part of the body accelerations,
//! −g seen from each body, is non-zero). Writes `data.jsc`, `data.a_gf`,
//! `data.f` and `data.g`; placements as in [`rnea`](super::rnea): not
//! `data.oMi` (nor does Pinocchio's `computeGeneralizedGravity`), `data.liMi`
//! only in part.

use nalgebra::Vector3;

use super::joint_ops::{act_force, with_joint, JointOps};
use super::kinematics::{fk_with_joint, Joints, Kin, FK_LOCAL};
use crate::error::Result;
use crate::model::{Data, Model};
use crate::spatial::{cross, Force, Motion};

/// g(q) into `data.g`.
pub fn generalized_gravity(model: &Model, data: &mut Data, q: &[f64]) -> Result<()> {
    model.check_vector("q", q)?;
    let n = model.njoints;
    let Data { oMi, liMi, jsc, a_gf, f: fs, g, .. } = data;
    let mut k = Kin::new(oMi, liMi, jsc, n);
    let (a_gf, fs, g) = (&mut a_gf[..n], &mut fs[..n], &mut g.as_mut_slice()[..n - 1]);
    let (parents, body, q) = (&model.parents[..n], &model.body[..n], &q[..n - 1]);
    a_gf[0] = Motion::new(-model.gravity, Vector3::zeros());
    for i in 1..n {
        let p = parents[i];
        fk_with_joint!(model, k, i, q[i - 1], FK_LOCAL, |j| {
            // A pure translation of −g: the angular part stays zero.
            let ag = j.rot_t(&a_gf[p].v);
            let Y = &body[i];
            fs[i] = Force { f: ag * Y.m, n: cross(&Y.h, &ag) };
            a_gf[i] = Motion::new(ag, Vector3::zeros());
        });
    }
    let k = Joints { liMi: k.liMi, jsc: k.jsc };
    for i in (1..n).rev() {
        let p = parents[i];
        let t = k.liMi[i].translation;
        with_joint!(model, k, i, |j| {
            let fi = fs[i];
            g[i - 1] = j.project(&fi);
            if p > 0 {
                fs[p] += act_force(&j, &t, &fi);
            }
        });
    }
    Ok(())
}
