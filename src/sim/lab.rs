//! The lab engine: q̈ by ABA on the controller's model, the external force
//! entering as joint torques through the frame's Jacobian,
//! q̈ = M⁻¹(τ + J_linᵀ F_ext − h(q, q̇)).

use nalgebra::{DVector, Matrix6xX, Vector3};

use super::{NonFiniteStep, SimState};
use crate::algorithms::{aba, compute_frame_jacobian, ReferenceFrame};
use crate::error::Result;
use crate::model::{Data, FrameId, Model};

/// q̈ into `data.ddq` at `state` under the torques `tau` (the motor torques
/// on entry, with J_linᵀ `f` added on return) and the force `f` (world
/// axes) at `frame`'s origin. `Some` names a torque that is not finite
/// (then q̈ is not computed). Allocation-free.
pub(super) fn acceleration(
    model: &Model,
    data: &mut Data,
    J: &mut Matrix6xX<f64>,
    tau: &mut DVector<f64>,
    frame: FrameId,
    state: &SimState,
    f: &Vector3<f64>,
) -> Result<Option<NonFiniteStep>> {
    if *f != Vector3::zeros() {
        compute_frame_jacobian(model, data, state.q.as_slice(), frame, ReferenceFrame::LocalWorldAligned, J)?;
        tau.gemv_tr(1.0, &J.fixed_rows::<3>(0), f, 1.0);
        if let Some(joint) = tau.iter().position(|x| !x.is_finite()) {
            return Ok(Some(NonFiniteStep::Torque { joint }));
        }
    }
    aba(model, data, state.q.as_slice(), state.v.as_slice(), tau.as_slice())?;
    Ok(None)
}
