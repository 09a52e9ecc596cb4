//! The ROS 1 nodes as a library (feature `ros`, on rosrust): the
//! simulator node ([`sim_node`]), the controller node ([`controller_node`],
//! which also runs a law of the caller's own, [`controller_node::run_with`]),
//! the nodes' own TCPROS lane ([`tcpros`]), their `/diagnostics`
//! ([`diagnostics`]), `~realtime_priority` on their loop thread
//! ([`realtime`]), and what they share (below):
//! message conversion, private parameters as text settings, the robot
//! from `/robot_description`, the display clock, the force arrow. Only ROS
//! plumbing lives here; the logic is in the rest of the library
//! ([`crate::node`], [`crate::sim`], [`crate::experiment`]), which
//! builds without this feature.
//!
//! The binaries `sim_node` and `controller_node` are one call each:
//!
//! ```no_run
//! fn main() -> std::process::ExitCode {
//!     task_space_control::ros::controller_node::main()
//! }
//! ```

pub mod controller_node;
pub mod diagnostics;
pub mod master_link;
pub mod realtime;
pub mod reconfigure;
pub mod sim_node;
pub mod target_handle;
pub mod tcpros;

use std::collections::BTreeMap;
use std::io;
use std::time::{Duration, Instant};

use crate::node::input::{check_wrench, Refusals};
use crate::node::markers::{force_arrow, MarkerShape, MarkerSpec, MARKER_FRAME};
use crate::Model;
use nalgebra::Vector3;
use rosrust::{Message, RosMsg};
use rosrust_msg::geometry_msgs::{Point, Pose, Quaternion, Vector3 as Vector3Msg, Vector3Stamped, WrenchStamped};
use rosrust_msg::sensor_msgs::JointState;
use rosrust_msg::std_msgs::{ColorRGBA, Header};
use rosrust_msg::visualization_msgs::{Marker, MarkerArray};

/// A message published exactly as given. rosrust replaces a header stamp of
/// zero by "now" (and a zero seq by a counter) when it sends a message with
/// a header; the first simulated state has stamp 0, which must stay 0.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Exact<T>(pub T);

impl<T: RosMsg> RosMsg for Exact<T> {
    fn encode<W: io::Write>(&self, w: W) -> io::Result<()> {
        self.0.encode(w)
    }
    fn decode<R: io::Read>(r: R) -> io::Result<Self> {
        T::decode(r).map(Exact)
    }
}

impl<T: Message> Message for Exact<T> {
    fn msg_definition() -> String {
        T::msg_definition()
    }
    fn md5sum() -> String {
        T::md5sum()
    }
    fn msg_type() -> String {
        T::msg_type()
    }
    // No set_header: the stamp goes out as it is.
}

/// A ROS time from nanoseconds (negative ones clamp to 0).
pub fn time_from_nanos(nanos: i64) -> rosrust::Time {
    rosrust::Time::from_nanos(nanos.max(0))
}

/// Nanoseconds of a ROS time.
pub fn nanos(t: &rosrust::Time) -> i64 {
    t.nanos()
}

/// A header with `stamp` and `frame_id`.
pub fn header(stamp: rosrust::Time, frame_id: &str) -> Header {
    Header { seq: 0, stamp, frame_id: frame_id.to_string() }
}

/// A joint state in model order.
pub fn joint_state(names: &[String], stamp: rosrust::Time, q: &[f64], v: &[f64], effort: &[f64]) -> JointState {
    JointState { header: header(stamp, ""), name: names.to_vec(), position: q.to_vec(), velocity: v.to_vec(), effort: effort.to_vec() }
}

/// A stamped vector in frame `world`.
pub fn vector3_stamped(stamp: rosrust::Time, v: &Vector3<f64>) -> Vector3Stamped {
    Vector3Stamped { header: header(stamp, MARKER_FRAME), vector: Vector3Msg { x: v.x, y: v.y, z: v.z } }
}

fn point(p: &Vector3<f64>) -> Point {
    Point { x: p.x, y: p.y, z: p.z }
}

