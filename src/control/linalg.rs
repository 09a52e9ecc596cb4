//! Small, allocation-free linear algebra for the control laws: Cholesky
//! solves with the mass matrix, the reflected inertia Λ, and
//! pseudo-inverses of a K×n task Jacobian through its K×K Gram matrix.

use nalgebra::{Const, DMatrix, DVector, Dyn, OMatrix, SMatrix, SVector};

use crate::error::{Error, Result};

/// A K×n task Jacobian.
pub type TaskJacobian<const K: usize> = OMatrix<f64, Const<K>, Dyn>;

/// How to invert a task's Gram matrix J Jᵀ (or J M⁻¹ Jᵀ).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PseudoInverse {
    /// Moore–Penrose pseudo-inverse (`np.linalg.pinv`): the inverse when
    /// J has full row rank, rank-deficient directions dropped (see
    /// [`EXACT_EIGEN_FLOOR`]).
    Exact,
    /// Damped least squares: (J Jᵀ + ρ² I)⁻¹ (lab eq. 24, 29).
    Damped(f64),
    /// Singular values below `rcond`·σ_max dropped (`np.linalg.pinv(J, rcond)`).
    Svd(f64),
}

/// In-place Cholesky factor (lower triangle) of a symmetric positive
/// definite matrix, for solving with M without allocating.
#[derive(Debug, Clone)]
pub struct Cholesky {
    l: DMatrix<f64>,
}

impl Cholesky {
    /// A workspace for n×n matrices.
    pub fn new(n: usize) -> Self {
        Self { l: DMatrix::zeros(n, n) }
    }

    /// Factors `m` (only its lower triangle is read).
    pub fn factor(&mut self, m: &DMatrix<f64>) -> Result<()> {
        let n = m.nrows();
        if self.l.nrows() != n {
            return Err(Error::SizeMismatch { what: "mass matrix", got: n, expected: self.l.nrows() });
        }
        for j in 0..n {
            let mut d = m[(j, j)];
            for k in 0..j {
                d -= self.l[(j, k)] * self.l[(j, k)];
            }
            if !(d > 0.0) {
                return Err(Error::Singular { what: "mass matrix (not positive definite)".into() });
            }
            let d = d.sqrt();
            self.l[(j, j)] = d;
            for i in j + 1..n {
                let mut s = m[(i, j)];
                for k in 0..j {
                    s -= self.l[(i, k)] * self.l[(j, k)];
                }
                self.l[(i, j)] = s / d;
            }
        }
        Ok(())
    }

    /// Solves M x = b in place (b ← x).
    #[allow(clippy::needless_range_loop)] // the triangular solves read as the maths
    pub fn solve_in_place(&self, b: &mut [f64]) {
        let n = self.l.nrows();
        for i in 0..n {
            let mut s = b[i];
            for k in 0..i {
                s -= self.l[(i, k)] * b[k];
            }
            b[i] = s / self.l[(i, i)];
        }
        for i in (0..n).rev() {
            let mut s = b[i];
            for k in i + 1..n {
                s -= self.l[(k, i)] * b[k];
            }
            b[i] = s / self.l[(i, i)];
        }
    }

    /// Solves M x = b for a vector.
    pub fn solve_vector(&self, b: &mut DVector<f64>) {
        self.solve_in_place(b.as_mut_slice());
    }
}

