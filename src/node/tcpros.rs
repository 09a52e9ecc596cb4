//! TCPROS on the wire, without ROS: the connection header both sides send
//! first, and the length-prefixed messages that follow it.
//!
//! A header is a little-endian u32 byte count, then fields, each a u32 byte
//! count and `key=value`. A message is a u32 byte count and the serialised
//! message. The nodes' own transport (`src/ros/tcpros/`)
//! reads and writes these; the parsing is here so that it is tested without
//! a ROS master, and so that bad bytes from a socket come back as an error
//! naming what was wrong, never as a panic.

use std::collections::HashMap;
use std::io::{self, Read};
use std::ops::Range;

/// The largest header or message taken: a larger count is a broken or
/// hostile stream, refused before anything is allocated for it.
pub const MAX_FRAME: usize = 64 << 20;

/// What is wrong with bytes read from a TCPROS connection.
#[derive(Debug, thiserror::Error)]
pub enum WireError {
    /// A connection header announcing more than [`MAX_FRAME`] bytes.
    #[error("a header of {0} bytes announced (at most {MAX_FRAME})")]
    HeaderTooLong(usize),
    /// A message announcing more than [`MAX_FRAME`] bytes.
    #[error("a message of {0} bytes announced (at most {MAX_FRAME})")]
    MessageTooLong(usize),
    /// A header field longer than what is left of the header.
    #[error("a header field is cut short: {wanted} bytes announced, {left} left")]
    FieldCutShort {
        /// The field's announced length.
        wanted: usize,
        /// The bytes left in the header.
        left: usize,
    },
    /// A header field that is not `key=value`.
    #[error("header field `{0}` has no `=`")]
    NoEquals(String),
    /// A message field (array, string) longer than what is left of the message.
    #[error("{what} at byte {at}: {wanted} bytes announced, {left} left")]
    Truncated {
        /// The field.
        what: &'static str,
        /// Its offset in the message.
        at: usize,
        /// The bytes it announces.
        wanted: usize,
        /// The bytes left.
        left: usize,
    },
    /// Bytes after the last field of a message.
    #[error("{0} bytes left after the message's last field")]
    Trailing(usize),
    /// The socket's own error.
    #[error("{0}")]
    Io(#[from] io::Error),
}

/// Reads a serialised ROS message field by field, checking each count
/// against the bytes left.
struct Walk<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl Walk<'_> {
    fn take(&mut self, what: &'static str, n: usize) -> Result<&[u8], WireError> {
        let left = self.bytes.len() - self.at;
        if n > left {
            return Err(WireError::Truncated { what, at: self.at, wanted: n, left });
        }
        let out = &self.bytes[self.at..self.at + n];
        self.at += n;
        Ok(out)
    }

    fn u32(&mut self, what: &'static str) -> Result<usize, WireError> {
        let b = self.take(what, 4)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
    }

    fn string(&mut self, what: &'static str) -> Result<(), WireError> {
        let n = self.u32(what)?;
        self.take(what, n).map(|_| ())
    }

    /// An array of `count` elements of `size` bytes each, the product
    /// checked without overflow.
    fn fixed_array(&mut self, what: &'static str, size: usize) -> Result<(), WireError> {
        let count = self.u32(what)?;
        let left = self.bytes.len() - self.at;
        match count.checked_mul(size) {
            Some(n) => self.take(what, n).map(|_| ()),
            None => Err(WireError::Truncated { what, at: self.at, wanted: usize::MAX, left }),
        }
    }

    fn end(&self) -> Result<(), WireError> {
        match self.bytes.len() - self.at {
            0 => Ok(()),
            n => Err(WireError::Trailing(n)),
        }
    }
}

/// A std_msgs/Header followed by exactly `body` bytes of fixed-size
/// fields, the shape of every stamped geometry message.
fn check_stamped(payload: &[u8], body: usize, what: &'static str) -> Result<(), WireError> {
    let mut w = Walk { bytes: payload, at: 0 };
    w.take("header.seq", 4)?;
    w.take("header.stamp", 8)?;
    w.string("header.frame_id")?;
    w.take(what, body)?;
    w.end()
}

