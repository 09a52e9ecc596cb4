//! Euler-angle orientation set-point (lab 3.2).

use nalgebra::Vector3;
use std::f64::consts::FRAC_PI_2;

use super::{AngularSample, OrientationReference};
use crate::orientation::eul2rot;

/// `w_R_d = eul2rot(rpy)`, `ω_d = ω̇_d = 0`; the sample's `rpy` is the
/// set-point itself (even at pitch = ±π/2, where `rot2eul` would not give
/// it back).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EulerSetpoint {
    /// ZYX Euler angles [roll, pitch, yaw] of the set-point (rad).
    pub rpy: Vector3<f64>,
}

impl EulerSetpoint {
    /// Lab 3.2's singular set-point (pitch = π/2): (0.8, π/2, 0).
    pub const LAB_SINGULAR: [f64; 3] = [0.8, FRAC_PI_2, 0.0];
    /// Lab 3.2's regular set-point: (0.2, 0.4, 0.8).
    pub const LAB_REGULAR: [f64; 3] = [0.2, 0.4, 0.8];
}

impl OrientationReference for EulerSetpoint {
    fn sample(&self, _t: f64) -> AngularSample {
        AngularSample::at_rest(eul2rot(&self.rpy), self.rpy)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::orientation::rot2eul;
    use crate::trajectory::fd_check;
    use nalgebra::Matrix3;

    #[test]
    fn euler_setpoint_builds_its_rotation_and_reports_its_own_angles() {
        for rpy in [EulerSetpoint::LAB_REGULAR, EulerSetpoint::LAB_SINGULAR] {
            let r = EulerSetpoint { rpy: Vector3::from(rpy) };
            let s = r.sample(0.7);
            assert_eq!(s.rpy, Vector3::from(rpy));
            assert_eq!(s.R, eul2rot(&Vector3::from(rpy)));
            assert_eq!((s.omega, s.omega_dot), (Vector3::zeros(), Vector3::zeros()));
            fd_check::angular(&r, &fd_check::times(0.0, 5.0, 10), 1e-5, 1e-12);
        }
        // Regular: rot2eul gives the angles back.
        let s = EulerSetpoint { rpy: Vector3::from(EulerSetpoint::LAB_REGULAR) }.sample(0.0);
        assert!((rot2eul(&s.R) - s.rpy).norm() < 1e-14);
        // Singular: at pitch π/2 only roll − yaw is defined (here 0.8).
        let s = EulerSetpoint { rpy: Vector3::from(EulerSetpoint::LAB_SINGULAR) }.sample(0.0);
        let c = 0.8f64.cos();
        let sn = 0.8f64.sin();
        let expected = Matrix3::new(0.0, sn, c, 0.0, c, -sn, -1.0, 0.0, 0.0);
        assert!((s.R - expected).norm() < 1e-15);
    }
}
