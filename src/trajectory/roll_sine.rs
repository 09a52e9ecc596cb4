//! Sinusoidal Euler-angle reference, the "drilling" roll (lab 3.3, 3.6).

use nalgebra::Vector3;
use std::f64::consts::PI;

use super::{AngularSample, OrientationReference};
use crate::orientation::{eul2rot, t_omega, t_omega_dot};

/// `rpy_d = rpy0 + A∘sin(w t)` (lab 3.3: roll `2.2π·sin t`), with
/// `rpẏ_d = A∘w∘cos(w t)`, `rpÿ_d = −A∘w²∘sin(w t)`, and
/// `w_R_d = eul2rot(rpy_d)`, `ω_d = T_ω(rpy_d)·rpẏ_d`,
/// `ω̇_d = T_ω(rpy_d)·rpÿ_d + Ṫ_ω(rpy_d, rpẏ_d)·rpẏ_d` (eq. 25), world frame.
///
/// The sample's `rpy` is `rpy_d`, continuous (beyond ±π: not wrapped).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RollSine {
    /// Euler angles about which the angles oscillate (rad).
    pub rpy0: Vector3<f64>,
    /// Amplitude per Euler angle (rad); lab (2.2π, 0, 0).
    pub amplitude: Vector3<f64>,
    /// Angular frequency per Euler angle (rad/s) (not Hz); lab (1, 0, 0).
    pub angular_frequency: Vector3<f64>,
}

impl RollSine {
    /// Lab 3.3 amplitude: 2.2π rad on roll.
    pub const LAB_AMPLITUDE: [f64; 3] = [2.2 * PI, 0.0, 0.0];
    /// Lab 3.3 angular frequency: 1 rad/s on roll.
    pub const LAB_ANGULAR_FREQUENCY: [f64; 3] = [1.0, 0.0, 0.0];

    /// The lab's roll sine about `rpy0`.
    pub fn lab(rpy0: Vector3<f64>) -> Self {
        Self { rpy0, amplitude: Vector3::from(Self::LAB_AMPLITUDE), angular_frequency: Vector3::from(Self::LAB_ANGULAR_FREQUENCY) }
    }

    /// Euler angles and their first two derivatives at `t`:
    /// `(rpy_d, rpẏ_d, rpÿ_d)`.
    pub fn euler(&self, t: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let w = self.angular_frequency;
        let arg = w * t;
        let s = arg.map(f64::sin);
        let c = arg.map(f64::cos);
        let aw = self.amplitude.component_mul(&w);
        (self.rpy0 + self.amplitude.component_mul(&s), aw.component_mul(&c), -aw.component_mul(&w).component_mul(&s))
    }
}

impl OrientationReference for RollSine {
    fn sample(&self, t: f64) -> AngularSample {
        let (rpy, rpy_dot, rpy_ddot) = self.euler(t);
        let T = t_omega(&rpy);
        AngularSample { R: eul2rot(&rpy), rpy, omega: T * rpy_dot, omega_dot: T * rpy_ddot + t_omega_dot(&rpy, &rpy_dot) * rpy_dot }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::fd_check;

    #[test]
    fn lab_roll_sine_values_at_known_times() {
        let rpy0 = Vector3::new(0.1, -0.2, 0.3);
        let r = RollSine::lab(rpy0);
        let s = r.sample(0.0);
        assert_eq!(s.rpy, rpy0);
        assert!((s.R - eul2rot(&rpy0)).norm() < 1e-15);
        // ω(0) = T_ω(rpy0)·(2.2π, 0, 0): the first column of T_ω, scaled
        let T = t_omega(&rpy0);
        assert!((s.omega - T.column(0) * (2.2 * PI)).norm() < 1e-14);
        // t = π/2: roll at its peak, rate 0, rpÿ = −2.2π on roll
        let (rpy, rd, rdd) = r.euler(PI / 2.0);
        assert!((rpy - (rpy0 + Vector3::new(2.2 * PI, 0.0, 0.0))).norm() < 1e-14);
        assert!(rd.norm() < 1e-14);
        assert!((rdd - Vector3::new(-2.2 * PI, 0.0, 0.0)).norm() < 1e-14);
        let s = r.sample(PI / 2.0);
        assert!(s.omega.norm() < 1e-14);
        assert!((s.omega_dot - t_omega(&rpy).column(0) * (-2.2 * PI)).norm() < 1e-13);
    }

    #[test]
    fn euler_rates_match_finite_differences_of_the_angles() {
        let r = RollSine::lab(Vector3::new(0.1, -0.2, 0.3));
        let h = 1e-5;
        for t in fd_check::times(0.0, 10.0, 50) {
            let (m, _, _) = r.euler(t - h);
            let (p, _, _) = r.euler(t + h);
            let (_, rd, rdd) = r.euler(t);
            let (_, rdm, _) = r.euler(t - h);
            let (_, rdp, _) = r.euler(t + h);
            assert!(((p - m) / (2.0 * h) - rd).norm() < 1e-8, "t = {t}");
            assert!(((rdp - rdm) / (2.0 * h) - rdd).norm() < 1e-8, "t = {t}");
        }
    }

    #[test]
    fn omega_and_omega_dot_match_finite_differences_of_the_rotation() {
        // the lab's roll sine about a general initial orientation ...
        let r = RollSine::lab(Vector3::new(0.4, 0.6, -1.1));
        fd_check::angular(&r, &fd_check::times(0.0, 10.0, 200), 1e-5, 1e-7);
        // ... and all three angles moving, so T_ω and Ṫ_ω are fully exercised
        let r = RollSine {
            rpy0: Vector3::new(0.2, 0.3, -0.5),
            amplitude: Vector3::new(1.0, 0.5, 2.0),
            angular_frequency: Vector3::new(1.0, 2.0, 0.5),
        };
        fd_check::angular(&r, &fd_check::times(0.0, 10.0, 200), 1e-5, 1e-7);
    }
}
