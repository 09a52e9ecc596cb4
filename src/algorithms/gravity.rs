//! Generalized gravity g(q): the torques that hold the robot still,
//! RNEA with q̇ = q̈ = 0. Writes `data.liMi`, `data.oMi`, `data.a_gf`,
//! `data.f` and `data.g`.

use nalgebra::Vector3;

use crate::error::Result;
use crate::model::{Data, Model};
use crate::spatial::Motion;

/// g(q) into `data.g`.
pub fn generalized_gravity(model: &Model, data: &mut Data, q: &[f64]) -> Result<()> {
    model.check_vector("q", q)?;
    data.a_gf[0] = Motion::new(-model.gravity, Vector3::zeros());
    for i in 1..model.njoints {
        let liMi = model.joints[i].placement(&model.jointPlacements[i], q[i - 1]);
        let p = model.parents[i];
        data.oMi[i] = if p == 0 { liMi } else { data.oMi[p].compose(&liMi) };
        // Only the linear part is non-zero: a pure translation of −g.
        let ai = Motion::new(liMi.rotation.tr_mul(&data.a_gf[p].v), Vector3::zeros());
        data.f[i] = model.inertias[i].mul_motion(&ai);
        data.a_gf[i] = ai;
        data.liMi[i] = liMi;
    }
    for i in (1..model.njoints).rev() {
        data.g[i - 1] = model.joints[i].project(&data.f[i]);
        let p = model.parents[i];
        if p > 0 {
            let fp = data.liMi[i].act_force(&data.f[i]);
            data.f[p] += fp;
        }
    }
    Ok(())
}