/// Eigen-decomposition of a symmetric K×K matrix by cyclic Jacobi
/// rotations: returns (eigenvalues, eigenvectors as columns). Accurate to
/// machine precision for the small, well-scaled Gram matrices of a task.
pub fn symmetric_eigen<const K: usize>(a: &SMatrix<f64, K, K>) -> (SVector<f64, K>, SMatrix<f64, K, K>) {
    let mut m = *a;
    let mut v = SMatrix::<f64, K, K>::identity();
    for _sweep in 0..64 {
        let mut off = 0.0;
        for p in 0..K {
            for q in p + 1..K {
                off += m[(p, q)] * m[(p, q)];
            }
        }
        let scale: f64 = (0..K).map(|i| m[(i, i)] * m[(i, i)]).sum::<f64>() + off;
        if off <= 1e-34 * scale.max(f64::MIN_POSITIVE) {
            break;
        }
        for p in 0..K {
            for q in p + 1..K {
                let apq = m[(p, q)];
                if apq == 0.0 {
                    continue;
                }
                let theta = (m[(q, q)] - m[(p, p)]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..K {
                    let mkp = m[(k, p)];
                    let mkq = m[(k, q)];
                    m[(k, p)] = c * mkp - s * mkq;
                    m[(k, q)] = s * mkp + c * mkq;
                }
                for k in 0..K {
                    let mpk = m[(p, k)];
                    let mqk = m[(q, k)];
                    m[(p, k)] = c * mpk - s * mqk;
                    m[(q, k)] = s * mpk + c * mqk;
                }
                for k in 0..K {
                    let vkp = v[(k, p)];
                    let vkq = v[(k, q)];
                    v[(k, p)] = c * vkp - s * vkq;
                    v[(k, q)] = s * vkp + c * vkq;
                }
            }
        }
    }
    (SVector::<f64, K>::from_fn(|i, _| m[(i, i)]), v)
}

/// Inverse of a symmetric positive definite K×K matrix by Cholesky, or
/// None if it is not (numerically) positive definite or its pivots spread
/// over more than `min_ratio` (a cheap conditioning check).
pub fn spd_inverse<const K: usize>(a: &SMatrix<f64, K, K>, min_ratio: f64) -> Option<SMatrix<f64, K, K>> {
    let mut l = SMatrix::<f64, K, K>::zeros();
    let (mut dmin, mut dmax) = (f64::INFINITY, 0.0f64);
    for j in 0..K {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= l[(j, k)] * l[(j, k)];
        }
        if !(d > 0.0) {
            return None;
        }
        dmin = dmin.min(d);
        dmax = dmax.max(d);
        let d = d.sqrt();
        l[(j, j)] = d;
        for i in j + 1..K {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= l[(i, k)] * l[(j, k)];
            }
            l[(i, j)] = s / d;
        }
    }
    if dmin < min_ratio * dmax {
        return None;
    }
    // A⁻¹ column by column: L Lᵀ x = e_c.
    let mut inv = SMatrix::<f64, K, K>::zeros();
    for c in 0..K {
        let mut x = SVector::<f64, K>::zeros();
        x[c] = 1.0;
        for i in 0..K {
            let mut s = x[i];
            for k in 0..i {
                s -= l[(i, k)] * x[k];
            }
            x[i] = s / l[(i, i)];
        }
        for i in (0..K).rev() {
            let mut s = x[i];
            for k in i + 1..K {
                s -= l[(k, i)] * x[k];
            }
            x[i] = s / l[(i, i)];
        }
        inv.set_column(c, &x);
    }
    Some((inv + inv.transpose()) * 0.5)
}

/// Relative eigenvalue floor of [`PseudoInverse::Exact`]: through the Gram
/// matrix A = J Jᵀ, rounding leaves eigenvalues of order ε·λ_max in the
/// null space of a rank-deficient J, so directions with λ < 1e-14·λ_max
/// (σ < 1e-7·σ_max) are treated as singular.
pub const EXACT_EIGEN_FLOOR: f64 = 1e-14;

/// Inverse of a symmetric positive semi-definite K×K matrix `A` (a Gram
/// matrix J Jᵀ or J M⁻¹ Jᵀ), regularised by `mode`:
/// * `Damped(ρ)`: (A + ρ²I)⁻¹ (by Cholesky);
/// * `Exact`: A⁻¹ when A is well conditioned (by Cholesky), else the
///   pseudo-inverse dropping eigen-directions below [`EXACT_EIGEN_FLOOR`];
/// * `Svd(rcond)`: the pseudo-inverse dropping directions whose singular
///   value √λ is below rcond·σ_max (numpy's `pinv` convention).
pub fn gram_inverse<const K: usize>(a: &SMatrix<f64, K, K>, mode: PseudoInverse) -> Result<SMatrix<f64, K, K>> {
    if a.iter().any(|x| !x.is_finite()) {
        return Err(Error::NonFinite { what: "task Gram matrix".into() });
    }
    let sym = (a + a.transpose()) * 0.5;
    match mode {
        PseudoInverse::Damped(rho) => {
            let damped = sym + SMatrix::<f64, K, K>::identity() * (rho * rho);
            if let Some(inv) = spd_inverse(&damped, 0.0) {
                return Ok(inv);
            }
            eigen_inverse(&damped, 0.0, 0.0)
        }
        PseudoInverse::Exact => {
            if let Some(inv) = spd_inverse(&sym, 1e-10) {
                return Ok(inv);
            }
            eigen_inverse(&sym, EXACT_EIGEN_FLOOR, 0.0)
        }
        PseudoInverse::Svd(rcond) => eigen_inverse(&sym, 0.0, rcond),
    }
}

