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

use super::kinematics::{fk_step_placement, Kin};
use super::{forward_kinematics, ReferenceFrame};
use crate::error::{Error, Result};
use crate::model::{Data, Frame, FrameId, Model};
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
/// `data.oMi` of the joints supporting the frame only, so
/// [`forward_kinematics`] must have run for the current q. Errors if `J`
/// has the wrong number of columns.
pub fn frame_jacobian(model: &Model, data: &Data, frame: FrameId, rf: ReferenceFrame, J: &mut Matrix6xX<f64>) -> Result<()> {
    if J.ncols() != model.nv {
        return Err(Error::SizeMismatch { what: "Jacobian columns", got: J.ncols(), expected: model.nv });
    }
    let f = model.frames.get(frame).ok_or_else(|| Error::UnknownFrame { name: format!("#{frame}") })?;
    match rf {
        ReferenceFrame::LocalWorldAligned => fill_frame_jacobian::<0>(model, data, f, J),
        ReferenceFrame::Local => fill_frame_jacobian::<1>(model, data, f, J),
        ReferenceFrame::World => fill_frame_jacobian::<2>(model, data, f, J),
    }
    Ok(())
}

/// [`frame_jacobian`] for `RF` = 0 (local world aligned), 1 (local), 2
/// (world). Column j: the twist of the frame for a unit rate of joint j.
#[inline(always)]
fn fill_frame_jacobian<const RF: u8>(model: &Model, data: &Data, f: &Frame, J: &mut Matrix6xX<f64>) {
    let n = model.njoints;
    let oMi = &data.oMi[..n];
    let jconst = &model.jconst[..n];
    let oMp = &oMi[f.parent];
    let oMf_t = oMp.act_point(&f.placement.translation);
    let oRf = oMp.rotation * f.placement.rotation;
    let mut next = model.supports[f.parent].iter().copied().peekable();
    for (c, col) in J.as_mut_slice().chunks_exact_mut(6).enumerate() {
        let j = c + 1;
        if next.next_if_eq(&j).is_none() {
            col.fill(0.0);
            continue;
        }
        let (oMj, jc) = (&oMi[j], &jconst[j]);
        let z = match jc.axis_k {
            k @ 0..=2 => {
                let r = &oMj.rotation.as_slice()[3 * k..3 * k + 3];
                Vector3::new(r[0], r[1], r[2])
            }
            _ => oMj.rotation * model.joints[j].axis.vector(),
        };
        let (mut lin, mut ang) = if jc.revolute { (z.cross(&(oMf_t - oMj.translation)), z) } else { (z, Vector3::zeros()) };
        if RF == 1 {
            lin = oRf.tr_mul(&lin);
            ang = oRf.tr_mul(&ang);
        } else if RF == 2 {
            // Velocity of the point at the world origin.
            lin += oMf_t.cross(&ang);
        }
        col.copy_from_slice(&[lin.x, lin.y, lin.z, ang.x, ang.y, ang.z]);
    }
}

/// Forward kinematics of the joints supporting `frame` for `q` (as
/// Pinocchio's `computeFrameJacobian`: `data.oMi` of those joints only; not
/// `data.liMi`, `data.jsc` nor the other joints), then the Jacobian of
/// `frame` in `rf`.
pub fn compute_frame_jacobian(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    frame: FrameId,
    rf: ReferenceFrame,
    J: &mut Matrix6xX<f64>,
) -> Result<()> {
    model.check_vector("q", q)?;
    let f = model.frames.get(frame).ok_or_else(|| Error::UnknownFrame { name: format!("#{frame}") })?;
    let mut k = Kin::new(&mut data.oMi, &mut data.liMi, &mut data.jsc, model.njoints);
    for &j in &model.supports[f.parent] {
        fk_step_placement(model, &mut k, j, q[j - 1]);
    }
    frame_jacobian(model, data, frame, rf, J)
}
