//! Lab 3.1–3.5: PD on position and orientation with gravity compensation,
//! τ = Jᵀ [F; Γ] + g (eq. 19–21), F = Kx(p_d − p) + Dx(ṗ_d − ṗ),
//! Γ = Ko e_o + Do(ω_d − ω). The orientation error e_o (world frame) is the
//! angle-axis of w_R_eᵀ w_R_d by atan2 (eq. 13–17, 22), or (3.5) the vector
//! part of the quaternion error q_e⁻¹ ⊗ q_d mapped to the world.

use nalgebra::{DVector, Vector3, Vector6};

use super::laws::{write_out, TaskAlgebra};
use super::{Controller, TaskReference, TaskState};
use crate::error::Result;
use crate::model::Model;
use crate::orientation::{orientation_error, quaternion_error_world};

/// Which orientation error closes the loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OrientationErrorKind {
    /// Angle-axis Δθ·r̂ by atan2 (3.1).
    AngleAxis,
    /// Quaternion vector part sin(Δθ/2)·r̂ (3.5).
    Quaternion,
}

/// Lab 3.1–3.5.
pub struct Pd6d {
    kind: OrientationErrorKind,
    kx: Vector3<f64>,
    dx: Vector3<f64>,
    ko: Vector3<f64>,
    do_: Vector3<f64>,
    tau: DVector<f64>,
}

impl Pd6d {
    /// A controller for `model`.
    pub fn new(model: &Model, kind: OrientationErrorKind, kx: Vector3<f64>, dx: Vector3<f64>, ko: Vector3<f64>, do_: Vector3<f64>) -> Self {
        Self { kind, kx, dx, ko, do_, tau: DVector::zeros(model.nv) }
    }

    /// The orientation error this law uses, world frame.
    pub fn orientation_error(kind: OrientationErrorKind, s: &TaskState, r: &TaskReference) -> Vector3<f64> {
        match kind {
            OrientationErrorKind::AngleAxis => orientation_error(&s.R, &r.orientation.R),
            OrientationErrorKind::Quaternion => quaternion_error_world(&s.R, &r.orientation.R),
        }
    }
}

impl Controller for Pd6d {
    fn name(&self) -> &'static str {
        match self.kind {
            OrientationErrorKind::AngleAxis => "pd_6d",
            OrientationErrorKind::Quaternion => "pd_6d_quaternion",
        }
    }

    fn start(&mut self, _model: &Model, _state: &TaskState) -> Result<()> {
        Ok(())
    }

    fn compute(&mut self, _model: &Model, s: &TaskState, r: &TaskReference, tau: &mut [f64]) -> Result<()> {
        let f = self.kx.component_mul(&(r.position.p - s.p)) + self.dx.component_mul(&(r.position.v - s.pd));
        let eo = Self::orientation_error(self.kind, s, r);
        let g = self.ko.component_mul(&eo) + self.do_.component_mul(&(r.orientation.omega - s.omega));
        let w = Vector6::new(f.x, f.y, f.z, g.x, g.y, g.z);
        self.tau.copy_from(&s.data.g);
        TaskAlgebra::<6>::add_jt(&s.J, &w, &mut self.tau);
        write_out(&self.tau, tau)
    }
}
