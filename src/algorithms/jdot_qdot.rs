//! J̇q̇ of a frame: the classical acceleration of the frame origin (and the
//! angular acceleration) when q̈ = 0, so that
//! `[p̈; ω̇] = J q̈ + J̇q̇`.

use nalgebra::Vector6;

use super::kinematics::fk_acc_pass;
use super::{frame_classical_acceleration, ReferenceFrame};
use crate::error::Result;
use crate::model::{Data, FrameId, Model};

/// Runs forward kinematics with (q, v, q̈ = 0) and returns J̇q̇ of `frame` in
/// `rf` (`LocalWorldAligned`: world axes, the lab's convention), as
/// [linear; angular]. Leaves `data.v` and `data.a` (the bias accelerations)
/// filled.
pub fn frame_jdot_qdot(model: &Model, data: &mut Data, q: &[f64], v: &[f64], frame: FrameId, rf: ReferenceFrame) -> Result<Vector6<f64>> {
    model.check_vector("q", q)?;
    model.check_vector("v", v)?;
    fk_acc_pass(model, data, q, v, None);
    Ok(frame_classical_acceleration(model, data, frame, rf).to_vector())
}
