//! Rigid-body algorithms as free functions, one file each, in the manner of
//! Pinocchio: `algorithm(model, data, inputs...)` reads the immutable
//! [`Model`](crate::Model), writes its results into [`Data`](crate::Data),
//! and allocates nothing.
//!
//! Inputs `q`, `v`, `a`, `tau` are slices of length `model.nv`; a wrong
//! length or a non-finite entry is an [`Error`](crate::Error), never a panic.
//!
//! References: R. Featherstone, *Rigid Body Dynamics Algorithms*, Springer
//! 2008 (RNEA §5.3, CRBA §6.2, ABA §7.3); B. Siciliano et al., *Robotics:
//! Modelling, Planning and Control*, Springer 2009 (Jacobians §3.1).

mod aba;
mod all_terms;
mod crba;
mod frames;
mod gravity;
mod jacobian;
mod jdot_qdot;
pub(crate) mod joint_ops;
pub(crate) mod kinematics;
mod rnea;

pub use aba::{aba, aba_with_armature};
pub use all_terms::compute_all_terms;
pub use crba::crba;
pub use frames::{frame_classical_acceleration, frame_placement, frame_velocity, update_frame_placements};
pub use gravity::generalized_gravity;
pub use jacobian::{compute_frame_jacobian, compute_joint_jacobians, frame_jacobian};
pub use jdot_qdot::frame_jdot_qdot;
pub use kinematics::{forward_kinematics, forward_kinematics_acc, forward_kinematics_vel};
pub use rnea::{nonlinear_effects, rnea};

/// The frame a frame-related quantity (twist, acceleration, Jacobian) is
/// expressed in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ReferenceFrame {
    /// The frame's own axes, at the frame's origin.
    Local,
    /// World axes, at the frame's origin (the lab's convention).
    #[default]
    LocalWorldAligned,
    /// World axes, at the world origin (spatial velocity, Featherstone's
    /// convention).
    World,
}
