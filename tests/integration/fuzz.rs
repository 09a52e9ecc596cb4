//! Property-based fuzzing (proptest) of everything that takes outside
//! input: the TCPROS framing and message checks the nodes read sockets
//! with, URDF loading, preset YAML, `NAME=VALUE` settings, the simulator
//! and the torque limiter. Each property says what must hold for *any*
//! input: no panic, a typed error naming the fault, valid input accepted
//! and taking effect.
//!
//! Case counts: small by default so `cargo test` stays fast; the long run
//! is `scripts/fuzz.sh` (`PROPTEST_CASES` for every property).

use proptest::prelude::*;
use proptest::sample::Index;

use task_space_control::control::{ControllerKind, LimitsConfig, TorqueLimiter, TorqueLimits};
use task_space_control::experiment::{Experiment, ExperimentConfig, PRESETS};
use task_space_control::model::load_model;
use task_space_control::node::sim_setup::SimSetup;
use task_space_control::node::tcpros::{
    check_joint_state, check_pose_stamped, check_wrench_stamped, decode_header, encode_header, FrameBuffer, MAX_FRAME,
};
use task_space_control::sim::{SimState, Simulator, StepOutcome};
use task_space_control::{Error, Model};

/// `cases` per property unless `PROPTEST_CASES` says otherwise. A failing
/// case's seed is appended to tests/proptest-regressions/fuzz.txt
/// (proptest's default place for this file), and every run replays the
/// seeds there before new cases: commit the line it adds.
fn config(cases: u32) -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(cases);
    ProptestConfig { cases, ..ProptestConfig::default() }
}

// ---------------------------------------------------------------- TCPROS

fn framed(payload: &[u8]) -> Vec<u8> {
    let mut f = (payload.len() as u32).to_le_bytes().to_vec();
    f.extend_from_slice(payload);
    f
}

/// Drains `stream` through a FrameBuffer in pieces of the given sizes
/// (cycled); the payloads, or the error that stopped the stream.
fn drain(stream: Vec<u8>, sizes: Vec<usize>, capacity: usize) -> (Vec<Vec<u8>>, Option<String>) {
    let mut fb = FrameBuffer::new(capacity);
    let mut out = Vec::new();
    let mut rest = stream.as_slice();
    let mut k = 0;
    loop {
        loop {
            match fb.next_frame() {
                Ok(Some(range)) => {
                    assert!(range.len() <= MAX_FRAME);
                    out.push(fb.bytes(range).to_vec());
                }
                Ok(None) => break,
                Err(e) => return (out, Some(e.to_string())),
            }
        }
        if rest.is_empty() {
            return (out, None);
        }
        // One piece, read by as many reads as the buffer's room needs.
        let (mut piece, tail) = rest.split_at(sizes[k % sizes.len()].max(1).min(rest.len()));
        rest = tail;
        k += 1;
        while !piece.is_empty() {
            if let Err(e) = fb.fill_from(&mut piece) {
                return (out, Some(e.to_string()));
            }
            match fb.next_frame() {
                Ok(Some(range)) => out.push(fb.bytes(range).to_vec()),
                Ok(None) => {}
                Err(e) => return (out, Some(e.to_string())),
            }
        }
    }
}

fn ros_string(out: &mut Vec<u8>, s: &str) {
    out.extend_from_slice(&(s.len() as u32).to_le_bytes());
    out.extend_from_slice(s.as_bytes());
}

fn ros_header(out: &mut Vec<u8>, seq: u32, secs: u32, nsecs: u32, frame_id: &str) {
    out.extend_from_slice(&seq.to_le_bytes());
    out.extend_from_slice(&secs.to_le_bytes());
    out.extend_from_slice(&nsecs.to_le_bytes());
    ros_string(out, frame_id);
}

fn ros_f64s(out: &mut Vec<u8>, v: &[f64]) {
    out.extend_from_slice(&(v.len() as u32).to_le_bytes());
    for x in v {
        out.extend_from_slice(&x.to_le_bytes());
    }
}

