//! TCPROS read and written in the node's own thread, for the lockstep loop.
//!
//! rosrust hands every received message through three threads (the socket
//! reader, the topic's fan-out, the callback) before the node's loop sees
//! it, and every sent one through a fourth (the publisher's writer); in
//! lockstep each hand-off is a thread wake-up, and on a two-core machine a
//! round trip state → command → state spent most of its time in them.
//!
//! [`DirectSubscriber`] is an ordinary ROS subscriber on the wire and in the
//! graph:
//!
//! * it registers with the master (`registerSubscriber`, with the node's
//!   own caller id and slave URI, so `rostopic info` lists the node) and
//!   unregisters when dropped;
//! * a background thread asks the master for the topic's publishers,
//!   connects to each one and exchanges the TCPROS connection headers
//!   (md5sum and type checked), and reconnects publishers that went away and
//!   came back;
//! * the caller's thread reads the sockets itself: it polls them without
//!   blocking for a short spin, then waits in `ppoll(2)`, and decodes the
//!   message where it lands.
//!
//! [`DirectPublisher`] is a rosrust publisher (registration, `requestTopic`,
//! every ordinary subscriber: robot_state_publisher, rostopic, rospy) plus a
//! second TCPROS listener, the *lane*, written by the caller's thread with
//! no thread in between. Its address is the parameter
//! `<node>/tcpros_lane/<topic>` (the node's slave URI, host and port; gone
//! when the publisher is dropped). A `DirectSubscriber` that finds a lane for
//! a publisher (same slave URI) connects there; to any other publisher it
//! connects the standard way, through `requestTopic`. The bytes on a lane
//! are TCPROS: the same connection headers, the same framed messages.
//!
//! The nodes take their hot topics through [`Subscriber`] and [`Publisher`],
//! which are these two by default ([`Transport::Lanes`]) and plain rosrust
//! with `~lanes false` ([`Transport::Rosrust`]): a rosrust subscriber whose
//! callback hands each message to the loop through a channel, and a rosrust
//! publisher. Either way each message is checked against its own length
//! before it is decoded (`task_space_control::node::tcpros`). The nodes
//! publish `/joint_states` and `/command` this way and take every topic they
//! subscribe to (those two, `/wrench`, `~target`, `~target_handle/feedback`);
//! the rest they publish through rosrust. docs/transport.md describes the
//! protocol, the threads and what happens on bad bytes and disconnects.

use std::time::Duration;

use crate::node::tcpros::{encode_header, WireError};
use rosrust::{Message, RosMsg};

/// A warning on rosout (and the terminal) once the node is up; on stderr
/// before that (the unit tests, `tests/`, run without a node). `every P;` first
/// throttles it to once per P seconds per call site.
macro_rules! log_warn {
    (every $period:expr; $($arg:tt)+) => {
        if rosrust::is_initialized() {
            rosrust::ros_warn_throttle!($period, $($arg)+);
        } else {
            eprintln!("tcpros: {}", format!($($arg)+));
        }
    };
    ($($arg:tt)+) => {
        if rosrust::is_initialized() {
            rosrust::ros_warn!($($arg)+);
        } else {
            eprintln!("tcpros: {}", format!($($arg)+));
        }
    };
}

mod fallback;
mod publisher;
mod subscriber;
#[cfg(test)]
mod tests;

pub use fallback::RosrustSubscriber;
pub use publisher::DirectPublisher;
pub use subscriber::DirectSubscriber;

/// What a message's bytes must pass before they are decoded.
pub type Check = fn(&[u8]) -> Result<(), WireError>;

/// How a node moves its hot topics (`~lanes`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Transport {
    /// [`DirectSubscriber`] and [`DirectPublisher`]: sockets read and
    /// written by the node's loop, lanes between the nodes (`~lanes true`,
    /// the default).
    Lanes,
    /// rosrust's own subscribers and publishers, a channel between the
    /// subscriber's callback and the loop (`~lanes false`).
    Rosrust,
}

impl Transport {
    /// `~lanes`: true is [`Transport::Lanes`], false [`Transport::Rosrust`].
    pub fn from_lanes(lanes: bool) -> Self {
        if lanes {
            Self::Lanes
        } else {
            Self::Rosrust
        }
    }
}

/// `bytes` (a message without its count) checked by `check`, then decoded.
fn decode_checked<T: RosMsg>(check: Check, bytes: &[u8]) -> Result<T, String> {
    check(bytes).map_err(|e| e.to_string())?;
    T::decode(bytes).map_err(|e| e.to_string())
}

