//! Pieces shared by the laws: the reflected inertia Λ, the pseudo-inverse
//! of Jᵀ, the postural task and its null-space projection. All write into
//! preallocated buffers.

use nalgebra::{Const, DVector, Dyn, OMatrix, SMatrix, SVector};

use super::config::NullSpace;
use super::linalg::{gram_inverse, PseudoInverse, TaskJacobian};
use super::task::TaskState;
use crate::error::Result;

/// Scratch buffers for a K-dimensional task on n joints.
#[derive(Debug, Clone)]
pub struct TaskAlgebra<const K: usize> {
    /// M⁻¹ Jᵀ (n×K).
    pub minv_jt: OMatrix<f64, Dyn, Const<K>>,
    /// Jᵀ# (K×n): (J Jᵀ)⁺ J, a left inverse of Jᵀ.
    pub jt_pinv: TaskJacobian<K>,
    /// Λ (K×K).
    pub lambda: SMatrix<f64, K, K>,
    /// An n-vector.
    pub tmp: DVector<f64>,
    /// An n-vector.
    pub tmp2: DVector<f64>,
}

impl<const K: usize> TaskAlgebra<K> {
    /// Buffers for n joints.
    pub fn new(n: usize) -> Self {
        Self {
            minv_jt: OMatrix::<f64, Dyn, Const<K>>::zeros(n),
            jt_pinv: TaskJacobian::<K>::zeros(n),
            lambda: SMatrix::zeros(),
            tmp: DVector::zeros(n),
            tmp2: DVector::zeros(n),
        }
    }

    /// Λ = (J M⁻¹ Jᵀ)⁻¹ (regularised by `mode`) into `self.lambda`, with
    /// M⁻¹Jᵀ kept in `self.minv_jt`.
    pub fn reflected_inertia(&mut self, J: &TaskJacobian<K>, state: &TaskState, mode: PseudoInverse) -> Result<()> {
        for k in 0..K {
            let mut col = self.minv_jt.column_mut(k);
            col.copy_from(&J.row(k).transpose());
            state.M_chol.solve_in_place(col.as_mut_slice());
        }
        let a: SMatrix<f64, K, K> = J * &self.minv_jt;
        let sym = (a + a.transpose()) * 0.5;
        self.lambda = gram_inverse(&sym, mode)?;
        Ok(())
    }

    /// Jᵀ# = (J Jᵀ)⁺ J into `self.jt_pinv` (the pseudo-inverse of Jᵀ).
    pub fn pinv_transpose(&mut self, J: &TaskJacobian<K>, mode: PseudoInverse) -> Result<()> {
        let gram: SMatrix<f64, K, K> = J * J.transpose();
        let inv = gram_inverse(&gram, mode)?;
        self.jt_pinv.gemm(1.0, &inv, J, 0.0);
        Ok(())
    }

    /// `tau += Jᵀ w`.
    pub fn add_jt(J: &TaskJacobian<K>, w: &SVector<f64, K>, tau: &mut DVector<f64>) {
        tau.gemv_tr(1.0, J, w, 1.0);
    }
}

/// The postural task τ₀ = Kq(q₀ − q) − Dq q̇ (lab eq. 2) and its projector.
#[derive(Debug, Clone)]
pub struct Postural {
    /// Stiffness per joint.
    pub kq: DVector<f64>,
    /// Damping per joint.
    pub dq: DVector<f64>,
    /// Target posture q₀.
    pub q0: DVector<f64>,
    /// Which projector.
    pub null_space: NullSpace,
}

impl Postural {
    /// τ₀ into `out`.
    pub fn torque(&self, state: &TaskState, out: &mut DVector<f64>) {
        for i in 0..out.len() {
            out[i] = self.kq[i] * (self.q0[i] - state.q[i]) - self.dq[i] * state.v[i];
        }
    }

    /// `tau += N τ₀` for the K-dimensional task with Jacobian J. With the
    /// lab's projector `alg.jt_pinv` must hold Jᵀ#; with the dynamically
    /// consistent one `alg.lambda` and `alg.minv_jt` must hold Λ and M⁻¹Jᵀ.
    pub fn add_projected<const K: usize>(&self, J: &TaskJacobian<K>, state: &TaskState, alg: &mut TaskAlgebra<K>, tau: &mut DVector<f64>) {
        self.torque(state, &mut alg.tmp);
        *tau += &alg.tmp;
        let w: SVector<f64, K> = match self.null_space {
            // N τ₀ = τ₀ − Jᵀ (Jᵀ# τ₀)
            NullSpace::Lab => &alg.jt_pinv * &alg.tmp,
            // N τ₀ = τ₀ − Jᵀ Λ J M⁻¹ τ₀ = τ₀ − Jᵀ Λ (M⁻¹Jᵀ)ᵀ τ₀
            NullSpace::DynamicallyConsistent => alg.lambda * alg.minv_jt.tr_mul(&alg.tmp),
        };
        tau.gemv_tr(-1.0, J, &w, 1.0);
    }
}

/// Copies the computed torques to the caller's buffer, refusing non-finite
/// values.
pub fn write_out(src: &DVector<f64>, dst: &mut [f64]) -> Result<()> {
    if dst.len() != src.len() {
        return Err(crate::Error::SizeMismatch { what: "torque buffer", got: dst.len(), expected: src.len() });
    }
    if src.iter().any(|x| !x.is_finite()) {
        return Err(crate::Error::NonFinite { what: "computed torque".into() });
    }
    dst.copy_from_slice(src.as_slice());
    Ok(())
}
