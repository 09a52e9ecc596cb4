//! Constant position reference (lab 2.3, the external-force test).

use nalgebra::Vector3;

use super::{LinearSample, PositionReference};

/// `p_d = p0`, `v = a = 0` at all times.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Constant {
    /// The set-point (m).
    pub p0: Vector3<f64>,
}

impl PositionReference for Constant {
    fn sample(&self, _t: f64) -> LinearSample {
        LinearSample::at_rest(self.p0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::fd_check;

    #[test]
    fn constant_is_p0_at_rest_at_all_times() {
        let p0 = Vector3::new(0.1, -0.2, 0.3);
        let r = Constant { p0 };
        for &t in &[-1.0, 0.0, 1.0, 2.0, 1e9] {
            assert_eq!(r.sample(t), LinearSample::at_rest(p0));
        }
        fd_check::linear(&r, &fd_check::times(0.0, 5.0, 10), 1e-5, 1e-12);
    }
}
