//! Lab 1.4–1.7: Cartesian PD on the frame position, with (1.5) a postural
//! task through N = I − Jᵀ Jᵀ#, (1.6) task-space gravity compensation
//! Jᵀ(Jᵀ# g), (1.7) the feed-forward Jᵀ(Λ p̈_d). J is the 3×n linear part
//! of the world-aligned Jacobian.
//!
//! τ = Jᵀ(Λ p̈_d + Kx(p_d − p) + Dx(ṗ_d − ṗ) + Jᵀ# g) + N τ₀, with the terms
//! present by variant.

use nalgebra::{DVector, Vector3};

use super::laws::{Postural, TaskAlgebra};
use super::linalg::PseudoInverse;
use super::{Controller, TaskReference, TaskState};
use crate::error::Result;
use crate::model::Model;

/// Which of the lab's four PD laws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CartesianPdVariant {
    /// 1.4: PD only.
    Plain,
    /// 1.5: + postural task.
    Postural,
    /// 1.6: + postural + gravity compensation.
    Gravity,
    /// 1.7: + postural + gravity + Λ p̈_d.
    Feedforward,
}

/// Lab 1.4–1.7.
pub struct CartesianPd {
    variant: CartesianPdVariant,
    kx: Vector3<f64>,
    dx: Vector3<f64>,
    postural: Postural,
    alg: TaskAlgebra<3>,
    tau: DVector<f64>,
}

impl CartesianPd {
    /// A controller for `model`.
    pub fn new(model: &Model, variant: CartesianPdVariant, kx: Vector3<f64>, dx: Vector3<f64>, postural: Postural) -> Self {
        Self { variant, kx, dx, postural, alg: TaskAlgebra::new(model.nv), tau: DVector::zeros(model.nv) }
    }
}

impl Controller for CartesianPd {
    fn name(&self) -> &'static str {
        match self.variant {
            CartesianPdVariant::Plain => "cartesian_pd",
            CartesianPdVariant::Postural => "cartesian_pd_postural",
            CartesianPdVariant::Gravity => "cartesian_pd_gravity",
            CartesianPdVariant::Feedforward => "cartesian_pd_feedforward",
        }
    }

    fn start(&mut self, _model: &Model, _state: &TaskState) -> Result<()> {
        Ok(())
    }

    fn compute(&mut self, _model: &Model, s: &TaskState, r: &TaskReference, tau: &mut [f64]) -> Result<()> {
        let J = &s.J3;
        let mut f = self.kx.component_mul(&(r.position.p - s.p)) + self.dx.component_mul(&(r.position.v - s.pd));
        let with_posture = self.variant != CartesianPdVariant::Plain;
        if with_posture {
            self.alg.task_inverse(J, s, self.postural.null_space)?;
        }
        if matches!(self.variant, CartesianPdVariant::Gravity | CartesianPdVariant::Feedforward) {
            f += self.alg.jt_pinv_mul(&s.data.g);
        }
        if self.variant == CartesianPdVariant::Feedforward {
            if self.postural.null_space == super::NullSpace::Lab {
                self.alg.reflected_inertia(J, s, PseudoInverse::Exact)?;
            }
            f += self.alg.lambda * r.position.a;
        }
        self.tau.fill(0.0);
        TaskAlgebra::<3>::add_jt(J, &f, &mut self.tau);
        if with_posture {
            self.postural.add_projected(J, s, &mut self.alg, &mut self.tau);
        }
        super::laws::write_out(&self.tau, tau)
    }
}