/// The markers of `specs` (visualization_msgs, frame `world`), stamped.
pub fn marker_array(specs: &[MarkerSpec], stamp: rosrust::Time) -> MarkerArray {
    let markers = specs
        .iter()
        .map(|s| {
            let mut m = Marker {
                header: header(stamp, MARKER_FRAME),
                ns: s.ns.to_string(),
                id: s.id,
                action: Marker::ADD as i32,
                scale: Vector3Msg { x: s.scale[0], y: s.scale[1], z: s.scale[2] },
                color: ColorRGBA { r: s.color[0], g: s.color[1], b: s.color[2], a: s.color[3] },
                ..Default::default()
            };
            m.pose = Pose { position: Point::default(), orientation: Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 1.0 } };
            match s.shape {
                MarkerShape::Sphere => {
                    m.type_ = Marker::SPHERE as i32;
                    m.pose.position = point(&s.points[0]);
                }
                MarkerShape::Arrow => {
                    m.type_ = Marker::ARROW as i32;
                    m.points = vec![point(&s.points[0]), point(&s.points[1])];
                }
                MarkerShape::Cube { quat } => {
                    m.type_ = Marker::CUBE as i32;
                    m.pose.position = point(&s.points[0]);
                    m.pose.orientation = Quaternion { x: quat[0], y: quat[1], z: quat[2], w: quat[3] };
                }
            }
            m
        })
        .collect();
    MarkerArray { markers }
}

/// One DELETEALL marker: clears what was drawn on the topic.
pub fn delete_all(stamp: rosrust::Time) -> MarkerArray {
    let m = Marker { header: header(stamp, MARKER_FRAME), action: Marker::DELETEALL as i32, ..Default::default() };
    MarkerArray { markers: vec![m] }
}

/// The node's private parameters as text, by name (from the parameter
/// cache, which the master keeps current, so this is cheap to poll). A
/// value that cannot be a setting (a dictionary) maps to an error text.
pub fn private_params() -> Result<BTreeMap<String, Result<String, String>>, String> {
    let p = rosrust::param("~").ok_or_else(|| "cannot resolve the private namespace".to_string())?;
    let value: serde_json::Value = match p.get() {
        Ok(v) => v,
        // No private parameter at all; or no answer from the master, or a
        // master that does not know the node yet (restarted): neither must
        // read as every parameter deleted.
        Err(e) if !master_link::settled() => {
            return Err(format!("cannot read the private parameters while the master is away or new: {e}"));
        }
        Err(e) => match p.exists() {
            Ok(false) => return Ok(BTreeMap::new()),
            _ => return Err(format!("cannot read the private parameters: {e}")),
        },
    };
    let serde_json::Value::Object(map) = value else {
        return Ok(BTreeMap::new());
    };
    Ok(map
        .into_iter()
        .map(|(k, v)| {
            let text = crate::node::param_sync::param_read(&v);
            (k, text)
        })
        .collect())
}

/// The robot: `~urdf_file` if given, else the `/robot_description`
/// parameter, else the exercise preset's `urdf:` (`preset_urdf`), else
/// (with a warning) the UR5 built into the library; with the movable joints
/// named in `locked` made fixed at zero ([`Model::from_urdf_locked`], the
/// runner's `lock_joints`). The error names the source and what was wrong.
pub fn load_model(urdf_file: Option<&str>, preset_urdf: Option<&str>, locked: &[String], node: &str) -> Result<Model, String> {
    load_robot(urdf_file, preset_urdf, locked, node).map(|(model, _)| model)
}

/// [`load_model`], with the URDF text the model was built from (what an
/// engine that loads the URDF itself, MuJoCo, reads).
pub fn load_robot(urdf_file: Option<&str>, preset_urdf: Option<&str>, locked: &[String], node: &str) -> Result<(Model, String), String> {
    let build = |text: &str, source: &str| -> Result<(Model, String), String> {
        let robot = urdf_rs::read_from_string(text).map_err(|e| format!("{source}: {}", crate::Error::UrdfParse(e.to_string())))?;
        let model = Model::from_urdf_locked(&robot, locked).map_err(|e| format!("{source}: {e}"))?;
        Ok((model, text.to_string()))
    };
    let file = |path: &str, source: &str| -> Result<(Model, String), String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{source} `{path}`: cannot read it: {e}"))?;
        build(&text, &format!("{source} `{path}`"))
    };
    if let Some(path) = urdf_file.filter(|p| !p.is_empty()) {
        return file(path, "~urdf_file");
    }
    if let Some(Ok(text)) = rosrust::param("/robot_description").map(|p| p.get::<String>()) {
        return build(&text, "/robot_description");
    }
    if let Some(path) = preset_urdf.filter(|p| !p.is_empty()) {
        rosrust::ros_info!("{}: no /robot_description parameter; the robot of the exercise, {}", node, path);
        return file(path, "the exercise's `urdf`");
    }
    rosrust::ros_warn!("{}: no /robot_description parameter; using the built-in UR5", node);
    build(crate::model::UR5_URDF, "the built-in UR5")
}

