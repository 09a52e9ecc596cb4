//! The nodes' watchdogs on their input streams: the controller's on its
//! joint states ([`StaleWatch`], `~state_timeout`) and the simulator's
//! hold-on-silence on its commands ([`Watchdog`], `~watchdog_timeout`).

use crate::error::{Error, Result};

/// The controller's watchdog on its input (`~state_timeout`): stale when no
/// state was accepted for `timeout` s of wall clock since the last one
/// (never before the first). Times are seconds on one monotonic clock.
#[derive(Debug, Clone, PartialEq)]
pub struct StaleWatch {
    timeout: f64,
    last: Option<f64>,
    stale: bool,
    /// Stale periods so far.
    pub stale_periods: u64,
}

impl StaleWatch {
    /// A watch with `timeout` s (finite, > 0).
    pub fn new(timeout: f64) -> Result<Self> {
        if !(timeout.is_finite() && timeout > 0.0) {
            return Err(Error::Config(format!("`state_timeout` = {timeout} must be finite and > 0")));
        }
        Ok(Self { timeout, last: None, stale: false, stale_periods: 0 })
    }

    /// A state was accepted at `now`; true if that ends a stale period.
    pub fn fed(&mut self, now: f64) -> bool {
        self.last = Some(now);
        std::mem::replace(&mut self.stale, false)
    }

    /// True if at `now` the states have just gone stale.
    pub fn poll(&mut self, now: f64) -> bool {
        let gone = !self.stale && self.last.is_some_and(|t| now - t > self.timeout);
        if gone {
            self.stale = true;
            self.stale_periods += 1;
        }
        gone
    }

    /// The timeout (s).
    pub fn timeout(&self) -> f64 {
        self.timeout
    }

    /// Whether the states are stale.
    pub fn is_stale(&self) -> bool {
        self.stale
    }

    /// Seconds since the last accepted state at `now` (None before one).
    pub fn age(&self, now: f64) -> Option<f64> {
        self.last.map(|t| now - t)
    }
}

/// is at most `timeout` seconds old (times in seconds on any monotonic
/// clock the caller chooses).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Watchdog {
    /// Longest accepted silence (s).
    pub timeout: f64,
    last: Option<f64>,
}

impl Watchdog {
    /// A watchdog that has seen nothing yet (so it is not fresh).
    pub fn new(timeout: f64) -> Self {
        Self { timeout, last: None }
    }

    /// A command arrived at `now`.
    pub fn feed(&mut self, now: f64) {
        self.last = Some(now);
    }

    /// Whether a command arrived within the timeout before `now`.
    pub fn is_fresh(&self, now: f64) -> bool {
        self.last.is_some_and(|t| now - t <= self.timeout)
    }

    /// Seconds since the last command at `now` (None before one).
    pub fn age(&self, now: f64) -> Option<f64> {
        self.last.map(|t| now - t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_state_watch_goes_stale_after_the_timeout_and_says_when_states_return() {
        let mut w = StaleWatch::new(0.05).unwrap();
        assert!(!w.poll(10.0), "never stale before the first state");
        assert!(!w.fed(10.0));
        assert!(!w.poll(10.049));
        assert!(w.poll(10.0501));
        assert!(w.is_stale() && !w.poll(11.0), "once per period");
        assert!(w.fed(11.0) && !w.is_stale());
        assert!(!w.fed(11.001));
        assert_eq!((w.stale_periods, w.age(11.011).map(|a| (a * 1e3).round())), (1, Some(10.0)));
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(StaleWatch::new(bad).unwrap_err().to_string().contains("state_timeout"));
        }
    }
}

#[test]
fn the_watchdog_is_fresh_only_within_its_timeout() {
    let mut w = Watchdog::new(0.1);
    assert!(!w.is_fresh(0.0));
    w.feed(1.0);
    assert!(w.is_fresh(1.05));
    assert!(w.is_fresh(1.09));
    assert!(!w.is_fresh(1.2));
    assert_eq!(w.age(1.25), Some(0.25));
    assert_eq!(Watchdog::new(0.1).age(1.0), None);
}
