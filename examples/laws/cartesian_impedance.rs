//! The Cartesian impedance law of `examples/cartesian_impedance.rs` (run
//! offline) and `examples/ros_cartesian_impedance.rs` (run as a ROS
//! controller node): one law, two ways to run it. Written against the
//! public `Controller` trait only; see `examples/cartesian_impedance.rs`
//! for the equations.

#![allow(non_snake_case)]

use nalgebra::{DVector, Dyn, OMatrix, SMatrix, Vector3, Vector6, U6};
use task_space_control::control::linalg::{gram_inverse, PseudoInverse};
use task_space_control::control::{Controller, Gains, TaskReference, TaskState};
use task_space_control::experiment::ExperimentConfig;
use task_space_control::orientation::orientation_error;
use task_space_control::{Model, Result};

/// The law's gains and its buffers (allocated once, in `new`).
pub struct CartesianImpedance {
    k: Vector6<f64>,
    d: Vector6<f64>,
    kq: DVector<f64>,
    dq: DVector<f64>,
    q0: DVector<f64>,
    minv_jt: OMatrix<f64, Dyn, U6>,
    tau0: DVector<f64>,
    out: DVector<f64>,
}

impl CartesianImpedance {
    /// The gains (Kx, Dx, Ko, Do, Kq, Dq) and the postural target (q0)
    /// from `config`, checked against `model` by the caller.
    pub fn new(model: &Model, config: &ExperimentConfig) -> Self {
        let (g, n) = (&config.controller.gains, model.nv);
        Self {
            k: Vector6::new(g.kx[0], g.kx[1], g.kx[2], g.ko[0], g.ko[1], g.ko[2]),
            d: Vector6::new(g.dx[0], g.dx[1], g.dx[2], g.do_[0], g.do_[1], g.do_[2]),
            kq: Gains::joint(&g.kq, n),
            dq: Gains::joint(&g.dq, n),
            q0: DVector::from_column_slice(&config.q0),
            minv_jt: OMatrix::<f64, Dyn, U6>::zeros(n),
            tau0: DVector::zeros(n),
            out: DVector::zeros(n),
        }
    }
}

impl Controller for CartesianImpedance {
    fn name(&self) -> &'static str {
        "cartesian_impedance"
    }

    fn start(&mut self, _model: &Model, _state: &TaskState) -> Result<()> {
        Ok(())
    }

    fn compute(&mut self, _model: &Model, s: &TaskState, r: &TaskReference, tau: &mut [f64]) -> Result<()> {
        // The wrench of the impedance.
        let ep: Vector3<f64> = r.position.p - s.p;
        let eo = orientation_error(&s.R, &r.orientation.R);
        let e = Vector6::new(ep.x, ep.y, ep.z, eo.x, eo.y, eo.z);
        let ev = Vector6::new(
            r.position.v.x - s.pd.x,
            r.position.v.y - s.pd.y,
            r.position.v.z - s.pd.z,
            r.orientation.omega.x - s.omega.x,
            r.orientation.omega.y - s.omega.y,
            r.orientation.omega.z - s.omega.z,
        );
        let w = self.k.component_mul(&e) + self.d.component_mul(&ev);
        // Λ = (J M⁻¹ Jᵀ + ρ² I)⁻¹, with M⁻¹Jᵀ from the factor of M.
        self.minv_jt.tr_copy_from(&s.J);
        for k in 0..6 {
            s.M_chol.solve_in_place(self.minv_jt.column_mut(k).as_mut_slice());
        }
        let a: SMatrix<f64, 6, 6> = &s.J * &self.minv_jt;
        let lambda = gram_inverse(&a, PseudoInverse::Damped(1e-4))?;
        // τ₀ and its dynamically consistent projection N τ₀ = τ₀ − Jᵀ Λ (J M⁻¹) τ₀.
        for i in 0..self.tau0.len() {
            self.tau0[i] = self.kq[i] * (self.q0[i] - s.q[i]) - self.dq[i] * s.v[i];
        }
        let task_part: Vector6<f64> = lambda * self.minv_jt.tr_mul(&self.tau0);
        // τ = Jᵀ (W − Λ J M⁻¹ τ₀) + h + τ₀.
        self.out.copy_from(&s.data.nle);
        self.out += &self.tau0;
        self.out.gemv_tr(1.0, &s.J, &(w - task_part), 1.0);
        tau.copy_from_slice(self.out.as_slice());
        Ok(())
    }
}
