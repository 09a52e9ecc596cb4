//! Generalized gravity g(q): the torques that hold the robot still,
//! RNEA with q̇ = q̈ = 0 (only the linear part of the body accelerations,
//! −g seen from each body, is non-zero). Writes `data.liMi`, `data.oMi`,
//! `data.jsc`, `data.a_gf`, `data.f` and `data.g`.

use nalgebra::Vector3;

use super::kinematics::{act_force, fk_step, with_joint, JointOps};
use crate::error::Result;
use crate::model::{Data, Model};
use crate::spatial::{cross, Force, Motion};

/// g(q) into `data.g`.
pub fn generalized_gravity(model: &Model, data: &mut Data, q: &[f64]) -> Result<()> {
    model.check_vector("q", q)?;
    data.a_gf[0] = Motion::new(-model.gravity, Vector3::zeros());
    for i in 1..model.njoints {
        fk_step(model, data, i, q[i - 1]);
        let p = model.parents[i];
        with_joint!(model, data, i, |j| {
            // A pure translation of −g: the angular part stays zero.
            let ag = j.rot_t(&data.a_gf[p].v);
            let Y = &model.body[i];
            data.f[i] = Force { f: ag * Y.m, n: cross(&Y.h, &ag) };
            data.a_gf[i] = Motion::new(ag, Vector3::zeros());
        });
    }
    for i in (1..model.njoints).rev() {
        let p = model.parents[i];
        let t = data.liMi[i].translation;
        with_joint!(model, data, i, |j| {
            let fi = data.f[i];
            data.g[i - 1] = j.project(&fi);
            if p > 0 {
                data.f[p] += act_force(&j, &t, &fi);
            }
        });
    }
    Ok(())
}
