//! Spatial algebra: rigid transforms, twists, wrenches and rigid-body
//! inertias, as in Featherstone's *Rigid Body Dynamics Algorithms* (2008),
//! with Pinocchio's ordering of 6-vectors: **[linear; angular]**.
//!
//! All types are small `Copy` structs of 3-vectors and 3×3 matrices, so the
//! algorithms in [`crate::algorithms`] read like the book and never allocate.

mod force;
mod inertia;
mod motion;
mod se3;
mod trig;

pub use force::Force;
pub use inertia::{Inertia, OriginInertia};
pub use motion::Motion;
pub use se3::Se3;
pub use trig::sin_cos;

use nalgebra::{Matrix3, Vector3};

/// The skew-symmetric matrix of `v`: `skew(v) * w == v.cross(&w)`.
#[inline]
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// `a * b` for 3×3 matrices, written out (nalgebra's generic product does
/// not unroll as well for this size).
#[inline(always)]
pub fn mat3_mul(a: &Matrix3<f64>, b: &Matrix3<f64>) -> Matrix3<f64> {
    let e = |i: usize, j: usize| a[(i, 0)] * b[(0, j)] + a[(i, 1)] * b[(1, j)] + a[(i, 2)] * b[(2, j)];
    Matrix3::new(e(0, 0), e(0, 1), e(0, 2), e(1, 0), e(1, 1), e(1, 2), e(2, 0), e(2, 1), e(2, 2))
}

/// `a * v`, written out.
#[inline(always)]
pub fn mat3_vec(a: &Matrix3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(
        a[(0, 0)] * v.x + a[(0, 1)] * v.y + a[(0, 2)] * v.z,
        a[(1, 0)] * v.x + a[(1, 1)] * v.y + a[(1, 2)] * v.z,
        a[(2, 0)] * v.x + a[(2, 1)] * v.y + a[(2, 2)] * v.z,
    )
}

/// `aᵀ * v`, written out.
#[inline(always)]
pub fn mat3_tr_vec(a: &Matrix3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(
        a[(0, 0)] * v.x + a[(1, 0)] * v.y + a[(2, 0)] * v.z,
        a[(0, 1)] * v.x + a[(1, 1)] * v.y + a[(2, 1)] * v.z,
        a[(0, 2)] * v.x + a[(1, 2)] * v.y + a[(2, 2)] * v.z,
    )
}

/// `a × b`, written out.
#[inline(always)]
pub fn cross(a: &Vector3<f64>, b: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x)
}
