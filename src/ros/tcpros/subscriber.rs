//! [`DirectSubscriber`]: a TCPROS subscriber read in the caller's thread,
//! and the connector thread that finds and connects its publishers.

use std::collections::{BTreeSet, HashMap};
use std::io::{self, Write};
use std::marker::PhantomData;
use std::net::{TcpStream, ToSocketAddrs};
use std::os::fd::AsRawFd;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use crate::node::tcpros::{read_header, FrameBuffer};
use rosrust::Message;

use super::{decode_checked, header_bytes, lane_param, resolve, Check};

/// How often the connector asks the master for publishers while none is
/// connected, and once one is.
const LOOKUP_UNCONNECTED: Duration = Duration::from_millis(50);
const LOOKUP_CONNECTED: Duration = Duration::from_millis(1000);

/// How long connecting to a publisher, and each read of its connection
/// header, may take.
pub(super) const CONNECT_TIMEOUT: Duration = Duration::from_secs(2);

/// The longest a subscriber's loop blocks in `ppoll` at once: it takes new
/// connections from the connector between two waits.
const MAX_WAIT: Duration = Duration::from_millis(10);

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

/// Waits until one of `fds` is readable or `wait` has passed: the number
/// of ready descriptors (0 on timeout), or ppoll's error (`Interrupted`
/// for a signal).
pub(super) type Poll = fn(&mut [libc::pollfd], Duration) -> io::Result<usize>;

/// [`Poll`] by `ppoll(2)`.
pub(super) fn ppoll_fds(fds: &mut [libc::pollfd], wait: Duration) -> io::Result<usize> {
    let ts = libc::timespec {
        tv_sec: libc::time_t::try_from(wait.as_secs()).unwrap_or(libc::time_t::MAX),
        tv_nsec: libc::c_long::from(wait.subsec_nanos() as i32),
    };
    ppoll_timespec(fds, &ts)
}

