//! Step position reference (lab 1.2).

use nalgebra::Vector3;

use super::{LinearSample, PositionReference};

/// `p_d = p0 + offset` for `t > time` (strictly), else `p0`; `v = a = 0`
/// everywhere (the step has no consistent derivative: the controller sees
/// it through the position error only).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// Set-point before the step (m).
    pub p0: Vector3<f64>,
    /// Jump added after `time` (m).
    pub offset: Vector3<f64>,
    /// Time of the step (s); the new value holds for `t > time`.
    pub time: f64,
}

impl Step {
    /// Lab 1.2 offset: 0.1 m along z.
    pub const LAB_OFFSET: [f64; 3] = [0.0, 0.0, 0.1];
    /// Lab 1.2: the step is at 2.0 s.
    pub const LAB_TIME: f64 = 2.0;

    /// The lab's step from `p0`: +0.1 m in z after 2.0 s.
    pub fn lab(p0: Vector3<f64>) -> Self {
        Self { p0, offset: Vector3::from(Self::LAB_OFFSET), time: Self::LAB_TIME }
    }
}

impl PositionReference for Step {
    fn sample(&self, t: f64) -> LinearSample {
        if t > self.time {
            LinearSample::at_rest(self.p0 + self.offset)
        } else {
            LinearSample::at_rest(self.p0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::fd_check;

    #[test]
    fn lab_step_jumps_strictly_after_two_seconds() {
        let p0 = Vector3::new(0.5, 0.2, 0.3);
        let r = Step::lab(p0);
        assert_eq!(r.sample(0.0), LinearSample::at_rest(p0));
        assert_eq!(r.sample(1.999), LinearSample::at_rest(p0));
        assert_eq!(r.sample(2.0), LinearSample::at_rest(p0), "at t = 2.0 the step has not happened yet");
        let after = LinearSample::at_rest(Vector3::new(0.5, 0.2, 0.3 + 0.1));
        assert_eq!(r.sample(2.0 + 1e-9), after);
        assert_eq!(r.sample(2.001), after);
        assert_eq!(r.sample(5.0), after);
    }

    #[test]
    fn step_derivatives_are_zero_away_from_the_jump() {
        let r = Step::lab(Vector3::new(0.5, 0.2, 0.3));
        fd_check::linear(&r, &fd_check::times(0.0, 1.99, 20), 1e-5, 1e-12);
        fd_check::linear(&r, &fd_check::times(2.01, 5.0, 20), 1e-5, 1e-12);
    }
}
