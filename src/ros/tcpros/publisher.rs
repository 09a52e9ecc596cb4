//! [`DirectPublisher`]: a rosrust publisher plus the lane, a TCPROS
//! listener whose connections the caller's thread writes.

use std::collections::HashMap;
use std::io::{self, Write};
use std::marker::PhantomData;
use std::net::{TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::sync::Arc;
use std::time::Duration;

use crate::node::tcpros::{begin_frame, encode_header, finish_frame, read_header};
use rosrust::Message;

use super::subscriber::CONNECT_TIMEOUT;
use super::{header_bytes, lane_param, resolve};

/// How long a write to a lane may block before the lane is dropped (its
/// subscriber stopped reading; it reconnects when it reads again).
const LANE_WRITE_TIMEOUT: Duration = Duration::from_millis(10);

/// A publisher whose messages go to rosrust's subscribers and, written in
/// the caller's thread, to those connected to its lane.
pub struct DirectPublisher<T: Message> {
    ros: rosrust::Publisher<T>,
    lane: LaneServer<T>,
    param: String,
}

impl<T: Message> DirectPublisher<T> {
    /// Advertises `topic` through rosrust (`queue_size` for its
    /// subscribers), opens the lane and publishes its address.
    pub fn new(topic: &str, queue_size: usize) -> Result<Self, String> {
        let topic = resolve(topic);
        let ros = rosrust::publish::<T>(&topic, queue_size).map_err(|e| format!("cannot advertise {topic}: {e}"))?;
        let host = rosrust::hostname();
        let bind = if host == "localhost" || host.starts_with("127.") { host.clone() } else { "0.0.0.0".to_string() };
        let (lane, port) = LaneServer::open(&topic, &bind, rosrust::name())?;
        let param = lane_param(&rosrust::name(), &topic);
        let mut address = HashMap::new();
        address.insert("uri", rosrust::uri());
        address.insert("host", host);
        address.insert("port", port.to_string());
        if let Some(p) = rosrust::param(&param) {
            if let Err(e) = p.set(&address) {
                // Subscribers still get every message, the rosrust way.
                log_warn!("{}: cannot set {}: {}; the lane is not announced", topic, param, e);
            }
        }
        Ok(Self { ros, lane, param })
    }

    /// Subscribers, on the lane and through rosrust.
    pub fn subscriber_count(&mut self) -> usize {
        self.lane.count() + self.ros.subscriber_count()
    }

    /// Sends `msg` to every subscriber.
    pub fn send(&mut self, msg: T) -> Result<(), String> {
        self.lane.send(&msg)?;
        if self.ros.subscriber_count() > 0 {
            self.ros.send(msg).map_err(|e| format!("{}: {e}", self.lane.topic))?;
        }
        Ok(())
    }
}

impl<T: Message> Drop for DirectPublisher<T> {
    fn drop(&mut self) {
        if let Some(p) = rosrust::param(&self.param) {
            let _ = p.delete();
        }
    }
}

/// The lane of a [`DirectPublisher`]: a TCPROS listener whose connections
/// (accepted and handshaken by a thread of its own) the caller's thread
/// writes.
pub(super) struct LaneServer<T: Message> {
    topic: String,
    lanes: Vec<(String, TcpStream)>,
    new_lanes: mpsc::Receiver<(String, TcpStream)>,
    frame: Vec<u8>,
    stop: Arc<AtomicBool>,
    _msg: PhantomData<fn() -> T>,
}

impl<T: Message> LaneServer<T> {
    /// Listens on `bind` (any free port: the port comes back) for
    /// subscribers of `topic`; `caller_id` is the node's name, sent in the
    /// connection header.
    pub(super) fn open(topic: &str, bind: &str, caller_id: String) -> Result<(Self, u16), String> {
        let listener = TcpListener::bind((bind, 0)).map_err(|e| format!("{topic}: cannot open the lane on {bind}: {e}"))?;
        let port = listener.local_addr().map_err(|e| e.to_string())?.port();
        listener.set_nonblocking(true).map_err(|e| e.to_string())?;
        let (tx, new_lanes) = mpsc::channel();
        let stop = Arc::new(AtomicBool::new(false));
        {
            let (name, stop) = (topic.to_string(), Arc::clone(&stop));
            std::thread::Builder::new()
                .name(format!("lane {topic}"))
                .spawn(move || accept_lanes::<T>(listener, name, caller_id, tx, stop))
                .map_err(|e| format!("{topic}: cannot start the lane's thread: {e}"))?;
        }
        let lane =
            Self { topic: topic.to_string(), lanes: Vec::new(), new_lanes, frame: Vec::with_capacity(1024), stop, _msg: PhantomData };
        Ok((lane, port))
    }

    fn take_new_lanes(&mut self) {
        while let Ok(lane) = self.new_lanes.try_recv() {
            self.lanes.push(lane);
        }
    }

    /// Subscribers connected to the lane.
    pub(super) fn count(&mut self) -> usize {
        self.take_new_lanes();
        self.lanes.len()
    }

    /// Writes `msg` to every lane; a lane whose write fails or blocks for
    /// [`LANE_WRITE_TIMEOUT`] is dropped. An error only if `msg` does not
    /// encode.
    pub(super) fn send(&mut self, msg: &T) -> Result<(), String> {
        self.take_new_lanes();
        if self.lanes.is_empty() {
            return Ok(());
        }
        begin_frame(&mut self.frame);
        msg.encode(&mut self.frame).map_err(|e| format!("{}: cannot encode: {e}", self.topic))?;
        finish_frame(&mut self.frame);
        let mut i = 0;
        while i < self.lanes.len() {
            match self.lanes[i].1.write_all(&self.frame) {
                Ok(()) => i += 1,
                Err(e) => {
                    let (who, _) = self.lanes.swap_remove(i);
                    log_warn!("{}: lane to {} dropped: {}", self.topic, who, e);
                }
            }
        }
        Ok(())
    }
}

impl<T: Message> Drop for LaneServer<T> {
    fn drop(&mut self) {
        // The accepting thread sees it within 20 ms and closes the listener;
        // the lanes close with `self.lanes`.
        self.stop.store(true, Ordering::SeqCst);
    }
}

/// The lane's thread: accepts connections, checks their headers, answers,
/// and hands them to the publisher.
fn accept_lanes<T: Message>(
    listener: TcpListener,
    topic: String,
    caller_id: String,
    lanes: mpsc::Sender<(String, TcpStream)>,
    stop: Arc<AtomicBool>,
) {
    while !stop.load(Ordering::SeqCst) {
        match listener.accept() {
            Ok((stream, peer)) => match lane_handshake::<T>(stream, &topic, &caller_id) {
                Ok(lane) => {
                    if lanes.send(lane).is_err() {
                        return;
                    }
                }
                Err(e) => {
                    log_warn!("{}: lane connection from {} refused: {}", topic, peer, e);
                }
            },
            Err(e) if e.kind() == io::ErrorKind::WouldBlock || e.kind() == io::ErrorKind::Interrupted => {
                std::thread::sleep(Duration::from_millis(20));
            }
            Err(e) => {
                log_warn!(every 5.0; "{}: lane accept failed: {}", topic, e);
                std::thread::sleep(Duration::from_millis(100));
            }
        }
    }
}

/// The publisher's side of the connection headers. The subscriber's
/// caller id and the stream, ready to write.
fn lane_handshake<T: Message>(mut stream: TcpStream, topic: &str, caller_id: &str) -> Result<(String, TcpStream), String> {
    stream.set_nonblocking(false).map_err(|e| e.to_string())?;
    stream.set_read_timeout(Some(CONNECT_TIMEOUT)).map_err(|e| e.to_string())?;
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
                ("callerid", caller_id.to_string()),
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
