//! Lab 2.2: the simplified Cartesian inverse dynamics, compensating the
//! bias forces in joint space: τ = Jᵀ(Λ F_d) + h + N τ₀ (eq. 11–12), with
//! F_d = p̈_d + Kx(p_d − p) + Dx(ṗ_d − ṗ), Λ = (J M⁻¹ Jᵀ)⁻¹.

use nalgebra::{DVector, Vector3};

use super::laws::{write_out, Postural, TaskAlgebra};
use super::linalg::PseudoInverse;
use super::{Controller, TaskReference, TaskState};
use crate::error::Result;
use crate::model::Model;

/// Lab 2.2.
pub struct CartesianIdSimplified {
    kx: Vector3<f64>,
    dx: Vector3<f64>,
    postural: Postural,
    alg: TaskAlgebra<3>,
    tau: DVector<f64>,
}

impl CartesianIdSimplified {
    /// A controller for `model`.
    pub fn new(model: &Model, kx: Vector3<f64>, dx: Vector3<f64>, postural: Postural) -> Self {
        Self { kx, dx, postural, alg: TaskAlgebra::new(model.nv), tau: DVector::zeros(model.nv) }
    }
}

impl Controller for CartesianIdSimplified {
    fn name(&self) -> &'static str {
        "cartesian_id_simplified"
    }

    fn start(&mut self, _model: &Model, _state: &TaskState) -> Result<()> {
        Ok(())
    }

    fn compute(&mut self, _model: &Model, s: &TaskState, r: &TaskReference, tau: &mut [f64]) -> Result<()> {
        let J = &s.J3;
        let fd = r.position.a + self.kx.component_mul(&(r.position.p - s.p)) + self.dx.component_mul(&(r.position.v - s.pd));
        self.alg.task_inverse(J, s, self.postural.null_space)?;
        if self.postural.null_space == super::NullSpace::Lab {
            self.alg.reflected_inertia(J, s, PseudoInverse::Exact)?;
        }
        let w = self.alg.lambda * fd;
        self.tau.copy_from(&s.data.nle);
        TaskAlgebra::<3>::add_jt(J, &w, &mut self.tau);
        self.postural.add_projected(J, s, &mut self.alg, &mut self.tau);
        write_out(&self.tau, tau)
    }
}
