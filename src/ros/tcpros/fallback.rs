//! `~lanes false`: the hot topics through rosrust's own subscriber, each
//! message checked before it is decoded.

use std::io::{self, Read, Write};
use std::marker::PhantomData;
use std::sync::mpsc;
use std::time::{Duration, Instant};

use rosrust::{Message, RosMsg};

use super::{decode_checked, resolve, Check};

/// A message's bytes as rosrust's subscriber hands them over, under `T`'s
/// type, md5sum and definition (so the graph and the publisher see a `T`
/// subscriber): [`RosrustSubscriber`] checks them before it decodes them.
pub(super) struct Raw<T>(pub(super) Vec<u8>, PhantomData<fn() -> T>);

impl<T> Clone for Raw<T> {
    fn clone(&self) -> Self {
        Self(self.0.clone(), PhantomData)
    }
}

impl<T> std::fmt::Debug for Raw<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Raw({} bytes)", self.0.len())
    }
}

impl<T> Default for Raw<T> {
    fn default() -> Self {
        Self(Vec::new(), PhantomData)
    }
}

impl<T> PartialEq for Raw<T> {
    fn eq(&self, other: &Self) -> bool {
        self.0 == other.0
    }
}

impl<T> RosMsg for Raw<T> {
    fn encode<W: Write>(&self, mut w: W) -> io::Result<()> {
        w.write_all(&self.0)
    }
    fn decode<R: Read>(mut r: R) -> io::Result<Self> {
        let mut bytes = Vec::new();
        r.read_to_end(&mut bytes)?;
        Ok(Self(bytes, PhantomData))
    }
}

impl<T: Message> Message for Raw<T> {
    fn msg_definition() -> String {
        T::msg_definition()
    }
    fn md5sum() -> String {
        T::md5sum()
    }
    fn msg_type() -> String {
        T::msg_type()
    }
}

/// Messages rosrust's subscriber takes in before they are dropped (the
/// oldest first) when the loop does not take them.
const ROSRUST_QUEUE: usize = 1000;

/// `~lanes false`: a rosrust subscriber whose callback checks and decodes
/// each message and hands it to the caller's thread through a bounded
/// channel (when it is full the callback waits, and rosrust's own queue
/// drops the oldest messages).
pub struct RosrustSubscriber<T: Message> {
    // Dropped first: rosrust stops calling back before the channel goes.
    sub: rosrust::Subscriber,
    rx: mpsc::Receiver<T>,
}

impl<T: Message> RosrustSubscriber<T> {
    /// Subscribes to `topic` through rosrust.
    pub fn new(topic: &str, check: Check) -> Result<Self, String> {
        let topic = resolve(topic);
        let (tx, rx) = mpsc::sync_channel(ROSRUST_QUEUE);
        let name = topic.clone();
        let sub = rosrust::subscribe_with_ids(&topic, ROSRUST_QUEUE, move |raw: Raw<T>, caller: &str| {
            match decode_checked::<T>(check, &raw.0) {
                Ok(m) => {
                    // An error only when the subscriber is being dropped.
                    let _ = tx.send(m);
                }
                Err(e) => {
                    log_warn!(every 1.0; "{}: a message from {} does not decode: {}", name, caller, e);
                }
            }
        })
        .map_err(|e| format!("cannot subscribe to {topic}: {e}"))?;
        Ok(Self { sub, rx })
    }

    /// The next message: waits on the channel without blocking for `spin`,
    /// then blocks until `timeout` (from the call) has passed. None on
    /// timeout.
    pub fn recv(&mut self, spin: Duration, timeout: Duration) -> Option<T> {
        let start = Instant::now();
        loop {
            match self.rx.try_recv() {
                Ok(m) => return Some(m),
                Err(mpsc::TryRecvError::Empty) => {}
                Err(mpsc::TryRecvError::Disconnected) => break,
            }
            let elapsed = start.elapsed();
            if elapsed >= timeout {
                return None;
            }
            if elapsed >= spin {
                match self.rx.recv_timeout(timeout - elapsed) {
                    Ok(m) => return Some(m),
                    Err(mpsc::RecvTimeoutError::Timeout) => return None,
                    Err(mpsc::RecvTimeoutError::Disconnected) => break,
                }
            }
            std::hint::spin_loop();
        }
        // rosrust dropped the callback (it does not while `sub` lives):
        // wait out the timeout rather than return at once, so that a
        // caller's loop does not spin.
        std::thread::sleep(timeout.saturating_sub(start.elapsed()));
        None
    }

    /// How many publishers rosrust has connected.
    pub fn publisher_count(&self) -> usize {
        self.sub.publisher_count()
    }
}
