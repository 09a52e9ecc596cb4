//! How near the controlled frame is to a singularity: of the arm (the task
//! Jacobian loses rank) and of the Euler angles (the map from ZYX Euler
//! rates to ω loses rank at pitch ±π/2, lab 3.2).
//!
//! * **σ_min**, the smallest singular value of the K×n task Jacobian
//!   (K = 3 rows for the position laws, 6 for the pose laws; world
//!   aligned): a unit task velocity in its direction takes joint rates of
//!   1/σ_min. With fewer joints than rows (n < K) the Jacobian has n
//!   singular values and σ_min is the n-th.
//! * **manipulability**, Yoshikawa's w = √det(J Jᵀ): the product of the
//!   singular values (of the min(K, n) there are), 0 at a singularity.
//! * **Euler-rate conditioning**, the reciprocal condition number
//!   σ_min(T_ω)/σ_max(T_ω) of [`crate::orientation::t_omega`] at the
//!   measured ZYX angles. With pitch θ, T_ωᵀT_ω has the eigenvalues 1 and
//!   1 ± |sin θ|, so it is √((1 − |sin θ|)/(1 + |sin θ|)) =
//!   |cos θ| / (1 + |sin θ|): 1 at pitch 0, 0 at ±π/2. It is computed from
//!   the rotation matrix (cos θ = √(R₂₁² + R₂₂²), sin θ = −R₂₀), which
//!   keeps its precision next to the singularity.
//!
//! The singular values come from the eigenvalues of the K×K Gram matrix
//! J Jᵀ, a fixed-size matrix: nothing allocates. Near zero a σ from the
//! Gram matrix is good to about √ε·σ_max (1.5e-8·σ_max), which is far
//! below any warning threshold.

use nalgebra::{Matrix3, Matrix6, Matrix6xX};

/// The measures at one state (see the module's documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Singularity {
    /// Rows of the task Jacobian the measures are of (3 or 6).
    pub task_rows: usize,
    /// The smallest singular value of the task Jacobian.
    pub sigma_min: f64,
    /// The largest singular value of the task Jacobian.
    pub sigma_max: f64,
    /// √det(J Jᵀ): the product of the singular values.
    pub manipulability: f64,
    /// σ_min/σ_max of the Euler-rate map T_ω at the measured orientation
    /// (1 at pitch 0, 0 at pitch ±π/2).
    pub euler_rcond: f64,
}

impl Default for Singularity {
    /// A regular state (σ = 1, conditioning 1), before any measure.
    fn default() -> Self {
        Self { task_rows: 3, sigma_min: 1.0, sigma_max: 1.0, manipulability: 1.0, euler_rcond: 1.0 }
    }
}

impl Singularity {
    /// The measures of the world-aligned Jacobian `J` (6×n, rows [linear;
    /// angular]) with its first `task_rows` rows as the task (3 or 6; any
    /// other value counts as 6), and of the frame orientation `R`.
    /// Allocation-free.
    pub fn of(J: &Matrix6xX<f64>, task_rows: usize, R: &Matrix3<f64>) -> Self {
        let mut sigma = [0.0; 6];
        let rows = if task_rows == 3 { 3 } else { 6 };
        let k = jacobian_singular_values(J, rows, &mut sigma);
        let (sigma_min, sigma_max) = if k == 0 { (0.0, 0.0) } else { (sigma[k - 1], sigma[0]) };
        let manipulability = if k == 0 { 0.0 } else { sigma[..k].iter().product() };
        Self { task_rows: rows, sigma_min, sigma_max, manipulability, euler_rcond: euler_rate_rcond(R) }
    }
}

