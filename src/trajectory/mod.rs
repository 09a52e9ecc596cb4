//! Reference trajectories that return the value and its derivatives
//! together, so the feed-forward terms are always consistent with the
//! set-point (lab 1.1, 1.2, 3.1–3.3, 3.6).
//!
//! * Position references ([`PositionReference`]) give a [`LinearSample`]:
//!   `p`, `ṗ = v`, `p̈ = a`, world frame.
//! * Orientation references ([`OrientationReference`]) give an
//!   [`AngularSample`]: `w_R_d`, its ZYX Euler angles (for logs and plots),
//!   and `ω_d`, `ω̇_d` in the **world frame**.
//!
//! One file per kind: [`Sine`], [`Step`], [`Constant`] (position) and
//! [`FixedRotation`], [`EulerSetpoint`], [`RollSine`] (orientation). The
//! YAML presets ([`PositionReferenceConfig`], [`OrientationReferenceConfig`])
//! build them around the initial pose, which comes from forward kinematics
//! at `q0` at run time.
//!
//! `sample` is cheap, allocation-free and pure: the same `t` always gives
//! the same sample, so a reference can be shared between threads.

mod config;
mod constant;
mod euler_setpoint;
mod fixed_rotation;
mod roll_sine;
mod sine;
mod smooth_target;
mod step;

pub use config::{
    ConstantConfig, EulerSetpointConfig, FixedRotationConfig, HoldConfig, OrientationReferenceConfig, PositionReferenceConfig,
    RollSineConfig, SineConfig, StepConfig,
};
pub use constant::Constant;
pub use euler_setpoint::EulerSetpoint;
pub use fixed_rotation::FixedRotation;
pub use roll_sine::RollSine;
pub use sine::Sine;
pub use smooth_target::SmoothTarget;
pub use step::Step;

use nalgebra::{Matrix3, Vector3};

/// A position set-point with its first two time derivatives, world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearSample {
    /// Desired position `p_d` (m).
    pub p: Vector3<f64>,
    /// Desired velocity `ṗ_d` (m/s).
    pub v: Vector3<f64>,
    /// Desired acceleration `p̈_d` (m/s²).
    pub a: Vector3<f64>,
}

impl LinearSample {
    /// At rest at `p`: zero velocity and acceleration.
    pub fn at_rest(p: Vector3<f64>) -> Self {
        Self { p, v: Vector3::zeros(), a: Vector3::zeros() }
    }
}

/// An orientation set-point with its angular velocity and acceleration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AngularSample {
    /// Desired orientation `w_R_d` (desired frame in the world).
    pub R: Matrix3<f64>,
    /// ZYX Euler angles [roll, pitch, yaw] of the reference, for logs and
    /// plots: the angles the reference is defined by where it has them
    /// (continuous, not wrapped), else `rot2eul(R)`.
    pub rpy: Vector3<f64>,
    /// Desired angular velocity `ω_d`, world frame (rad/s).
    pub omega: Vector3<f64>,
    /// Desired angular acceleration `ω̇_d`, world frame (rad/s²).
    pub omega_dot: Vector3<f64>,
}

impl AngularSample {
    /// At rest at `R`, with Euler angles `rpy`: zero ω and ω̇.
    pub fn at_rest(R: Matrix3<f64>, rpy: Vector3<f64>) -> Self {
        Self { R, rpy, omega: Vector3::zeros(), omega_dot: Vector3::zeros() }
    }
}

/// A reference for the end-effector position.
pub trait PositionReference: Send + Sync {
    /// The set-point and its derivatives at time `t` (s).
    fn sample(&self, t: f64) -> LinearSample;
}

/// A reference for the end-effector orientation.
pub trait OrientationReference: Send + Sync {
    /// The set-point and its derivatives at time `t` (s).
    fn sample(&self, t: f64) -> AngularSample;
}

impl<T: PositionReference + ?Sized> PositionReference for Box<T> {
    fn sample(&self, t: f64) -> LinearSample {
        (**self).sample(t)
    }
}

impl<T: OrientationReference + ?Sized> OrientationReference for Box<T> {
    fn sample(&self, t: f64) -> AngularSample {
        (**self).sample(t)
    }
}

/// Checks shared by the tests of every reference: derivatives against
/// central finite differences of the value.
#[cfg(test)]
pub(crate) mod fd_check {
    use super::*;
    use crate::orientation::{eul2rot, unskew};

    /// `v` ≈ (p(t+h) − p(t−h))/2h and `a` ≈ the same of `v`, to
    /// `tol·(1 + |value|)`, at each of `times`.
    pub(crate) fn linear(r: &dyn PositionReference, times: &[f64], h: f64, tol: f64) {
        for &t in times {
            let (m, s, p) = (r.sample(t - h), r.sample(t), r.sample(t + h));
            let v_fd = (p.p - m.p) / (2.0 * h);
            let a_fd = (p.v - m.v) / (2.0 * h);
            assert!((v_fd - s.v).norm() < tol * (1.0 + s.v.norm()), "t = {t}: v {:?} vs finite difference {:?}", s.v, v_fd);
            assert!((a_fd - s.a).norm() < tol * (1.0 + s.a.norm()), "t = {t}: a {:?} vs finite difference {:?}", s.a, a_fd);
        }
    }

    /// `R` is a rotation equal to `eul2rot(rpy)`, `ω` ≈ unskew(Ṙ·Rᵀ) with Ṙ
    /// by central differences, and `ω̇` ≈ the central difference of `ω`.
    pub(crate) fn angular(r: &dyn OrientationReference, times: &[f64], h: f64, tol: f64) {
        for &t in times {
            let (m, s, p) = (r.sample(t - h), r.sample(t), r.sample(t + h));
            let ortho = (s.R.transpose() * s.R - Matrix3::identity()).norm();
            assert!(ortho < 1e-12 && (s.R.determinant() - 1.0).abs() < 1e-12, "t = {t}: not a rotation");
            assert!((eul2rot(&s.rpy) - s.R).norm() < 1e-12, "t = {t}: rpy does not describe R");
            let Rdot = (p.R - m.R) / (2.0 * h);
            let omega_fd = unskew(&(Rdot * s.R.transpose()));
            let omega_dot_fd = (p.omega - m.omega) / (2.0 * h);
            assert!(
                (omega_fd - s.omega).norm() < tol * (1.0 + s.omega.norm()),
                "t = {t}: omega {:?} vs finite difference {:?}",
                s.omega,
                omega_fd
            );
            assert!(
                (omega_dot_fd - s.omega_dot).norm() < tol * (1.0 + s.omega_dot.norm()),
                "t = {t}: omega_dot {:?} vs finite difference {:?}",
                s.omega_dot,
                omega_dot_fd
            );
        }
    }

    /// `n` times evenly spread over the open interval (`a`, `b`).
    pub(crate) fn times(a: f64, b: f64, n: usize) -> Vec<f64> {
        (1..=n).map(|k| a + (b - a) * k as f64 / (n + 1) as f64).collect()
    }
}
