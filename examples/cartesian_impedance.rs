#![allow(non_snake_case)]
//! A control law of your own, run offline by the runner: a Cartesian
//! impedance on the frame's pose with a postural task in the dynamically
//! consistent null space,
//!
//! ```text
//! W   = [Kx (p_d − p) + Dx (ṗ_d − ṗ);  Ko e_o + Do (ω_d − ω)]
//! τ   = Jᵀ W + h + N τ₀,   τ₀ = Kq (q₀ − q) − Dq q̇
//! N   = I − Jᵀ Λ J M⁻¹,    Λ = (J M⁻¹ Jᵀ + ρ² I)⁻¹
//! ```
//!
//! written against the public `Controller` trait and nothing else of the
//! crate's laws. The gains, references, robot and start come from a preset.
//!
//! ```text
//! cargo run --release --example cartesian_impedance                 # UR5, preset 3.1
//! export EXAMPLE_ROBOT_DATA=$(scripts/install_robot_data.sh)
//! cargo run --release --example cartesian_impedance config/exercises/panda/3.1.yaml
//! ```
//!
//! It prints the RMS and final position errors (mm) and the RMS
//! orientation error (rad) and exits non-zero if the run diverged.

use nalgebra::{DVector, Dyn, OMatrix, SMatrix, Vector3, Vector6, U6};
use task_space_control::cli::load_model_locked;
use task_space_control::control::linalg::{gram_inverse, PseudoInverse};
use task_space_control::control::{Controller, Gains, TaskReference, TaskState};
use task_space_control::experiment::{Experiment, ExperimentConfig};
use task_space_control::orientation::orientation_error;
use task_space_control::{Model, Result};

/// The law's gains and its buffers (allocated once, in `new`).
struct CartesianImpedance {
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
    fn new(model: &Model, config: &ExperimentConfig) -> Self {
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
        let ev = Vector6::new(r.position.v.x - s.pd.x, r.position.v.y - s.pd.y, r.position.v.z - s.pd.z, r.orientation.omega.x - s.omega.x, r.orientation.omega.y - s.omega.y, r.orientation.omega.z - s.omega.z);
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

fn main() -> std::result::Result<(), Box<dyn std::error::Error>> {
    let preset = std::env::args().nth(1).unwrap_or_else(|| "3.1".into());
    let config = ExperimentConfig::preset(&preset)?;
    let model = load_model_locked(config.urdf.as_deref(), &config.lock_joints)?;
    let law = CartesianImpedance::new(&model, &config);
    let mut exp = Experiment::with_controller(model, config, Box::new(law))?;
    let mut log = exp.new_log()?;
    let outcome = exp.run(&mut log, |_, _| {});

    let rms = |v: Vec<f64>| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
    let mut errors = Vec::new();
    for axis in ["x", "y", "z"] {
        let (p, d) = (log.require(axis)?, log.require(&format!("{axis}_des"))?);
        errors.push(p.iter().zip(d).map(|(p, d)| p - d).collect::<Vec<f64>>());
    }
    let eo: Vec<f64> = (0..log.len()).map(|k| ["eo_x", "eo_y", "eo_z"].iter().map(|c| log.column(c).map_or(0.0, |v| v[k] * v[k])).sum::<f64>().sqrt()).collect();
    println!("cartesian_impedance on {preset}: {} steps", outcome.steps);
    for (axis, e) in ["x", "y", "z"].iter().zip(&errors) {
        println!("  rms error {axis}: {:.3} mm, final {:.3} mm", 1e3 * rms(e.clone()), 1e3 * e.last().copied().unwrap_or(f64::NAN));
    }
    println!("  rms orientation error: {:.5} rad", rms(eo));
    if let Some(why) = outcome.diverged {
        return Err(format!("diverged: {why}").into());
    }
    Ok(())
}