/// `x` seconds as a Duration, saturating: negative or NaN is zero, more
/// than 10⁹ s (a parameter gone wild) is 10⁹ s, so that adding it to an
/// Instant cannot overflow.
pub fn secs(x: f64) -> Duration {
    if x.is_nan() || x <= 0.0 {
        Duration::ZERO
    } else {
        Duration::from_secs_f64(x.min(1e9))
    }
}

/// True at most every `period` of wall-clock time.
pub struct Every {
    period: Duration,
    last: Option<Instant>,
}

impl Every {
    /// Every 1/rate seconds (a rate ≤ 0 or not finite: never).
    pub fn hz(rate: f64) -> Self {
        let period = if rate.is_finite() && rate > 0.0 { secs(1.0 / rate) } else { Duration::MAX };
        Self { period, last: None }
    }

    /// Whether it is time (and if so, the clock restarts).
    pub fn due(&mut self) -> bool {
        let now = Instant::now();
        if self.period == Duration::MAX {
            return false;
        }
        match self.last {
            Some(t) if now.duration_since(t) < self.period => false,
            _ => {
                self.last = Some(now);
                true
            }
        }
    }
}

/// `/wrench` (geometry_msgs/WrenchStamped, the force part, world frame),
/// read in the loop's own thread: the latest acceptable force since the
/// last [`take`](Self::take). Refused with a throttled warning and counted:
/// frames other than "" and `world` (`wrench_frame`), non-finite forces
/// (`wrench_not_finite`), forces above `~max_wrench` N (`wrench_too_large`,
/// see `node::input::check_wrench`); a message whose bytes are not a whole
/// WrenchStamped is refused by the transport.
pub struct WrenchInput {
    sub: tcpros::Subscriber<WrenchStamped>,
    node: &'static str,
    max_wrench: f64,
}

/// `~max_wrench` when not given (N): the lab pushes with 200 N.
pub const DEFAULT_MAX_WRENCH: f64 = crate::node::options::MAX_WRENCH;

impl WrenchInput {
    /// Subscribes to `/wrench` over `transport`; forces above `max_wrench`
    /// N are refused.
    pub fn new(node: &'static str, max_wrench: f64, transport: tcpros::Transport) -> Result<Self, String> {
        let sub = tcpros::Subscriber::new("/wrench", crate::node::tcpros::check_wrench_stamped, transport)?;
        Ok(Self { sub, node, max_wrench })
    }

    /// The force that arrived since the last call, if any (the latest
    /// acceptable one); refusals are counted in `refusals`.
    pub fn take(&mut self, refusals: &mut Refusals) -> Option<[f64; 3]> {
        let mut latest = None;
        while let Some(w) = self.sub.try_recv() {
            let f = [w.wrench.force.x, w.wrench.force.y, w.wrench.force.z];
            let frame = w.header.frame_id.trim_start_matches('/');
            let refused = if !(frame.is_empty() || frame == MARKER_FRAME) {
                Some(("wrench_frame", format!("/wrench in frame `{frame}` refused: give the force in `world`")))
            } else {
                check_wrench(&f, self.max_wrench).err().map(|e| {
                    let class = if f.iter().all(|x| x.is_finite()) { "wrench_too_large" } else { "wrench_not_finite" };
                    (class, format!("{e}; refused"))
                })
            };
            match refused {
                Some((class, msg)) => {
                    rosrust::ros_warn_throttle!(1.0, "{}: {} ({})", self.node, msg, class);
                    refusals.record(class, &msg);
                }
                None => latest = Some(f),
            }
        }
        latest
    }
}

