//! Lab 1.3: inverse kinematics to joint references, then a joint-space PD
//! with feed-forward.
//!
//! q_d = IK(p_d) (Newton iterations on the position from the previous
//! solution, so q_d is continuous), q̇_d = J# ṗ_d,
//! q̈_d = J#(p̈_d − J̇q̇) with J, J̇q̇ at (q_d, q̇_d), and
//! τ = M(q) q̈_d + h(q, q̇) + Kp(q_d − q) + Kd(q̇_d − q̇).

use nalgebra::{DVector, Matrix6xX, Vector3};

use super::laws::{write_out, TaskAlgebra};
use super::linalg::{PseudoInverse, TaskJacobian};
use super::{Controller, TaskReference, TaskState};
use crate::algorithms::{forward_kinematics, frame_jacobian, frame_jdot_qdot, frame_placement, ReferenceFrame};
use crate::error::{Error, Result};
use crate::model::{Data, Model};

/// Newton iterations per tick at most.
const IK_MAX_ITERATIONS: usize = 50;
/// Position tolerance of the IK (m).
const IK_TOLERANCE: f64 = 1e-10;

/// Lab 1.3.
pub struct IkJointPd {
    kp: DVector<f64>,
    kd: DVector<f64>,
    q_d: DVector<f64>,
    qd_d: DVector<f64>,
    qdd_d: DVector<f64>,
    ik: Data,
    J: Matrix6xX<f64>,
    J3: TaskJacobian<3>,
    alg: TaskAlgebra<3>,
    tau: DVector<f64>,
    started: bool,
}

impl IkJointPd {
    /// A controller for `model`; `q0` seeds the IK until `start`.
    pub fn new(model: &Model, kp: DVector<f64>, kd: DVector<f64>, q0: DVector<f64>) -> Self {
        let n = model.nv;
        Self {
            kp,
            kd,
            q_d: q0,
            qd_d: DVector::zeros(n),
            qdd_d: DVector::zeros(n),
            ik: Data::new(model),
            J: Matrix6xX::zeros(n),
            J3: TaskJacobian::<3>::zeros(n),
            alg: TaskAlgebra::new(n),
            tau: DVector::zeros(n),
            started: false,
        }
    }

    /// The joint references of the last tick (q_d, q̇_d, q̈_d).
    pub fn joint_references(&self) -> (&DVector<f64>, &DVector<f64>, &DVector<f64>) {
        (&self.q_d, &self.qd_d, &self.qdd_d)
    }

    fn jacobian_at_qd(&mut self, model: &Model, frame: usize) -> Result<Vector3<f64>> {
        forward_kinematics(model, &mut self.ik, self.q_d.as_slice())?;
        let p = frame_placement(model, &mut self.ik, frame).translation;
        frame_jacobian(model, &self.ik, frame, ReferenceFrame::LocalWorldAligned, &mut self.J)?;
        self.J3.copy_from(&self.J.fixed_rows::<3>(0));
        self.alg.pinv_transpose(&self.J3, PseudoInverse::Damped(1e-6))?;
        Ok(p)
    }
}

impl Controller for IkJointPd {
    fn name(&self) -> &'static str {
        "ik_joint_pd"
    }

    fn start(&mut self, _model: &Model, state: &TaskState) -> Result<()> {
        self.q_d.copy_from(&state.q);
        self.started = true;
        Ok(())
    }

    fn compute(&mut self, model: &Model, s: &TaskState, r: &TaskReference, tau: &mut [f64]) -> Result<()> {
        if !self.started {
            self.q_d.copy_from(&s.q);
            self.started = true;
        }
        // q_d = IK(p_d): Newton steps δq = J# (p_d − p(q_d)).
        let mut converged = false;
        for _ in 0..IK_MAX_ITERATIONS {
            let p = self.jacobian_at_qd(model, s.frame)?;
            let e = r.position.p - p;
            if e.norm() < IK_TOLERANCE {
                converged = true;
                break;
            }
            // J# e = (Jᵀ#)ᵀ e
            self.q_d.gemv_tr(1.0, &self.alg.jt_pinv, &e, 1.0);
        }
        if !converged {
            let p = self.jacobian_at_qd(model, s.frame)?;
            if (r.position.p - p).norm() > 1e-6 {
                return Err(Error::InvalidInput(format!("inverse kinematics did not converge for p_d = {:?}", r.position.p.as_slice())));
            }
        }
        // q̇_d = J# ṗ_d (J# at q_d, from the last Newton step).
        self.qd_d.gemv_tr(1.0, &self.alg.jt_pinv, &r.position.v, 0.0);
        // q̈_d = J# (p̈_d − J̇q̇) at (q_d, q̇_d).
        let jdqd =
            frame_jdot_qdot(model, &mut self.ik, self.q_d.as_slice(), self.qd_d.as_slice(), s.frame, ReferenceFrame::LocalWorldAligned)?;
        let acc = r.position.a - jdqd.fixed_rows::<3>(0);
        self.qdd_d.gemv_tr(1.0, &self.alg.jt_pinv, &acc, 0.0);
        // τ = M q̈_d + h + Kp (q_d − q) + Kd (q̇_d − q̇)
        self.tau.copy_from(&s.data.nle);
        self.tau.gemv(1.0, &s.data.M, &self.qdd_d, 1.0);
        for i in 0..self.tau.len() {
            self.tau[i] += self.kp[i] * (self.q_d[i] - s.q[i]) + self.kd[i] * (self.qd_d[i] - s.v[i]);
        }
        write_out(&self.tau, tau)
    }
}
