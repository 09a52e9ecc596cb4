//! The target handle: a 6-DoF interactive marker at the desired
//! end-effector pose that a user drags in RViz to move the reference, as
//! plain data and logic without ROS (`controller_node` converts it to and
//! from visualization_msgs and serves it with the ROS 1 interactive_markers
//! protocol: `<ns>/update_full`, `<ns>/update`, `<ns>/feedback`).
//!
//! * [`handle_spec`] — what the marker looks like: move and rotate rings on
//!   x, y and z (the control frames' x axes along the handle's axes) and a
//!   sphere in the middle that moves in the view plane.
//! * [`handle_pose`] — where it stands: the goal of the session's smooth
//!   target once one was set (so a released handle stays where it was
//!   dropped while the reference travels there), the reference otherwise
//!   (so it follows an exercise's moving reference).
//! * [`TargetHandle`] — the server's state: the sequence number of the
//!   updates, when a pose update or a keep-alive is due, the drag in
//!   progress, and what a feedback message asks for
//!   ([`TargetHandle::on_feedback`]: checked, refused by name, or a pose to
//!   move the reference to).
//!
//! The protocol as the ROS 1 clients (RViz's InteractiveMarkers display,
//! interactive_markers' client) read it: an `UPDATE` carries seq_num one
//! above the previous one, a `KEEP_ALIVE` the current seq_num unchanged; a
//! client waits for an update or keep-alive whose seq_num is at least the
//! latched init's, and warns when nothing came for 2 s. So keep-alives go
//! out every [`KEEP_ALIVE_PERIOD`] s, and the init is republished with the
//! current seq_num after each update.
//!
//! Dragging: RViz sends `MOUSE_DOWN`, `POSE_UPDATE`s while the mouse moves
//! (and feedback `KEEP_ALIVE`s while it is held still), then `MOUSE_UP`.
//! During a drag the handle's pose updates stop (they would fight the
//! user) and the reference stays; the pose at `MOUSE_UP` becomes the
//! target (one smooth move, not one restarted at every mouse event). A
//! `POSE_UPDATE` outside a drag (a script, another client) is a target at
//! once. A pose where the handle already stands asks for nothing (RViz
//! sends one at each click, before `MOUSE_DOWN`; a click must not stop an
//! exercise). A drag whose client went silent for [`DRAG_TIMEOUT`] s ends
//! with its last pose. Times are seconds on one monotonic (wall) clock.

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

use crate::error::{Error, Result};
use crate::experiment::ControlSession;
use crate::node::markers::{Rgba, MARKER_FRAME};

/// The handle's marker name.
pub const HANDLE_NAME: &str = "ee_target";
/// The topic namespace of the server, under the node (`~target_handle`).
pub const HANDLE_NAMESPACE: &str = "target_handle";
/// Seconds between keep-alives (the reference servers' period).
pub const KEEP_ALIVE_PERIOD: f64 = 0.5;
/// Pose updates per second at most while the handle moves.
pub const DEFAULT_POSE_RATE: f64 = 20.0;
/// A drag with no feedback for this long (s) is over.
pub const DRAG_TIMEOUT: f64 = 1.0;
/// Feedback of another client within this long (s) of the last one of the
/// client dragging is refused (two users must not pull the handle at once).
pub const OTHER_CLIENT_WINDOW: f64 = 1.0;
/// Smallest move (m) or turn (rad) of the handle worth an update.
const MIN_CHANGE: f64 = 1e-6;

/// How a control of the handle is dragged
/// (visualization_msgs/InteractiveMarkerControl interaction modes).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interaction {
    /// Along the control frame's x axis.
    MoveAxis,
    /// About the control frame's x axis.
    RotateAxis,
    /// In the view plane (the middle sphere).
    Move3d,
}

impl Interaction {
    /// The `interaction_mode` constant of InteractiveMarkerControl.
    pub fn mode(self) -> u8 {
        match self {
            Interaction::MoveAxis => 3,
            Interaction::RotateAxis => 5,
            Interaction::Move3d => 7,
        }
    }
}

