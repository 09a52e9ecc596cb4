//! The transport over loopback, without a ROS master: a `TcpListener` on
//! 127.0.0.1 plays the publisher (the connection headers, then frames
//! written whole, split, coalesced, oversized or malformed; closing;
//! coming back), a tiny HTTP server plays a publisher's XML-RPC slave
//! (`requestTopic`), and the lane server is checked against raw clients.
//! The master's part (registerSubscriber, the lane parameters) is the
//! `lookup` and `lane` closures here; the rostests cover it with a master.

use super::fallback::Raw;
use super::publisher::LaneServer;
use super::subscriber::{open, ppoll_fds, ppoll_timespec, request_topic, CONNECT_TIMEOUT};
use super::*;
use crate::node::tcpros::{check_joint_state, encode_header, read_header, MAX_FRAME};
use rosrust_msg::sensor_msgs::JointState;
use rosrust_msg::std_msgs::Header;
use std::collections::HashMap;
use std::io::{self, Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc, Mutex};
use std::thread;
use std::time::Instant;

mod lane;
mod poll;
mod request_topic;
mod subscriber;

const TOPIC: &str = "/joint_states";
const CALLER: &str = "/test_sub";
/// A bound for what should take milliseconds, loose enough for a loaded
/// two-core machine.
const WAIT: Duration = Duration::from_secs(5);

fn state(seq: u32, q: f64) -> JointState {
    JointState {
        header: Header { seq, stamp: rosrust::Time::from_nanos(i64::from(seq) * 1_000_000), frame_id: String::new() },
        name: vec!["a".into(), "b".into()],
        position: vec![q, -q],
        velocity: vec![0.5, 0.25],
        effort: Vec::new(),
    }
}

/// `msg` framed: its byte count, then its bytes.
fn frame(msg: &JointState) -> Vec<u8> {
    msg.encode_vec().expect("encodes")
}

/// Offsets in a framed `state(..)` (names "a" and "b"): the count of
/// `position`, and the first byte of the first name.
const POSITION_COUNT_AT: usize = 4 + 12 + 4 + 4 + (4 + 1) + (4 + 1);
const FIRST_NAME_AT: usize = 4 + 12 + 4 + 4 + 4;

fn with_position_count(msg: &JointState, count: u32) -> Vec<u8> {
    let mut f = frame(msg);
    assert_eq!(&f[POSITION_COUNT_AT..POSITION_COUNT_AT + 4], &2u32.to_le_bytes(), "the layout assumed");
    f[POSITION_COUNT_AT..POSITION_COUNT_AT + 4].copy_from_slice(&count.to_le_bytes());
    f
}

fn publisher_reply() -> Vec<u8> {
    let (md5, ty) = (JointState::md5sum(), JointState::msg_type());
    encode_header(&[("callerid", "/fake_publisher"), ("topic", TOPIC), ("md5sum", &md5), ("type", &ty), ("latching", "0")])
}

/// A TCPROS publisher written from the protocol, on loopback. Each
/// connection: read the subscriber's header (kept in `requests`), send
/// `reply()`, then `script(k, stream)` for the k-th connection; when
/// the script returns true the connection stays open until the fake is
/// dropped. Dropping it closes the listener and every connection.
struct FakePublisher {
    addr: SocketAddr,
    requests: Arc<Mutex<Vec<HashMap<String, String>>>>,
    stop: Arc<AtomicBool>,
}

impl FakePublisher {
    fn start(reply: fn() -> Vec<u8>, script: impl Fn(usize, &mut TcpStream) -> bool + Send + Sync + 'static) -> Self {
        let listener = TcpListener::bind("127.0.0.1:0").expect("bind");
        let addr = listener.local_addr().expect("address");
        listener.set_nonblocking(true).expect("non-blocking");
        let requests = Arc::new(Mutex::new(Vec::new()));
        let stop = Arc::new(AtomicBool::new(false));
        let script = Arc::new(script);
        let (reqs, halt) = (Arc::clone(&requests), Arc::clone(&stop));
        thread::spawn(move || {
            let mut k = 0;
            while !halt.load(Ordering::SeqCst) {
                let Ok((mut s, _)) = listener.accept() else {
                    thread::sleep(Duration::from_millis(2));
                    continue;
                };
                let (reqs, halt, script) = (Arc::clone(&reqs), Arc::clone(&halt), Arc::clone(&script));
                let n = k;
                k += 1;
                thread::spawn(move || {
                    s.set_nonblocking(false).expect("blocking");
                    s.set_nodelay(true).expect("nodelay");
                    let Ok(request) = read_header(&mut s) else { return };
                    reqs.lock().expect("lock").push(request);
                    let bytes = reply();
                    if !bytes.is_empty() && s.write_all(&bytes).is_err() {
                        return;
                    }
                    if script(n, &mut s) {
                        while !halt.load(Ordering::SeqCst) {
                            thread::sleep(Duration::from_millis(5));
                        }
                    }
                });
            }
        });
        Self { addr, requests, stop }
    }

