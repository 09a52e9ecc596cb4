//! ppoll's outcomes (ready, timeout, EINVAL, EINTR) and what the subscriber's loop does with them.

use super::*;
use std::os::fd::AsRawFd;
use std::sync::atomic::AtomicUsize;

/// Two ends of a loopback connection.
fn socket_pair() -> (TcpStream, TcpStream) {
    let l = TcpListener::bind("127.0.0.1:0").expect("bind");
    let a = TcpStream::connect(l.local_addr().expect("address")).expect("connect");
    let (b, _) = l.accept().expect("accept");
    (a, b)
}

fn pollfd(s: &TcpStream) -> libc::pollfd {
    libc::pollfd { fd: s.as_raw_fd(), events: libc::POLLIN, revents: 0 }
}

#[test]
fn ppoll_reports_readiness_timeout_and_errors() {
    let (mut a, b) = socket_pair();
    let mut fds = [pollfd(&b)];
    let t = Instant::now();
    assert_eq!(ppoll_fds(&mut fds, Duration::from_millis(30)).expect("times out"), 0);
    assert!(t.elapsed() >= Duration::from_millis(30));
    a.write_all(b"x").expect("write");
    assert_eq!(ppoll_fds(&mut fds, WAIT).expect("ready"), 1);
    assert!(fds[0].revents & libc::POLLIN != 0);
    // A timeout ppoll refuses (tv_nsec beyond a second).
    let bad = libc::timespec { tv_sec: 0, tv_nsec: 2_000_000_000 };
    let e = ppoll_timespec(&mut fds, &bad).expect_err("EINVAL");
    assert_eq!(e.raw_os_error(), Some(libc::EINVAL));
    // The peer gone: readable (the end of the stream), not an error.
    drop(a);
    let mut fds = [pollfd(&b)];
    assert_eq!(ppoll_fds(&mut fds, WAIT).expect("ready"), 1);
}

extern "C" fn on_sigusr1(_: libc::c_int) {}

#[test]
fn ppoll_interrupted_by_a_signal_returns_interrupted() {
    // SAFETY: a handler that does nothing, for a signal nothing else in
    // the tests uses; no SA_RESTART (ppoll is never restarted anyway).
    unsafe {
        let mut action: libc::sigaction = std::mem::zeroed();
        action.sa_sigaction = on_sigusr1 as extern "C" fn(libc::c_int) as libc::sighandler_t;
        assert_eq!(libc::sigaction(libc::SIGUSR1, &action, std::ptr::null_mut()), 0);
    }
    let (_a, b) = socket_pair();
    let (tx, rx) = mpsc::channel();
    let waiter = thread::spawn(move || {
        // SAFETY: pthread_self has no preconditions.
        tx.send(unsafe { libc::pthread_self() }).expect("send");
        let mut fds = [pollfd(&b)];
        let t = Instant::now();
        (ppoll_fds(&mut fds, Duration::from_secs(20)), t.elapsed())
    });
    let id = rx.recv().expect("thread id");
    // Signalled until it returns: a signal that lands before the thread
    // enters ppoll does not interrupt it.
    while !waiter.is_finished() {
        // SAFETY: the thread is alive (not finished, not joined).
        unsafe { libc::pthread_kill(id, libc::SIGUSR1) };
        thread::sleep(Duration::from_millis(20));
    }
    let (result, took) = waiter.join().expect("joins");
    assert_eq!(result.expect_err("interrupted").kind(), io::ErrorKind::Interrupted);
    assert!(took < Duration::from_secs(10), "{took:?}");
}

static FAILED_POLLS: AtomicUsize = AtomicUsize::new(0);

fn failing_poll(_: &mut [libc::pollfd], _: Duration) -> io::Result<usize> {
    FAILED_POLLS.fetch_add(1, Ordering::SeqCst);
    Err(io::Error::from_raw_os_error(libc::ENOMEM))
}

fn interrupted_poll(_: &mut [libc::pollfd], _: Duration) -> io::Result<usize> {
    thread::sleep(Duration::from_millis(1));
    Err(io::Error::from_raw_os_error(libc::EINTR))
}

#[test]
fn a_failing_ppoll_becomes_a_sleep_and_messages_still_come() {
    let p = FakePublisher::start(publisher_reply, |_, s| {
        thread::sleep(Duration::from_millis(400));
        s.write_all(&frame(&state(3, 0.9))).expect("write");
        true
    });
    let mut sub = subscriber_to(&p);
    sub.poll = failing_poll;
    assert!(wait_until(|| sub.publisher_count() == 1));
    let t = Instant::now();
    assert_eq!(sub.recv(Duration::ZERO, Duration::from_millis(100)), None);
    assert!(t.elapsed() >= Duration::from_millis(100));
    // About one call per 10 ms sleep, not a spin.
    let calls = FAILED_POLLS.load(Ordering::SeqCst);
    assert!((1..=15).contains(&calls), "{calls} calls to ppoll in 100 ms");
    assert_eq!(sub.recv(Duration::ZERO, WAIT), Some(state(3, 0.9)));
}

#[test]
fn an_interrupted_ppoll_keeps_the_timeout() {
    let p = FakePublisher::start(publisher_reply, |_, _| true);
    let mut sub = subscriber_to(&p);
    sub.poll = interrupted_poll;
    assert!(wait_until(|| sub.publisher_count() == 1));
    let t = Instant::now();
    assert_eq!(sub.recv(Duration::ZERO, Duration::from_millis(50)), None);
    let waited = t.elapsed();
    assert!(waited >= Duration::from_millis(50) && waited < Duration::from_secs(2), "{waited:?}");
}