/// One control of the handle.
#[derive(Debug, Clone, PartialEq)]
pub struct HandleControl {
    /// Control name (reported back in feedback).
    pub name: &'static str,
    /// Orientation of the control frame in the handle frame, (x, y, z, w):
    /// its x axis is the axis moved along or turned about.
    pub orientation: [f64; 4],
    /// How it is dragged.
    pub interaction: Interaction,
    /// A visible sphere of this diameter (m) and colour, for controls that
    /// are not rings or arrows (RViz draws those itself).
    pub sphere: Option<(f64, Rgba)>,
}

/// What the handle looks like.
#[derive(Debug, Clone, PartialEq)]
pub struct HandleSpec {
    /// Marker name.
    pub name: &'static str,
    /// Shown above the handle.
    pub description: &'static str,
    /// Frame of its pose.
    pub frame: &'static str,
    /// Size of the rings and arrows (m).
    pub scale: f32,
    /// Move and rotate on x, y, z, then the middle sphere.
    pub controls: Vec<HandleControl>,
}

/// The handle: move and rotate controls on x, y, z (INHERIT orientation,
/// so the rings turn with the handle and show the desired orientation),
/// and a grey sphere that moves in the view plane.
pub fn handle_spec() -> HandleSpec {
    let h = std::f64::consts::FRAC_1_SQRT_2;
    // Control frames whose x axis is the handle's x, y and z axis.
    let axes: [(&str, [f64; 4]); 3] = [("x", [h, 0.0, 0.0, h]), ("y", [0.0, 0.0, h, h]), ("z", [0.0, -h, 0.0, h])];
    let mut controls = Vec::with_capacity(7);
    for (axis, orientation) in axes {
        let (mv, rot) = match axis {
            "x" => ("move_x", "rotate_x"),
            "y" => ("move_y", "rotate_y"),
            _ => ("move_z", "rotate_z"),
        };
        controls.push(HandleControl { name: mv, orientation, interaction: Interaction::MoveAxis, sphere: None });
        controls.push(HandleControl { name: rot, orientation, interaction: Interaction::RotateAxis, sphere: None });
    }
    controls.push(HandleControl {
        name: "move_3d",
        orientation: [0.0, 0.0, 0.0, 1.0],
        interaction: Interaction::Move3d,
        sphere: Some((0.04, [0.8, 0.8, 0.8, 0.8])),
    });
    HandleSpec { name: HANDLE_NAME, description: "target (drag, release to move)", frame: MARKER_FRAME, scale: 0.2, controls }
}

/// A pose in the marker frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandlePose {
    /// Position (m).
    pub p: Vector3<f64>,
    /// Orientation.
    pub R: Matrix3<f64>,
}

impl HandlePose {
    /// The orientation as a unit quaternion (x, y, z, w).
    pub fn quaternion(&self) -> [f64; 4] {
        let q = UnitQuaternion::from_matrix(&self.R);
        [q.i, q.j, q.k, q.w]
    }

    /// Whether `other` is more than a negligible move or turn away.
    fn differs(&self, other: &HandlePose) -> bool {
        let turn = (self.R.transpose() * other.R - Matrix3::identity()).abs().max();
        (self.p - other.p).abs().max() > MIN_CHANGE || turn > MIN_CHANGE
    }
}

/// Where the handle stands at time t: the goal of the session's smooth
/// target once one was set, else the reference at t.
pub fn handle_pose(session: &ControlSession, t: f64) -> HandlePose {
    match session.target() {
        Some(m) => HandlePose { p: m.p_b, R: m.rotation(m.t0 + m.duration) },
        None => {
            let r = session.reference(t);
            HandlePose { p: r.position.p, R: r.orientation.R }
        }
    }
}

