//! The subscriber against a fake publisher: the header exchange, frames whole, split, coalesced, bad or oversized, publishers that close and come back.

use super::*;

#[test]
fn the_subscriber_sends_the_tcpros_header_and_takes_whole_frames() {
    let p = FakePublisher::start(publisher_reply, |_, s| {
        for k in 1..=3 {
            s.write_all(&frame(&state(k, 0.1 * f64::from(k)))).expect("write");
        }
        true
    });
    let mut sub = subscriber_to(&p);
    for k in 1..=3 {
        assert_eq!(sub.recv(Duration::ZERO, WAIT), Some(state(k, 0.1 * f64::from(k))), "message {k}");
    }
    assert_eq!(sub.publisher_count(), 1);
    let request = p.requests.lock().expect("lock")[0].clone();
    assert_eq!(request["callerid"], CALLER);
    assert_eq!(request["topic"], TOPIC);
    assert_eq!(request["md5sum"], JointState::md5sum());
    assert_eq!(request["type"], "sensor_msgs/JointState");
    assert_eq!(request["message_definition"], JointState::msg_definition());
    assert_eq!(request["tcp_nodelay"], "1");
    assert_eq!(request.len(), 6);
}

#[test]
fn frames_split_into_single_bytes_or_coalesced_come_out_whole_and_in_order() {
    let p = FakePublisher::start(publisher_reply, |_, s| {
        let bytes: Vec<u8> = (1..=2).flat_map(|k| frame(&state(k, 1.5))).collect();
        for (i, b) in bytes.iter().enumerate() {
            s.write_all(&[*b]).expect("write");
            if i % 16 == 0 {
                thread::sleep(Duration::from_millis(1));
            }
        }
        let many: Vec<u8> = (3..=52).flat_map(|k| frame(&state(k, -0.5))).collect();
        s.write_all(&many).expect("write");
        true
    });
    let mut sub = subscriber_to(&p);
    for k in 1..=2 {
        assert_eq!(sub.recv(Duration::ZERO, WAIT), Some(state(k, 1.5)), "split message {k}");
    }
    for k in 3..=52 {
        assert_eq!(sub.recv(Duration::ZERO, WAIT), Some(state(k, -0.5)), "coalesced message {k}");
    }
    assert_eq!(sub.try_recv(), None);
}

#[test]
fn messages_that_fail_their_check_or_do_not_decode_are_skipped_and_the_link_kept() {
    let p = FakePublisher::start(publisher_reply, |_, s| {
        s.write_all(&frame(&state(1, 0.3))).expect("write");
        // A position count of four billion (32 GB if trusted).
        s.write_all(&with_position_count(&state(90, 0.3), u32::MAX)).expect("write");
        // Cut short by 8 bytes, its frame count telling the truth.
        let whole = frame(&state(91, 0.3));
        let mut cut = whole[..whole.len() - 8].to_vec();
        let n = (cut.len() - 4) as u32;
        cut[..4].copy_from_slice(&n.to_le_bytes());
        s.write_all(&cut).expect("write");
        // Three stray bytes after the last field.
        let mut padded = whole.clone();
        padded.extend_from_slice(&[1, 2, 3]);
        let n = (padded.len() - 4) as u32;
        padded[..4].copy_from_slice(&n.to_le_bytes());
        s.write_all(&padded).expect("write");
        // Whole by its counts, but a name that is not UTF-8.
        let mut bad_name = frame(&state(92, 0.3));
        bad_name[FIRST_NAME_AT] = 0xff;
        s.write_all(&bad_name).expect("write");
        // An empty message.
        s.write_all(&0u32.to_le_bytes()).expect("write");
        s.write_all(&frame(&state(2, 0.3))).expect("write");
        true
    });
    let mut sub = subscriber_to(&p);
    assert_eq!(sub.recv(Duration::ZERO, WAIT), Some(state(1, 0.3)));
    assert_eq!(sub.recv(Duration::ZERO, WAIT), Some(state(2, 0.3)), "the bad ones skipped, the next good one taken");
    assert_eq!(sub.publisher_count(), 1);
    assert_eq!(p.connections(), 1, "no reconnection for a bad message");
}

#[test]
fn an_oversized_frame_ends_the_link_and_the_publisher_is_connected_again() {
    let p = FakePublisher::start(publisher_reply, |k, s| {
        if k == 0 {
            s.write_all(&frame(&state(1, 0.2))).expect("write");
            s.write_all(&(MAX_FRAME as u32 + 1).to_le_bytes()).expect("write");
            s.write_all(&[0; 64]).expect("write");
            // Held open: the subscriber must end the link itself.
            true
        } else {
            s.write_all(&frame(&state(2, 0.2))).expect("write");
            true
        }
    });
    let mut sub = subscriber_to(&p);
    assert_eq!(sub.recv(Duration::ZERO, WAIT), Some(state(1, 0.2)));
    assert_eq!(sub.recv(Duration::ZERO, WAIT), Some(state(2, 0.2)), "the message after the reconnection");
    assert_eq!(p.connections(), 2);
    assert_eq!(sub.publisher_count(), 1);
}

