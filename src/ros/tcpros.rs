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
//! The nodes publish the hot topics of the lockstep loop (`/joint_states`,
//! `/command`) with `DirectPublisher`, and take every topic they subscribe
//! to (those two, `/wrench`, `~target`) with `DirectSubscriber`, each
//! message checked against its own length before it is decoded
//! (`task_space_control::node::tcpros`); the rest they publish through
//! rosrust.

use std::collections::{BTreeSet, HashMap};
use std::io::{self, Write};
use std::marker::PhantomData;
use std::net::{TcpListener, TcpStream, ToSocketAddrs};
use std::os::fd::AsRawFd;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use crate::node::tcpros::{begin_frame, encode_header, finish_frame, read_header, FrameBuffer, WireError};
use rosrust::Message;

/// What a message's bytes must pass before they are decoded.
pub type Check = fn(&[u8]) -> Result<(), WireError>;

/// How often the connector asks the master for publishers while none is
/// connected, and once one is.
const LOOKUP_UNCONNECTED: Duration = Duration::from_millis(50);
const LOOKUP_CONNECTED: Duration = Duration::from_millis(1000);

/// One connection to a publisher.
struct Link {
    uri: String,
    stream: TcpStream,
    frames: FrameBuffer,
}

impl Link {
    fn new(uri: String, stream: TcpStream) -> io::Result<Self> {
        stream.set_nonblocking(true)?;
        Ok(Self { uri, stream, frames: FrameBuffer::new(1 << 16) })
    }

    /// Reads what the socket has. Ok(true) if bytes came, Ok(false) if
    /// none were waiting; an error (or the end of the stream) ends the link.
    fn fill(&mut self) -> Result<bool, String> {
        match self.frames.fill_from(&mut self.stream) {
            Ok(0) => Err("the publisher closed the connection".into()),
            Ok(_) => Ok(true),
            Err(e) if e.kind() == io::ErrorKind::WouldBlock || e.kind() == io::ErrorKind::Interrupted => Ok(false),
            Err(e) => Err(e.to_string()),
        }
    }
}

/// A subscriber to one topic whose messages are read by [`recv`](Self::recv)
/// in the calling thread.
pub struct DirectSubscriber<T: Message> {
    topic: String,
    links: Vec<Link>,
    new_links: mpsc::Receiver<Link>,
    connected: Arc<Mutex<BTreeSet<String>>>,
    stop: Arc<AtomicBool>,
    connector: Option<std::thread::JoinHandle<()>>,
    fds: Vec<libc::pollfd>,
    check: Check,
    _msg: PhantomData<fn() -> T>,
    _owned: super::master_link::Ownership,
}

impl<T: Message> DirectSubscriber<T> {
    /// Subscribes to `topic` (an absolute name; command-line remappings
    /// apply) and starts looking for its publishers. Each message must
    /// pass `check` (the message's bytes, without their count) before it is
    /// decoded (`task_space_control::node::tcpros::check_joint_state`).
    pub fn new(topic: &str, check: Check) -> Result<Self, String> {
        let topic = resolve(topic);
        let master_uri = rosrust::api::resolve::master();
        let caller_id = rosrust::name();
        let caller_api = rosrust::uri();
        let master =
            rosrust::api::Master::new(&master_uri, &caller_id, &caller_api).map_err(|e| format!("{topic}: master `{master_uri}`: {e}"))?;
        // Registered again with a restarted master (`ros::master_link`).
        let owned = super::master_link::own_subscription(&topic, &T::msg_type());
        // The first registration here, so that a master that refuses it is
        // an error of the caller rather than a warning of the thread.
        let first =
            master.register_subscriber(&topic, &T::msg_type()).map_err(|e| format!("cannot register as a subscriber of {topic}: {e}"))?;
        let (tx, new_links) = mpsc::channel();
        let connected = Arc::new(Mutex::new(BTreeSet::new()));
        let stop = Arc::new(AtomicBool::new(false));
        let connector = {
            let (name, connected, stop) = (topic.clone(), Arc::clone(&connected), Arc::clone(&stop));
            std::thread::Builder::new()
                .name(format!("tcpros {topic}"))
                .spawn(move || connector::<T>(master, name, caller_id, first, tx, connected, stop))
                .map_err(|e| format!("{topic}: cannot start the connector thread: {e}"))?
        };
        Ok(Self {
            topic,
            links: Vec::new(),
            new_links,
            connected,
            stop,
            connector: Some(connector),
            fds: Vec::new(),
            check,
            _msg: PhantomData,
            _owned: owned,
        })
    }