/// visualization_msgs/InteractiveMarkerFeedback event types.
pub mod event {
    /// Still dragging, the mouse held.
    pub const KEEP_ALIVE: u8 = 0;
    /// The handle was moved.
    pub const POSE_UPDATE: u8 = 1;
    /// A menu entry picked.
    pub const MENU_SELECT: u8 = 2;
    /// A button control clicked.
    pub const BUTTON_CLICK: u8 = 3;
    /// A drag starts.
    pub const MOUSE_DOWN: u8 = 4;
    /// A drag ends.
    pub const MOUSE_UP: u8 = 5;
}

/// The fields of a feedback message the server uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandleFeedback<'a> {
    /// The client that sent it.
    pub client_id: &'a str,
    /// The marker it is about.
    pub marker_name: &'a str,
    /// `header.frame_id` of the pose.
    pub frame_id: &'a str,
    /// One of [`event`].
    pub event_type: u8,
    /// The handle's position (m).
    pub position: [f64; 3],
    /// The handle's orientation (x, y, z, w); all zero keeps the
    /// reference's orientation.
    pub orientation: [f64; 4],
}

/// A refused feedback message: the class counted in `~status` and a
/// message naming what was wrong.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct HandleRefusal {
    /// `handle_unknown_marker`, `handle_wrong_frame`, `handle_non_finite`,
    /// `handle_other_client` or `handle_unknown_event`.
    pub class: &'static str,
    /// What was wrong.
    pub detail: String,
}

impl HandleRefusal {
    fn new(class: &'static str, detail: String) -> Self {
        Self { class, detail }
    }
}

impl std::fmt::Display for HandleRefusal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.detail)
    }
}

/// The pose a feedback message gives, or why it is refused. The frame must
/// be the marker frame (or empty); a zero quaternion keeps `R_now`; any
/// other is normalised.
pub fn feedback_pose(fb: &HandleFeedback, R_now: &Matrix3<f64>) -> std::result::Result<HandlePose, HandleRefusal> {
    if fb.marker_name != HANDLE_NAME {
        return Err(HandleRefusal::new(
            "handle_unknown_marker",
            format!("feedback for marker `{}`: this server has only `{HANDLE_NAME}`", fb.marker_name),
        ));
    }
    let frame = fb.frame_id.trim_start_matches('/');
    if !(frame.is_empty() || frame == MARKER_FRAME) {
        return Err(HandleRefusal::new("handle_wrong_frame", format!("feedback pose in frame `{frame}`: give it in `{MARKER_FRAME}`")));
    }
    if fb.position.iter().chain(&fb.orientation).any(|x| !x.is_finite()) {
        return Err(HandleRefusal::new(
            "handle_non_finite",
            format!("feedback pose is not finite: position {:?}, orientation {:?}", fb.position, fb.orientation),
        ));
    }
    let [x, y, z, w] = fb.orientation;
    let q = Quaternion::new(w, x, y, z);
    let R = if q.norm() < 1e-9 { *R_now } else { UnitQuaternion::from_quaternion(q).to_rotation_matrix().into_inner() };
    Ok(HandlePose { p: Vector3::from(fb.position), R })
}

/// What the server publishes now.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Publish {
    /// An `UPDATE` with the handle at this pose (seq_num already advanced),
    /// then the init republished.
    Pose(HandlePose),
    /// A `KEEP_ALIVE` with the current seq_num.
    KeepAlive,
}

#[derive(Debug, Clone, PartialEq)]
struct Drag {
    client: String,
    last_feedback: f64,
    pending: Option<HandlePose>,
}

/// The target handle server's state (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct TargetHandle {
    seq: u64,
    pose_period: f64,
    next_pose: f64,
    next_keep_alive: f64,
    shown: HandlePose,
    drag: Option<Drag>,
    last_client: Option<(String, f64)>,
}

