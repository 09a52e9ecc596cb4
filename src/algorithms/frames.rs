//! Operational frames: placement, twist and classical acceleration of a
//! frame rigidly attached to a body.
//!
//! These read `data.oMi` (and `data.v`, `data.a`), so call
//! [`forward_kinematics`](super::forward_kinematics) (or the `_vel`/`_acc`
//! variants, or [`compute_all_terms`](super::compute_all_terms)) first.

use nalgebra::Vector3;

use super::ReferenceFrame;
use crate::model::{Data, FrameId, Model};
use crate::spatial::{Motion, Se3};

/// Writes the world placement of every frame into `data.oMf`.
pub fn update_frame_placements(model: &Model, data: &mut Data) {
    for (k, f) in model.frames.iter().enumerate() {
        data.oMf[k] = data.oMi[f.parent].compose(&f.placement);
    }
}

/// World placement `oMf` of frame `frame` (also stored in `data.oMf`).
/// Panics if `frame` is not an index of `model.frames` (ids come from
/// [`Model::frame_id`], which checks names).
pub fn frame_placement(model: &Model, data: &mut Data, frame: FrameId) -> Se3 {
    let f = &model.frames[frame];
    let oMf = data.oMi[f.parent].compose(&f.placement);
    data.oMf[frame] = oMf;
    oMf
}

/// Rotates a (point-velocity-like) pair given in joint-frame axes at the
/// frame origin into the requested reference frame.
#[inline]
fn express(model: &Model, data: &Data, frame: FrameId, lin: Vector3<f64>, ang: Vector3<f64>, rf: ReferenceFrame) -> Motion {
    let f = &model.frames[frame];
    let oMi = &data.oMi[f.parent];
    match rf {
        ReferenceFrame::Local => {
            let r = f.placement.rotation.transpose();
            Motion::new(r * lin, r * ang)
        }
        ReferenceFrame::LocalWorldAligned => Motion::new(oMi.rotation * lin, oMi.rotation * ang),
        ReferenceFrame::World => {
            let w = oMi.rotation * ang;
            let p = oMi.act_point(&f.placement.translation);
            Motion::new(oMi.rotation * lin + p.cross(&w), w)
        }
    }
}

/// Twist of frame `frame`: linear velocity of its origin and angular
/// velocity, in `rf`. With `World`, the spatial velocity at the world origin.
/// Needs `data.v` (forward kinematics with velocity).
pub fn frame_velocity(model: &Model, data: &Data, frame: FrameId, rf: ReferenceFrame) -> Motion {
    let f = &model.frames[frame];
    let vi = &data.v[f.parent];
    let p = &f.placement.translation;
    express(model, data, frame, vi.v + vi.w.cross(p), vi.w, rf)
}

/// Classical acceleration of frame `frame`: the second time derivative of
/// its origin's position and its angular acceleration, in `rf`
/// (`Local` or `LocalWorldAligned`; `World` gives the spatial acceleration
/// at the world origin). With `data.a` computed at q̈ = 0 this is J̇q̇.
pub fn frame_classical_acceleration(model: &Model, data: &Data, frame: FrameId, rf: ReferenceFrame) -> Motion {
    let f = &model.frames[frame];
    let vi = &data.v[f.parent];
    let ai = &data.a[f.parent];
    let p = &f.placement.translation;
    let v_lin = vi.v + vi.w.cross(p);
    let a_lin = ai.v + ai.w.cross(p);
    match rf {
        ReferenceFrame::World => express(model, data, frame, a_lin, ai.w, rf),
        _ => express(model, data, frame, a_lin + vi.w.cross(&v_lin), ai.w, rf),
    }
}