    /// How many publishers are connected.
    pub fn publisher_count(&mut self) -> usize {
        self.take_new_links();
        self.links.len()
    }

    fn take_new_links(&mut self) {
        while let Ok(link) = self.new_links.try_recv() {
            self.links.push(link);
        }
    }

    fn drop_link(&mut self, i: usize, why: &str) {
        let link = self.links.swap_remove(i);
        // Throttled: a publisher that the master still lists but that closes
        // every connection (a crashed `rostopic pub`) is retried every 50 ms.
        rosrust::ros_warn_throttle!(1.0, "{}: connection to {} ended: {}", self.topic, link.uri, why);
        if let Ok(mut c) = self.connected.lock() {
            c.remove(&link.uri);
        }
    }

    /// The next message already read, decoded (undecodable ones skipped).
    fn buffered(&mut self) -> Option<T> {
        let mut i = 0;
        while i < self.links.len() {
            match self.links[i].frames.next_frame() {
                Ok(Some(range)) => match (self.check)(self.links[i].frames.bytes(range.clone()))
                    .map_err(|e| e.to_string())
                    .and_then(|()| T::decode(self.links[i].frames.bytes(range)).map_err(|e| e.to_string()))
                {
                    Ok(m) => return Some(m),
                    Err(e) => {
                        rosrust::ros_warn_throttle!(1.0, "{}: a message from {} does not decode: {}", self.topic, self.links[i].uri, e);
                        continue;
                    }
                },
                Ok(None) => i += 1,
                Err(e) => self.drop_link(i, &e.to_string()),
            }
        }
        None
    }

    /// Reads every socket once; true if any bytes came.
    fn fill(&mut self) -> bool {
        let mut any = false;
        let mut i = 0;
        while i < self.links.len() {
            match self.links[i].fill() {
                Ok(got) => {
                    any |= got;
                    i += 1;
                }
                Err(e) => self.drop_link(i, &e),
            }
        }
        any
    }

    /// Waits up to `wait` for a socket to become readable.
    fn wait(&mut self, wait: Duration) {
        if self.links.is_empty() {
            std::thread::sleep(wait);
            return;
        }
        self.fds.clear();
        self.fds.extend(self.links.iter().map(|l| libc::pollfd { fd: l.stream.as_raw_fd(), events: libc::POLLIN, revents: 0 }));
        let ts = libc::timespec { tv_sec: wait.as_secs() as libc::time_t, tv_nsec: wait.subsec_nanos() as libc::c_long };
        // SAFETY: `fds` is a live, initialised array of `fds.len()` pollfd
        // entries and `ts` a valid timespec; ppoll only writes `revents`.
        unsafe {
            libc::ppoll(self.fds.as_mut_ptr(), self.fds.len() as libc::nfds_t, &ts, std::ptr::null());
        }
    }

    /// The next message: polls without blocking for `spin`, then blocks
    /// until `timeout` (from the call) has passed. None on timeout.
    pub fn recv(&mut self, spin: Duration, timeout: Duration) -> Option<T> {
        let start = Instant::now();
        loop {
            self.take_new_links();
            if let Some(m) = self.buffered() {
                return Some(m);
            }
            if self.fill() {
                continue;
            }
            let elapsed = start.elapsed();
            if elapsed >= timeout {
                return None;
            }
            if elapsed < spin {
                std::hint::spin_loop();
                continue;
            }
            // Wake at least every 10 ms to take new connections.
            self.wait((timeout - elapsed).min(Duration::from_millis(10)));
        }
    }