#[test]
fn a_publisher_that_goes_away_is_connected_again_when_it_is_back() {
    let first = FakePublisher::start(publisher_reply, |k, s| {
        if k == 0 {
            s.write_all(&frame(&state(1, 0.7))).expect("write");
        }
        false
    });
    let at = Arc::new(Mutex::new(first.addr));
    let mut sub = subscriber(vec![(dead_uri("p"), Arc::clone(&at))]);
    assert_eq!(sub.recv(Duration::ZERO, WAIT), Some(state(1, 0.7)));
    // The publisher closed the connection, and now its listener.
    drop(first);
    assert!(wait_until(|| sub.try_recv().is_none() && sub.publisher_count() == 0), "the link ends with the connection");
    let t = Instant::now();
    assert_eq!(sub.recv(Duration::ZERO, Duration::from_millis(200)), None);
    assert!(t.elapsed() >= Duration::from_millis(200));
    // It comes back elsewhere (a restarted node announces a new lane).
    let second = FakePublisher::start(publisher_reply, |_, s| {
        s.write_all(&frame(&state(2, 0.7))).expect("write");
        true
    });
    *at.lock().expect("lock") = second.addr;
    assert_eq!(sub.recv(Duration::ZERO, WAIT), Some(state(2, 0.7)));
    assert_eq!(sub.publisher_count(), 1);
}

#[test]
fn two_publishers_of_one_topic_both_come_through_each_in_its_order() {
    let a = FakePublisher::start(publisher_reply, |_, s| {
        (1..=5).for_each(|k| s.write_all(&frame(&state(k, 1.0))).expect("write"));
        true
    });
    let b = FakePublisher::start(publisher_reply, |_, s| {
        (101..=105).for_each(|k| s.write_all(&frame(&state(k, 2.0))).expect("write"));
        true
    });
    let mut sub = subscriber(vec![(dead_uri("a"), Arc::new(Mutex::new(a.addr))), (dead_uri("b"), Arc::new(Mutex::new(b.addr)))]);
    let mut got = Vec::new();
    while got.len() < 10 {
        let m = sub.recv(Duration::ZERO, WAIT).expect("ten messages");
        got.push(m.header.seq);
    }
    let from_a: Vec<u32> = got.iter().copied().filter(|&s| s < 100).collect();
    let from_b: Vec<u32> = got.iter().copied().filter(|&s| s > 100).collect();
    assert_eq!(from_a, vec![1, 2, 3, 4, 5]);
    assert_eq!(from_b, vec![101, 102, 103, 104, 105]);
    assert_eq!(sub.publisher_count(), 2);
}

#[test]
fn recv_keeps_its_timeout_and_try_recv_does_not_block() {
    let mut sub = DirectSubscriber::<JointState>::start(
        TOPIC.into(),
        check_joint_state,
        CALLER.into(),
        Vec::new(),
        || Ok(Vec::new()),
        |_: &str| None,
    )
    .expect("subscriber");
    let t = Instant::now();
    assert_eq!(sub.recv(Duration::ZERO, Duration::from_millis(50)), None);
    let waited = t.elapsed();
    assert!(waited >= Duration::from_millis(50) && waited < Duration::from_secs(1), "{waited:?}");
    let t = Instant::now();
    assert_eq!(sub.recv(Duration::from_millis(20), Duration::from_millis(30)), None);
    assert!(t.elapsed() >= Duration::from_millis(30));
    let t = Instant::now();
    assert_eq!(sub.try_recv(), None);
    assert!(t.elapsed() < Duration::from_millis(100), "{:?}", t.elapsed());
    assert_eq!(sub.publisher_count(), 0);
}

fn open_fake(reply: fn() -> Vec<u8>, hold: bool) -> Result<TcpStream, String> {
    let p = FakePublisher::start(reply, move |_, _| hold);
    open::<JointState>("127.0.0.1", p.addr.port(), CALLER, TOPIC)
}

#[test]
fn the_subscriber_refuses_a_publisher_whose_header_does_not_match() {
    let err = |r: Result<TcpStream, String>| r.expect_err("refused");
    assert_eq!(err(open_fake(|| encode_header(&[("error", "go away")]), false)), "the publisher refused: go away");
    let e = err(open_fake(|| encode_header(&[("md5sum", "0123"), ("type", "sensor_msgs/JointState")]), false));
    assert!(e.starts_with("md5sum `0123`, expected"), "{e}");
    let md5 = || encode_header(&[("md5sum", "*"), ("type", "std_msgs/String")]);
    assert!(err(open_fake(md5, false)).starts_with("type `std_msgs/String`, expected `sensor_msgs/JointState`"));
    assert_eq!(err(open_fake(|| encode_header(&[("type", "*")]), false)), "no md5sum in the publisher's header");
    // The wildcard is taken, as rosrust and roscpp take it.
    open_fake(|| encode_header(&[("md5sum", "*"), ("type", "*")]), false).expect("wildcards accepted");
    // Closed without a header; a header that announces 4 GB.
    assert!(err(open_fake(Vec::new, false)).starts_with("reading the connection header"));
    assert!(err(open_fake(|| u32::MAX.to_le_bytes().to_vec(), false)).contains("header of 4294967295 bytes"));
    // Nobody listening.
    let closed = TcpListener::bind("127.0.0.1:0").expect("bind").local_addr().expect("address").port();
    assert!(err(open::<JointState>("127.0.0.1", closed, CALLER, TOPIC)).contains("refused"));
}

#[test]
fn a_publisher_that_never_answers_the_header_times_out() {
    let t = Instant::now();
    let e = open_fake(Vec::new, true).expect_err("times out");
    assert!(e.starts_with("reading the connection header"), "{e}");
    assert!(t.elapsed() >= CONNECT_TIMEOUT && t.elapsed() < CONNECT_TIMEOUT + WAIT, "{:?}", t.elapsed());
}