/// A subscriber whose messages the caller's thread takes with
/// [`recv`](Self::recv), over either [`Transport`].
pub enum Subscriber<T: Message> {
    /// Read from the sockets in the caller's thread.
    Lanes(DirectSubscriber<T>),
    /// Read by rosrust, handed over through a channel.
    Rosrust(RosrustSubscriber<T>),
}

impl<T: Message> Subscriber<T> {
    /// Subscribes to `topic` (command-line remappings apply); each message
    /// must pass `check` before it is decoded.
    pub fn new(topic: &str, check: Check, transport: Transport) -> Result<Self, String> {
        match transport {
            Transport::Lanes => DirectSubscriber::new(topic, check).map(Self::Lanes),
            Transport::Rosrust => RosrustSubscriber::new(topic, check).map(Self::Rosrust),
        }
    }

    /// The next message: polls without blocking for `spin`, then blocks
    /// until `timeout` (from the call) has passed. None on timeout.
    pub fn recv(&mut self, spin: Duration, timeout: Duration) -> Option<T> {
        match self {
            Self::Lanes(s) => s.recv(spin, timeout),
            Self::Rosrust(s) => s.recv(spin, timeout),
        }
    }

    /// The next message if one is already here (never blocks).
    pub fn try_recv(&mut self) -> Option<T> {
        self.recv(Duration::ZERO, Duration::ZERO)
    }

    /// How many publishers are connected.
    pub fn publisher_count(&mut self) -> usize {
        match self {
            Self::Lanes(s) => s.publisher_count(),
            Self::Rosrust(s) => s.publisher_count(),
        }
    }
}

/// A publisher written from the caller's thread, over either [`Transport`].
pub enum Publisher<T: Message> {
    /// rosrust's publisher plus the lane.
    Lanes(DirectPublisher<T>),
    /// rosrust's publisher alone.
    Rosrust(rosrust::Publisher<T>),
}

impl<T: Message> Publisher<T> {
    /// Advertises `topic` (`queue_size` for rosrust's subscribers), with a
    /// lane for [`Transport::Lanes`].
    pub fn new(topic: &str, queue_size: usize, transport: Transport) -> Result<Self, String> {
        match transport {
            Transport::Lanes => DirectPublisher::new(topic, queue_size).map(Self::Lanes),
            Transport::Rosrust => {
                let topic = resolve(topic);
                rosrust::publish::<T>(&topic, queue_size).map(Self::Rosrust).map_err(|e| format!("cannot advertise {topic}: {e}"))
            }
        }
    }

    /// Subscribers, on the lane and through rosrust.
    pub fn subscriber_count(&mut self) -> usize {
        match self {
            Self::Lanes(p) => p.subscriber_count(),
            Self::Rosrust(p) => p.subscriber_count(),
        }
    }

    /// Sends `msg` to every subscriber (nothing is encoded when there is
    /// none).
    pub fn send(&mut self, msg: T) -> Result<(), String> {
        match self {
            Self::Lanes(p) => p.send(msg),
            Self::Rosrust(p) if p.subscriber_count() > 0 => p.send(msg).map_err(|e| e.to_string()),
            Self::Rosrust(_) => Ok(()),
        }
    }
}

/// The parameter that holds the lane of `node` for `topic`.
fn lane_param(node: &str, topic: &str) -> String {
    format!("{}/tcpros_lane/{}", node.trim_end_matches('/'), topic.trim_start_matches('/'))
}

/// A connection header from owned values.
fn header_bytes(fields: &[(&str, String)]) -> Vec<u8> {
    let refs: Vec<(&str, &str)> = fields.iter().map(|(k, v)| (*k, v.as_str())).collect();
    encode_header(&refs)
}

/// `name` after the node's command-line remappings (`from:=to`), made
/// absolute: `/x` stays, `~x` is under the node's name, `x` under its
/// namespace.
fn resolve(name: &str) -> String {
    resolve_in(name, &rosrust::api::resolve::namespace(), &rosrust::name(), &rosrust::api::resolve::mappings())
}

/// [`resolve`] for the namespace `ns`, the node `node` and the remappings
/// `mappings`.
fn resolve_in(name: &str, ns: &str, node: &str, mappings: &[(String, String)]) -> String {
    let absolute = |n: &str| -> String {
        if n.starts_with('/') {
            n.to_string()
        } else if let Some(private) = n.strip_prefix('~') {
            format!("{}/{}", node.trim_end_matches('/'), private.trim_start_matches('/'))
        } else {
            format!("{}/{}", ns.trim_end_matches('/'), n)
        }
    };
    let name = absolute(name);
    for (from, to) in mappings {
        if absolute(from) == name {
            return absolute(to);
        }
    }
    name
}
