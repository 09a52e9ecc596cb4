//! `~realtime_priority`: real-time scheduling of a node's loop, as plain
//! data. The ROS side (`ros::realtime`) makes the system calls; what is
//! asked, whether memory may be locked, and what the node reports about it
//! are decided here.
//!
//! * [`RealtimeRequest::from_param`]: the parameter's text. Absent, empty
//!   or `0` is off (the default); a whole number 1…[`MAX_PRIORITY`] asks
//!   for SCHED_FIFO at that priority for the loop thread only (not the
//!   threads of rosrust or of the lanes), and for the process's memory
//!   locked (`mlockall(MCL_CURRENT | MCL_FUTURE)`). Anything else
//!   (negative, above 99, a fraction, text) is refused by name and the
//!   default, off, kept.
//! * [`memory_lock_allowed`]: memory is locked only where it cannot make a
//!   later allocation fail: with `RLIMIT_MEMLOCK` unlimited, or as root.
//! * [`Realtime`]: the outcome (granted, or refused with the call and the
//!   errno's name and text), for the log ([`Realtime::log_line`]) and the
//!   `loop` status of `/diagnostics` (keys [`PARAM`] and `memory_locked`;
//!   WARN when refused: `node::diagnostics::Diagnostics::loop_status`).

use std::fmt;

/// The private parameter's name.
pub const PARAM: &str = "realtime_priority";

/// The highest SCHED_FIFO priority (Linux's `sched_get_priority_max`).
pub const MAX_PRIORITY: u8 = 99;

/// What `~realtime_priority` asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RealtimeRequest {
    /// The default: the loop runs under the normal policy, nothing locked.
    #[default]
    Off,
    /// SCHED_FIFO at this priority (1…99) for the loop thread, and the
    /// process's memory locked.
    Fifo(u8),
}

impl RealtimeRequest {
    /// The request of the parameter's value as text (`None`: not given; an
    /// `Err` is a value that is no text or number, and its reason). A bad
    /// value gives `Off` and a message naming the parameter and the value.
    pub fn from_param(value: Option<&Result<String, String>>) -> (Self, Option<String>) {
        let text = match value {
            None => return (Self::Off, None),
            Some(Ok(s)) if s.trim().is_empty() => return (Self::Off, None),
            Some(Ok(s)) => s.trim().to_string(),
            Some(Err(e)) => e.clone(),
        };
        match text.parse::<i64>() {
            Ok(0) => (Self::Off, None),
            Ok(p) if (1..=i64::from(MAX_PRIORITY)).contains(&p) => (Self::Fifo(p as u8), None),
            _ => (
                Self::Off,
                Some(format!(
                    "`{PARAM}` = `{text}` refused: must be a whole number from 0 (off) to {MAX_PRIORITY} (SCHED_FIFO priority); using 0 (off)"
                )),
            ),
        }
    }

    /// The priority asked for (None: off).
    pub fn priority(self) -> Option<u8> {
        match self {
            Self::Off => None,
            Self::Fifo(p) => Some(p),
        }
    }
}

/// A system call that failed: which, and its errno.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SysError {
    /// The call (`sched_setscheduler`, `mlockall`), or the check that kept
    /// it from being made.
    pub call: &'static str,
    /// The errno's name (`EPERM`), or what stood in for one.
    pub name: String,
    /// What it means (`Operation not permitted`).
    pub text: String,
}

impl fmt::Display for SysError {
    /// `Operation not permitted (EPERM)`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} ({})", self.text, self.name)
    }
}

