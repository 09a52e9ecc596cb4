//! The lab's controllers behind one trait.
//!
//! A [`Controller`] has the life cycle of a ros_control controller:
//! built from a typed [`ControllerConfig`] (refusing bad values with a
//! message naming them), [`Controller::start`]ed from the current state
//! (so switching between two ticks is bumpless), then
//! [`Controller::compute`]d every tick into a caller's torque buffer,
//! without allocating.
//!
//! [`TorqueLimited`] wraps any controller with torque saturation and a
//! rate limit ([`limits`]); [`JointLimitMonitor`] counts the states beyond
//! the URDF's position and velocity limits; [`singularity`] measures how
//! near the task is to a singularity (σ_min, manipulability, the Euler-rate
//! map's conditioning).
//!
//! Every tick the caller updates one [`TaskState`] (pose, twist, J, J̇q̇, M,
//! h, g of the controlled frame) and passes it with the [`TaskReference`].
//!
//! | lab | name | law |
//! |---|---|---|
//! | 1.3 | `ik_joint_pd` | IK to joint references, joint PD + inverse-dynamics feed-forward |
//! | 1.4 | `cartesian_pd` | τ = Jᵀ(Kx e + Dx ė) |
//! | 1.5 | `cartesian_pd_postural` | + N τ₀, N = I − JᵀJᵀ#, τ₀ = Kq(q₀ − q) − Dq q̇ |
//! | 1.6 | `cartesian_pd_gravity` | + Jᵀ(Jᵀ# g) |
//! | 1.7 | `cartesian_pd_feedforward` | + Jᵀ(Λ p̈_d) |
//! | 2.1 | `cartesian_id` | τ = Jᵀ(Λ F_d + μ) + N τ₀, μ = Jᵀ# h − Λ J̇q̇ |
//! | 2.2 | `cartesian_id_simplified` | τ = Jᵀ(Λ F_d) + h + N τ₀ |
//! | 3.1–3.4 | `pd_6d` | τ = Jᵀ[F; Γ] + g, angle-axis error |
//! | 3.5 | `pd_6d_quaternion` | the same, quaternion error |
//! | 3.6 | `id_6d` | τ = Jᵀ(Λ W_d + μ), damped Λ and Jᵀ# |

mod cartesian_id;
mod cartesian_id_simplified;
mod cartesian_pd;
mod config;
mod id_6d;
mod ik_joint_pd;
mod laws;
pub mod limits;
pub mod linalg;
mod pd_6d;
pub mod singularity;
mod task;

pub use cartesian_id::CartesianId;
pub use cartesian_id_simplified::CartesianIdSimplified;
pub use cartesian_pd::{CartesianPd, CartesianPdVariant};
pub use config::{ControllerConfig, ControllerKind, Gains, PseudoInverseKind};
pub use id_6d::Id6d;
pub use ik_joint_pd::IkJointPd;
pub use laws::NullSpace;
pub use limits::{
    JointLimitMonitor, JointLimitStats, JointLimitTick, LimitTick, LimitsConfig, TorqueLimitStats, TorqueLimited, TorqueLimiter,
    TorqueLimits,
};
pub use pd_6d::{OrientationErrorKind, Pd6d};
pub use singularity::Singularity;
pub use task::TaskState;

use crate::error::Result;
use crate::model::Model;
use crate::trajectory::{AngularSample, LinearSample};

/// What the controlled frame should do at time `t`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskReference {
    /// Time (s).
    pub t: f64,
    /// Desired position, velocity, acceleration of the frame origin.
    pub position: LinearSample,
    /// Desired orientation, ω_d, ω̇_d (ignored by position-only laws).
    pub orientation: AngularSample,
}

/// One control law.
pub trait Controller: Send {
    /// The config name of the law (e.g. `cartesian_id`).
    fn name(&self) -> &'static str;

    /// Takes over from the current state (bumpless switch): internal
    /// states such as IK joint references start from `state`.
    fn start(&mut self, model: &Model, state: &TaskState) -> Result<()>;

    /// The joint torques for this tick into `tau` (length nv). Errors (a
    /// singular matrix, a non-finite value) leave `tau` unspecified; the
    /// caller keeps the system safe (holds the last command or stops).
    fn compute(&mut self, model: &Model, state: &TaskState, reference: &TaskReference, tau: &mut [f64]) -> Result<()>;
}