impl TargetHandle {
    /// A server showing the handle at `start` (the init's pose, seq_num 0)
    /// from time `now`, with pose updates at `pose_rate` Hz at most.
    pub fn new(now: f64, start: HandlePose, pose_rate: f64) -> Result<Self> {
        if !(pose_rate.is_finite() && pose_rate > 0.0) {
            return Err(Error::Config(format!("target handle pose rate {pose_rate} Hz must be finite and > 0")));
        }
        if start.p.iter().chain(start.R.iter()).any(|x| !x.is_finite()) {
            return Err(Error::InvalidInput("target handle start pose is not finite".into()));
        }
        Ok(Self { seq: 0, pose_period: 1.0 / pose_rate, next_pose: now, next_keep_alive: now, shown: start, drag: None, last_client: None })
    }

    /// The sequence number of the last update (and of the init).
    pub fn seq(&self) -> u64 {
        self.seq
    }

    /// The pose the clients were last sent.
    pub fn shown(&self) -> &HandlePose {
        &self.shown
    }

    /// Whether a user is dragging the handle.
    pub fn dragging(&self) -> bool {
        self.drag.is_some()
    }

    /// A feedback message at `now`: `Ok(Some(pose))` to move the reference
    /// to, `Ok(None)` when it asks for nothing (yet), `Err` when refused.
    /// `R_now` is the reference's orientation (kept for a zero quaternion).
    pub fn on_feedback(
        &mut self,
        now: f64,
        fb: &HandleFeedback,
        R_now: &Matrix3<f64>,
    ) -> std::result::Result<Option<HandlePose>, HandleRefusal> {
        if fb.marker_name != HANDLE_NAME {
            return Err(HandleRefusal::new(
                "handle_unknown_marker",
                format!("feedback for marker `{}`: this server has only `{HANDLE_NAME}`", fb.marker_name),
            ));
        }
        if let Some((client, at)) = &self.last_client {
            if client != fb.client_id && now - at < OTHER_CLIENT_WINDOW {
                return Err(HandleRefusal::new(
                    "handle_other_client",
                    format!("feedback from client `{}` while `{client}` moves the handle (last {:.2} s ago)", fb.client_id, now - at),
                ));
            }
        }
        let pose = match fb.event_type {
            event::KEEP_ALIVE | event::MENU_SELECT | event::BUTTON_CLICK => None,
            event::POSE_UPDATE | event::MOUSE_DOWN | event::MOUSE_UP => Some(feedback_pose(fb, R_now)?),
            other => return Err(HandleRefusal::new("handle_unknown_event", format!("feedback event_type {other} is not one of 0..=5"))),
        };
        self.last_client = Some((fb.client_id.to_string(), now));
        let target = match fb.event_type {
            event::MOUSE_DOWN => {
                self.drag = Some(Drag { client: fb.client_id.to_string(), last_feedback: now, pending: None });
                None
            }
            event::POSE_UPDATE => match &mut self.drag {
                Some(d) => {
                    d.last_feedback = now;
                    d.pending = pose;
                    None
                }
                None => pose,
            },
            event::MOUSE_UP => {
                self.drag = None;
                pose
            }
            _ => {
                if let Some(d) = &mut self.drag {
                    d.last_feedback = now;
                }
                None
            }
        };
        // A pose where the handle already is asks for nothing: RViz sends
        // one at each click, before MOUSE_DOWN, and a click without a drag
        // must not stop an exercise's reference.
        let target = target.filter(|p| p.differs(&self.shown));
        if target.is_some() {
            // The clients see the handle where it was put, at once.
            self.next_pose = self.next_pose.min(now);
        }
        Ok(target)
    }

    /// At `now`: a drag whose client went silent ends with its last pose
    /// (returned, to move the reference to).
    pub fn expire_drag(&mut self, now: f64) -> Option<HandlePose> {
        let d = self.drag.as_ref()?;
        if now - d.last_feedback < DRAG_TIMEOUT {
            return None;
        }
        let pending = d.pending;
        self.drag = None;
        self.last_client = None;
        pending
    }

    /// Whether a pose update may be due at `now` (cheap; call before
    /// computing the handle's pose for [`TargetHandle::poll`]).
    pub fn pose_due(&self, now: f64) -> bool {
        self.drag.is_none() && now >= self.next_pose
    }

