//! The lab engine: q̈ by ABA on the simulated arm's model, the external
//! force entering as joint torques through the frame's Jacobian,
//! q̈ = M⁻¹(τ + J_linᵀ F_ext − h(q, q̇)); with a real arm's armature,
//! damping and friction, ABA with a diagonal
//! ([`super::imperfections`]).

use nalgebra::{DVector, Matrix6xX, Vector3};

use super::imperfections::JointTerms;
use super::{NonFiniteStep, SimState};
use crate::algorithms::{aba, aba_with_armature, compute_frame_jacobian, ReferenceFrame};
use crate::error::Result;
use crate::model::{Data, FrameId, Model};

/// What one lab step works on.
pub(super) struct Step<'a> {
    /// The controller's model (the frame's Jacobian).
    pub model: &'a Model,
    /// The simulated arm's model: `model`, or with a payload its own.
    pub arm_model: &'a Model,
    /// The frame the external force acts at.
    pub frame: FrameId,
    /// The step (s).
    pub dt: f64,
}

impl Step<'_> {
    /// q̈ into `data.ddq` at `state` under the torques `tau` (the motor
    /// torques on entry, with J_linᵀ `f` added and the joints' dissipation
    /// taken off on return) and the force `f` (world axes) at the frame's
    /// origin. `Some` names a torque that is not finite (then q̈ is not
    /// computed). Allocation-free.
    pub(super) fn acceleration(
        &self,
        data: &mut Data,
        J: &mut Matrix6xX<f64>,
        tau: &mut DVector<f64>,
        joints: &mut JointTerms,
        state: &SimState,
        f: &Vector3<f64>,
    ) -> Result<Option<NonFiniteStep>> {
        if *f != Vector3::zeros() {
            compute_frame_jacobian(self.model, data, state.q.as_slice(), self.frame, ReferenceFrame::LocalWorldAligned, J)?;
            tau.gemv_tr(1.0, &J.fixed_rows::<3>(0), f, 1.0);
            if let Some(joint) = tau.iter().position(|x| !x.is_finite()) {
                return Ok(Some(NonFiniteStep::Torque { joint }));
            }
        }
        let (q, v) = (state.q.as_slice(), state.v.as_slice());
        if joints.has_diagonal() {
            // Armature, and damping and friction at the end-of-step velocity.
            let (diag, dissipation) = joints.prepare(v, self.dt);
            for (t, d) in tau.iter_mut().zip(dissipation) {
                *t -= d;
            }
            aba_with_armature(self.arm_model, data, q, v, tau.as_slice(), diag)?;
        } else {
            aba(self.arm_model, data, q, v, tau.as_slice())?;
        }
        Ok(None)
    }
}