/// Σ u uᵀ / λ over the eigen-directions with λ > floor·λ_max and
/// √λ > rcond·σ_max.
fn eigen_inverse<const K: usize>(a: &SMatrix<f64, K, K>, floor: f64, rcond: f64) -> Result<SMatrix<f64, K, K>> {
    let (eigenvalues, vectors) = symmetric_eigen(a);
    let lmax = eigenvalues.iter().fold(0.0f64, |m, e| m.max(*e));
    let cut_sigma = rcond * lmax.max(0.0).sqrt();
    let mut inv = SMatrix::<f64, K, K>::zeros();
    let mut kept = 0;
    for k in 0..K {
        let lam = eigenvalues[k];
        if lam > 0.0 && lam > floor * lmax && lam.sqrt() > cut_sigma {
            let u = vectors.column(k);
            inv += u * u.transpose() / lam;
            kept += 1;
        }
    }
    if kept == 0 {
        return Err(Error::Singular { what: "task Gram matrix (all singular values are zero)".into() });
    }
    Ok(inv)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Matrix3x6, Matrix6};

    fn jacobian() -> Matrix3x6<f64> {
        Matrix3x6::new(-0.19, 0.27, -0.08, -0.08, 0.07, 0.0, 0.58, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -0.58, -0.35, 0.05, -0.04, 0.0)
    }

    #[test]
    fn jacobi_eigen_reconstructs_the_matrix() {
        let j = jacobian();
        let a = j * j.transpose();
        let (l, v) = symmetric_eigen(&a);
        let rec = v * Matrix3::from_diagonal(&l) * v.transpose();
        assert!((rec - a).norm() < 1e-14, "{}", (rec - a).norm());
        assert!((v.transpose() * v - Matrix3::identity()).norm() < 1e-14);
    }

    #[test]
    fn exact_gram_inverse_gives_the_moore_penrose_pseudo_inverse() {
        let j = jacobian();
        let inv = gram_inverse(&(j * j.transpose()), PseudoInverse::Exact).unwrap();
        let pinv = j.transpose() * inv; // J# (6×3)
                                        // Penrose conditions.
        assert!((j * pinv * j - j).norm() < 1e-12);
        assert!((pinv * j * pinv - pinv).norm() < 1e-12);
        assert!(((j * pinv).transpose() - j * pinv).norm() < 1e-12);
        let svd = j.pseudo_inverse(1e-15).unwrap();
        assert!((svd - pinv).norm() < 1e-12);
    }

    #[test]
    fn damped_and_threshold_inverses_agree_away_from_zero_and_drop_the_null_direction() {
        // A rank-5 6×6 Gram matrix: damped (ρ = 1e-4) and SVD threshold agree.
        let mut b = Matrix6::<f64>::identity();
        b[(5, 5)] = 0.0;
        b[(0, 1)] = 0.3;
        let a = b * b.transpose();
        let d = gram_inverse(&a, PseudoInverse::Damped(1e-4)).unwrap();
        let s = gram_inverse(&a, PseudoInverse::Svd(1e-4)).unwrap();
        let e = gram_inverse(&a, PseudoInverse::Exact).unwrap();
        // Damped: the null direction gets 1/ρ²; threshold: 0.
        assert!((d[(5, 5)] - 1e8).abs() < 1.0);
        assert!(s[(5, 5)].abs() < 1e-12 && e[(5, 5)].abs() < 1e-12);
        let mut d5 = d;
        d5[(5, 5)] = 0.0;
        assert!((d5 - s).norm() < 1e-6 * s.norm());
    }

    #[test]
    fn exact_inverse_of_a_rank_deficient_gram_matrix_drops_the_null_direction() {
        // J with a repeated row: J Jᵀ is singular, its rounding-level
        // eigenvalue must not be inverted.
        let mut j = jacobian();
        let r0 = j.row(0).into_owned();
        j.set_row(2, &(r0 * 3.0));
        let inv = gram_inverse(&(j * j.transpose()), PseudoInverse::Exact).unwrap();
        let pinv = j.transpose() * inv;
        assert!(pinv.norm() < 1e3, "blown up: {}", pinv.norm());
        assert!((j * pinv * j - j).norm() < 1e-10);
        let svd = j.pseudo_inverse(1e-12).unwrap();
        assert!((svd - pinv).norm() < 1e-8, "{}", (svd - pinv).norm());
    }

    #[test]
    fn cholesky_solves_with_a_spd_matrix() {
        let m = DMatrix::from_row_slice(3, 3, &[4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0]);
        let mut c = Cholesky::new(3);
        c.factor(&m).unwrap();
        let mut b = DVector::from_vec(vec![1.0, -2.0, 0.5]);
        let want = m.clone().lu().solve(&b).unwrap();
        c.solve_vector(&mut b);
        assert!((b - want).norm() < 1e-14);
        let bad = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        let mut c2 = Cholesky::new(2);
        assert!(c2.factor(&bad).is_err());
    }
}