    /// What to publish at `now` with the handle at `desired`: a pose update
    /// (at most at the pose rate, only when it moved, never during a drag)
    /// and a keep-alive every [`KEEP_ALIVE_PERIOD`] s. `desired` is only
    /// read when [`TargetHandle::pose_due`].
    pub fn poll(&mut self, now: f64, desired: impl FnOnce() -> HandlePose) -> [Option<Publish>; 2] {
        let mut out = [None, None];
        if self.pose_due(now) {
            let p = desired();
            let finite = p.p.iter().chain(p.R.iter()).all(|x| x.is_finite());
            if finite && p.differs(&self.shown) {
                self.seq += 1;
                self.shown = p;
                self.next_pose = now + self.pose_period;
                out[0] = Some(Publish::Pose(p));
            }
        }
        if now >= self.next_keep_alive {
            self.next_keep_alive = now + KEEP_ALIVE_PERIOD;
            out[1] = Some(Publish::KeepAlive);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Rotation3;

    fn pose(x: f64, y: f64, z: f64) -> HandlePose {
        HandlePose { p: Vector3::new(x, y, z), R: Matrix3::identity() }
    }

    fn fb(event_type: u8, position: [f64; 3]) -> HandleFeedback<'static> {
        HandleFeedback {
            client_id: "/rviz/InteractiveMarkers",
            marker_name: HANDLE_NAME,
            frame_id: "world",
            event_type,
            position,
            orientation: [0.0, 0.0, 0.0, 1.0],
        }
    }

    fn rot(q: [f64; 4]) -> Matrix3<f64> {
        UnitQuaternion::from_quaternion(Quaternion::new(q[3], q[0], q[1], q[2])).to_rotation_matrix().into_inner()
    }

    #[test]
    fn the_controls_move_and_turn_along_the_handle_axes() {
        let spec = handle_spec();
        assert_eq!(spec.name, HANDLE_NAME);
        assert_eq!(spec.frame, "world");
        assert_eq!(spec.controls.len(), 7);
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            let mv = &spec.controls[2 * k];
            let rt = &spec.controls[2 * k + 1];
            assert_eq!(mv.name, format!("move_{axis}"));
            assert_eq!(rt.name, format!("rotate_{axis}"));
            assert_eq!(mv.interaction.mode(), 3);
            assert_eq!(rt.interaction.mode(), 5);
            let q = mv.orientation;
            assert!((q.iter().map(|x| x * x).sum::<f64>() - 1.0).abs() < 1e-12, "unit quaternion");
            // The control frame's x axis is the handle's axis k (up to sign).
            let x = rot(q).column(0).into_owned();
            assert!((x[k].abs() - 1.0).abs() < 1e-12, "control {} x axis {:?}", mv.name, x);
            assert_eq!(mv.orientation, rt.orientation);
        }
        assert_eq!(spec.controls[6].interaction.mode(), 7);
        assert!(spec.controls[6].sphere.is_some());
    }