/// A force drawn as an arrow at the display rate, while it is non-zero;
/// one DELETEALL when it goes back to zero: `/arrow` (the external force,
/// [`ArrowDisplay::new`]) or another topic and marker ([`ArrowDisplay::on`]).
pub struct ArrowDisplay {
    publisher: rosrust::Publisher<MarkerArray>,
    topic: &'static str,
    arrow: fn(&Vector3<f64>, &Vector3<f64>) -> Option<MarkerSpec>,
    every: Every,
    shown: bool,
}

impl ArrowDisplay {
    /// Advertises `/arrow`: the external force, green.
    pub fn new(rate: f64) -> Result<Self, String> {
        Self::on("/arrow", rate, force_arrow)
    }

    /// Advertises `topic`, drawing a force at a point with `arrow`.
    pub fn on(topic: &'static str, rate: f64, arrow: fn(&Vector3<f64>, &Vector3<f64>) -> Option<MarkerSpec>) -> Result<Self, String> {
        let publisher = rosrust::publish(topic, 10).map_err(|e| format!("cannot advertise {topic}: {e}"))?;
        Ok(Self { publisher, topic, arrow, every: Every::hz(rate), shown: false })
    }

    /// Draws `force` acting at the point `position()` (called only when a
    /// marker is due), stamped `stamp`.
    pub fn update(&mut self, stamp: rosrust::Time, force: &Vector3<f64>, position: impl FnOnce() -> Option<Vector3<f64>>) {
        let on = force.norm() > 0.0;
        let msg = if on {
            if !self.every.due() && self.shown {
                return;
            }
            let Some(p) = position() else { return };
            let Some(spec) = (self.arrow)(&p, force) else { return };
            self.shown = true;
            marker_array(&[spec], stamp)
        } else if self.shown {
            self.shown = false;
            delete_all(stamp)
        } else {
            return;
        };
        if let Err(e) = self.publisher.send(msg) {
            rosrust::ros_warn_throttle!(5.0, "cannot publish {}: {}", self.topic, e);
        }
    }
}

/// A number option from the private parameters, or its default (with an
/// error naming it if the value is not a number).
pub fn option_f64(params: &BTreeMap<String, Result<String, String>>, name: &str, default: f64, node: &str) -> f64 {
    match params.get(name) {
        None => default,
        Some(Ok(s)) if s.trim().is_empty() => default,
        Some(Ok(s)) => match s.trim().parse::<f64>() {
            Ok(x) if x.is_finite() => x,
            _ => {
                rosrust::ros_err!("{}: ~{} = `{}` is not a number; using {}", node, name, s, default);
                default
            }
        },
        Some(Err(e)) => {
            rosrust::ros_err!("{}: ~{}: {}; using {}", node, name, e, default);
            default
        }
    }
}

/// A number option that must be finite and > 0 (`~state_timeout`,
/// `~max_wrench`, ...): a bad value is refused by name (logged, and added
/// to `refused` for `~status`) and the default used.
pub fn positive_option(
    params: &BTreeMap<String, Result<String, String>>,
    name: &str,
    default: f64,
    node: &str,
    refused: &mut Vec<String>,
) -> f64 {
    let text = match params.get(name) {
        None => return default,
        Some(Ok(s)) if s.trim().is_empty() => return default,
        Some(Ok(s)) => s.trim().to_string(),
        Some(Err(e)) => e.clone(),
    };
    match text.parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 => x,
        _ => {
            let msg = format!("`{name}` = `{text}` refused: must be a finite number > 0; using {default}");
            rosrust::ros_err!("{}: {}", node, msg);
            refused.push(msg);
            default
        }
    }
}

/// A text option, or its default.
pub fn option_str(params: &BTreeMap<String, Result<String, String>>, name: &str, default: &str) -> String {
    match params.get(name) {
        Some(Ok(s)) if !s.trim().is_empty() => s.trim().to_string(),
        _ => default.to_string(),
    }
}

/// A boolean option, or its default (with an error naming it if bad).
pub fn option_bool(params: &BTreeMap<String, Result<String, String>>, name: &str, default: bool, node: &str) -> bool {
    match params.get(name) {
        None => default,
        Some(Ok(s)) => crate::parse::parse_bool(name, s).unwrap_or_else(|e| {
            rosrust::ros_err!("{}: ~{}: {}; using {}", node, name, e, default);
            default
        }),
        Some(Err(e)) => {
            rosrust::ros_err!("{}: ~{}: {}; using {}", node, name, e, default);
            default
        }
    }
}