    /// The next message if one is already here (never blocks).
    pub fn try_recv(&mut self) -> Option<T> {
        self.recv(Duration::ZERO, Duration::ZERO)
    }
}

impl<T: Message> Drop for DirectSubscriber<T> {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        if let Some(handle) = self.connector.take() {
            // The thread checks the flag every 50 ms; it may be inside a
            // call to the master or a publisher, so wait a little, not
            // forever.
            let until = Instant::now() + Duration::from_millis(500);
            while !handle.is_finished() && Instant::now() < until {
                std::thread::sleep(Duration::from_millis(5));
            }
        }
        let master_uri = rosrust::api::resolve::master();
        if let Ok(master) = rosrust::api::Master::new(&master_uri, &rosrust::name(), &rosrust::uri()) {
            if let Err(e) = master.unregister_subscriber(&self.topic) {
                rosrust::ros_warn!("{}: cannot unregister the subscriber: {}", self.topic, e);
            }
        }
    }
}

/// The connector thread: publishers from the master, connections to them.
fn connector<T: Message>(
    master: rosrust::api::Master,
    topic: String,
    caller_id: String,
    first: Vec<String>,
    links: mpsc::Sender<Link>,
    connected: Arc<Mutex<BTreeSet<String>>>,
    stop: Arc<AtomicBool>,
) {
    let mut publishers = Some(first);
    let mut failed: HashMap<String, String> = HashMap::new();
    while !stop.load(Ordering::SeqCst) {
        let uris = match publishers.take() {
            Some(p) => p,
            None => match master.register_subscriber(&topic, &T::msg_type()) {
                Ok(p) => p,
                Err(e) => {
                    rosrust::ros_warn_throttle!(5.0, "{}: cannot ask the master for publishers: {}", topic, e);
                    Vec::new()
                }
            },
        };
        for uri in uris {
            let known = connected.lock().map(|c| c.contains(&uri)).unwrap_or(true);
            if known {
                continue;
            }
            match connect::<T>(&uri, &caller_id, &topic).and_then(|s| Link::new(uri.clone(), s).map_err(|e| e.to_string())) {
                Ok(link) => {
                    failed.remove(&uri);
                    if let Ok(mut c) = connected.lock() {
                        c.insert(uri.clone());
                    }
                    if links.send(link).is_err() {
                        return;
                    }
                }
                Err(e) => {
                    // Once per publisher and reason, not every lookup.
                    if failed.get(&uri) != Some(&e) {
                        rosrust::ros_warn!("{}: cannot connect to the publisher at {}: {}", topic, uri, e);
                        failed.insert(uri, e);
                    }
                }
            }
        }
        let any = || connected.lock().map(|c| !c.is_empty()).unwrap_or(false);
        let was_connected = any();
        let pause = if was_connected { LOOKUP_CONNECTED } else { LOOKUP_UNCONNECTED };
        let until = Instant::now() + pause;
        while Instant::now() < until && !stop.load(Ordering::SeqCst) {
            std::thread::sleep(Duration::from_millis(50).min(pause));
            // The last publisher went away (a simulator killed): look for
            // its successor at the faster pace from now on.
            if was_connected && !any() {
                break;
            }
        }
    }
}

/// Opens a TCPROS connection to `topic` at the publisher whose slave is
/// `uri` (its lane if it has one, else where `requestTopic` says) and
/// exchanges the connection headers.
fn connect<T: Message>(uri: &str, caller_id: &str, topic: &str) -> Result<TcpStream, String> {
    if let Some((host, port)) = lane_of(uri, topic) {
        match open::<T>(&host, port, caller_id, topic) {
            Ok(stream) => return Ok(stream),
            // The standard way still works (say, a host name that resolves
            // differently here).
            Err(e) => {
                rosrust::ros_warn_throttle!(
                    10.0,
                    "{}: the lane of {} at {}:{} failed ({}); connecting through requestTopic",
                    topic,
                    uri,
                    host,
                    port,
                    e
                );
            }
        }
    }
    let (host, port) = request_topic(uri, caller_id, topic)?;
    open::<T>(&host, port, caller_id, topic)
}