    #[test]
    fn a_feedback_pose_is_checked_and_refused_by_name() {
        let R_now = Rotation3::from_euler_angles(0.1, 0.2, 0.3).into_inner();
        let ok = feedback_pose(&fb(event::POSE_UPDATE, [0.1, 0.2, 0.3]), &R_now).unwrap();
        assert_eq!(ok.p, Vector3::new(0.1, 0.2, 0.3));
        assert!((ok.R - Matrix3::identity()).abs().max() < 1e-15);

        let mut zero = fb(event::POSE_UPDATE, [0.1, 0.2, 0.3]);
        zero.orientation = [0.0; 4];
        assert_eq!(feedback_pose(&zero, &R_now).unwrap().R, R_now, "a zero quaternion keeps the orientation");

        let mut scaled = fb(event::POSE_UPDATE, [0.0; 3]);
        scaled.orientation = [0.0, 0.0, 2.0, 2.0]; // 90° about z, not normalised
        let R = feedback_pose(&scaled, &R_now).unwrap().R;
        assert!((R - Rotation3::from_euler_angles(0.0, 0.0, std::f64::consts::FRAC_PI_2).into_inner()).abs().max() < 1e-12);

        let mut name = fb(event::POSE_UPDATE, [0.0; 3]);
        name.marker_name = "other";
        let e = feedback_pose(&name, &R_now).unwrap_err();
        assert_eq!(e.class, "handle_unknown_marker");
        assert!(e.detail.contains("`other`"), "{}", e.detail);

        let mut frame = fb(event::POSE_UPDATE, [0.0; 3]);
        frame.frame_id = "tool0";
        let e = feedback_pose(&frame, &R_now).unwrap_err();
        assert_eq!(e.class, "handle_wrong_frame");
        assert!(e.detail.contains("`tool0`"), "{}", e.detail);
        frame.frame_id = "/world";
        assert!(feedback_pose(&frame, &R_now).is_ok(), "a leading slash is the same frame");
        frame.frame_id = "";
        assert!(feedback_pose(&frame, &R_now).is_ok(), "an empty frame is the marker frame");

        let e = feedback_pose(&fb(event::POSE_UPDATE, [0.0, f64::NAN, 0.0]), &R_now).unwrap_err();
        assert_eq!(e.class, "handle_non_finite");
        let mut inf = fb(event::POSE_UPDATE, [0.0; 3]);
        inf.orientation = [0.0, 0.0, f64::INFINITY, 1.0];
        assert_eq!(feedback_pose(&inf, &R_now).unwrap_err().class, "handle_non_finite");
    }

    #[test]
    fn a_pose_update_outside_a_drag_is_a_target_at_once() {
        let mut h = TargetHandle::new(0.0, pose(0.0, 0.0, 0.0), 20.0).unwrap();
        let t = h.on_feedback(1.0, &fb(event::POSE_UPDATE, [0.1, 0.0, 0.0]), &Matrix3::identity()).unwrap();
        assert_eq!(t.map(|p| p.p), Some(Vector3::new(0.1, 0.0, 0.0)));
        // Feedback keep-alives, menus and buttons ask for nothing.
        for e in [event::KEEP_ALIVE, event::MENU_SELECT, event::BUTTON_CLICK] {
            assert_eq!(h.on_feedback(1.1, &fb(e, [0.5, 0.0, 0.0]), &Matrix3::identity()), Ok(None));
        }
        let e = h.on_feedback(1.2, &fb(9, [0.0; 3]), &Matrix3::identity()).unwrap_err();
        assert_eq!(e.class, "handle_unknown_event");
        // A refused pose is no target.
        let e = h.on_feedback(1.3, &fb(event::POSE_UPDATE, [f64::NAN, 0.0, 0.0]), &Matrix3::identity()).unwrap_err();
        assert_eq!(e.class, "handle_non_finite");
    }

    #[test]
    fn a_drag_moves_the_reference_once_at_mouse_up_and_pauses_the_pose_updates() {
        let I = Matrix3::identity();
        let mut h = TargetHandle::new(0.0, pose(0.0, 0.0, 0.0), 20.0).unwrap();
        assert_eq!(h.on_feedback(1.0, &fb(event::MOUSE_DOWN, [0.0; 3]), &I), Ok(None));
        assert!(h.dragging());
        for k in 1..=10 {
            let x = 0.01 * k as f64;
            assert_eq!(
                h.on_feedback(1.0 + 0.03 * k as f64, &fb(event::POSE_UPDATE, [x, 0.0, 0.0]), &I),
                Ok(None),
                "no target while dragging"
            );
        }
        // The reference moved (an exercise): no pose update while dragging.
        assert!(!h.pose_due(1.5));
        let [pose_update, _] = h.poll(1.5, || pose(0.5, 0.5, 0.5));
        assert_eq!(pose_update, None);
        let t = h.on_feedback(1.6, &fb(event::MOUSE_UP, [0.12, 0.0, 0.0]), &I).unwrap();
        assert_eq!(t.map(|p| p.p), Some(Vector3::new(0.12, 0.0, 0.0)), "the pose at MOUSE_UP");
        assert!(!h.dragging());
        // The clients are sent the new pose at once.
        let [pose_update, _] = h.poll(1.6, || pose(0.12, 0.0, 0.0));
        assert_eq!(pose_update, Some(Publish::Pose(pose(0.12, 0.0, 0.0))));
    }

