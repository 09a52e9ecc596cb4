//! Pieces shared by the laws: the reflected inertia Λ, the pseudo-inverse
//! of Jᵀ, the postural task and its null-space projection. All write into
//! preallocated buffers.

use nalgebra::{Const, DVector, Dyn, OMatrix, SMatrix, SVector};
use serde::{Deserialize, Serialize};

use super::linalg::{gram_inverse, PseudoInverse, TaskJacobian};
use super::task::TaskState;
use crate::error::Result;

/// Which null-space projector the postural task goes through.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum NullSpace {
    /// The lab's N = I − Jᵀ Jᵀ# with the Moore–Penrose Jᵀ#.
    #[default]
    Lab,
    /// The dynamically consistent N = I − Jᵀ Λ J M⁻¹.
    DynamicallyConsistent,
}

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
        let n = J.ncols();
        for k in 0..K {
            for i in 0..n {
                self.minv_jt[(i, k)] = J[(k, i)];
            }
            state.M_chol.solve_in_place(self.minv_jt.column_mut(k).as_mut_slice());
        }
        // A = J (M⁻¹Jᵀ), element by element (no heap buffer for the product).
        let mut a = SMatrix::<f64, K, K>::zeros();
        for r in 0..K {
            for c in 0..K {
                let mut acc = 0.0;
                for i in 0..n {
                    acc += J[(r, i)] * self.minv_jt[(i, c)];
                }
                a[(r, c)] = acc;
            }
        }
        self.lambda = gram_inverse(&a, mode)?;
        Ok(())
    }

    /// Jᵀ# = (J Jᵀ)⁺ J into `self.jt_pinv` (the Moore–Penrose or damped
    /// pseudo-inverse of Jᵀ, by `mode`).
    pub fn pinv_transpose(&mut self, J: &TaskJacobian<K>, mode: PseudoInverse) -> Result<()> {
        let n = J.ncols();
        let mut gram = SMatrix::<f64, K, K>::zeros();
        for r in 0..K {
            for c in r..K {
                let mut acc = 0.0;
                for i in 0..n {
                    acc += J[(r, i)] * J[(c, i)];
                }
                gram[(r, c)] = acc;
                gram[(c, r)] = acc;
            }
        }
        let inv = gram_inverse(&gram, mode)?;
        for i in 0..n {
            for r in 0..K {
                let mut acc = 0.0;
                for c in 0..K {
                    acc += inv[(r, c)] * J[(c, i)];
                }
                self.jt_pinv[(r, i)] = acc;
            }
        }
        Ok(())
    }

    /// The dynamically consistent inverse of Jᵀ, J̄ᵀ = Λ J M⁻¹, into
    /// `self.jt_pinv`; needs [`Self::reflected_inertia`] first.
    pub fn dynamically_consistent_pinv(&mut self) {
        let n = self.minv_jt.nrows();
        for i in 0..n {
            for r in 0..K {
                let mut acc = 0.0;
                for c in 0..K {
                    acc += self.lambda[(r, c)] * self.minv_jt[(i, c)];
                }
                self.jt_pinv[(r, i)] = acc;
            }
        }
    }

    /// The inverse of Jᵀ that the postural projector N = I − Jᵀ Jᵀ# (and
    /// the task-space bias terms) use: the lab's Moore–Penrose one, or the
    /// dynamically consistent Λ J M⁻¹ (which also computes Λ).
    pub fn task_inverse(&mut self, J: &TaskJacobian<K>, state: &TaskState, null_space: NullSpace) -> Result<()> {
        match null_space {
            NullSpace::Lab => self.pinv_transpose(J, PseudoInverse::Exact),
            NullSpace::DynamicallyConsistent => {
                self.reflected_inertia(J, state, PseudoInverse::Exact)?;
                self.dynamically_consistent_pinv();
                Ok(())
            }
        }
    }

    /// `tau += Jᵀ w`.
    pub fn add_jt(J: &TaskJacobian<K>, w: &SVector<f64, K>, tau: &mut DVector<f64>) {
        for i in 0..tau.len() {
            let mut acc = 0.0;
            for r in 0..K {
                acc += J[(r, i)] * w[r];
            }
            tau[i] += acc;
        }
    }

    /// `Jᵀ# x` for an n-vector x.
    pub fn jt_pinv_mul(&self, x: &DVector<f64>) -> SVector<f64, K> {
        let mut out = SVector::<f64, K>::zeros();
        for r in 0..K {
            let mut acc = 0.0;
            for i in 0..x.len() {
                acc += self.jt_pinv[(r, i)] * x[i];
            }
            out[r] = acc;
        }
        out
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

    /// `tau += N τ₀ = τ₀ − Jᵀ(Jᵀ# τ₀)` for the K-dimensional task with
    /// Jacobian J, where `alg.jt_pinv` holds the Jᵀ# chosen by
    /// [`TaskAlgebra::task_inverse`] (so N is the lab's projector or the
    /// dynamically consistent one).
    pub fn add_projected<const K: usize>(&self, J: &TaskJacobian<K>, state: &TaskState, alg: &mut TaskAlgebra<K>, tau: &mut DVector<f64>) {
        self.torque(state, &mut alg.tmp);
        *tau += &alg.tmp;
        let w = -alg.jt_pinv_mul(&alg.tmp);
        TaskAlgebra::<K>::add_jt(J, &w, tau);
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
