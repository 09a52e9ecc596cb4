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

pub use force::Force;
pub use inertia::Inertia;
pub use motion::Motion;
pub use se3::Se3;

use nalgebra::{Matrix3, Vector3};

/// The skew-symmetric matrix of `v`: `skew(v) * w == v.cross(&w)`.
#[inline]
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}