/// A sensor_msgs/JointState serialised as ROS does.
#[derive(Debug, Clone)]
struct JointStateMsg {
    seq: u32,
    secs: u32,
    nsecs: u32,
    frame_id: String,
    name: Vec<String>,
    position: Vec<f64>,
    velocity: Vec<f64>,
    effort: Vec<f64>,
}

impl JointStateMsg {
    fn encode(&self) -> Vec<u8> {
        let mut out = Vec::new();
        ros_header(&mut out, self.seq, self.secs, self.nsecs, &self.frame_id);
        out.extend_from_slice(&(self.name.len() as u32).to_le_bytes());
        for n in &self.name {
            ros_string(&mut out, n);
        }
        ros_f64s(&mut out, &self.position);
        ros_f64s(&mut out, &self.velocity);
        ros_f64s(&mut out, &self.effort);
        out
    }
}

fn joint_state() -> impl Strategy<Value = JointStateMsg> {
    let floats = || prop::collection::vec(any::<f64>(), 0..10);
    (any::<u32>(), any::<u32>(), any::<u32>(), ".{0,12}", prop::collection::vec(".{0,12}", 0..10), floats(), floats(), floats()).prop_map(
        |(seq, secs, nsecs, frame_id, name, position, velocity, effort)| JointStateMsg {
            seq,
            secs,
            nsecs,
            frame_id,
            name,
            position,
            velocity,
            effort,
        },
    )
}

/// A stamped message with `n` float64 after the header (WrenchStamped: 6,
/// PoseStamped: 7).
fn stamped(n: usize) -> impl Strategy<Value = Vec<u8>> {
    (any::<u32>(), any::<u32>(), any::<u32>(), ".{0,16}", prop::collection::vec(any::<f64>(), n..=n)).prop_map(
        |(seq, secs, nsecs, frame_id, v)| {
            let mut out = Vec::new();
            ros_header(&mut out, seq, secs, nsecs, &frame_id);
            for x in v {
                out.extend_from_slice(&x.to_le_bytes());
            }
            out
        },
    )
}

proptest! {
    #![proptest_config(config(256))]

    /// Whole messages come out of any split of the stream, in order, equal.
    #[test]
    fn frames_come_out_whole_under_any_split(
        payloads in prop::collection::vec(prop::collection::vec(any::<u8>(), 0..300), 0..12),
        sizes in prop::collection::vec(1usize..64, 1..20),
        capacity in 0usize..64,
    ) {
        let stream: Vec<u8> = payloads.iter().flat_map(|p| framed(p)).collect();
        let (got, err) = drain(stream, sizes, capacity);
        prop_assert_eq!(err, None);
        prop_assert_eq!(got, payloads);
    }

    /// Arbitrary bytes in any split: frames or an error, never a panic, and
    /// every frame taken is bytes of the stream.
    #[test]
    fn arbitrary_bytes_never_panic_the_frame_buffer(
        bytes in prop::collection::vec(any::<u8>(), 0..2000),
        sizes in prop::collection::vec(1usize..300, 1..10),
        capacity in 0usize..512,
    ) {
        let (frames, err) = drain(bytes.clone(), sizes, capacity);
        let taken: usize = frames.iter().map(|f| f.len() + 4).sum();
        prop_assert!(taken <= bytes.len());
        if let Some(e) = err {
            prop_assert!(e.contains("bytes announced"), "{}", e);
        }
    }

    /// The message checks take arbitrary bytes without panicking.
    #[test]
    fn the_message_checks_never_panic_on_arbitrary_bytes(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        let _ = check_joint_state(&bytes);
        let _ = check_wrench_stamped(&bytes);
        let _ = check_pose_stamped(&bytes);
        let _ = decode_header(&bytes);
    }

    /// Every valid JointState is accepted; every strict prefix of it and
    /// it with a byte more are refused.
    #[test]
    fn every_valid_joint_state_is_accepted_and_any_cut_refused(msg in joint_state(), cut in any::<Index>(), extra in any::<u8>()) {
        let bytes = msg.encode();
        prop_assert!(check_joint_state(&bytes).is_ok(), "{:?}", check_joint_state(&bytes));
        let k = cut.index(bytes.len());
        prop_assert!(check_joint_state(&bytes[..k]).is_err());
        let mut longer = bytes.clone();
        longer.push(extra);
        prop_assert!(check_joint_state(&longer).unwrap_err().to_string().contains("left after"));
    }

    /// The same for WrenchStamped and PoseStamped, and each refuses the other.
    #[test]
    fn every_valid_wrench_and_pose_is_accepted_and_any_cut_refused(wrench in stamped(6), pose in stamped(7), cut in any::<Index>()) {
        prop_assert!(check_wrench_stamped(&wrench).is_ok());
        prop_assert!(check_pose_stamped(&pose).is_ok());
        prop_assert!(check_pose_stamped(&wrench).is_err());
        prop_assert!(check_wrench_stamped(&pose).is_err());
        prop_assert!(check_wrench_stamped(&wrench[..cut.index(wrench.len())]).is_err());
        prop_assert!(check_pose_stamped(&pose[..cut.index(pose.len())]).is_err());
    }

    /// A connection header comes back as it was written.
    #[test]
    fn headers_round_trip(fields in prop::collection::btree_map("[a-z_]{1,12}", ".{0,24}", 0..8)) {
        let list: Vec<(&str, &str)> = fields.iter().map(|(k, v)| (k.as_str(), v.as_str())).collect();
        let bytes = encode_header(&list);
        let back = decode_header(&bytes[4..]).unwrap();
        prop_assert_eq!(back.len(), fields.len());
        for (k, v) in &fields {
            prop_assert_eq!(back.get(k), Some(v));
        }
    }
}