    #[test]
    fn a_click_where_the_handle_stands_asks_for_nothing() {
        let I = Matrix3::identity();
        let mut h = TargetHandle::new(0.0, pose(0.1, 0.2, 0.3), 20.0).unwrap();
        // RViz's click: POSE_UPDATE at the handle, MOUSE_DOWN, MOUSE_UP.
        assert_eq!(h.on_feedback(1.0, &fb(event::POSE_UPDATE, [0.1, 0.2, 0.3]), &I), Ok(None));
        assert_eq!(h.on_feedback(1.0, &fb(event::MOUSE_DOWN, [0.1, 0.2, 0.3]), &I), Ok(None));
        assert_eq!(h.on_feedback(1.2, &fb(event::MOUSE_UP, [0.1, 0.2, 0.3]), &I), Ok(None));
        // 1 mm away is a move.
        assert!(h.on_feedback(2.0, &fb(event::POSE_UPDATE, [0.101, 0.2, 0.3]), &I).unwrap().is_some());
        // So is a turn alone.
        let mut turn = fb(event::POSE_UPDATE, [0.1, 0.2, 0.3]);
        turn.orientation = [0.0, 0.0, 0.01, 1.0];
        assert!(h.on_feedback(2.1, &turn, &I).unwrap().is_some());
    }

    #[test]
    fn a_silent_drag_ends_with_its_last_pose() {
        let I = Matrix3::identity();
        let mut h = TargetHandle::new(0.0, pose(0.0, 0.0, 0.0), 20.0).unwrap();
        h.on_feedback(1.0, &fb(event::MOUSE_DOWN, [0.0; 3]), &I).unwrap();
        h.on_feedback(1.1, &fb(event::POSE_UPDATE, [0.0, 0.1, 0.0]), &I).unwrap();
        // Held still: RViz's feedback keep-alives keep the drag.
        h.on_feedback(1.9, &fb(event::KEEP_ALIVE, [0.0, 0.1, 0.0]), &I).unwrap();
        assert_eq!(h.expire_drag(2.5), None);
        assert!(h.dragging());
        let p = h.expire_drag(2.9 + 1e-9).expect("the drag timed out");
        assert_eq!(p.p, Vector3::new(0.0, 0.1, 0.0));
        assert!(!h.dragging());
        assert_eq!(h.expire_drag(10.0), None);
        // A drag that never moved ends with nothing.
        h.on_feedback(20.0, &fb(event::MOUSE_DOWN, [0.0; 3]), &I).unwrap();
        assert_eq!(h.expire_drag(21.5), None);
        assert!(!h.dragging());
    }

    #[test]
    fn another_client_is_refused_while_one_drags() {
        let I = Matrix3::identity();
        let mut h = TargetHandle::new(0.0, pose(0.0, 0.0, 0.0), 20.0).unwrap();
        h.on_feedback(1.0, &fb(event::MOUSE_DOWN, [0.0; 3]), &I).unwrap();
        let mut other = fb(event::POSE_UPDATE, [0.3, 0.0, 0.0]);
        other.client_id = "/rviz2/InteractiveMarkers";
        let e = h.on_feedback(1.5, &other, &I).unwrap_err();
        assert_eq!(e.class, "handle_other_client");
        assert!(e.detail.contains("/rviz2/InteractiveMarkers"), "{}", e.detail);
        // After the first client let go and the window passed, it may.
        h.on_feedback(1.6, &fb(event::MOUSE_UP, [0.1, 0.0, 0.0]), &I).unwrap();
        assert_eq!(h.on_feedback(2.7, &other, &I).unwrap().map(|p| p.p), Some(Vector3::new(0.3, 0.0, 0.0)));
    }

