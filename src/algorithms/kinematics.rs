//! Forward kinematics: joint placements, and optionally body velocities and
//! accelerations.
//!
//! Writes `data.liMi`, `data.oMi` (and `data.v`, `data.a`). Velocities and
//! accelerations are spatial, in each body's joint frame, without gravity.
//! Operational frames are not updated: call
//! [`update_frame_placements`](super::update_frame_placements) or
//! [`frame_placement`](super::frame_placement).

use crate::error::Result;
use crate::model::{Data, Model};
use crate::spatial::Motion;

/// Placements of every joint for configuration `q`.
pub fn forward_kinematics(model: &Model, data: &mut Data, q: &[f64]) -> Result<()> {
    model.check_vector("q", q)?;
    for i in 1..model.njoints {
        let liMi = model.joints[i].placement(&model.jointPlacements[i], q[i - 1]);
        let p = model.parents[i];
        data.oMi[i] = if p == 0 { liMi } else { data.oMi[p].compose(&liMi) };
        data.liMi[i] = liMi;
    }
    Ok(())
}

/// Placements and spatial velocities (`data.v`) for `q`, `v`.
pub fn forward_kinematics_vel(model: &Model, data: &mut Data, q: &[f64], v: &[f64]) -> Result<()> {
    model.check_vector("q", q)?;
    model.check_vector("v", v)?;
    data.v[0] = Motion::zero();
    for i in 1..model.njoints {
        let liMi = model.joints[i].placement(&model.jointPlacements[i], q[i - 1]);
        let p = model.parents[i];
        data.oMi[i] = if p == 0 { liMi } else { data.oMi[p].compose(&liMi) };
        data.v[i] = liMi.act_inv_motion(&data.v[p]) + model.joints[i].motion(v[i - 1]);
        data.liMi[i] = liMi;
    }
    Ok(())
}

/// Placements, spatial velocities (`data.v`) and spatial accelerations
/// without gravity (`data.a`) for `q`, `v`, `a`.
pub fn forward_kinematics_acc(model: &Model, data: &mut Data, q: &[f64], v: &[f64], a: &[f64]) -> Result<()> {
    model.check_vector("q", q)?;
    model.check_vector("v", v)?;
    model.check_vector("a", a)?;
    data.v[0] = Motion::zero();
    data.a[0] = Motion::zero();
    for i in 1..model.njoints {
        let jm = &model.joints[i];
        let liMi = jm.placement(&model.jointPlacements[i], q[i - 1]);
        let p = model.parents[i];
        data.oMi[i] = if p == 0 { liMi } else { data.oMi[p].compose(&liMi) };
        let vj = jm.motion(v[i - 1]);
        let vi = liMi.act_inv_motion(&data.v[p]) + vj;
        data.a[i] = liMi.act_inv_motion(&data.a[p]) + jm.motion(a[i - 1]) + vi.cross(&vj);
        data.v[i] = vi;
        data.liMi[i] = liMi;
    }
    Ok(())
}
