//! Lab 3.6: full 6D task-space inverse dynamics (eq. 26–31):
//! F_d = p̈_d + Kx(p_d − p) + Dx(ṗ_d − ṗ),
//! Γ_d = ω̇_d + Ko e_o + Do(ω_d − ω), W_d = [F_d; Γ_d],
//! Λ = (J M⁻¹ Jᵀ + ρ² I)⁻¹, μ = Jᵀ# h − Λ J̇q̇, τ = Jᵀ(Λ W_d + μ),
//! with the damped Jᵀ# = (J Jᵀ + ρ² I)⁻¹ J (eq. 24), or Jᵀ# by SVD with
//! singular values below ρ·σ_max dropped (`np.linalg.pinv(Jᵀ, ρ)`, the
//! lab's alternative). Λ is always the damped one of eq. 29.
//!
//! On an arm with more than six joints (the lab's UR5 has none to spare)
//! the law as written leaves the self-motion free: μ = Jᵀ#h compensates
//! only the part of h in the range of Jᵀ, so gravity drives the null space
//! and the joints run away. There the law adds the lab's postural task
//! (eq. 2) and the rest of h through the projector of `null_space`:
//! τ += N (h + Kq(q₀ − q) − Dq q̇), N = I − Jᵀ Jᵀ#. With the lab's
//! projector, Jᵀ# is the one μ uses, so Jᵀ Jᵀ#h + N h = h; with the
//! dynamically consistent one, μ uses it too (Jᵀ# = Λ J M⁻¹, Λ undamped),
//! which gives τ = Jᵀ Λ (W_d − J̇q̇) + h + N τ₀ and a null-space torque
//! that accelerates no task direction. On six joints nothing changes.

use nalgebra::{DVector, Vector3, Vector6};

use super::laws::{write_out, NullSpace, Postural, TaskAlgebra};
use super::linalg::PseudoInverse;
use super::{Controller, TaskReference, TaskState};
use crate::error::Result;
use crate::model::Model;
use crate::orientation::orientation_error;

/// Lab 3.6.
pub struct Id6d {
    kx: Vector3<f64>,
    dx: Vector3<f64>,
    ko: Vector3<f64>,
    do_: Vector3<f64>,
    mode: PseudoInverse,
    rho: f64,
    postural: Postural,
    alg: TaskAlgebra<6>,
    tau: DVector<f64>,
}

impl Id6d {
    /// A controller for `model`; `postural` acts only on an arm with more
    /// than six joints.
    pub fn new(
        model: &Model,
        kx: Vector3<f64>,
        dx: Vector3<f64>,
        ko: Vector3<f64>,
        do_: Vector3<f64>,
        mode: PseudoInverse,
        postural: Postural,
    ) -> Self {
        let rho = match mode {
            PseudoInverse::Damped(r) | PseudoInverse::Svd(r) => r,
            PseudoInverse::Exact => 0.0,
        };
        Self { kx, dx, ko, do_, mode, rho, postural, alg: TaskAlgebra::new(model.nv), tau: DVector::zeros(model.nv) }
    }
}

impl Controller for Id6d {
    fn name(&self) -> &'static str {
        "id_6d"
    }

    fn start(&mut self, _model: &Model, _state: &TaskState) -> Result<()> {
        Ok(())
    }

    fn compute(&mut self, _model: &Model, s: &TaskState, r: &TaskReference, tau: &mut [f64]) -> Result<()> {
        let f = r.position.a + self.kx.component_mul(&(r.position.p - s.p)) + self.dx.component_mul(&(r.position.v - s.pd));
        let eo = orientation_error(&s.R, &r.orientation.R);
        let g = r.orientation.omega_dot + self.ko.component_mul(&eo) + self.do_.component_mul(&(r.orientation.omega - s.omega));
        let wd = Vector6::new(f.x, f.y, f.z, g.x, g.y, g.z);
        let redundant = self.tau.len() > 6;
        if redundant && self.postural.null_space == NullSpace::DynamicallyConsistent {
            self.alg.task_inverse(&s.J, s, NullSpace::DynamicallyConsistent)?;
        } else {
            self.alg.reflected_inertia(&s.J, s, PseudoInverse::Damped(self.rho))?;
            self.alg.pinv_transpose(&s.J, self.mode)?;
        }
        let mu = self.alg.jt_pinv_mul(&s.data.nle) - self.alg.lambda * s.Jdot_qdot;
        let w = self.alg.lambda * wd + mu;
        self.tau.fill(0.0);
        TaskAlgebra::<6>::add_jt(&s.J, &w, &mut self.tau);
        if redundant {
            // N (h + τ₀), with the Jᵀ# μ used.
            self.postural.torque(s, &mut self.alg.tmp);
            self.alg.tmp += &s.data.nle;
            self.tau += &self.alg.tmp;
            let back = -self.alg.jt_pinv_mul(&self.alg.tmp);
            TaskAlgebra::<6>::add_jt(&s.J, &back, &mut self.tau);
        }
        write_out(&self.tau, tau)
    }
}