/// Connects to a TCPROS server at `host:port` (each of its addresses in
/// turn) and exchanges the connection headers.
fn open<T: Message>(host: &str, port: u16, caller_id: &str, topic: &str) -> Result<TcpStream, String> {
    let mut last = format!("{host}:{port}: no address");
    let mut stream = None;
    for addr in (host, port).to_socket_addrs().map_err(|e| format!("{host}:{port}: {e}"))? {
        match TcpStream::connect_timeout(&addr, Duration::from_secs(2)) {
            Ok(s) => {
                stream = Some(s);
                break;
            }
            Err(e) => last = format!("{addr}: {e}"),
        }
    }
    let mut stream = stream.ok_or(last)?;
    stream.set_nodelay(true).map_err(|e| e.to_string())?;
    stream.set_read_timeout(Some(Duration::from_secs(2))).map_err(|e| e.to_string())?;
    let request = [
        ("callerid", caller_id.to_string()),
        ("topic", topic.to_string()),
        ("md5sum", T::md5sum()),
        ("type", T::msg_type()),
        ("message_definition", T::msg_definition()),
        ("tcp_nodelay", "1".to_string()),
    ];
    stream.write_all(&header_bytes(&request)).map_err(|e| format!("sending the connection header: {e}"))?;
    let fields = read_header(&mut stream).map_err(|e| format!("reading the connection header: {e}"))?;
    if let Some(err) = fields.get("error") {
        return Err(format!("the publisher refused: {err}"));
    }
    for (key, want) in [("md5sum", T::md5sum()), ("type", T::msg_type())] {
        match fields.get(key) {
            Some(v) if *v == want || v == "*" => {}
            Some(v) => return Err(format!("{key} `{v}`, expected `{want}`")),
            None => return Err(format!("no {key} in the publisher's header")),
        }
    }
    stream.set_read_timeout(None).map_err(|e| e.to_string())?;
    Ok(stream)
}

/// The parameter that holds the lane of `node` for `topic`.
fn lane_param(node: &str, topic: &str) -> String {
    format!("{}/tcpros_lane/{}", node.trim_end_matches('/'), topic.trim_start_matches('/'))
}

/// The lane (host, port) of the publisher of `topic` whose slave is `uri`,
/// if it has one: the publishing nodes from the master, their lane
/// parameters, the one naming `uri`.
fn lane_of(uri: &str, topic: &str) -> Option<(String, u16)> {
    let state = rosrust::state().ok()?;
    let nodes = state.publishers.into_iter().find(|t| t.name == topic)?.connections;
    for node in nodes {
        let Some(Ok(lane)) = rosrust::param(&lane_param(&node, topic)).map(|p| p.get::<HashMap<String, String>>()) else {
            continue;
        };
        if lane.get("uri").map(String::as_str) != Some(uri) {
            continue;
        }
        let host = lane.get("host")?.clone();
        let port = lane.get("port")?.parse::<u16>().ok()?;
        return Some((host, port));
    }
    None
}