    #[test]
    fn updates_advance_the_sequence_number_and_keep_alives_do_not() {
        let mut h = TargetHandle::new(0.0, pose(0.0, 0.0, 0.0), 20.0).unwrap();
        assert_eq!(h.seq(), 0);
        // At rest: keep-alives every 0.5 s, no pose update, seq stays.
        let mut keep_alives = Vec::new();
        let mut t = 0.0;
        while t < 2.0 - 1e-9 {
            let [p, k] = h.poll(t, || pose(0.0, 0.0, 0.0));
            assert_eq!(p, None, "the handle did not move");
            if k == Some(Publish::KeepAlive) {
                keep_alives.push(t);
            }
            t += 0.01;
        }
        assert_eq!(keep_alives.len(), 4, "{keep_alives:?}");
        for w in keep_alives.windows(2) {
            assert!((w[1] - w[0] - KEEP_ALIVE_PERIOD).abs() < 0.011, "{keep_alives:?}");
        }
        assert_eq!(h.seq(), 0);
        // Moving 1 mm per 10 ms for 1 s: at most 20 updates, each seq + 1.
        let mut updates = 0;
        for k in 0..100 {
            let x = 0.001 * (k + 1) as f64;
            let before = h.seq();
            let [p, _] = h.poll(2.0 + 0.01 * k as f64, || pose(x, 0.0, 0.0));
            if let Some(Publish::Pose(p)) = p {
                updates += 1;
                assert_eq!(h.seq(), before + 1);
                assert_eq!(p.p.x, x);
                assert_eq!(h.shown().p.x, x);
            } else {
                assert_eq!(h.seq(), before);
            }
        }
        assert!((19..=21).contains(&updates), "{updates} updates in 1 s at 20 Hz");
        // Not finite: not sent.
        let [p, _] = h.poll(10.0, || pose(f64::NAN, 0.0, 0.0));
        assert_eq!(p, None);
    }

    #[test]
    fn bad_settings_are_refused() {
        assert!(TargetHandle::new(0.0, pose(0.0, 0.0, 0.0), 0.0).is_err());
        assert!(TargetHandle::new(0.0, pose(0.0, 0.0, 0.0), f64::NAN).is_err());
        assert!(TargetHandle::new(0.0, pose(f64::INFINITY, 0.0, 0.0), 20.0).is_err());
    }

    #[test]
    fn the_handle_stands_at_the_reference_then_at_the_goal_of_a_target() {
        use crate::experiment::ExperimentConfig;
        let model = crate::Model::from_urdf_str(crate::model::UR5_URDF).unwrap();
        let config = ExperimentConfig::preset("3.5").unwrap();
        let mut s = ControlSession::new(model, config).unwrap();
        for t in [0.0, 0.3, 1.1] {
            let r = s.reference(t);
            let h = handle_pose(&s, t);
            assert_eq!(h.p, r.position.p, "follows the moving reference at t = {t}");
            assert_eq!(h.R, r.orientation.R);
        }
        let goal = s.reference(1.0).position.p + Vector3::new(0.0, 0.1, 0.0);
        let R_goal = Rotation3::from_euler_angles(0.2, 0.0, 0.0).into_inner() * s.reference(1.0).orientation.R;
        s.set_target(1.0, goal, R_goal, 2.0).unwrap();
        for t in [1.0, 1.5, 3.5] {
            let h = handle_pose(&s, t);
            assert!((h.p - goal).norm() < 1e-12, "at the goal at t = {t}");
            assert!((h.R - R_goal).abs().max() < 1e-9);
        }
        let q = HandlePose { p: goal, R: R_goal }.quaternion();
        assert!((rot(q) - R_goal).abs().max() < 1e-9, "quaternion (x, y, z, w) of R");
    }
}
