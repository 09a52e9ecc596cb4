//! The simulator node's timing for the speed bench (`~stats_file`):
//! state-to-command latency and missed cycles ([`CycleStats`]), without
//! allocating while it records.

/// How many recent sends [`CycleStats`] remembers: an answer to a state
/// older than this is counted as unmatched, not timed.
pub const CYCLE_STATS_WINDOW: usize = 64;

#[derive(Debug, Clone, Copy, Default)]
struct SentState {
    step: u64,
    at_ns: u64,
    sent: bool,
    answered: bool,
}

/// Timing of a loop that sends state k and is answered by a command for k
/// (the simulator node and the controller across a topic), for the speed
/// bench. Times are nanoseconds on one monotonic clock, from any origin.
///
/// Definitions (counting starts with the first state answered; steps
/// before it are warm-up, while the other side connects):
///
/// * **latency** of state k: the arrival of the first command answering k
///   minus the (first) send of state k;
/// * **missed command**: when step k starts (the step that should apply
///   the command answering state k), that command has not arrived, so the
///   step runs on an older one; an answer arriving later is still timed;
/// * **late cycle**: step k started more than one period after its
///   deadline;
/// * **missed cycle**: a step with a missed command, a late start, or both.
///
/// [`CycleStats::new`] allocates everything; recording never allocates.
/// Latencies beyond the capacity are counted (`not_kept`) but not kept.
#[derive(Debug, Clone)]
pub struct CycleStats {
    period_ns: u64,
    latencies_ns: Vec<u32>,
    not_kept: u64,
    recent: [SentState; CYCLE_STATS_WINDOW],
    started: bool,
    warmup_steps: u64,
    steps: u64,
    missed_commands: u64,
    late_cycles: u64,
    missed_cycles: u64,
    max_lateness_ns: u64,
    unmatched: u64,
}

/// What [`CycleStats`] measured; latencies in µs (None when none was
/// timed).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct CycleSummary {
    /// Steps counted (after the warm-up).
    pub steps: u64,
    /// Steps before the first answered state.
    pub warmup_steps: u64,
    /// Latencies timed.
    pub answered: u64,
    /// Median latency (nearest rank).
    pub latency_p50_us: Option<f64>,
    /// 99th percentile latency (nearest rank).
    pub latency_p99_us: Option<f64>,
    /// Largest latency.
    pub latency_max_us: Option<f64>,
    /// Mean latency.
    pub latency_mean_us: Option<f64>,
    /// Steps that started without the command answering their state.
    pub missed_commands: u64,
    /// Steps that started more than one period after their deadline.
    pub late_cycles: u64,
    /// Steps with a missed command or a late start.
    pub missed_cycles: u64,
    /// The latest start of a step after its deadline (µs).
    pub max_lateness_us: f64,
    /// Commands for states not sent, or sent too long ago to be matched.
    pub unmatched: u64,
    /// Latencies timed beyond the capacity, left out of the percentiles.
    pub not_kept: u64,
}

impl CycleStats {
    /// Stats for a loop of period `period_s` keeping up to `capacity`
    /// latencies.
    pub fn new(period_s: f64, capacity: usize) -> Self {
        let period_ns = if period_s.is_finite() && period_s > 0.0 { (period_s * 1e9).min(u64::MAX as f64) as u64 } else { 0 };
        Self {
            period_ns,
            latencies_ns: Vec::with_capacity(capacity),
            not_kept: 0,
            recent: [SentState::default(); CYCLE_STATS_WINDOW],
            started: false,
            warmup_steps: 0,
            steps: 0,
            missed_commands: 0,
            late_cycles: 0,
            missed_cycles: 0,
            max_lateness_ns: 0,
            unmatched: 0,
        }
    }

    fn slot(&mut self, k: u64) -> &mut SentState {
        &mut self.recent[(k % CYCLE_STATS_WINDOW as u64) as usize]
    }

    /// State k went out at `at_ns` (a resend of k keeps the first time).
    pub fn sent(&mut self, k: u64, at_ns: u64) {
        let slot = self.slot(k);
        if !(slot.sent && slot.step == k) {
            *slot = SentState { step: k, at_ns, sent: true, answered: false };
        }
    }

    /// A command answering state k arrived at `at_ns`. Repeats are
    /// ignored.
    pub fn answered(&mut self, k: u64, at_ns: u64) {
        let slot = self.slot(k);
        if !(slot.sent && slot.step == k) {
            self.unmatched += 1;
            return;
        }
        if slot.answered {
            return;
        }
        slot.answered = true;
        let latency = at_ns.saturating_sub(slot.at_ns);
        self.started = true;
        if self.latencies_ns.len() < self.latencies_ns.capacity() {
            self.latencies_ns.push(latency.min(u32::MAX as u64) as u32);
        } else {
            self.not_kept += 1;
        }
    }

    /// Step k (from state k to k + 1) starts, `lateness_ns` after its
    /// deadline (0 when on time or not paced).
    pub fn step_starts(&mut self, k: u64, lateness_ns: u64) {
        if !self.started {
            self.warmup_steps += 1;
            return;
        }
        let slot = *self.slot(k);
        let missed = !(slot.sent && slot.step == k && slot.answered);
        let late = lateness_ns > self.period_ns;
        self.steps += 1;
        self.missed_commands += missed as u64;
        self.late_cycles += late as u64;
        self.missed_cycles += (missed || late) as u64;
        self.max_lateness_ns = self.max_lateness_ns.max(lateness_ns);
    }