/// Checks a whole geometry_msgs/WrenchStamped (header, then force and
/// torque: six float64).
pub fn check_wrench_stamped(payload: &[u8]) -> Result<(), WireError> {
    check_stamped(payload, 6 * 8, "wrench")
}

/// Checks a whole geometry_msgs/PoseStamped (header, then position and
/// orientation: seven float64).
pub fn check_pose_stamped(payload: &[u8]) -> Result<(), WireError> {
    check_stamped(payload, 7 * 8, "pose")
}

/// Checks a whole visualization_msgs/InteractiveMarkerFeedback (header,
/// client_id, marker_name, control_name, event_type, pose, menu_entry_id,
/// mouse_point, mouse_point_valid).
pub fn check_interactive_marker_feedback(payload: &[u8]) -> Result<(), WireError> {
    let mut w = Walk { bytes: payload, at: 0 };
    w.take("header.seq", 4)?;
    w.take("header.stamp", 8)?;
    w.string("header.frame_id")?;
    w.string("client_id")?;
    w.string("marker_name")?;
    w.string("control_name")?;
    w.take("event_type", 1)?;
    w.take("pose", 7 * 8)?;
    w.take("menu_entry_id", 4)?;
    w.take("mouse_point", 3 * 8)?;
    w.take("mouse_point_valid", 1)?;
    w.end()
}

/// Checks that `payload` (a message without its byte count) is a whole
/// sensor_msgs/JointState: every string and array count fits in the bytes
/// that follow it, and nothing is left over. A decoder that trusts the
/// counts (rosrust's reserves an array's capacity from its count) can then
/// not be made to allocate more than the message's own size; a count of
/// 4·10⁹ from a broken publisher would otherwise abort the process.
pub fn check_joint_state(payload: &[u8]) -> Result<(), WireError> {
    let mut w = Walk { bytes: payload, at: 0 };
    w.take("header.seq", 4)?;
    w.take("header.stamp", 8)?;
    w.string("header.frame_id")?;
    let names = w.u32("name")?;
    for _ in 0..names {
        w.string("name[i]")?;
    }
    w.fixed_array("position", 8)?;
    w.fixed_array("velocity", 8)?;
    w.fixed_array("effort", 8)?;
    w.end()
}

/// A connection header with `fields`, ready to send.
pub fn encode_header(fields: &[(&str, &str)]) -> Vec<u8> {
    let body_len: usize = fields.iter().map(|(k, v)| 4 + k.len() + 1 + v.len()).sum();
    let mut out = Vec::with_capacity(4 + body_len);
    out.extend_from_slice(&(body_len as u32).to_le_bytes());
    for (k, v) in fields {
        out.extend_from_slice(&((k.len() + 1 + v.len()) as u32).to_le_bytes());
        out.extend_from_slice(k.as_bytes());
        out.push(b'=');
        out.extend_from_slice(v.as_bytes());
    }
    out
}

/// The fields of a header's body (what follows its byte count). A field
/// that is not UTF-8 is read lossily; a repeated key keeps the last value.
pub fn decode_header(mut body: &[u8]) -> Result<HashMap<String, String>, WireError> {
    let mut fields = HashMap::new();
    while !body.is_empty() {
        if body.len() < 4 {
            return Err(WireError::FieldCutShort { wanted: 4, left: body.len() });
        }
        let n = u32::from_le_bytes([body[0], body[1], body[2], body[3]]) as usize;
        body = &body[4..];
        if n > body.len() {
            return Err(WireError::FieldCutShort { wanted: n, left: body.len() });
        }
        let entry = String::from_utf8_lossy(&body[..n]);
        body = &body[n..];
        let Some((k, v)) = entry.split_once('=') else {
            return Err(WireError::NoEquals(entry.into_owned()));
        };
        fields.insert(k.to_string(), v.to_string());
    }
    Ok(fields)
}