/// Where the publisher at `uri` takes TCPROS connections to `topic`.
fn request_topic(uri: &str, caller_id: &str, topic: &str) -> Result<(String, u16), String> {
    let url: xml_rpc::Url = uri.parse().map_err(|e| format!("bad URI: {e}"))?;
    let reply: Result<(i32, String, (String, String, i32)), _> = xml_rpc::Client::new()
        .map_err(|e| e.to_string())?
        .call(&url, "requestTopic", (caller_id, topic, [["TCPROS"]]))
        .map_err(|e| format!("requestTopic: {e}"))?;
    let (code, status, (protocol, host, port)) = reply.map_err(|f| format!("requestTopic fault: {f:?}"))?;
    if code != 1 {
        return Err(format!("requestTopic refused: {status}"));
    }
    if protocol != "TCPROS" {
        return Err(format!("the publisher offers {protocol}, not TCPROS"));
    }
    let port = u16::try_from(port).map_err(|_| format!("port {port} out of range"))?;
    Ok((host, port))
}

/// How long a write to a lane may block before the lane is dropped (its
/// subscriber stopped reading; it reconnects when it reads again).
const LANE_WRITE_TIMEOUT: Duration = Duration::from_millis(10);

/// A publisher whose messages go to rosrust's subscribers and, written in
/// the caller's thread, to those connected to its lane.
pub struct DirectPublisher<T: Message> {
    topic: String,
    ros: rosrust::Publisher<T>,
    lanes: Vec<(String, TcpStream)>,
    new_lanes: mpsc::Receiver<(String, TcpStream)>,
    frame: Vec<u8>,
    param: String,
    stop: Arc<AtomicBool>,
}

impl<T: Message> DirectPublisher<T> {
    /// Advertises `topic` through rosrust (`queue_size` for its
    /// subscribers), opens the lane and publishes its address.
    pub fn new(topic: &str, queue_size: usize) -> Result<Self, String> {
        let topic = resolve(topic);
        let ros = rosrust::publish::<T>(&topic, queue_size).map_err(|e| format!("cannot advertise {topic}: {e}"))?;
        let host = rosrust::hostname();
        let bind = if host == "localhost" || host.starts_with("127.") { host.clone() } else { "0.0.0.0".to_string() };
        let listener = TcpListener::bind((bind.as_str(), 0)).map_err(|e| format!("{topic}: cannot open the lane on {bind}: {e}"))?;
        let port = listener.local_addr().map_err(|e| e.to_string())?.port();
        listener.set_nonblocking(true).map_err(|e| e.to_string())?;
        let (tx, new_lanes) = mpsc::channel();
        let stop = Arc::new(AtomicBool::new(false));
        {
            let (name, stop) = (topic.clone(), Arc::clone(&stop));
            std::thread::Builder::new()
                .name(format!("lane {topic}"))
                .spawn(move || accept_lanes::<T>(listener, name, tx, stop))
                .map_err(|e| format!("{topic}: cannot start the lane's thread: {e}"))?;
        }
        let param = lane_param(&rosrust::name(), &topic);
        let mut lane = HashMap::new();
        lane.insert("uri", rosrust::uri());
        lane.insert("host", host);
        lane.insert("port", port.to_string());
        if let Some(p) = rosrust::param(&param) {
            if let Err(e) = p.set(&lane) {
                // Subscribers still get every message, the rosrust way.
                rosrust::ros_warn!("{}: cannot set {}: {}; the lane is not announced", topic, param, e);
            }
        }
        Ok(Self { topic, ros, lanes: Vec::new(), new_lanes, frame: Vec::with_capacity(1024), param, stop })
    }

    fn take_new_lanes(&mut self) {
        while let Ok(lane) = self.new_lanes.try_recv() {
            self.lanes.push(lane);
        }
    }

    /// Subscribers, on the lane and through rosrust.
    pub fn subscriber_count(&mut self) -> usize {
        self.take_new_lanes();
        self.lanes.len() + self.ros.subscriber_count()
    }

