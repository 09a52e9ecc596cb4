//! Jacobians: the world joint Jacobian `data.J`, and frame Jacobians.
//!
//! A frame Jacobian J (6×nv, rows [linear; angular]) maps joint velocities
//! to the frame's twist in the chosen [`ReferenceFrame`]:
//! `LocalWorldAligned` gives (ṗ, ω) of the frame origin in world axes
//! (Siciliano eq. 3.30 for revolute columns: [zⱼ × (p − pⱼ); zⱼ], prismatic:
//! [zⱼ; 0]); `Local` the same in the frame's own axes; `World` the spatial
//! velocity at the world origin. Columns of joints that do not support the
//! frame are zero.

use nalgebra::{Matrix6xX, Vector3};

use super::{forward_kinematics, ReferenceFrame};
use crate::error::{Error, Result};
use crate::model::{Data, FrameId, Model};
use crate::spatial::Motion;

/// World direction of joint j's axis: a column of `oMi[j].rotation` for a
/// coordinate axis.
#[inline(always)]
fn world_axis(model: &Model, data: &Data, j: usize) -> Vector3<f64> {
    let r = &data.oMi[j].rotation;
    match model.jconst[j].axis_k {
        k @ 0..=2 => r.column(k).into_owned(),
        _ => r * model.joints[j].axis.vector(),
    }
}

/// The world motion subspace of joint j (the spatial velocity, at the world
/// origin, of its unit motion).
#[inline(always)]
pub(crate) fn world_subspace(model: &Model, data: &Data, j: usize) -> Motion {
    let z = world_axis(model, data, j);
    if model.jconst[j].revolute {
        Motion::new(data.oMi[j].translation.cross(&z), z)
    } else {
        Motion::new(z, Vector3::zeros())
    }
}

/// Forward kinematics, then the world joint Jacobian into `data.J`
/// (column j: the spatial velocity, at the world origin, of joint j's unit
/// motion).
pub fn compute_joint_jacobians(model: &Model, data: &mut Data, q: &[f64]) -> Result<()> {
    forward_kinematics(model, data, q)?;
    fill_world_subspaces(model, data);
    fill_joint_jacobians(model, data);
    Ok(())
}

/// `data.oS` from `data.oMi`.
pub(crate) fn fill_world_subspaces(model: &Model, data: &mut Data) {
    for j in 1..model.njoints {
        data.oS[j] = world_subspace(model, data, j);
    }
}

/// `data.J` from `data.oS`.
pub(crate) fn fill_joint_jacobians(model: &Model, data: &mut Data) {
    let J = data.J.as_mut_slice();
    for j in 1..model.njoints {
        let s = &data.oS[j];
        J[6 * (j - 1)..6 * j].copy_from_slice(&[s.v.x, s.v.y, s.v.z, s.w.x, s.w.y, s.w.z]);
    }
}

/// The Jacobian of frame `frame` in `rf`, written into `J` (6×nv). Reads
/// `data.oMi` only, so [`forward_kinematics`] must have run for the current
/// q. Errors if `J` has the wrong number of columns.
pub fn frame_jacobian(
    model: &Model,
    data: &Data,
    frame: FrameId,
    rf: ReferenceFrame,
    J: &mut Matrix6xX<f64>,
) -> Result<()> {
    if J.ncols() != model.nv {
        return Err(Error::SizeMismatch { what: "Jacobian columns", got: J.ncols(), expected: model.nv });
    }
    let f = model.frames.get(frame).ok_or_else(|| Error::UnknownFrame { name: format!("#{frame}") })?;
    J.as_mut_slice().fill(0.0);
    let oMf_t = data.oMi[f.parent].act_point(&f.placement.translation);
    let oRf = data.oMi[f.parent].rotation * f.placement.rotation;
    for &j in &model.supports[f.parent] {
        let z = world_axis(model, data, j);
        let (mut lin, mut ang) = if model.jconst[j].revolute {
            (z.cross(&(oMf_t - data.oMi[j].translation)), z)
        } else {
            (z, Vector3::zeros())
        };
        match rf {
            ReferenceFrame::LocalWorldAligned => {}
            ReferenceFrame::Local => {
                lin = oRf.tr_mul(&lin);
                ang = oRf.tr_mul(&ang);
            }
            ReferenceFrame::World => {
                // Velocity of the point at the world origin.
                lin += oMf_t.cross(&ang);
            }
        }
        let mut col = J.column_mut(j - 1);
        col.fixed_rows_mut::<3>(0).copy_from(&lin);
        col.fixed_rows_mut::<3>(3).copy_from(&ang);
    }
    Ok(())
}

/// Forward kinematics for `q`, then the Jacobian of `frame` in `rf`.
pub fn compute_frame_jacobian(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    frame: FrameId,
    rf: ReferenceFrame,
    J: &mut Matrix6xX<f64>,
) -> Result<()> {
    forward_kinematics(model, data, q)?;
    frame_jacobian(model, data, frame, rf, J)
}