/// A count option (`~steps`): None when absent or 0.
pub fn option_count(params: &BTreeMap<String, Result<String, String>>, name: &str, node: &str) -> Option<u64> {
    let x = option_f64(params, name, 0.0, node);
    if x < 0.0 || x.fract() != 0.0 {
        rosrust::ros_err!("{}: ~{} = {} is not a whole number >= 0; ignored", node, name, x);
        return None;
    }
    (x > 0.0).then_some(x as u64)
}

/// Sleeps until `deadline` (returns at once if it has passed).
pub fn sleep_until(deadline: Instant) {
    if let Some(wait) = deadline.checked_duration_since(Instant::now()) {
        std::thread::sleep(wait);
    }
}

/// Writes `value` as JSON to `path` (`~stats_file`, for the bench); a
/// failure is logged, the run's outcome stays.
pub fn write_stats(path: &str, value: &serde_json::Value, node: &str) {
    let text = serde_json::to_string_pretty(value).unwrap_or_default();
    match std::fs::write(path, text + "\n") {
        Ok(()) => {
            rosrust::ros_info!("{}: timing written to {}", node, path);
        }
        Err(e) => {
            rosrust::ros_err!("{}: cannot write ~stats_file `{}`: {}", node, path, e);
        }
    }
}

/// A node's `main`: initialise rosrust as `node`, run, log a fatal error,
/// unregister from the master (`rosrust::shutdown`) and exit accordingly.
pub fn node_main(node: &str, run: impl FnOnce() -> Result<(), String>) -> std::process::ExitCode {
    if let Err(e) = rosrust::try_init(node) {
        eprintln!("{node}: cannot start the ROS node: {e}");
        return std::process::ExitCode::FAILURE;
    }
    // Registers the node again with a master restarted while it runs.
    let link = master_link::start(node);
    if let Err(e) = &link {
        rosrust::ros_warn!("{}: {}; the node will not register again with a restarted master", node, e);
    }
    let result = run();
    drop(link);
    if let Err(e) = &result {
        rosrust::ros_err!("{}: {}", node, e);
    }
    rosrust::shutdown();
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(_) => std::process::ExitCode::FAILURE,
    }
}

/// How long a lockstep loop polls its sockets before it blocks: the answer
/// to a state usually arrives within tens of µs, and a blocked thread costs
/// a wake-up (tens of µs on a small VM) per message. Longer spins lose on
/// two cores: the spinning loops take the CPUs the publishers' threads need.
pub const SPIN_BEFORE_BLOCKING: Duration = Duration::from_micros(crate::node::options::SPIN_US as u64);

/// `~spin_us`: the spin of a lockstep loop in µs; 0 blocks at once. The
/// default is [`SPIN_BEFORE_BLOCKING`], or 0 when the process may run on one
/// CPU only (taskset, cgroup): there a spinning loop only delays the thread
/// it waits for.
pub fn option_spin(params: &BTreeMap<String, Result<String, String>>, node: &str) -> Duration {
    let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
    let default = if cpus > 1 { SPIN_BEFORE_BLOCKING } else { Duration::ZERO };
    let default_us = default.as_secs_f64() * 1e6;
    let us = option_f64(params, "spin_us", default_us, node);
    if us < 0.0 {
        rosrust::ros_err!("{}: ~spin_us = {} must be >= 0; using {}", node, us, default_us);
        return default;
    }
    secs(us * 1e-6)
}

/// `~lanes` (default true): the nodes' own transport for their hot topics,
/// or with false plain rosrust subscribers and publishers
/// ([`tcpros::Transport`]). Read once, at the start.
pub fn option_transport(params: &BTreeMap<String, Result<String, String>>, node: &str) -> tcpros::Transport {
    let transport = tcpros::Transport::from_lanes(option_bool(params, "lanes", true, node));
    if transport == tcpros::Transport::Rosrust {
        rosrust::ros_info!("{}: ~lanes false: the hot topics go through rosrust's subscribers and publishers", node);
    }
    transport
}