// ---------------------------------------------------------- mutated text

/// One edit of a text: delete, insert or replace at a position.
#[derive(Debug, Clone)]
enum Edit {
    Delete(Index, usize),
    Insert(Index, String),
    Replace(Index, usize, String),
}

/// What a mutation inserts: tokens that break numbers, markup and YAML,
/// or arbitrary text.
fn token() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::sample::select(vec![
            "nan",
            "NaN",
            "-1",
            "0",
            "1e400",
            "-1e400",
            "inf",
            "-.inf",
            ".nan",
            "1e308",
            "-0",
            "\"",
            "'",
            "<",
            ">",
            "/>",
            "</",
            "<joint",
            "</link>",
            "=",
            "[",
            "]",
            "{",
            "}",
            ":",
            ": ",
            "- ",
            "\n",
            "\n  ",
            "  ",
            ",",
            "~",
            "null",
            "true",
            "&amp;",
            "&#0;",
            "<!--",
            "*a",
            "&a",
            "!!binary",
            "?",
            "#",
            "%",
            "@",
            "\t",
            "\u{0}",
            "\u{feff}",
            "é",
            "ee_link",
            "revolute",
            "prismatic",
            "floating",
            "planar",
            "continuous",
            "fixed",
            "id_6d",
            "sine",
            "urdf",
            "none",
        ])
        .prop_map(str::to_string),
        ".{0,8}",
        any::<f64>().prop_map(|x| x.to_string()),
        any::<i64>().prop_map(|x| x.to_string()),
    ]
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<Index>(), 1usize..40).prop_map(|(i, n)| Edit::Delete(i, n)),
        (any::<Index>(), token()).prop_map(|(i, s)| Edit::Insert(i, s)),
        (any::<Index>(), 1usize..12, token()).prop_map(|(i, n, s)| Edit::Replace(i, n, s)),
    ]
}

