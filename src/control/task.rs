//! The state of the controlled frame, computed once per tick and shared by
//! every controller: pose, twist, world-aligned Jacobian, J̇q̇, and the joint
//! space M, h, g (all from one [`compute_all_terms`] pass), plus the factor
//! of M.

use nalgebra::{Matrix3, Matrix6xX, Vector3, Vector6};

use super::linalg::{Cholesky, TaskJacobian};
use crate::algorithms::{compute_all_terms, frame_classical_acceleration, frame_jacobian, frame_placement, frame_velocity, ReferenceFrame};
use crate::error::Result;
use crate::model::{Data, FrameId, Model};

/// Everything the task-space laws read, for one (q, q̇).
#[derive(Debug, Clone)]
pub struct TaskState {
    /// The dynamics workspace: `data.M`, `data.nle` (h), `data.g`.
    pub data: Data,
    /// The controlled frame.
    pub frame: FrameId,
    /// Frame origin in the world, p (m).
    pub p: Vector3<f64>,
    /// Frame orientation, w_R_e.
    pub R: Matrix3<f64>,
    /// Linear velocity of the frame origin, ṗ, world axes (m/s).
    pub pd: Vector3<f64>,
    /// Angular velocity ω, world axes (rad/s).
    pub omega: Vector3<f64>,
    /// The 6×n Jacobian, world aligned, rows [linear; angular].
    pub J: Matrix6xX<f64>,
    /// The first three rows of `J`.
    pub J3: TaskJacobian<3>,
    /// J̇q̇, world aligned, [linear; angular].
    pub Jdot_qdot: Vector6<f64>,
    /// Cholesky factor of M.
    pub M_chol: Cholesky,
    /// Joint positions and velocities the state was computed at.
    pub q: nalgebra::DVector<f64>,
    /// Joint velocities.
    pub v: nalgebra::DVector<f64>,
}

impl TaskState {
    /// A workspace for `model`, controlling `frame`.
    pub fn new(model: &Model, frame: FrameId) -> Self {
        let n = model.nv;
        Self {
            data: Data::new(model),
            frame,
            p: Vector3::zeros(),
            R: Matrix3::identity(),
            pd: Vector3::zeros(),
            omega: Vector3::zeros(),
            J: Matrix6xX::zeros(n),
            J3: TaskJacobian::<3>::zeros(n),
            Jdot_qdot: Vector6::zeros(),
            M_chol: Cholesky::new(n),
            q: nalgebra::DVector::zeros(n),
            v: nalgebra::DVector::zeros(n),
        }
    }

    /// Recomputes everything for (q, q̇). Allocation-free.
    pub fn update(&mut self, model: &Model, q: &[f64], v: &[f64]) -> Result<()> {
        compute_all_terms(model, &mut self.data, q, v)?;
        let oMf = frame_placement(model, &mut self.data, self.frame);
        self.p = oMf.translation;
        self.R = oMf.rotation;
        frame_jacobian(model, &self.data, self.frame, ReferenceFrame::LocalWorldAligned, &mut self.J)?;
        self.J3.copy_from(&self.J.fixed_rows::<3>(0));
        let tw = frame_velocity(model, &self.data, self.frame, ReferenceFrame::LocalWorldAligned);
        self.pd = tw.v;
        self.omega = tw.w;
        self.Jdot_qdot = frame_classical_acceleration(model, &self.data, self.frame, ReferenceFrame::LocalWorldAligned).to_vector();
        self.M_chol.factor(&self.data.M)?;
        self.q.copy_from_slice(q);
        self.v.copy_from_slice(v);
        Ok(())
    }
}