    fn connections(&self) -> usize {
        self.requests.lock().expect("lock").len()
    }
}

impl Drop for FakePublisher {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
    }
}

/// A subscriber (caller id [`CALLER`]) to publishers the fake master
/// always lists, each reached through the lane `lanes` gives for it
/// (the address in the shared cell, so that a test can move it).
fn subscriber(lanes: Vec<(String, Arc<Mutex<SocketAddr>>)>) -> DirectSubscriber<JointState> {
    let uris: Vec<String> = lanes.iter().map(|(u, _)| u.clone()).collect();
    let listed = uris.clone();
    let lane = move |uri: &str| {
        let (_, at) = lanes.iter().find(|(u, _)| u == uri)?;
        let a = *at.lock().expect("lock");
        Some((a.ip().to_string(), a.port()))
    };
    DirectSubscriber::start(TOPIC.into(), check_joint_state, CALLER.into(), uris, move || Ok(listed.clone()), lane).expect("subscriber")
}

/// A slave URI that refuses at once (requestTopic fails fast).
fn dead_uri(name: &str) -> String {
    format!("http://127.0.0.1:1/{name}")
}

fn subscriber_to(p: &FakePublisher) -> DirectSubscriber<JointState> {
    subscriber(vec![(dead_uri("p"), Arc::new(Mutex::new(p.addr)))])
}

fn wait_until(mut done: impl FnMut() -> bool) -> bool {
    let until = Instant::now() + WAIT;
    while Instant::now() < until {
        if done() {
            return true;
        }
        thread::sleep(Duration::from_millis(2));
    }
    done()
}

#[test]
fn names_resolve_like_ros_and_the_lane_parameter_sits_under_the_node() {
    let none: Vec<(String, String)> = Vec::new();
    assert_eq!(resolve_in("/joint_states", "/", "/sim_node", &none), "/joint_states");
    assert_eq!(resolve_in("~target", "/", "/controller_node", &none), "/controller_node/target");
    assert_eq!(resolve_in("wrench", "/arm", "/arm/sim", &none), "/arm/wrench");
    assert_eq!(resolve_in("wrench", "/", "/sim", &none), "/wrench");
    let remap = vec![("/command".to_string(), "/arm/command".to_string()), ("~target".to_string(), "/goal".to_string())];
    assert_eq!(resolve_in("/command", "/", "/sim", &remap), "/arm/command");
    assert_eq!(resolve_in("~target", "/", "/ctl", &remap), "/goal");
    assert_eq!(resolve_in("/joint_states", "/", "/sim", &remap), "/joint_states");
    assert_eq!(lane_param("/sim_node", "/joint_states"), "/sim_node/tcpros_lane/joint_states");
    assert_eq!(lane_param("/arm/sim/", "/arm/command"), "/arm/sim/tcpros_lane/arm/command");
}

#[test]
fn the_rosrust_fallback_checks_the_bytes_before_it_decodes_them() {
    let good = frame(&state(5, 0.6));
    let raw = Raw::<JointState>::decode(&good[4..]).expect("raw bytes");
    assert_eq!(raw.0, &good[4..]);
    assert_eq!(Raw::<JointState>::md5sum(), JointState::md5sum());
    assert_eq!(Raw::<JointState>::msg_type(), JointState::msg_type());
    assert_eq!(Raw::<JointState>::msg_definition(), JointState::msg_definition());
    assert_eq!(decode_checked::<JointState>(check_joint_state, &raw.0), Ok(state(5, 0.6)));
    let huge = with_position_count(&state(5, 0.6), u32::MAX);
    let e = decode_checked::<JointState>(check_joint_state, &huge[4..]).expect_err("refused");
    assert!(e.starts_with("position at byte"), "{e}");
    let mut bad_name = good.clone();
    bad_name[FIRST_NAME_AT] = 0xff;
    assert!(decode_checked::<JointState>(check_joint_state, &bad_name[4..]).is_err());
    assert_eq!(Transport::from_lanes(true), Transport::Lanes);
    assert_eq!(Transport::from_lanes(false), Transport::Rosrust);
}
