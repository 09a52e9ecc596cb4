//! Composite Rigid Body Algorithm: the joint-space mass matrix M(q)
//! (Featherstone 2008, §6.2). Writes `data.liMi`, `data.oMi`, `data.Ycrb`
//! and `data.M` (both triangles: M is symmetric).

use super::forward_kinematics;
use crate::error::Result;
use crate::model::{Data, Model};

/// M(q) into `data.M`.
pub fn crba(model: &Model, data: &mut Data, q: &[f64]) -> Result<()> {
    forward_kinematics(model, data, q)?;
    crba_from_placements(model, data);
    Ok(())
}

/// CRBA backward pass, given `data.liMi` for the current q.
pub(crate) fn crba_from_placements(model: &Model, data: &mut Data) {
    for i in 1..model.njoints {
        data.Ycrb[i] = model.inertias[i];
    }
    for i in (1..model.njoints).rev() {
        let jm = &model.joints[i];
        let mut F = data.Ycrb[i].mul_motion(&jm.motion_subspace());
        let ci = i - 1;
        data.M[(ci, ci)] = jm.project(&F);
        let mut j = i;
        while model.parents[j] > 0 {
            F = data.liMi[j].act_force(&F);
            j = model.parents[j];
            let mji = model.joints[j].project(&F);
            data.M[(j - 1, ci)] = mji;
            data.M[(ci, j - 1)] = mji;
        }
        let p = model.parents[i];
        if p > 0 {
            let y = data.Ycrb[i].transformed(&data.liMi[i]);
            data.Ycrb[p] = data.Ycrb[p].add(&y);
        }
    }
}
