//! Sinusoidal position reference (lab 1.1).

use nalgebra::Vector3;
use std::f64::consts::PI;

use super::{LinearSample, PositionReference};

/// `p_d = p0 + A∘sin(2π f t + φ)` per axis while `t < stop_time`, then `p0`
/// at rest (lab 1.1: the sine stops after 4 s and the reference holds p0).
///
/// `v = A∘2πf∘cos(·)`, `a = −A∘(2πf)²∘sin(·)`; after `stop_time`, `v = a = 0`.
/// With the lab's numbers (1.5 Hz, stop at 4 s, φ = 0) the position is
/// continuous at the stop, the velocity is not.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sine {
    /// Centre of the oscillation and the set-point after `stop_time` (m).
    pub p0: Vector3<f64>,
    /// Amplitude per axis (m).
    pub amplitude: Vector3<f64>,
    /// Frequency per axis (Hz) (not rad/s).
    pub frequency: Vector3<f64>,
    /// Phase per axis (rad).
    pub phase: Vector3<f64>,
    /// Time from which the reference is `p0` at rest (s).
    pub stop_time: f64,
}

impl Sine {
    /// Lab 1.1 amplitude: 0.1 m along x.
    pub const LAB_AMPLITUDE: [f64; 3] = [0.1, 0.0, 0.0];
    /// Lab 1.1 frequency: 1.5 Hz along x.
    pub const LAB_FREQUENCY: [f64; 3] = [1.5, 0.0, 0.0];
    /// Lab 1.1: the sine stops at 4.0 s.
    pub const LAB_STOP_TIME: f64 = 4.0;

    /// The lab's sine about `p0`: 0.1 m, 1.5 Hz along x, phase 0, stop at 4 s.
    pub fn lab(p0: Vector3<f64>) -> Self {
        Self {
            p0,
            amplitude: Vector3::from(Self::LAB_AMPLITUDE),
            frequency: Vector3::from(Self::LAB_FREQUENCY),
            phase: Vector3::zeros(),
            stop_time: Self::LAB_STOP_TIME,
        }
    }
}

impl PositionReference for Sine {
    fn sample(&self, t: f64) -> LinearSample {
        // `t < stop_time` is false for a NaN t too: at rest at p0.
        if t >= self.stop_time || t.is_nan() {
            return LinearSample::at_rest(self.p0);
        }
        let w = self.frequency * (2.0 * PI);
        let arg = w * t + self.phase;
        let s = arg.map(f64::sin);
        let c = arg.map(f64::cos);
        let aw = self.amplitude.component_mul(&w);
        LinearSample { p: self.p0 + self.amplitude.component_mul(&s), v: aw.component_mul(&c), a: -aw.component_mul(&w).component_mul(&s) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::fd_check;

    fn p0() -> Vector3<f64> {
        Vector3::new(0.576501, 0.19145, 0.363721)
    }

    #[test]
    fn lab_sine_starts_at_p0_moving_and_peaks_at_one_sixth_of_a_second() {
        let r = Sine::lab(p0());
        let s = r.sample(0.0);
        assert!((s.p - p0()).norm() < 1e-15);
        // v(0) = 0.1·2π·1.5 = 0.3π along x
        assert!((s.v - Vector3::new(0.3 * PI, 0.0, 0.0)).norm() < 1e-14);
        assert!(s.a.norm() < 1e-15);
        // quarter period of 1.5 Hz: t = 1/6 s, p = p0 + (0.1, 0, 0), v = 0, a = −0.1(3π)²
        let s = r.sample(1.0 / 6.0);
        assert!((s.p - (p0() + Vector3::new(0.1, 0.0, 0.0))).norm() < 1e-15);
        assert!(s.v.norm() < 1e-14);
        assert!((s.a - Vector3::new(-0.1 * 9.0 * PI * PI, 0.0, 0.0)).norm() < 1e-12);
        // y and z stay at p0
        for k in 0..400 {
            let s = r.sample(k as f64 * 0.01);
            assert_eq!((s.p.y, s.p.z, s.v.y, s.v.z, s.a.y, s.a.z), (p0().y, p0().z, 0.0, 0.0, 0.0, 0.0));
        }
    }

    #[test]
    fn lab_sine_holds_p0_at_rest_from_the_stop_time() {
        let r = Sine::lab(p0());
        let before = r.sample(4.0 - 1e-9);
        assert!(before.v.x > 0.9, "still moving just before the stop: {:?}", before.v);
        for &t in &[4.0, 4.0 + 1e-12, 4.5, 5.0, 1e6] {
            assert_eq!(r.sample(t), LinearSample::at_rest(p0()), "t = {t}");
        }
        // a NaN time gives the safe answer, p0 at rest
        assert_eq!(r.sample(f64::NAN), LinearSample::at_rest(p0()));
        // position is continuous at the stop (sin(12π) = 0)
        assert!((before.p - p0()).norm() < 1e-9);
    }

    #[test]
    fn sine_derivatives_match_finite_differences() {
        let r = Sine {
            p0: p0(),
            amplitude: Vector3::new(0.1, -0.05, 0.02),
            frequency: Vector3::new(1.5, 0.7, 2.0),
            phase: Vector3::new(0.0, 0.3, -1.0),
            stop_time: 4.0,
        };
        fd_check::linear(&r, &fd_check::times(0.0, 4.0 - 1e-3, 97), 1e-5, 1e-7);
        fd_check::linear(&Sine::lab(p0()), &fd_check::times(0.0, 4.0 - 1e-3, 97), 1e-5, 1e-7);
        // and after the stop (all zero)
        fd_check::linear(&r, &fd_check::times(4.0 + 1e-3, 5.0, 10), 1e-5, 1e-12);
    }
}