pub(super) fn ppoll_timespec(fds: &mut [libc::pollfd], ts: &libc::timespec) -> io::Result<usize> {
    // SAFETY: `fds` is a live, initialised slice of `fds.len()` pollfd
    // entries and `ts` a valid timespec; ppoll only writes `revents`.
    let n = unsafe { libc::ppoll(fds.as_mut_ptr(), fds.len() as libc::nfds_t, ts, std::ptr::null()) };
    if n < 0 {
        Err(io::Error::last_os_error())
    } else {
        Ok(n as usize)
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
    pub(super) poll: Poll,
    /// Registered with the master (unregistered on drop).
    registered: bool,
    /// Registered again with a restarted master (`ros::master_link`).
    _owned: Option<crate::ros::master_link::Ownership>,
    _msg: PhantomData<fn() -> T>,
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
        let owned = crate::ros::master_link::own_subscription(&topic, &T::msg_type());
        // The first registration here, so that a master that refuses it is
        // an error of the caller rather than a warning of the thread.
        let first =
            master.register_subscriber(&topic, &T::msg_type()).map_err(|e| format!("cannot register as a subscriber of {topic}: {e}"))?;
        let lookup = {
            let topic = topic.clone();
            move || master.register_subscriber(&topic, &T::msg_type()).map_err(|e| e.to_string())
        };
        let lane = {
            let topic = topic.clone();
            move |uri: &str| lane_of(uri, &topic)
        };
        let mut sub = Self::start(topic, check, caller_id, first, lookup, lane)?;
        sub.registered = true;
        sub._owned = Some(owned);
        Ok(sub)
    }

    /// The subscriber with its connector thread: `first` are the publishers
    /// known now, `lookup` asks for them again, `lane` gives the lane of a
    /// publisher (its slave URI) if it has one.
    pub(super) fn start<L, P>(
        topic: String,
        check: Check,
        caller_id: String,
        first: Vec<String>,
        lookup: L,
        lane: P,
    ) -> Result<Self, String>
    where
        L: FnMut() -> Result<Vec<String>, String> + Send + 'static,
        P: Fn(&str) -> Option<(String, u16)> + Send + 'static,
    {
        let (tx, new_links) = mpsc::channel();
        let connected = Arc::new(Mutex::new(BTreeSet::new()));
        let stop = Arc::new(AtomicBool::new(false));
        let connector = {
            let (name, connected, stop) = (topic.clone(), Arc::clone(&connected), Arc::clone(&stop));
            let links = Connector { topic: name, caller_id, links: tx, connected, stop };
            std::thread::Builder::new()
                .name(format!("tcpros {topic}"))
                .spawn(move || links.run::<T, L, P>(first, lookup, lane))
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
            poll: ppoll_fds,
            registered: false,
            _owned: None,
            _msg: PhantomData,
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
        log_warn!(every 1.0; "{}: connection to {} ended: {}", self.topic, link.uri, why);
        if let Ok(mut c) = self.connected.lock() {
            c.remove(&link.uri);
        }
    }

    /// The next message already read, decoded (undecodable ones skipped).
    fn buffered(&mut self) -> Option<T> {
        let mut i = 0;
        while i < self.links.len() {
            match self.links[i].frames.next_frame() {
                Ok(Some(range)) => match decode_checked::<T>(self.check, self.links[i].frames.bytes(range)) {
                    Ok(m) => return Some(m),
                    Err(e) => {
                        log_warn!(every 1.0; "{}: a message from {} does not decode: {}", self.topic, self.links[i].uri, e);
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

    /// Waits up to `wait` for a socket to become readable (or to report an
    /// error or its end, which the next [`fill`](Self::fill) reads). The
    /// caller reads the sockets and its clock again after any outcome: on a
    /// timeout, a signal (EINTR) or readiness alike. If ppoll itself fails
    /// (ENOMEM; EINVAL or EFAULT would be a bug here), the wait is a sleep
    /// instead, with a throttled warning, so the loop keeps its timeout and
    /// does not spin.
    fn wait(&mut self, wait: Duration) {
        if self.links.is_empty() {
            std::thread::sleep(wait);
            return;
        }
        self.fds.clear();
        self.fds.extend(self.links.iter().map(|l| libc::pollfd { fd: l.stream.as_raw_fd(), events: libc::POLLIN, revents: 0 }));
        match (self.poll)(&mut self.fds, wait) {
            Ok(_) => {}
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(e) => {
                log_warn!(every 5.0; "{}: ppoll failed ({}); waiting by sleeping instead", self.topic, e);
                std::thread::sleep(wait);
            }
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
            self.wait((timeout - elapsed).min(MAX_WAIT));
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
        if !self.registered {
            return;
        }
        let master_uri = rosrust::api::resolve::master();
        if let Ok(master) = rosrust::api::Master::new(&master_uri, &rosrust::name(), &rosrust::uri()) {
            if let Err(e) = master.unregister_subscriber(&self.topic) {
                log_warn!("{}: cannot unregister the subscriber: {}", self.topic, e);
            }
        }
    }
}

/// The connector thread's side of a [`DirectSubscriber`]: publishers from
/// the master, connections to them.
struct Connector {
    topic: String,
    caller_id: String,
    links: mpsc::Sender<Link>,
    /// The slave URIs of the publishers connected (the loop removes one
    /// when its link ends, and the next lookup connects it again).
    connected: Arc<Mutex<BTreeSet<String>>>,
    stop: Arc<AtomicBool>,
}

impl Connector {
    fn run<T, L, P>(self, first: Vec<String>, mut lookup: L, lane: P)
    where
        T: Message,
        L: FnMut() -> Result<Vec<String>, String>,
        P: Fn(&str) -> Option<(String, u16)>,
    {
        let mut publishers = Some(first);
        let mut failed: HashMap<String, String> = HashMap::new();
        while !self.stop.load(Ordering::SeqCst) {
            let uris = match publishers.take() {
                Some(p) => p,
                None => lookup().unwrap_or_else(|e| {
                    log_warn!(every 5.0; "{}: cannot ask the master for publishers: {}", self.topic, e);
                    Vec::new()
                }),
            };
            for uri in uris {
                let known = self.connected.lock().map(|c| c.contains(&uri)).unwrap_or(true);
                if known || self.stop.load(Ordering::SeqCst) {
                    continue;
                }
                let link = connect::<T>(&uri, &self.caller_id, &self.topic, lane(&uri))
                    .and_then(|s| Link::new(uri.clone(), s).map_err(|e| e.to_string()));
                match link {
                    Ok(link) => {
                        failed.remove(&uri);
                        if let Ok(mut c) = self.connected.lock() {
                            c.insert(uri.clone());
                        }
                        if self.links.send(link).is_err() {
                            return;
                        }
                    }
                    Err(e) => {
                        // Once per publisher and reason, not every lookup.
                        if failed.get(&uri) != Some(&e) {
                            log_warn!("{}: cannot connect to the publisher at {}: {}", self.topic, uri, e);
                            failed.insert(uri, e);
                        }
                    }
                }
            }
            let any = || self.connected.lock().map(|c| !c.is_empty()).unwrap_or(false);
            let was_connected = any();
            let pause = if was_connected { LOOKUP_CONNECTED } else { LOOKUP_UNCONNECTED };
            let until = Instant::now() + pause;
            while Instant::now() < until && !self.stop.load(Ordering::SeqCst) {
                std::thread::sleep(Duration::from_millis(50).min(pause));
                // The last publisher went away (a simulator killed): look for
                // its successor at the faster pace from now on.
                if was_connected && !any() {
                    break;
                }
            }
        }
    }
}

/// Opens a TCPROS connection to `topic` at the publisher whose slave is
/// `uri` (at `lane` if it has one, else where `requestTopic` says) and
/// exchanges the connection headers.
fn connect<T: Message>(uri: &str, caller_id: &str, topic: &str, lane: Option<(String, u16)>) -> Result<TcpStream, String> {
    if let Some((host, port)) = lane {
        match open::<T>(&host, port, caller_id, topic) {
            Ok(stream) => return Ok(stream),
            // The standard way still works (say, a host name that resolves
            // differently here).
            Err(e) => {
                log_warn!(every 10.0;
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
pub(super) fn open<T: Message>(host: &str, port: u16, caller_id: &str, topic: &str) -> Result<TcpStream, String> {
    let mut last = format!("{host}:{port}: no address");
    let mut stream = None;
    for addr in (host, port).to_socket_addrs().map_err(|e| format!("{host}:{port}: {e}"))? {
        match TcpStream::connect_timeout(&addr, CONNECT_TIMEOUT) {
            Ok(s) => {
                stream = Some(s);
                break;
            }
            Err(e) => last = format!("{addr}: {e}"),
        }
    }
    let mut stream = stream.ok_or(last)?;
    stream.set_nodelay(true).map_err(|e| e.to_string())?;
    stream.set_read_timeout(Some(CONNECT_TIMEOUT)).map_err(|e| e.to_string())?;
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
pub(super) fn request_topic(uri: &str, caller_id: &str, topic: &str) -> Result<(String, u16), String> {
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