/// Whether `mlockall(MCL_CURRENT | MCL_FUTURE)` may be called: with
/// `RLIMIT_MEMLOCK` finite (`memlock_limit` in bytes; None: unlimited) and
/// no privilege (`root`: the effective user is 0, which the limit does not
/// bind), locking future mappings would make an allocation past the limit
/// fail, and a Rust allocation that fails aborts the process; so memory is
/// then not locked, and why is returned.
pub fn memory_lock_allowed(memlock_limit: Option<u64>, root: bool) -> Result<(), SysError> {
    match memlock_limit {
        Some(limit) if !root => Err(SysError {
            call: "mlockall",
            name: "RLIMIT_MEMLOCK".into(),
            text: format!(
                "not called: RLIMIT_MEMLOCK is {} KiB, and with it finite a later allocation beyond it would fail (ulimit -l unlimited, or limits.conf memlock)",
                limit / 1024
            ),
        }),
        _ => Ok(()),
    }
}

/// What `~realtime_priority` gave.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum Realtime {
    /// Not asked for (the default).
    #[default]
    Off,
    /// Asked for at `priority`: what the scheduler and the memory lock
    /// answered.
    Applied {
        /// The SCHED_FIFO priority asked for.
        priority: u8,
        /// The loop thread's policy: granted, or refused.
        scheduling: Result<(), SysError>,
        /// The process's memory: locked, or not.
        memory_lock: Result<(), SysError>,
    },
}

impl Realtime {
    /// Whether something asked for was refused (the `loop` status then
    /// warns).
    pub fn refused(&self) -> bool {
        matches!(self, Self::Applied { scheduling, memory_lock, .. } if scheduling.is_err() || memory_lock.is_err())
    }

    /// The `realtime_priority` key of the `loop` status: `off`,
    /// `granted 50`, or `refused: Operation not permitted (EPERM)`.
    pub fn scheduling_text(&self) -> String {
        match self {
            Self::Off => "off".into(),
            Self::Applied { priority, scheduling: Ok(()), .. } => format!("granted {priority}"),
            Self::Applied { scheduling: Err(e), .. } => format!("refused: {e}"),
        }
    }

    /// The `memory_locked` key: `no (realtime_priority off)`, `yes`, or
    /// `refused: …`.
    pub fn memory_text(&self) -> String {
        match self {
            Self::Off => "no (realtime_priority off)".into(),
            Self::Applied { memory_lock: Ok(()), .. } => "yes".into(),
            Self::Applied { memory_lock: Err(e), .. } => format!("refused: {e}"),
        }
    }

    /// What was refused, for the `loop` status's message (None: nothing).
    pub fn refusal(&self) -> Option<String> {
        let Self::Applied { priority, scheduling, memory_lock } = self else { return None };
        let mut parts = Vec::new();
        if let Err(e) = scheduling {
            parts.push(format!("{PARAM} {priority} refused by {}: {e}", e.call));
        }
        if let Err(e) = memory_lock {
            parts.push(format!("memory not locked, {}: {e}", e.call));
        }
        (!parts.is_empty()).then(|| parts.join("; "))
    }

