//! requestTopic against a fake XML-RPC slave, and the choice between a publisher's lane and requestTopic.

use super::*;

/// A publisher's XML-RPC slave answering every call with `body` (an
/// XML-RPC methodResponse); the calls' bodies are kept.
struct FakeSlave {
    uri: String,
    calls: Arc<Mutex<Vec<String>>>,
    stop: Arc<AtomicBool>,
}

impl FakeSlave {
    fn start(body: String) -> Self {
        let listener = TcpListener::bind("127.0.0.1:0").expect("bind");
        let uri = format!("http://127.0.0.1:{}/", listener.local_addr().expect("address").port());
        listener.set_nonblocking(true).expect("non-blocking");
        let calls = Arc::new(Mutex::new(Vec::new()));
        let stop = Arc::new(AtomicBool::new(false));
        let (kept, halt) = (Arc::clone(&calls), Arc::clone(&stop));
        thread::spawn(move || {
            while !halt.load(Ordering::SeqCst) {
                let Ok((mut s, _)) = listener.accept() else {
                    thread::sleep(Duration::from_millis(2));
                    continue;
                };
                s.set_nonblocking(false).expect("blocking");
                if let Some(request) = http_body(&mut s) {
                    kept.lock().expect("lock").push(request);
                    let reply = format!(
                        "HTTP/1.1 200 OK\r\nContent-Type: text/xml\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
                        body.len()
                    );
                    let _ = s.write_all(reply.as_bytes());
                }
            }
        });
        Self { uri, calls, stop }
    }

    fn calls(&self) -> Vec<String> {
        self.calls.lock().expect("lock").clone()
    }
}

impl Drop for FakeSlave {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
    }
}

/// The body of one HTTP request (after its headers, Content-Length bytes).
fn http_body(s: &mut TcpStream) -> Option<String> {
    s.set_read_timeout(Some(WAIT)).ok()?;
    let mut bytes = Vec::new();
    let mut buf = [0u8; 4096];
    let head_end = loop {
        if let Some(i) = bytes.windows(4).position(|w| w == b"\r\n\r\n") {
            break i + 4;
        }
        let n = s.read(&mut buf).ok()?;
        if n == 0 {
            return None;
        }
        bytes.extend_from_slice(&buf[..n]);
    };
    let head = String::from_utf8_lossy(&bytes[..head_end]).to_lowercase();
    let length: usize = head.lines().find_map(|l| l.strip_prefix("content-length:")).and_then(|v| v.trim().parse().ok())?;
    while bytes.len() < head_end + length {
        let n = s.read(&mut buf).ok()?;
        if n == 0 {
            return None;
        }
        bytes.extend_from_slice(&buf[..n]);
    }
    Some(String::from_utf8_lossy(&bytes[head_end..head_end + length]).into_owned())
}

fn xml_int(x: i64) -> String {
    format!("<value><i4>{x}</i4></value>")
}

fn xml_str(s: &str) -> String {
    format!("<value><string>{s}</string></value>")
}

/// requestTopic's answer: [code, status, [protocol, host, port]].
fn request_topic_reply(code: i64, status: &str, protocol: &str, host: &str, port: i64) -> String {
    let inner = format!("<value><array><data>{}{}{}</data></array></value>", xml_str(protocol), xml_str(host), xml_int(port));
    format!(
        "<?xml version=\"1.0\"?><methodResponse><params><param><value><array><data>{}{}{inner}</data></array></value></param></params></methodResponse>",
        xml_int(code),
        xml_str(status)
    )
}

#[test]
fn request_topic_reads_the_publishers_answer_and_refuses_what_it_cannot_use() {
    let ok = FakeSlave::start(request_topic_reply(1, "ready on 127.0.0.1:4711", "TCPROS", "127.0.0.1", 4711));
    assert_eq!(request_topic(&ok.uri, CALLER, TOPIC), Ok(("127.0.0.1".to_string(), 4711)));
    let calls = ok.calls();
    assert_eq!(calls.len(), 1);
    for part in ["<methodName>requestTopic</methodName>", CALLER, TOPIC, "TCPROS"] {
        assert!(calls[0].contains(part), "`{part}` not in the call: {}", calls[0]);
    }
    let refused = FakeSlave::start(request_topic_reply(0, "no such topic", "", "", 0));
    assert_eq!(request_topic(&refused.uri, CALLER, TOPIC), Err("requestTopic refused: no such topic".to_string()));
    let udp = FakeSlave::start(request_topic_reply(1, "", "UDPROS", "127.0.0.1", 4711));
    assert_eq!(request_topic(&udp.uri, CALLER, TOPIC), Err("the publisher offers UDPROS, not TCPROS".to_string()));
    let port = FakeSlave::start(request_topic_reply(1, "", "TCPROS", "127.0.0.1", 70000));
    assert_eq!(request_topic(&port.uri, CALLER, TOPIC), Err("port 70000 out of range".to_string()));
    let fault = FakeSlave::start(
        "<?xml version=\"1.0\"?><methodResponse><fault><value><struct><member><name>faultCode</name><value><i4>-1</i4></value></member><member><name>faultString</name><value><string>boom</string></value></member></struct></value></fault></methodResponse>".to_string(),
    );
    let e = request_topic(&fault.uri, CALLER, TOPIC).expect_err("a fault");
    assert!(e.starts_with("requestTopic fault") && e.contains("boom"), "{e}");
    let e = request_topic(&dead_uri("x"), CALLER, TOPIC).expect_err("nobody there");
    assert!(e.starts_with("requestTopic:"), "{e}");
    assert!(request_topic("not a uri", CALLER, TOPIC).expect_err("bad").starts_with("bad URI"));
}

#[test]
fn the_lane_is_taken_when_the_publisher_has_one_and_request_topic_otherwise() {
    let p = FakePublisher::start(publisher_reply, |_, s| {
        s.write_all(&frame(&state(7, 0.1))).expect("write");
        true
    });
    let slave = FakeSlave::start(request_topic_reply(1, "", "TCPROS", "127.0.0.1", i64::from(p.addr.port())));
    // A lane: requestTopic is not called.
    let mut by_lane = subscriber(vec![(slave.uri.clone(), Arc::new(Mutex::new(p.addr)))]);
    assert_eq!(by_lane.recv(Duration::ZERO, WAIT), Some(state(7, 0.1)));
    assert_eq!(slave.calls().len(), 0);
    // No lane: requestTopic at the publisher's slave, then its port.
    let uri = slave.uri.clone();
    let mut standard = DirectSubscriber::<JointState>::start(
        TOPIC.into(),
        check_joint_state,
        CALLER.into(),
        vec![uri.clone()],
        move || Ok(vec![uri.clone()]),
        |_: &str| None,
    )
    .expect("subscriber");
    assert_eq!(standard.recv(Duration::ZERO, WAIT), Some(state(7, 0.1)));
    assert_eq!(slave.calls().len(), 1);
    // A lane that does not answer: requestTopic after all.
    let closed = TcpListener::bind("127.0.0.1:0").expect("bind").local_addr().expect("address");
    let mut fallback = subscriber(vec![(slave.uri.clone(), Arc::new(Mutex::new(closed)))]);
    assert_eq!(fallback.recv(Duration::ZERO, WAIT), Some(state(7, 0.1)));
    assert_eq!(slave.calls().len(), 2);
    assert_eq!(p.connections(), 3);
}