/// The singular values of the first `rows` rows (3 or 6) of `J`, largest
/// first, into `out`; returns how many there are, min(rows, n). From the
/// eigenvalues of J Jᵀ (fixed size, no allocation); round-off below zero
/// reads as 0.
pub fn jacobian_singular_values(J: &Matrix6xX<f64>, rows: usize, out: &mut [f64; 6]) -> usize {
    out.fill(0.0);
    let n = J.ncols();
    let k = rows.min(n);
    if rows == 3 {
        let mut gram = Matrix3::zeros();
        for c in J.column_iter() {
            let top = c.fixed_rows::<3>(0);
            gram.ger(1.0, &top, &top, 1.0);
        }
        let ev = gram.symmetric_eigenvalues();
        out[..3].copy_from_slice(ev.as_slice());
    } else {
        let mut gram = Matrix6::zeros();
        for c in J.column_iter() {
            gram.ger(1.0, &c, &c, 1.0);
        }
        let ev = gram.symmetric_eigenvalues();
        out.copy_from_slice(ev.as_slice());
    }
    let m = if rows == 3 { 3 } else { 6 };
    let s = &mut out[..m];
    // Largest first; NaN (a non-finite J) sorts last and stays NaN.
    s.sort_unstable_by(|a, b| b.total_cmp(a));
    for x in s.iter_mut() {
        *x = if *x > 0.0 {
            x.sqrt()
        } else if x.is_nan() {
            f64::NAN
        } else {
            0.0
        };
    }
    k
}

/// σ_min/σ_max of the Euler-rate map T_ω at the ZYX angles of `R`:
/// |cos θ| / (1 + |sin θ|) with the pitch θ of
/// [`crate::orientation::rot2eul`] (cos θ = √(R₂₁² + R₂₂²) ≥ 0,
/// sin θ = −R₂₀).
pub fn euler_rate_rcond(R: &Matrix3<f64>) -> f64 {
    let c = R[(2, 1)].hypot(R[(2, 2)]);
    let s = R[(2, 0)].abs();
    c / (1.0 + s)
}