    /// The line the node logs (WARN when [`refused`](Self::refused), else
    /// INFO).
    pub fn log_line(&self) -> String {
        match self {
            Self::Off => format!("{PARAM} off: the loop runs under the normal scheduling policy"),
            Self::Applied { priority, scheduling, memory_lock } => {
                let sched = match scheduling {
                    Ok(()) => format!("the loop thread runs SCHED_FIFO at priority {priority} (its other threads do not)"),
                    Err(e) => format!("{PARAM} {priority} refused by {}: {e}; the loop runs under the normal policy", e.call),
                };
                let memory = match memory_lock {
                    Ok(()) => "memory locked (mlockall MCL_CURRENT | MCL_FUTURE)".to_string(),
                    Err(e) => format!("memory not locked, {}: {e}", e.call),
                };
                format!("{sched}; {memory}")
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ask(text: &str) -> (RealtimeRequest, Option<String>) {
        RealtimeRequest::from_param(Some(&Ok(text.to_string())))
    }

    fn eperm() -> SysError {
        SysError { call: "sched_setscheduler", name: "EPERM".into(), text: "Operation not permitted".into() }
    }

    #[test]
    fn a_priority_from_1_to_99_asks_for_fifo_and_absent_empty_or_zero_is_off() {
        assert_eq!(RealtimeRequest::from_param(None), (RealtimeRequest::Off, None));
        assert_eq!(ask(""), (RealtimeRequest::Off, None));
        assert_eq!(ask("0"), (RealtimeRequest::Off, None));
        assert_eq!(ask("1"), (RealtimeRequest::Fifo(1), None));
        assert_eq!(ask(" 50 "), (RealtimeRequest::Fifo(50), None));
        assert_eq!(ask("99"), (RealtimeRequest::Fifo(99), None));
        assert_eq!(ask("50").0.priority(), Some(50));
        assert_eq!(ask("0").0.priority(), None);
    }

    #[test]
    fn a_negative_too_large_fractional_or_textual_priority_is_refused_by_name_and_off_kept() {
        for bad in ["-1", "100", "1000000000000000000000", "50.0", "1.5", "fifo", "true", "nan"] {
            let (r, msg) = ask(bad);
            assert_eq!(r, RealtimeRequest::Off, "{bad}");
            let msg = msg.unwrap_or_else(|| panic!("`{bad}` was not refused"));
            assert!(msg.contains("`realtime_priority`") && msg.contains(&format!("`{bad}`")) && msg.contains("using 0"), "{msg}");
        }
        let (r, msg) = RealtimeRequest::from_param(Some(&Err("a dictionary, not a number".into())));
        assert_eq!(r, RealtimeRequest::Off);
        assert!(msg.is_some_and(|m| m.contains("a dictionary")));
    }

    #[test]
    fn memory_is_locked_only_with_the_limit_unlimited_or_as_root() {
        assert_eq!(memory_lock_allowed(None, false), Ok(()));
        assert_eq!(memory_lock_allowed(Some(8 << 20), true), Ok(()));
        let e = memory_lock_allowed(Some(8 << 20), false).unwrap_err();
        assert_eq!((e.call, e.name.as_str()), ("mlockall", "RLIMIT_MEMLOCK"));
        assert!(e.text.contains("8192 KiB"), "{}", e.text);
    }

    #[test]
    fn the_outcome_reads_off_granted_or_refused_with_the_errno() {
        let off = Realtime::Off;
        assert_eq!(
            (off.scheduling_text(), off.memory_text(), off.refused(), off.refusal()),
            ("off".into(), "no (realtime_priority off)".into(), false, None)
        );

        let granted = Realtime::Applied { priority: 50, scheduling: Ok(()), memory_lock: Ok(()) };
        assert_eq!((granted.scheduling_text(), granted.memory_text()), ("granted 50".into(), "yes".into()));
        assert!(!granted.refused() && granted.refusal().is_none());
        assert!(granted.log_line().contains("SCHED_FIFO at priority 50") && granted.log_line().contains("memory locked"));

        let refused = Realtime::Applied { priority: 50, scheduling: Err(eperm()), memory_lock: Ok(()) };
        assert_eq!(refused.scheduling_text(), "refused: Operation not permitted (EPERM)");
        assert!(refused.refused());
        assert_eq!(
            refused.refusal().as_deref(),
            Some("realtime_priority 50 refused by sched_setscheduler: Operation not permitted (EPERM)")
        );
        assert!(refused.log_line().contains("normal policy"), "{}", refused.log_line());

        let unlocked = Realtime::Applied {
            priority: 10,
            scheduling: Ok(()),
            memory_lock: Err(SysError { call: "mlockall", name: "ENOMEM".into(), text: "Cannot allocate memory".into() }),
        };
        assert!(unlocked.refused());
        assert_eq!(unlocked.memory_text(), "refused: Cannot allocate memory (ENOMEM)");
        assert_eq!(unlocked.refusal().as_deref(), Some("memory not locked, mlockall: Cannot allocate memory (ENOMEM)"));
    }
}
