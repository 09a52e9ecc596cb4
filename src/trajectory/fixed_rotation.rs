//! Constant orientation reference (lab 3.1, and `hold`).

use nalgebra::{Matrix3, Vector3};

use super::{AngularSample, OrientationReference};
use crate::orientation::rot2eul;

/// `w_R_d = R`, `ω_d = ω̇_d = 0`; `rpy = rot2eul(R)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedRotation {
    /// The desired orientation `w_R_d`.
    pub R: Matrix3<f64>,
}

impl FixedRotation {
    /// Lab 3.1: x_d along x_w, y_d along −y_w, z_d along −z_w, i.e. the world
    /// rotated by π about x: `diag(1, −1, −1)`.
    pub fn lab() -> Self {
        Self { R: Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0)) }
    }
}

impl OrientationReference for FixedRotation {
    fn sample(&self, _t: f64) -> AngularSample {
        AngularSample::at_rest(self.R, rot2eul(&self.R))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::fd_check;
    use std::f64::consts::PI;

    #[test]
    fn lab_fixed_rotation_is_pi_about_x_at_rest() {
        let r = FixedRotation::lab();
        let s = r.sample(1.3);
        assert_eq!(s.R, Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0));
        assert!((s.rpy - Vector3::new(PI, 0.0, 0.0)).norm() < 1e-15);
        assert_eq!((s.omega, s.omega_dot), (Vector3::zeros(), Vector3::zeros()));
        fd_check::angular(&r, &fd_check::times(0.0, 5.0, 10), 1e-5, 1e-12);
    }
}
