//! Lab 2.1: Cartesian inverse dynamics on the frame position, with the
//! postural task in the null space.
//!
//! F_d = p̈_d + Kx(p_d − p) + Dx(ṗ_d − ṗ), Λ = (J M⁻¹ Jᵀ)⁻¹,
//! μ = Jᵀ# h − Λ J̇q̇, τ = Jᵀ(Λ F_d + μ) + N τ₀ (eq. 7–10).

use nalgebra::{DVector, Vector3};

use super::laws::{write_out, Postural, TaskAlgebra};
use super::linalg::PseudoInverse;
use super::{Controller, TaskReference, TaskState};
use crate::error::Result;
use crate::model::Model;

/// Lab 2.1.
pub struct CartesianId {
    kx: Vector3<f64>,
    dx: Vector3<f64>,
    postural: Postural,
    alg: TaskAlgebra<3>,
    tau: DVector<f64>,
}

impl CartesianId {
    /// A controller for `model`.
    pub fn new(model: &Model, kx: Vector3<f64>, dx: Vector3<f64>, postural: Postural) -> Self {
        Self { kx, dx, postural, alg: TaskAlgebra::new(model.nv), tau: DVector::zeros(model.nv) }
    }
}

impl Controller for CartesianId {
    fn name(&self) -> &'static str {
        "cartesian_id"
    }

    fn start(&mut self, _model: &Model, _state: &TaskState) -> Result<()> {
        Ok(())
    }

    fn compute(&mut self, _model: &Model, s: &TaskState, r: &TaskReference, tau: &mut [f64]) -> Result<()> {
        let J = &s.J3;
        let fd = r.position.a + self.kx.component_mul(&(r.position.p - s.p)) + self.dx.component_mul(&(r.position.v - s.pd));
        // Jᵀ# of μ and of the projector: the lab's, or Λ J M⁻¹ (consistent).
        self.alg.task_inverse(J, s, self.postural.null_space)?;
        if self.postural.null_space == super::NullSpace::Lab {
            self.alg.reflected_inertia(J, s, PseudoInverse::Exact)?;
        }
        let jdqd: Vector3<f64> = s.Jdot_qdot.fixed_rows::<3>(0).into_owned();
        let mu = self.alg.jt_pinv_mul(&s.data.nle) - self.alg.lambda * jdqd;
        let w = self.alg.lambda * fd + mu;
        self.tau.fill(0.0);
        TaskAlgebra::<3>::add_jt(J, &w, &mut self.tau);
        self.postural.add_projected(J, s, &mut self.alg, &mut self.tau);
        write_out(&self.tau, tau)
    }
}