/// `text` with the edits applied (on bytes, read back lossily as UTF-8).
fn mutate(text: &str, edits: &[Edit]) -> String {
    let mut b = text.as_bytes().to_vec();
    for e in edits {
        let at = |i: &Index, len: usize| i.index(len + 1);
        match e {
            Edit::Delete(i, n) => {
                let k = at(i, b.len());
                let end = (k + n).min(b.len());
                b.drain(k..end);
            }
            Edit::Insert(i, s) => {
                let k = at(i, b.len());
                b.splice(k..k, s.bytes());
            }
            Edit::Replace(i, n, s) => {
                let k = at(i, b.len());
                let end = (k + n).min(b.len());
                b.splice(k..end, s.bytes());
            }
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

// ----------------------------------------------------------------- URDF

/// One joint of a generated serial chain.
#[derive(Debug, Clone)]
struct GenJoint {
    kind: &'static str,
    axis: [f64; 3],
    xyz: [f64; 3],
    rpy: [f64; 3],
    mass: f64,
    inertia: [f64; 3],
    com: [f64; 3],
    limits: [f64; 4],
}

fn gen_joint() -> impl Strategy<Value = GenJoint> {
    let v3 = |r: f64| [-r..r, -r..r, -r..r];
    (
        prop::sample::select(vec!["revolute", "continuous", "prismatic", "fixed"]),
        v3(1.0).prop_filter("a non-zero axis", |a| a.iter().map(|x| x * x).sum::<f64>() > 1e-6),
        v3(0.5),
        v3(3.2),
        0.01f64..20.0,
        [0.001f64..1.0, 0.001f64..1.0, 0.001f64..1.0],
        v3(0.2),
        (-3.0f64..0.0, 0.0f64..3.0, 0.1f64..10.0, 1.0f64..300.0),
    )
        .prop_map(|(kind, axis, xyz, rpy, mass, inertia, com, (lo, hi, vel, eff))| GenJoint {
            kind,
            axis,
            xyz,
            rpy,
            mass,
            inertia,
            com,
            limits: [lo, hi, vel, eff],
        })
}

/// A serial-chain URDF from the joints (each child link carries an inertia
/// satisfying the triangle inequality: principal moments a, a, a + small).
fn chain_urdf(joints: &[GenJoint]) -> String {
    let f3 = |v: &[f64; 3]| format!("{} {} {}", v[0], v[1], v[2]);
    let mut s = String::from("<?xml version=\"1.0\"?>\n<robot name=\"gen\">\n  <link name=\"base\"/>\n");
    for (i, j) in joints.iter().enumerate() {
        let a = j.inertia[0];
        s.push_str(&format!(
            "  <link name=\"l{i}\"><inertial><origin xyz=\"{}\" rpy=\"0 0 0\"/><mass value=\"{}\"/><inertia ixx=\"{a}\" ixy=\"0\" ixz=\"0\" iyy=\"{a}\" iyz=\"0\" izz=\"{}\"/></inertial></link>\n",
            f3(&j.com),
            j.mass,
            a + j.inertia[1] * a,
        ));
        let parent = if i == 0 { "base".to_string() } else { format!("l{}", i - 1) };
        let [lo, hi, vel, eff] = j.limits;
        s.push_str(&format!(
            "  <joint name=\"j{i}\" type=\"{}\"><parent link=\"{parent}\"/><child link=\"l{i}\"/><origin xyz=\"{}\" rpy=\"{}\"/><axis xyz=\"{}\"/><limit lower=\"{lo}\" upper=\"{hi}\" velocity=\"{vel}\" effort=\"{eff}\"/></joint>\n",
            j.kind,
            f3(&j.xyz),
            f3(&j.rpy),
            f3(&j.axis),
        ));
    }
    s.push_str("</robot>\n");
    s
}

/// A loaded model must survive the algorithms at rest and a controller
/// tick's worth of limits without a panic.
fn exercise_model(model: &Model) {
    use task_space_control::algorithms::{aba, crba, forward_kinematics};
    let mut data = task_space_control::model::Data::new(model);
    let q = vec![0.1; model.nv];
    let z = vec![0.0; model.nv];
    let _ = forward_kinematics(model, &mut data, &q);
    let _ = crba(model, &mut data, &q);
    let _ = aba(model, &mut data, &q, &z, &z);
    if let Ok(mut l) = TorqueLimiter::new(model, &LimitsConfig { torque_limits: TorqueLimits::Urdf, torque_rate_limit: Some(1000.0) }, 1e-3)
    {
        let mut tau = vec![1e6; model.nv];
        l.apply(&mut tau).unwrap();
        assert!(tau.iter().zip(model.limits.effort.iter()).all(|(t, e)| !(e.is_finite() && *e > 0.0) || t.abs() <= *e));
    }
}

fn ur5_text() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/ur5.urdf")).unwrap()
}

proptest! {
    #![proptest_config(config(96))]

    /// A generated chain loads, with one degree of freedom per movable
    /// joint and the URDF's limits.
    #[test]
    fn generated_chains_load_with_their_joints_and_limits(joints in prop::collection::vec(gen_joint(), 1..8)) {
        let model = Model::from_urdf_str(&chain_urdf(&joints)).unwrap();
        let movable: Vec<&GenJoint> = joints.iter().filter(|j| j.kind != "fixed").collect();
        prop_assert_eq!(model.nv, movable.len());
        for (k, j) in movable.iter().enumerate() {
            prop_assert_eq!(model.limits.effort[k], j.limits[3]);
            if j.kind == "continuous" {
                prop_assert!(model.limits.upper[k].is_infinite());
            } else {
                prop_assert_eq!(model.limits.lower[k], j.limits[0]);
            }
        }
        exercise_model(&model);
    }

    /// Mutated URDF (generated chains and the UR5): a model or a typed
    /// error with a message, never a panic.
    #[test]
    fn mutated_urdf_never_panics(joints in prop::collection::vec(gen_joint(), 1..5), edits in prop::collection::vec(edit(), 1..5), ur5 in any::<bool>()) {
        let text = if ur5 { ur5_text() } else { chain_urdf(&joints) };
        match Model::from_urdf_str(&mutate(&text, &edits)) {
            Ok(model) => exercise_model(&model),
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }

    /// Arbitrary text as URDF: an error, never a panic.
    #[test]
    fn arbitrary_text_as_urdf_never_panics(text in ".{0,200}") {
        prop_assert!(Model::from_urdf_str(&text).is_err());
    }
}

// -------------------------------------------------- presets and settings

/// Builds and steps a configuration the way `run` does, a few steps.
fn exercise_config(model: &Model, cfg: ExperimentConfig) {
    if cfg.validate(model.nv).is_err() {
        return;
    }
    if let Ok(mut exp) = Experiment::new(model.clone(), cfg) {
        let _ = exp.new_log().map(|mut log| {
            for _ in 0..exp.config().steps().min(20) {
                if exp.step(&mut log).is_err() {
                    break;
                }
            }
        });
    }
}

/// The setting names of [`ExperimentConfig::set_value`].
const SETTINGS: &[&str] = &[
    "q0",
    "kx",
    "dx",
    "ko",
    "do",
    "kq",
    "dq",
    "kp",
    "kd",
    "rho",
    "duration",
    "dt",
    "ext_force",
    "ext_force_start",
    "torque_limits",
    "torque_rate_limit",
    "controller",
    "pseudo_inverse",
    "null_space",
    "frame",
];

fn value_text() -> impl Strategy<Value = String> {
    prop_oneof![
        token(),
        prop::collection::vec(any::<f64>(), 0..8).prop_map(|v| v.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(",")),
        ".{0,30}",
    ]
}

proptest! {
    #![proptest_config(config(64))]

    /// Mutated presets: a config or an error naming the source, never a
    /// panic; one that validates is built and stepped without a panic.
    #[test]
    fn mutated_presets_never_panic(preset in any::<Index>(), edits in prop::collection::vec(edit(), 1..5)) {
        let (name, text) = PRESETS[preset.index(PRESETS.len())];
        let model = load_model(None).unwrap();
        match ExperimentConfig::from_yaml(&mutate(text, &edits), name) {
            Ok(cfg) => exercise_config(&model, cfg),
            Err(e) => prop_assert!(e.to_string().contains(name), "{}", e),
        }
    }

    /// Arbitrary names and values: applied or refused with the config
    /// unchanged, never a panic; a config that then validates runs.
    #[test]
    fn arbitrary_settings_never_panic_and_a_refusal_changes_nothing(
        known in any::<bool>(), name in prop::sample::select(SETTINGS.to_vec()), other in ".{0,16}", value in value_text(),
    ) {
        let mut cfg = ExperimentConfig::preset("3.6").unwrap();
        let before = cfg.clone();
        let name = if known { name.to_string() } else { other };
        if cfg.set_value(&name, &value).is_err() {
            prop_assert_eq!(&cfg, &before);
        }
        let _ = cfg.set(&format!("{name}={value}"));
        let (setup, refused) = SimSetup::from_settings([(name.as_str(), value.as_str())]);
        prop_assert!(refused.len() <= 1);
        let _ = setup.validate(6);
        exercise_config(&load_model(None).unwrap(), cfg);
    }
}

/// Found by the fuzzing: `duration=1e308` (or a tiny `dt`) passed the
/// checks and the log's reservation aborted the process ("memory allocation
/// of 247827038419971208 bytes failed"). Now refused by name.
#[test]
fn a_run_too_long_to_log_is_refused_not_an_abort() {
    let model = load_model(None).unwrap();
    for set in ["duration=1e308", "dt=1e-300", "duration=1e5"] {
        let mut cfg = ExperimentConfig::preset("2.1").unwrap();
        cfg.set(set).unwrap();
        let e = cfg.validate(model.nv).unwrap_err().to_string();
        assert!(e.contains("`duration` / `dt`") && e.contains("1e7 steps"), "{set}: {e}");
        assert!(Experiment::new(model.clone(), cfg).is_err());
    }
}

/// A valid setting and what it must set.
#[derive(Debug, Clone)]
enum Valid {
    Gain(&'static str, f64),
    Gain3(&'static str, [f64; 3]),
    Q0([f64; 6]),
    Rho(f64),
    Duration(f64),
    Dt(f64),
    Force([f64; 3]),
    Controller(ControllerKind),
    TorqueLimits(TorqueLimits),
    RateLimit(Option<f64>),
}

fn valid() -> impl Strategy<Value = Valid> {
    let pos = || 1e-3f64..1e4;
    let gain = prop::sample::select(vec!["kx", "dx", "ko", "do"]);
    prop_oneof![
        (gain.clone(), pos()).prop_map(|(g, v)| Valid::Gain(g, v)),
        (gain, [pos(), pos(), pos()]).prop_map(|(g, v)| Valid::Gain3(g, v)),
        [-3.0f64..3.0, -3.0f64..3.0, -3.0f64..3.0, -3.0f64..3.0, -3.0f64..3.0, -3.0f64..3.0].prop_map(Valid::Q0),
        (1e-8f64..1.0).prop_map(Valid::Rho),
        (0.01f64..10.0).prop_map(Valid::Duration),
        (1e-5f64..0.01).prop_map(Valid::Dt),
        [-500.0f64..500.0, -500.0f64..500.0, -500.0f64..500.0].prop_map(Valid::Force),
        prop::sample::select(ControllerKind::ALL.to_vec()).prop_map(Valid::Controller),
        prop_oneof![
            Just(TorqueLimits::Urdf),
            Just(TorqueLimits::None),
            prop::collection::vec(0.1f64..500.0, 6..=6).prop_map(TorqueLimits::Values),
        ]
        .prop_map(Valid::TorqueLimits),
        prop::option::of(1.0f64..1e5).prop_map(Valid::RateLimit),
    ]
}

fn list(v: &[f64]) -> String {
    v.iter().map(|x| format!("{x:?}")).collect::<Vec<_>>().join(",")
}

/// A check of a configuration.
type ConfigCheck = Box<dyn Fn(&ExperimentConfig) -> bool>;

proptest! {
    #![proptest_config(config(256))]

    /// Every valid `NAME=VALUE` takes effect exactly (numbers written by
    /// Rust's shortest round-trip form come back bit for bit).
    #[test]
    fn valid_settings_take_effect(v in valid()) {
        let mut cfg = ExperimentConfig::preset("2.1").unwrap();
        let (assignment, check): (String, ConfigCheck) = match v.clone() {
            Valid::Gain(g, x) => (format!("{g}={x:?}"), Box::new(move |c| gain(c, g) == [x; 3])),
            Valid::Gain3(g, x) => (format!("{g}={}", list(&x)), Box::new(move |c| gain(c, g) == x)),
            Valid::Q0(q) => (format!("q0={}", list(&q)), Box::new(move |c| c.q0 == q.to_vec())),
            Valid::Rho(x) => (format!("rho={x:?}"), Box::new(move |c| c.controller.rho == x)),
            Valid::Duration(x) => (format!("duration={x:?}"), Box::new(move |c| c.duration == x)),
            Valid::Dt(x) => (format!("dt={x:?}"), Box::new(move |c| c.sim.dt == x)),
            Valid::Force(f) => (format!("ext_force={}", list(&f)), Box::new(move |c| c.sim.ext_force == f)),
            Valid::Controller(k) => (format!("controller={}", k.name()), Box::new(move |c| c.controller.kind == k)),
            Valid::TorqueLimits(t) => {
                let text = match &t { TorqueLimits::Values(v) => list(v), other => other.to_string() };
                (format!("torque_limits={text}"), Box::new(move |c| c.limits.torque_limits == t && c.sim.torque_limits == t))
            }
            Valid::RateLimit(r) => (
                format!("torque_rate_limit={}", r.map_or("none".to_string(), |x| format!("{x:?}"))),
                Box::new(move |c| c.limits.torque_rate_limit == r),
            ),
        };
        cfg.set(&assignment).unwrap();
        prop_assert!(check(&cfg), "{} did not take effect", assignment);
        prop_assert!(cfg.validate(6).is_ok(), "{}: {:?}", assignment, cfg.validate(6));
    }
}

fn gain(c: &ExperimentConfig, g: &str) -> [f64; 3] {
    let k = &c.controller.gains;
    match g {
        "kx" => k.kx,
        "dx" => k.dx,
        "ko" => k.ko,
        _ => k.do_,
    }
}

// ------------------------------------------- the simulator and the limiter

fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![any::<f64>(), -1e3f64..1e3, Just(1e308), Just(-1e308), Just(f64::NAN), Just(f64::INFINITY)]
}

proptest! {
    #![proptest_config(config(128))]

    /// Whatever the commands and forces, the simulated state stays finite:
    /// a step either advances or is refused with the state kept.
    #[test]
    fn the_simulator_never_leaves_a_finite_state(
        commands in prop::collection::vec(prop::collection::vec(wild(), 6..=6), 1..20),
        force in [wild(), wild(), wild()],
    ) {
        let model = load_model(None).unwrap();
        let frame = model.frame_id("ee_link").unwrap();
        let mut sim = Simulator::new(&model, frame, Default::default()).unwrap();
        let _ = sim.set_constant_force(force);
        let mut state = SimState::at_rest(&[0.0, -1.0, 1.0, 0.5, 0.0, 0.5]);
        for tau in &commands {
            let before = state.clone();
            match sim.try_step(&model, &mut state, tau).unwrap() {
                StepOutcome::Stepped => prop_assert!(state.t > before.t),
                StepOutcome::Refused(why) => {
                    prop_assert_eq!(&state, &before);
                    prop_assert!(!why.to_string().is_empty());
                }
            }
            prop_assert!(state.q.iter().chain(state.v.iter()).all(|x| x.is_finite()));
        }
    }

    /// Whatever the law asks, the limiter's output is within the limits and
    /// within rate · dt of the previous command (or refused if not finite).
    #[test]
    fn the_limiter_output_is_always_within_its_limits(
        ticks in prop::collection::vec(prop::collection::vec(wild(), 6..=6), 1..30),
        rate in prop::option::of(1.0f64..1e4),
        values in prop::option::of(prop::collection::vec(0.1f64..300.0, 6..=6)),
    ) {
        let model = load_model(None).unwrap();
        let torque_limits = values.map_or(TorqueLimits::Urdf, TorqueLimits::Values);
        let mut l = TorqueLimiter::new(&model, &LimitsConfig { torque_limits, torque_rate_limit: rate }, 1e-3).unwrap();
        let lim = l.limits().to_vec();
        let mut prev: Option<Vec<f64>> = None;
        for raw in &ticks {
            let mut tau = raw.clone();
            match l.apply(&mut tau) {
                Ok(_) => {
                    for i in 0..6 {
                        prop_assert!(tau[i].abs() <= lim[i]);
                        if let (Some(p), Some(r)) = (&prev, rate) {
                            prop_assert!((tau[i] - p[i]).abs() <= r * 1e-3 * (1.0 + 1e-12));
                        }
                    }
                    prev = Some(tau);
                }
                Err(e) => {
                    prop_assert!(matches!(e, Error::NonFinite { .. }), "{}", e);
                    prop_assert!(raw.iter().any(|x| !x.is_finite()));
                }
            }
        }
    }
}
