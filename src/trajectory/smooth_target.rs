//! A smooth move to a new pose: a minimum-jerk (quintic) blend from the
//! pose the reference had when the target arrived to the target pose, so a
//! new set-point is not a step (as franka_ros filters its targets).
//!
//! With τ = (t − t₀)/T clamped to [0, 1] and s(τ) = 10τ³ − 15τ⁴ + 6τ⁵:
//! p = p_a + s·(p_b − p_a); R = R_a·Exp(s·θ) with θ = Log(R_aᵀ R_b)
//! (body frame), so ω = R_a θ ṡ and ω̇ = R_a θ s̈ in the world frame.

use nalgebra::{Matrix3, Vector3};

use super::{AngularSample, LinearSample, OrientationReference, PositionReference};
use crate::orientation::{angle_axis_atan2, exp_so3, rot2eul};

/// Minimum-jerk move from one pose to another, in both position and
/// orientation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmoothTarget {
    /// Start time (s).
    pub t0: f64,
    /// Duration (s), > 0.
    pub duration: f64,
    /// Start position.
    pub p_a: Vector3<f64>,
    /// Target position.
    pub p_b: Vector3<f64>,
    /// Start orientation.
    pub R_a: Matrix3<f64>,
    /// Rotation vector from R_a to the target, in the R_a frame.
    pub theta: Vector3<f64>,
}

impl SmoothTarget {
    /// A move starting at `t0` from (p_a, R_a) to (p_b, R_b) in `duration`.
    pub fn new(t0: f64, duration: f64, p_a: Vector3<f64>, R_a: Matrix3<f64>, p_b: Vector3<f64>, R_b: Matrix3<f64>) -> Self {
        let theta = angle_axis_atan2(&(R_a.transpose() * R_b));
        Self { t0, duration: duration.max(1e-6), p_a, p_b, R_a, theta }
    }

    /// s, ṡ, s̈ at time t.
    fn profile(&self, t: f64) -> (f64, f64, f64) {
        let tau = ((t - self.t0) / self.duration).clamp(0.0, 1.0);
        if !(t > self.t0) || tau >= 1.0 {
            return (if tau >= 1.0 { 1.0 } else { 0.0 }, 0.0, 0.0);
        }
        let T = self.duration;
        let (t2, t3) = (tau * tau, tau * tau * tau);
        let s = 10.0 * t3 - 15.0 * t3 * tau + 6.0 * t3 * t2;
        let sd = (30.0 * t2 - 60.0 * t3 + 30.0 * t2 * t2) / T;
        let sdd = (60.0 * tau - 180.0 * t2 + 120.0 * t3) / (T * T);
        (s, sd, sdd)
    }

    /// Orientation at time t.
    pub fn rotation(&self, t: f64) -> Matrix3<f64> {
        let (s, _, _) = self.profile(t);
        self.R_a * exp_so3(&(self.theta * s))
    }
}

impl PositionReference for SmoothTarget {
    fn sample(&self, t: f64) -> LinearSample {
        let (s, sd, sdd) = self.profile(t);
        let d = self.p_b - self.p_a;
        LinearSample { p: self.p_a + d * s, v: d * sd, a: d * sdd }
    }
}

impl OrientationReference for SmoothTarget {
    fn sample(&self, t: f64) -> AngularSample {
        let (_, sd, sdd) = self.profile(t);
        let R = self.rotation(t);
        let w = self.R_a * self.theta;
        AngularSample { R, rpy: rot2eul(&R), omega: w * sd, omega_dot: w * sdd }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::orientation::eul2rot;

    #[test]
    fn smooth_target_starts_and_ends_at_rest_with_consistent_derivatives() {
        let Ra = eul2rot(&Vector3::new(0.1, -0.2, 0.3));
        let Rb = eul2rot(&Vector3::new(-0.5, 0.4, 1.2));
        let m = SmoothTarget::new(1.0, 2.0, Vector3::new(0.1, 0.2, 0.3), Ra, Vector3::new(0.5, -0.1, 0.6), Rb);
        let a = PositionReference::sample(&m, 0.5);
        assert_eq!(a.p, Vector3::new(0.1, 0.2, 0.3));
        assert_eq!(a.v, Vector3::zeros());
        let b = PositionReference::sample(&m, 3.5);
        assert!((b.p - Vector3::new(0.5, -0.1, 0.6)).norm() < 1e-15);
        assert!((m.rotation(3.5) - Rb).norm() < 1e-12);
        let h = 1e-5;
        for &t in &[1.3, 1.9, 2.4, 2.95] {
            let (pm, pp) = (PositionReference::sample(&m, t - h), PositionReference::sample(&m, t + h));
            let s = PositionReference::sample(&m, t);
            assert!(((pp.p - pm.p) / (2.0 * h) - s.v).norm() < 1e-8);
            assert!(((pp.v - pm.v) / (2.0 * h) - s.a).norm() < 1e-6);
            let o = OrientationReference::sample(&m, t);
            let dR = (m.rotation(t + h) - m.rotation(t - h)) / (2.0 * h);
            let W = dR * o.R.transpose();
            let w = Vector3::new(W[(2, 1)] - W[(1, 2)], W[(0, 2)] - W[(2, 0)], W[(1, 0)] - W[(0, 1)]) * 0.5;
            assert!((w - o.omega).norm() < 1e-7, "omega {w} vs {}", o.omega);
            let (om, op) = (OrientationReference::sample(&m, t - h), OrientationReference::sample(&m, t + h));
            assert!(((op.omega - om.omega) / (2.0 * h) - o.omega_dot).norm() < 1e-5);
        }
    }
}