    /// Sends `msg` to every subscriber.
    pub fn send(&mut self, msg: T) -> Result<(), String> {
        self.take_new_lanes();
        if !self.lanes.is_empty() {
            begin_frame(&mut self.frame);
            msg.encode(&mut self.frame).map_err(|e| format!("{}: cannot encode: {e}", self.topic))?;
            finish_frame(&mut self.frame);
            let mut i = 0;
            while i < self.lanes.len() {
                match self.lanes[i].1.write_all(&self.frame) {
                    Ok(()) => i += 1,
                    Err(e) => {
                        let (who, _) = self.lanes.swap_remove(i);
                        rosrust::ros_warn!("{}: lane to {} dropped: {}", self.topic, who, e);
                    }
                }
            }
        }
        if self.ros.subscriber_count() > 0 {
            self.ros.send(msg).map_err(|e| format!("{}: {e}", self.topic))?;
        }
        Ok(())
    }
}

impl<T: Message> Drop for DirectPublisher<T> {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        if let Some(p) = rosrust::param(&self.param) {
            let _ = p.delete();
        }
    }
}

/// The lane's thread: accepts connections, checks their headers, answers,
/// and hands them to the publisher.
fn accept_lanes<T: Message>(listener: TcpListener, topic: String, lanes: mpsc::Sender<(String, TcpStream)>, stop: Arc<AtomicBool>) {
    while !stop.load(Ordering::SeqCst) {
        match listener.accept() {
            Ok((stream, peer)) => match lane_handshake::<T>(stream, &topic) {
                Ok(lane) => {
                    if lanes.send(lane).is_err() {
                        return;
                    }
                }
                Err(e) => {
                    rosrust::ros_warn!("{}: lane connection from {} refused: {}", topic, peer, e);
                }
            },
            Err(e) if e.kind() == io::ErrorKind::WouldBlock || e.kind() == io::ErrorKind::Interrupted => {
                std::thread::sleep(Duration::from_millis(20));
            }
            Err(e) => {
                rosrust::ros_warn_throttle!(5.0, "{}: lane accept failed: {}", topic, e);
                std::thread::sleep(Duration::from_millis(100));
            }
        }
    }
}

/// The publisher's side of the connection headers. The subscriber's
/// caller id and the stream, ready to write.
fn lane_handshake<T: Message>(mut stream: TcpStream, topic: &str) -> Result<(String, TcpStream), String> {
    stream.set_nonblocking(false).map_err(|e| e.to_string())?;
    stream.set_read_timeout(Some(Duration::from_secs(2))).map_err(|e| e.to_string())?;
    let fields = read_header(&mut stream).map_err(|e| e.to_string())?;
    let get = |k: &str| fields.get(k).cloned().ok_or_else(|| format!("no `{k}` in the header"));
    let refusal = (|| {
        let caller = get("callerid")?;
        let wanted = get("topic")?;
        if wanted != topic {
            return Err(format!("asks for topic {wanted}"));
        }
        for (key, ours) in [("md5sum", T::md5sum()), ("type", T::msg_type())] {
            let theirs = get(key)?;
            if theirs != ours && theirs != "*" {
                return Err(format!("{key} `{theirs}`, this topic has `{ours}`"));
            }
        }
        Ok(caller)
    })();
    match refusal {
        Ok(caller) => {
            let reply = [
                ("callerid", rosrust::name()),
                ("topic", topic.to_string()),
                ("md5sum", T::md5sum()),
                ("type", T::msg_type()),
                ("message_definition", T::msg_definition()),
                ("latching", "0".to_string()),
            ];
            stream.write_all(&header_bytes(&reply)).map_err(|e| e.to_string())?;
            stream.set_nodelay(true).map_err(|e| e.to_string())?;
            stream.set_read_timeout(None).map_err(|e| e.to_string())?;
            stream.set_write_timeout(Some(LANE_WRITE_TIMEOUT)).map_err(|e| e.to_string())?;
            Ok((caller, stream))
        }
        Err(e) => {
            let _ = stream.write_all(&encode_header(&[("error", e.as_str())]));
            Err(e)
        }
    }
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
    let ns = rosrust::api::resolve::namespace();
    let node = rosrust::name();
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
    for (from, to) in rosrust::api::resolve::mappings() {
        if absolute(&from) == name {
            return absolute(&to);
        }
    }
    name
}
