//! Simulated time in message stamps ([`StepClock`]): a stamp is step k
//! times dt in whole nanoseconds, and the time read back from it is the
//! simulator's own `t` (dt added k times from 0), bit for bit, so a
//! controller across a topic computes what the offline runner computes.

use crate::error::{Error, Result};

/// Longest run of additions [`StepClock`] does to reach a step; beyond it
/// a stamp is taken as plain seconds (a wall-clock stamp that happens to
/// fall on the grid would otherwise mean 10¹² additions).
pub const MAX_CLOCK_ADVANCE: u64 = 10_000_000;

/// Simulated time on a grid of steps of dt, as carried by message stamps.
///
/// The simulator's time after k steps is `t = 0 + dt + dt + …` (k
/// additions), which is not exactly `k·dt` and not a whole number of
/// nanoseconds. A stamp is therefore `k · dt_ns` (dt rounded to whole
/// nanoseconds), which identifies k exactly, and [`StepClock::time_of_stamp`]
/// returns the simulator's accumulated t for it. Stamps off the grid (from
/// another publisher) are read as plain seconds.
#[derive(Debug, Clone, PartialEq)]
pub struct StepClock {
    dt: f64,
    dt_ns: i64,
    k: u64,
    t: f64,
}

impl StepClock {
    /// A clock with step `dt` (s, finite, ≥ 1 ns).
    pub fn new(dt: f64) -> Result<Self> {
        let dt_ns = (dt * 1e9).round();
        if !(dt.is_finite() && dt_ns >= 1.0 && dt_ns < i64::MAX as f64) {
            return Err(Error::Config(format!("`dt` = {dt} must be finite and at least 1 ns")));
        }
        Ok(Self { dt, dt_ns: dt_ns as i64, k: 0, t: 0.0 })
    }

    /// The step (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The stamp of step k, in nanoseconds.
    pub fn stamp_nanos(&self, k: u64) -> i64 {
        (k as i64).saturating_mul(self.dt_ns)
    }

    /// The simulator's time after k steps: dt added k times to 0.
    pub fn time_of_step(&mut self, k: u64) -> f64 {
        if k < self.k {
            self.k = 0;
            self.t = 0.0;
        }
        while self.k < k {
            self.t += self.dt;
            self.k += 1;
        }
        self.t
    }

    /// The step a stamp is on, if it is on the grid (and near enough to be
    /// reached, see [`MAX_CLOCK_ADVANCE`]).
    pub fn step_of_stamp(&self, nanos: i64) -> Option<u64> {
        if nanos < 0 || nanos % self.dt_ns != 0 {
            return None;
        }
        let k = (nanos / self.dt_ns) as u64;
        let from = if k >= self.k { self.k } else { 0 };
        (k - from <= MAX_CLOCK_ADVANCE).then_some(k)
    }

    /// The time a stamp stands for: the simulator's t for a stamp on the
    /// grid, else the stamp in seconds.
    pub fn time_of_stamp(&mut self, nanos: i64) -> f64 {
        match self.step_of_stamp(nanos) {
            Some(k) => self.time_of_step(k),
            None => nanos as f64 / 1e9,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ur5() -> crate::Model {
        crate::model::load_model(None).unwrap()
    }

    #[test]
    fn a_stamp_on_the_grid_gives_back_the_simulators_time_bit_for_bit() {
        use crate::sim::{SimConfig, SimState, Simulator};
        let model = ur5();
        let frame = model.frame_id("ee_link").unwrap();
        let mut sim = Simulator::new(&model, frame, SimConfig::default()).unwrap();
        let mut state = SimState::at_rest(&crate::experiment::LAB_Q0);
        let mut clock = StepClock::new(1e-3).unwrap();
        let mut tau = vec![0.0; 6];
        for k in 0..3000u64 {
            let stamp = clock.stamp_nanos(k);
            assert_eq!(stamp, k as i64 * 1_000_000);
            assert_eq!(clock.time_of_stamp(stamp).to_bits(), state.t.to_bits(), "step {k}");
            sim.hold_torque(&model, &state, 5.0, &mut tau).unwrap();
            sim.step(&model, &mut state, &tau).unwrap();
        }
        // k·dt is not the accumulated time: the difference is why stamps
        // carry the step.
        assert_ne!(clock.time_of_step(2000), 2.0);
        // Backwards (a new run) starts again from 0; off the grid and far
        // away are plain seconds.
        assert_eq!(clock.time_of_stamp(0), 0.0);
        assert_eq!(clock.time_of_stamp(1_500_000_123), 1.500000123);
        assert_eq!(clock.time_of_stamp(-1_000_000), -1e-3);
        assert_eq!(clock.step_of_stamp(1_700_000_000_000_000_000), None);
        assert!(StepClock::new(0.0).is_err() && StepClock::new(f64::NAN).is_err());
    }
}
