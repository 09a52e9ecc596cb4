//! The lane server against raw TCPROS clients and this module's own subscriber.

use super::*;

fn lane() -> (LaneServer<JointState>, SocketAddr) {
    let (lane, port) = LaneServer::<JointState>::open(TOPIC, "127.0.0.1", "/test_pub".into()).expect("lane");
    (lane, SocketAddr::from(([127, 0, 0, 1], port)))
}

/// A raw subscriber's request header.
fn request(fields: &[(&str, &str)], to: SocketAddr) -> (TcpStream, HashMap<String, String>) {
    let mut s = TcpStream::connect(to).expect("connect");
    s.set_read_timeout(Some(WAIT)).expect("timeout");
    s.write_all(&encode_header(fields)).expect("write");
    let reply = read_header(&mut s).expect("a reply header");
    (s, reply)
}

#[test]
fn the_lane_answers_the_header_and_carries_the_messages_to_a_subscriber() {
    let (mut lane, addr) = lane();
    let (md5, ty) = (JointState::md5sum(), JointState::msg_type());
    let (_raw, reply) = request(&[("callerid", "/raw"), ("topic", TOPIC), ("md5sum", &md5), ("type", &ty)], addr);
    assert_eq!(reply["callerid"], "/test_pub");
    assert_eq!(reply["topic"], TOPIC);
    assert_eq!(reply["md5sum"], md5);
    assert_eq!(reply["type"], ty);
    assert_eq!(reply["latching"], "0");
    assert_eq!(reply["message_definition"], JointState::msg_definition());
    assert!(!reply.contains_key("error"));
    // This module's own subscriber on the lane, end to end.
    let mut sub = subscriber(vec![(dead_uri("lane"), Arc::new(Mutex::new(addr)))]);
    assert!(wait_until(|| lane.count() == 2), "both connected");
    for k in 1..=3 {
        lane.send(&state(k, 0.4)).expect("sends");
    }
    for k in 1..=3 {
        assert_eq!(sub.recv(Duration::ZERO, WAIT), Some(state(k, 0.4)));
    }
}

#[test]
fn the_lane_refuses_a_wrong_header_with_an_error_field_and_keeps_serving() {
    let (mut lane, addr) = lane();
    let (md5, ty) = (JointState::md5sum(), JointState::msg_type());
    let error = |fields: &[(&str, &str)]| request(fields, addr).1.get("error").cloned().unwrap_or_default();
    assert_eq!(error(&[("callerid", "/raw"), ("topic", "/other"), ("md5sum", &md5), ("type", &ty)]), "asks for topic /other");
    assert!(error(&[("callerid", "/raw"), ("topic", TOPIC), ("md5sum", "0123"), ("type", &ty)]).starts_with("md5sum `0123`"));
    assert!(error(&[("callerid", "/raw"), ("topic", TOPIC), ("md5sum", &md5), ("type", "std_msgs/String")]).starts_with("type"));
    assert_eq!(error(&[("topic", TOPIC), ("md5sum", &md5), ("type", &ty)]), "no `callerid` in the header");
    // Garbage: a header of four billion bytes, then silence.
    let mut junk = TcpStream::connect(addr).expect("connect");
    junk.write_all(&u32::MAX.to_le_bytes()).expect("write");
    junk.set_read_timeout(Some(WAIT)).expect("timeout");
    let _ = read_header(&mut junk);
    assert_eq!(lane.count(), 0, "nothing refused was taken");
    // The wildcards of a generic subscriber (rostopic) are taken.
    let (_ok, reply) = request(&[("callerid", "/rostopic"), ("topic", TOPIC), ("md5sum", "*"), ("type", "*")], addr);
    assert!(!reply.contains_key("error"), "{reply:?}");
    assert!(wait_until(|| lane.count() == 1));
}

#[test]
fn a_lane_whose_subscriber_stops_reading_or_leaves_is_dropped_without_blocking_the_writer() {
    let (mut lane, addr) = lane();
    let (md5, ty) = (JointState::md5sum(), JointState::msg_type());
    let fields = [("callerid", "/raw"), ("topic", TOPIC), ("md5sum", md5.as_str()), ("type", ty.as_str())];
    let (_stalled, _) = request(&fields, addr);
    assert!(wait_until(|| lane.count() == 1));
    // Half a megabyte each: the socket buffers fill within a few.
    let mut big = state(1, 0.0);
    big.position = vec![0.5; 1 << 16];
    let mut sends = 0;
    while lane.count() == 1 && sends < 200 {
        let t = Instant::now();
        lane.send(&big).expect("sends");
        assert!(t.elapsed() < Duration::from_secs(1), "a send blocked for {:?}", t.elapsed());
        sends += 1;
    }
    assert_eq!(lane.count(), 0, "the stalled lane dropped after {sends} sends");
    let (gone, _) = request(&fields, addr);
    assert!(wait_until(|| lane.count() == 1));
    drop(gone);
    let mut sends = 0;
    while lane.count() == 1 && sends < 200 {
        lane.send(&state(2, 0.0)).expect("sends");
        thread::sleep(Duration::from_millis(5));
        sends += 1;
    }
    assert_eq!(lane.count(), 0, "the closed lane dropped after {sends} sends");
}

#[test]
fn dropping_the_lane_closes_its_connections_and_its_listener() {
    let (mut lane, addr) = lane();
    let (md5, ty) = (JointState::md5sum(), JointState::msg_type());
    let (mut raw, _) = request(&[("callerid", "/raw"), ("topic", TOPIC), ("md5sum", &md5), ("type", &ty)], addr);
    assert!(wait_until(|| lane.count() == 1));
    drop(lane);
    let mut buf = [0u8; 16];
    assert_eq!(raw.read(&mut buf).expect("the end of the stream"), 0);
    assert!(wait_until(|| TcpStream::connect(addr).is_err()), "the listener closes");
}