    /// Starts a new window: the counts and the latencies kept go back to
    /// zero (the capacity stays), the states sent and whether the warm-up
    /// is over are kept, so an answer to a state of the last window is
    /// still matched.
    pub fn clear(&mut self) {
        self.latencies_ns.clear();
        self.not_kept = 0;
        self.warmup_steps = 0;
        self.steps = 0;
        self.missed_commands = 0;
        self.late_cycles = 0;
        self.missed_cycles = 0;
        self.max_lateness_ns = 0;
        self.unmatched = 0;
    }

    /// The figures (sorts the kept latencies in place; no allocation).
    pub fn summary(&mut self) -> CycleSummary {
        let lat = &mut self.latencies_ns;
        lat.sort_unstable();
        let us = |ns: u32| ns as f64 / 1e3;
        // Nearest rank: the smallest value with at least p of them at or below it.
        let rank = |p: f64| -> Option<f64> {
            let n = lat.len();
            (n > 0).then(|| us(lat[((p * n as f64).ceil() as usize).clamp(1, n) - 1]))
        };
        let mean = (!lat.is_empty()).then(|| lat.iter().map(|&x| x as f64).sum::<f64>() / lat.len() as f64 / 1e3);
        CycleSummary {
            steps: self.steps,
            warmup_steps: self.warmup_steps,
            answered: lat.len() as u64 + self.not_kept,
            latency_p50_us: rank(0.50),
            latency_p99_us: rank(0.99),
            latency_max_us: lat.last().map(|&x| us(x)),
            latency_mean_us: mean,
            missed_commands: self.missed_commands,
            late_cycles: self.late_cycles,
            missed_cycles: self.missed_cycles,
            max_lateness_us: self.max_lateness_ns as f64 / 1e3,
            unmatched: self.unmatched,
            not_kept: self.not_kept,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cycle_stats_time_answers_and_count_missed_and_late_cycles() {
        const MS: u64 = 1_000_000;
        let mut st = CycleStats::new(1e-3, 8);
        // Warm-up: nothing answered yet.
        st.sent(0, 0);
        st.step_starts(0, 0);
        // State 1 answered after 0.1 ms, state 2 after 0.3 ms (state 2 sent
        // twice: the first send counts), state 3 never, state 4 late (after
        // step 4 started), then answered twice.
        for (k, answer) in [(1, Some(100_000)), (2, Some(300_000)), (3, None), (4, Some(1_500_000))] {
            st.sent(k, k * MS);
            if k == 2 {
                st.sent(2, 2 * MS + 50_000);
            }
            if let Some(dt) = answer.filter(|&dt| dt < MS) {
                st.answered(k, k * MS + dt);
            }
            st.step_starts(k, if k == 3 { 2 * MS } else { 10_000 });
            if let Some(dt) = answer.filter(|&dt| dt >= MS) {
                st.answered(k, k * MS + dt);
                st.answered(k, k * MS + dt + 1);
            }
        }
        // An answer to a state never sent, and one to a state long gone.
        st.answered(1000, 0);
        st.sent(1 + CYCLE_STATS_WINDOW as u64, 0);
        st.answered(1, 0);
        let s = st.summary();
        assert_eq!((s.warmup_steps, s.steps, s.answered), (1, 4, 3));
        assert_eq!((s.missed_commands, s.late_cycles, s.missed_cycles), (2, 1, 2));
        assert_eq!((s.latency_p50_us, s.latency_p99_us, s.latency_max_us), (Some(300.0), Some(1500.0), Some(1500.0)));
        assert_eq!(s.latency_mean_us, Some((100.0 + 300.0 + 1500.0) / 3.0));
        assert_eq!((s.max_lateness_us, s.unmatched, s.not_kept), (2000.0, 2, 0));
    }

    #[test]
    fn cycle_stats_percentiles_are_nearest_rank_and_capacity_is_kept() {
        let mut st = CycleStats::new(1e-3, 100);
        assert_eq!(st.summary().latency_p50_us, None);
        for k in 0..150u64 {
            st.sent(k, 0);
            // 1..=100 µs, then 50 more that are not kept.
            st.answered(k, (k % 100 + 1) * 1000);
            st.step_starts(k, 0);
        }
        let s = st.summary();
        assert_eq!((s.answered, s.not_kept, s.missed_cycles), (150, 50, 0));
        assert_eq!((s.latency_p50_us, s.latency_p99_us, s.latency_max_us), (Some(50.0), Some(99.0), Some(100.0)));
        // A bad period counts every step as late, never panics.
        let mut st = CycleStats::new(f64::NAN, 0);
        st.sent(0, 5);
        st.answered(0, 1);
        st.step_starts(0, 1);
        let s = st.summary();
        assert_eq!((s.late_cycles, s.not_kept, s.latency_max_us), (1, 1, None));
    }

    #[test]
    fn a_cleared_window_counts_afresh_and_still_matches_the_states_sent_before() {
        let mut st = CycleStats::new(1e-3, 8);
        st.sent(0, 0);
        st.answered(0, 100_000);
        st.step_starts(0, 2_000_000);
        st.sent(1, 1_000_000);
        st.clear();
        assert_eq!(st.summary(), CycleStats::new(1e-3, 8).summary());
        // State 1 went out in the last window; its answer is timed in this one.
        st.answered(1, 1_300_000);
        st.step_starts(1, 0);
        let s = st.summary();
        assert_eq!((s.steps, s.warmup_steps, s.missed_cycles, s.late_cycles, s.latency_max_us), (1, 0, 0, 0, Some(300.0)));
    }
}