/// σ_min/σ_max of the Euler-rate map T_ω at pitch `pitch` (rad):
/// |cos θ| / (1 + |sin θ|).
pub fn euler_rate_rcond_at_pitch(pitch: f64) -> f64 {
    let (s, c) = pitch.sin_cos();
    c.abs() / (1.0 + s.abs())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algorithms::{compute_all_terms, frame_jacobian, ReferenceFrame};
    use crate::model::{load_model, Data};
    use crate::orientation::{eul2rot, t_omega};
    use nalgebra::{DMatrix, Vector3};

    /// The world-aligned ee_link Jacobian of the UR5 at `q`.
    fn jacobian(q: &[f64]) -> Matrix6xX<f64> {
        let model = load_model(None).unwrap();
        let mut data = Data::new(&model);
        compute_all_terms(&model, &mut data, q, &[0.0; 6]).unwrap();
        let frame = model.frame_id("ee_link").unwrap();
        let mut J = Matrix6xX::zeros(6);
        frame_jacobian(&model, &data, frame, ReferenceFrame::LocalWorldAligned, &mut J).unwrap();
        J
    }

    /// The singular values by nalgebra's SVD of the K×n matrix itself
    /// (another route than the Gram matrix's eigenvalues), largest first.
    fn svd(J: &Matrix6xX<f64>, rows: usize) -> Vec<f64> {
        let m = DMatrix::from_fn(rows, J.ncols(), |i, j| J[(i, j)]);
        let mut s: Vec<f64> = m.svd(false, false).singular_values.iter().copied().collect();
        s.sort_by(|a, b| b.total_cmp(a));
        s
    }

    #[test]
    fn sigma_min_and_manipulability_equal_the_svd_and_the_determinant_at_several_states() {
        let states = [
            [0.0, -1.0, 1.0, 0.5, 0.3, 0.5],
            [0.4, -1.3, 1.7, -0.9, 1.1, 2.0],
            [-1.2, -0.6, -1.4, 0.7, -0.8, -0.3],
            [2.5, -2.0, 0.6, 1.9, 2.2, 0.0],
        ];
        let R = Matrix3::identity();
        for q in &states {
            let J = jacobian(q);
            for rows in [3, 6] {
                let s = svd(&J, rows);
                let m = Singularity::of(&J, rows, &R);
                assert!((m.sigma_min - s[rows - 1]).abs() < 1e-9, "q {q:?} rows {rows}: {} vs {:?}", m.sigma_min, s);
                assert!((m.sigma_max - s[0]).abs() < 1e-9);
                let top = DMatrix::from_fn(rows, 6, |i, j| J[(i, j)]);
                let det = (&top * top.transpose()).determinant().sqrt();
                assert!((m.manipulability - det).abs() < 1e-9 * det.max(1.0), "q {q:?} rows {rows}: {} vs {det}", m.manipulability);
            }
        }
    }

    #[test]
    fn the_straight_elbow_and_the_aligned_wrist_are_singular() {
        let R = Matrix3::identity();
        // Elbow straight (q3 = 0): upper arm and forearm in line, the arm
        // cannot move its wrist along them; the 6D Jacobian loses rank.
        let bent = Singularity::of(&jacobian(&[0.0, -1.0, 1.0, 0.5, 0.3, 0.5]), 6, &R);
        let straight = Singularity::of(&jacobian(&[0.0, -1.0, 0.0, 0.5, 0.3, 0.5]), 6, &R);
        assert!(bent.sigma_min > 0.05, "{bent:?}");
        assert!(straight.sigma_min < 1e-7 && straight.manipulability < 1e-7, "{straight:?}");
        // Approaching it, σ_min goes to zero with the elbow angle.
        let near = Singularity::of(&jacobian(&[0.0, -1.0, 1e-3, 0.5, 0.3, 0.5]), 6, &R);
        assert!(near.sigma_min > 1e-5 && near.sigma_min < 1e-3, "{near:?}");
        // Wrist 2 at zero (the lab's q0): joints 4 and 6 aligned, the 6D
        // Jacobian is singular; the position rows are not.
        let q0 = Singularity::of(&jacobian(&[0.0, -1.0, 1.0, 0.5, 0.0, 0.5]), 6, &R);
        assert!(q0.sigma_min < 1e-7 && q0.manipulability < 1e-7, "{q0:?}");
        let q0_3 = Singularity::of(&jacobian(&[0.0, -1.0, 1.0, 0.5, 0.0, 0.5]), 3, &R);
        assert!(q0_3.sigma_min > 0.1, "{q0_3:?}");
    }

    #[test]
    fn fewer_joints_than_rows_count_only_the_singular_values_there_are() {
        let J = jacobian(&[0.4, -1.3, 1.7, -0.9, 1.1, 2.0]);
        let two = Matrix6xX::from_fn(2, |i, j| J[(i, j)]);
        let s = svd(&two, 6);
        let m = Singularity::of(&two, 6, &Matrix3::identity());
        assert_eq!(s.len(), 2);
        assert!((m.sigma_min - s[1]).abs() < 1e-9 && (m.manipulability - s[0] * s[1]).abs() < 1e-9, "{m:?} {s:?}");
        let none = Singularity::of(&Matrix6xX::zeros(0), 3, &Matrix3::identity());
        assert_eq!((none.sigma_min, none.manipulability), (0.0, 0.0));
    }

    #[test]
    fn the_euler_rate_map_is_conditioned_one_at_pitch_zero_and_zero_at_a_right_angle() {
        // Against the SVD of T_ω itself, at several angles.
        let near = std::f64::consts::FRAC_PI_2 - 1e-3;
        for rpy in [[0.0, 0.0, 0.0], [0.3, 0.4, -1.2], [-2.0, -1.0, 2.5], [0.8, 1.5, 0.1], [0.8, near, -0.7], [0.1, -near, 3.0]] {
            let rpy = Vector3::from(rpy);
            let s = t_omega(&rpy).svd(false, false).singular_values;
            let (lo, hi) = (s.min(), s.max());
            let r = euler_rate_rcond(&eul2rot(&rpy));
            assert!((r - lo / hi).abs() < 1e-9, "rpy {rpy:?}: {r} vs {}", lo / hi);
            assert!((euler_rate_rcond_at_pitch(rpy[1]) - lo / hi).abs() < 1e-9);
        }
        assert_eq!(euler_rate_rcond_at_pitch(0.0), 1.0);
        assert!((euler_rate_rcond(&Matrix3::identity()) - 1.0).abs() < 1e-15);
        // Near π/2 it goes to zero as (π/2 − θ)/2, with its precision kept.
        for eps in [1e-2, 1e-4, 1e-6, 1e-8] {
            let R = eul2rot(&Vector3::new(0.8, std::f64::consts::FRAC_PI_2 - eps, 0.0));
            let r = euler_rate_rcond(&R);
            assert!((r / (eps / 2.0) - 1.0).abs() < 1e-3, "eps {eps}: {r}");
        }
        // 3.2's set-point: pitch π/2 (to the last bit of the float).
        let R = eul2rot(&Vector3::new(0.8, std::f64::consts::FRAC_PI_2, 0.0));
        assert!(euler_rate_rcond(&R) < 1e-15);
    }
}