/// Reads one whole header from `r`.
pub fn read_header<R: Read>(r: &mut R) -> Result<HashMap<String, String>, WireError> {
    let mut len = [0u8; 4];
    r.read_exact(&mut len)?;
    let len = u32::from_le_bytes(len) as usize;
    if len > MAX_FRAME {
        return Err(WireError::HeaderTooLong(len));
    }
    let mut body = vec![0u8; len];
    r.read_exact(&mut body)?;
    decode_header(&body)
}

/// Prefixes the message serialised after the first 4 bytes of `frame`
/// with its byte count: reserve with [`begin_frame`], write the message,
/// then call this.
pub fn finish_frame(frame: &mut [u8]) {
    let len = (frame.len().saturating_sub(4)) as u32;
    frame[..4].copy_from_slice(&len.to_le_bytes());
}

/// Clears `frame` and reserves its byte count.
pub fn begin_frame(frame: &mut Vec<u8>) {
    frame.clear();
    frame.extend_from_slice(&[0; 4]);
}

/// The receiving end of a stream of messages: bytes go in as they come
/// (any split), whole messages come out. It keeps one buffer, grown only
/// when a message is larger than it.
#[derive(Debug)]
pub struct FrameBuffer {
    buf: Vec<u8>,
    start: usize,
    end: usize,
}

impl FrameBuffer {
    /// A buffer of `capacity` bytes to begin with (at least 4).
    pub fn new(capacity: usize) -> Self {
        Self { buf: vec![0; capacity.max(4)], start: 0, end: 0 }
    }

    /// Bytes received and not yet taken as messages.
    pub fn pending(&self) -> usize {
        self.end - self.start
    }

    /// The next whole message, as a range for [`bytes`](Self::bytes);
    /// None while it is not all here. A count above [`MAX_FRAME`] is an
    /// error (the stream can only be dropped then).
    pub fn next_frame(&mut self) -> Result<Option<Range<usize>>, WireError> {
        let have = self.end - self.start;
        if have < 4 {
            return Ok(None);
        }
        let b = &self.buf[self.start..self.start + 4];
        let len = u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize;
        if len > MAX_FRAME {
            return Err(WireError::MessageTooLong(len));
        }
        if have < 4 + len {
            if self.start + 4 + len > self.buf.len() {
                // Room for the whole message from the front of the buffer.
                self.compact();
                if 4 + len > self.buf.len() {
                    self.buf.resize(4 + len, 0);
                }
            }
            return Ok(None);
        }
        let range = self.start + 4..self.start + 4 + len;
        self.start += 4 + len;
        Ok(Some(range))
    }

    /// The bytes of a message [`next_frame`](Self::next_frame) returned
    /// (valid until the next call that takes bytes in).
    pub fn bytes(&self, range: Range<usize>) -> &[u8] {
        &self.buf[range]
    }

    fn compact(&mut self) {
        if self.start > 0 {
            self.buf.copy_within(self.start..self.end, 0);
            self.end -= self.start;
            self.start = 0;
        }
    }

