//! `~realtime_priority` on a node's loop thread: the system calls behind
//! [`crate::node::realtime`], which decides what is asked for and reports
//! the outcome.
//!
//! [`enter`] is called by the loop thread itself, once everything that
//! starts a thread (rosrust's publishers and subscribers, the lanes, the
//! master link) has started: `sched_setscheduler(0, …)` changes the calling
//! thread only, so the threads already running keep the normal policy, and
//! `SCHED_RESET_ON_FORK` puts any thread the loop starts later back to it.

use std::collections::BTreeMap;
use std::io;

use crate::node::realtime::{memory_lock_allowed, Realtime, RealtimeRequest, SysError, PARAM};

/// The request of the node's private parameters (`~realtime_priority`); a
/// bad value is logged, added to `refused` (for `~status` and the
/// refusals status) and off kept.
pub fn request(params: &BTreeMap<String, Result<String, String>>, node: &str, refused: &mut Vec<String>) -> RealtimeRequest {
    let (r, bad) = RealtimeRequest::from_param(params.get(PARAM));
    if let Some(msg) = bad {
        rosrust::ros_err!("{}: {}", node, msg);
        refused.push(msg);
    }
    r
}

/// The errno's name (the common ones of these calls), else `errno N`.
fn errno_name(errno: i32) -> String {
    match errno {
        libc::EPERM => "EPERM".into(),
        libc::EINVAL => "EINVAL".into(),
        libc::ESRCH => "ESRCH".into(),
        libc::ENOMEM => "ENOMEM".into(),
        libc::EAGAIN => "EAGAIN".into(),
        n => format!("errno {n}"),
    }
}

/// The failure of `call`, from errno.
fn last_error(call: &'static str) -> SysError {
    let e = io::Error::last_os_error();
    let errno = e.raw_os_error().unwrap_or(0);
    let text = e.to_string();
    let text = text.strip_suffix(&format!(" (os error {errno})")).unwrap_or(&text).to_string();
    SysError { call, name: errno_name(errno), text }
}

/// `RLIMIT_MEMLOCK`'s soft limit in bytes (None: unlimited, or unknown).
fn memlock_limit() -> Option<u64> {
    let mut lim = libc::rlimit { rlim_cur: 0, rlim_max: 0 };
    // SAFETY: getrlimit writes the struct we own.
    let rc = unsafe { libc::getrlimit(libc::RLIMIT_MEMLOCK, &mut lim) };
    (rc == 0 && lim.rlim_cur != libc::RLIM_INFINITY).then_some(lim.rlim_cur)
}

/// SCHED_FIFO at `priority` for the calling thread only; threads it
/// starts later get the normal policy (`SCHED_RESET_ON_FORK`).
fn set_fifo(priority: u8) -> Result<(), SysError> {
    let param = libc::sched_param { sched_priority: libc::c_int::from(priority) };
    // SAFETY: pid 0 is the calling thread; `param` outlives the call.
    let rc = unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO | libc::SCHED_RESET_ON_FORK, &param) };
    if rc == 0 {
        Ok(())
    } else {
        Err(last_error("sched_setscheduler"))
    }
}

/// The process's memory locked, now and to come, where that is allowed
/// ([`memory_lock_allowed`]).
fn lock_memory() -> Result<(), SysError> {
    // SAFETY: geteuid cannot fail.
    let root = unsafe { libc::geteuid() } == 0;
    memory_lock_allowed(memlock_limit(), root)?;
    // SAFETY: mlockall takes flags only.
    let rc = unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) };
    if rc == 0 {
        Ok(())
    } else {
        Err(last_error("mlockall"))
    }
}

/// Applies `request` to the calling thread (the loop's) and the process's
/// memory, and logs the outcome (a warning when refused). Off does
/// nothing.
pub fn enter(request: RealtimeRequest, node: &str) -> Realtime {
    let Some(priority) = request.priority() else { return Realtime::Off };
    let outcome = Realtime::Applied { priority, scheduling: set_fifo(priority), memory_lock: lock_memory() };
    if outcome.refused() {
        rosrust::ros_warn!("{}: {}", node, outcome.log_line());
    } else {
        rosrust::ros_info!("{}: {}", node, outcome.log_line());
    }
    outcome
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The calling thread's policy, without the reset-on-fork flag.
    fn policy() -> libc::c_int {
        // SAFETY: pid 0 is the calling thread.
        let policy = unsafe { libc::sched_getscheduler(0) };
        policy & !libc::SCHED_RESET_ON_FORK
    }

    #[test]
    fn fifo_goes_to_the_calling_thread_only_and_not_to_the_threads_it_starts() {
        let (here, child, outcome) = std::thread::spawn(|| {
            let outcome = set_fifo(1);
            let child = std::thread::spawn(policy).join().expect("child thread");
            (policy(), child, outcome)
        })
        .join()
        .expect("thread");
        match outcome {
            Ok(()) => {
                assert_eq!(here, libc::SCHED_FIFO, "the calling thread");
                assert_eq!(child, libc::SCHED_OTHER, "a thread it started");
            }
            // Without the privilege: refused, named, and nothing changed.
            Err(e) => {
                assert_eq!((e.call, e.name.as_str(), e.text.as_str()), ("sched_setscheduler", "EPERM", "Operation not permitted"));
                assert_eq!(here, libc::SCHED_OTHER);
            }
        }
        assert_eq!(policy(), libc::SCHED_OTHER, "the test's own thread is untouched");
    }

    #[test]
    fn a_priority_beyond_fifos_range_is_refused_with_einval() {
        let e = std::thread::spawn(|| set_fifo(200)).join().expect("thread").unwrap_err();
        assert_eq!(e.to_string(), "Invalid argument (EINVAL)");
    }
}