    /// Reads once from `r` into the buffer: the byte count read (0 at the
    /// end of the stream); `WouldBlock` from a non-blocking reader passes
    /// through as the error it is.
    pub fn fill_from<R: Read>(&mut self, r: &mut R) -> io::Result<usize> {
        if self.start == self.end {
            self.start = 0;
            self.end = 0;
        }
        if self.end == self.buf.len() {
            if self.start > 0 {
                self.compact();
            } else {
                let n = self.buf.len() * 2;
                self.buf.resize(n, 0);
            }
        }
        let n = r.read(&mut self.buf[self.end..])?;
        self.end += n;
        Ok(n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(payload: &[u8]) -> Vec<u8> {
        let mut f = Vec::new();
        begin_frame(&mut f);
        f.extend_from_slice(payload);
        finish_frame(&mut f);
        f
    }

    /// A reader that hands out its bytes in pieces of the given sizes.
    struct Pieces {
        data: Vec<u8>,
        at: usize,
        sizes: Vec<usize>,
        k: usize,
    }

    impl Read for Pieces {
        fn read(&mut self, out: &mut [u8]) -> io::Result<usize> {
            if self.at == self.data.len() {
                return Err(io::ErrorKind::WouldBlock.into());
            }
            let want = self.sizes[self.k % self.sizes.len()].max(1);
            self.k += 1;
            let n = want.min(out.len()).min(self.data.len() - self.at);
            out[..n].copy_from_slice(&self.data[self.at..self.at + n]);
            self.at += n;
            Ok(n)
        }
    }

    fn drain(fb: &mut FrameBuffer, r: &mut Pieces) -> Vec<Vec<u8>> {
        let mut out = Vec::new();
        loop {
            while let Some(range) = fb.next_frame().expect("valid stream") {
                out.push(fb.bytes(range).to_vec());
            }
            match fb.fill_from(r) {
                Ok(0) => break,
                Ok(_) => {}
                Err(e) if e.kind() == io::ErrorKind::WouldBlock => {
                    while let Some(range) = fb.next_frame().expect("valid stream") {
                        out.push(fb.bytes(range).to_vec());
                    }
                    break;
                }
                Err(e) => panic!("{e}"),
            }
        }
        out
    }

    #[test]
    fn header_round_trip_matches_the_byte_layout() {
        let bytes = encode_header(&[("topic", "/joint_states"), ("md5sum", "*")]);
        // 4 + ("topic=/joint_states" 19 + 4) + ("md5sum=*" 8 + 4)
        assert_eq!(bytes.len(), 4 + 23 + 12);
        assert_eq!(&bytes[..4], &35u32.to_le_bytes());
        assert_eq!(&bytes[4..8], &19u32.to_le_bytes());
        assert_eq!(&bytes[8..27], b"topic=/joint_states");
        let fields = read_header(&mut &bytes[..]).expect("decodes");
        assert_eq!(fields["topic"], "/joint_states");
        assert_eq!(fields["md5sum"], "*");
        assert_eq!(fields.len(), 2);
    }

    #[test]
    fn a_value_may_hold_equals_signs_and_newlines() {
        let def = "Header header\nstring[] name\n# a=b";
        let bytes = encode_header(&[("message_definition", def)]);
        let fields = read_header(&mut &bytes[..]).expect("decodes");
        assert_eq!(fields["message_definition"], def);
    }

    #[test]
    fn bad_headers_are_errors_naming_the_fault() {
        let huge = (MAX_FRAME as u32 + 1).to_le_bytes();
        assert!(matches!(read_header(&mut &huge[..]), Err(WireError::HeaderTooLong(n)) if n == MAX_FRAME + 1));
        // A field announcing more bytes than the body has.
        let mut body = 50u32.to_le_bytes().to_vec();
        body.extend_from_slice(b"topic=/x");
        assert!(matches!(decode_header(&body), Err(WireError::FieldCutShort { wanted: 50, left: 8 })));
        // Three stray bytes after a good field.
        let mut body = 3u32.to_le_bytes().to_vec();
        body.extend_from_slice(b"a=b");
        body.extend_from_slice(&[1, 2, 3]);
        assert!(matches!(decode_header(&body), Err(WireError::FieldCutShort { wanted: 4, left: 3 })));
        let mut body = 5u32.to_le_bytes().to_vec();
        body.extend_from_slice(b"noeq!");
        assert!(matches!(decode_header(&body), Err(WireError::NoEquals(ref s)) if s == "noeq!"));
        // The stream ends inside the header.
        let cut = &encode_header(&[("topic", "/x")])[..6];
        assert!(matches!(read_header(&mut &cut[..]), Err(WireError::Io(_))));
    }

    #[test]
    fn messages_come_out_whole_however_the_bytes_are_split() {
        let payloads: Vec<Vec<u8>> = (0..40).map(|i| (0..(i * 37 % 301)).map(|b| (b * 7 + i) as u8).collect()).collect();
        let stream: Vec<u8> = payloads.iter().flat_map(|p| frame(p)).collect();
        for sizes in [vec![1], vec![3, 1, 7], vec![4096], vec![5, 600, 2]] {
            // A small buffer, so that it compacts and grows on the way.
            let mut fb = FrameBuffer::new(16);
            let mut r = Pieces { data: stream.clone(), at: 0, sizes: sizes.clone(), k: 0 };
            let got = drain(&mut fb, &mut r);
            assert_eq!(got, payloads, "split {sizes:?}");
            assert_eq!(fb.pending(), 0);
        }
    }

    #[test]
    fn an_empty_message_is_a_message() {
        let mut fb = FrameBuffer::new(8);
        let mut r = Pieces { data: [frame(b""), frame(b"x")].concat(), at: 0, sizes: vec![100], k: 0 };
        assert_eq!(drain(&mut fb, &mut r), vec![Vec::<u8>::new(), b"x".to_vec()]);
    }

    #[test]
    fn a_huge_count_is_refused_before_allocating() {
        let mut fb = FrameBuffer::new(64);
        let mut bytes = 0xffff_fff0u32.to_le_bytes().to_vec();
        bytes.extend_from_slice(b"junk");
        let mut r = Pieces { data: bytes, at: 0, sizes: vec![100], k: 0 };
        fb.fill_from(&mut r).expect("reads");
        assert!(matches!(fb.next_frame(), Err(WireError::MessageTooLong(n)) if n == 0xffff_fff0));
    }

    /// A sensor_msgs/JointState serialised by hand, as ROS 1 lays it out.
    fn joint_state(frame_id: &str, names: &[&str], q: &[f64], v: &[f64], e: &[f64]) -> Vec<u8> {
        let mut b = Vec::new();
        b.extend_from_slice(&7u32.to_le_bytes()); // seq
        b.extend_from_slice(&3u32.to_le_bytes()); // stamp.secs
        b.extend_from_slice(&5_000_000u32.to_le_bytes()); // stamp.nsecs
        let string = |b: &mut Vec<u8>, s: &str| {
            b.extend_from_slice(&(s.len() as u32).to_le_bytes());
            b.extend_from_slice(s.as_bytes());
        };
        string(&mut b, frame_id);
        b.extend_from_slice(&(names.len() as u32).to_le_bytes());
        for n in names {
            string(&mut b, n);
        }
        for arr in [q, v, e] {
            b.extend_from_slice(&(arr.len() as u32).to_le_bytes());
            for x in arr {
                b.extend_from_slice(&x.to_le_bytes());
            }
        }
        b
    }

    #[test]
    fn a_joint_state_checks_and_every_cut_of_it_is_refused() {
        let names = ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint"];
        let msg = joint_state("", &names, &[0.1, -1.0, 1.0], &[0.0; 3], &[]);
        check_joint_state(&msg).expect("a whole JointState");
        // 12 header + 4 frame_id + 4 + (4+18) + (4+19) + (4+11) + 4+24 + 4+24 + 4
        assert_eq!(msg.len(), 12 + 4 + 4 + 22 + 23 + 15 + 28 + 28 + 4);
        for cut in 0..msg.len() {
            assert!(check_joint_state(&msg[..cut]).is_err(), "cut at {cut} passed");
        }
        let mut longer = msg.clone();
        longer.push(0);
        assert!(matches!(check_joint_state(&longer), Err(WireError::Trailing(1))));
        // Empty arrays and a frame id are fine.
        check_joint_state(&joint_state("world", &[], &[], &[], &[])).expect("empty JointState");
    }

    #[test]
    fn huge_counts_in_a_joint_state_are_refused_by_name() {
        let msg = joint_state("", &["a"], &[1.0], &[2.0], &[3.0]);
        // Offsets of the counts: frame_id, name, name[0], position, velocity, effort.
        let frame_id = 12;
        let name = frame_id + 4;
        let name0 = name + 4;
        let position = name0 + 4 + 1;
        let velocity = position + 4 + 8;
        let effort = velocity + 4 + 8;
        for (at, what) in [
            (frame_id, "header.frame_id"),
            (name, "name[i]"),
            (name0, "name[i]"),
            (position, "position"),
            (velocity, "velocity"),
            (effort, "effort"),
        ] {
            let mut bad = msg.clone();
            bad[at..at + 4].copy_from_slice(&u32::MAX.to_le_bytes());
            match check_joint_state(&bad) {
                Err(WireError::Truncated { what: w, .. }) => assert_eq!(w, what, "count at {at}"),
                other => panic!("count at {at}: {other:?}"),
            }
        }
    }

    fn stamped(frame_id: &[u8], body: &[f64]) -> Vec<u8> {
        let mut b = vec![0u8; 12];
        b.extend_from_slice(&(frame_id.len() as u32).to_le_bytes());
        b.extend_from_slice(frame_id);
        for x in body {
            b.extend_from_slice(&x.to_le_bytes());
        }
        b
    }

    #[test]
    fn stamped_geometry_messages_check_their_exact_size() {
        let wrench = stamped(b"world", &[0.0, 0.0, 200.0, 0.0, 0.0, 0.0]);
        check_wrench_stamped(&wrench).expect("a whole WrenchStamped");
        let pose = stamped(b"", &[0.5, 0.1, 0.4, 0.0, 0.0, 0.0, 1.0]);
        check_pose_stamped(&pose).expect("a whole PoseStamped");
        // The one is not the other: 48 against 56 bytes after the header.
        assert!(matches!(check_pose_stamped(&wrench), Err(WireError::Truncated { what: "pose", .. })));
        assert!(matches!(check_wrench_stamped(&pose), Err(WireError::Trailing(8))));
        for cut in 0..wrench.len() {
            assert!(check_wrench_stamped(&wrench[..cut]).is_err(), "cut at {cut} passed");
        }
        let mut huge = wrench.clone();
        huge[12..16].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(matches!(check_wrench_stamped(&huge), Err(WireError::Truncated { what: "header.frame_id", .. })));
    }

    fn string(b: &mut Vec<u8>, s: &[u8]) {
        b.extend_from_slice(&(s.len() as u32).to_le_bytes());
        b.extend_from_slice(s);
    }

    #[test]
    fn interactive_marker_feedback_checks_every_field() {
        let mut fb = vec![0u8; 12];
        string(&mut fb, b"world");
        string(&mut fb, b"/rviz/InteractiveMarkers");
        string(&mut fb, b"ee_target");
        string(&mut fb, b"move_x");
        fb.push(1); // POSE_UPDATE
        for x in [0.5, 0.1, 0.4, 0.0, 0.0, 0.0, 1.0] {
            fb.extend_from_slice(&f64::to_le_bytes(x));
        }
        fb.extend_from_slice(&0u32.to_le_bytes());
        for x in [0.0f64; 3] {
            fb.extend_from_slice(&x.to_le_bytes());
        }
        fb.push(0);
        assert_eq!(fb.len(), 12 + 4 + 5 + 4 + 24 + 4 + 9 + 4 + 6 + 1 + 56 + 4 + 24 + 1);
        check_interactive_marker_feedback(&fb).expect("a whole InteractiveMarkerFeedback");
        for cut in 0..fb.len() {
            assert!(check_interactive_marker_feedback(&fb[..cut]).is_err(), "cut at {cut} passed");
        }
        let mut long = fb.clone();
        long.push(0);
        assert!(matches!(check_interactive_marker_feedback(&long), Err(WireError::Trailing(1))));
        // A huge marker_name count is refused before anything is taken.
        let at = 12 + 4 + 5 + 4 + 24;
        let mut huge = fb.clone();
        huge[at..at + 4].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(matches!(check_interactive_marker_feedback(&huge), Err(WireError::Truncated { what: "marker_name", .. })));
        // A PoseStamped is not one.
        assert!(check_interactive_marker_feedback(&stamped(b"", &[0.5, 0.1, 0.4, 0.0, 0.0, 0.0, 1.0])).is_err());
    }

    #[test]
    fn the_end_of_the_stream_reads_zero() {
        let mut fb = FrameBuffer::new(8);
        let mut empty: &[u8] = &[];
        assert_eq!(fb.fill_from(&mut empty).expect("reads"), 0);
        assert!(fb.next_frame().expect("nothing").is_none());
    }
}
