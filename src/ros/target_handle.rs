//! The target handle on ROS: `controller_node`'s interactive marker server
//! (the ROS 1 interactive_markers protocol, as RViz's InteractiveMarkers
//! display and python3-interactive-markers speak it), in the node's
//! namespace `~target_handle`:
//!
//! * `~target_handle/update_full` (visualization_msgs/InteractiveMarkerInit,
//!   latched): the handle with the current seq_num, republished after each
//!   update;
//! * `~target_handle/update` (visualization_msgs/InteractiveMarkerUpdate):
//!   pose updates (seq_num + 1 each) while the handle moves, at most
//!   20 Hz and not while a user drags it, and a KEEP_ALIVE every 0.5 s;
//! * `~target_handle/feedback` (visualization_msgs/InteractiveMarkerFeedback,
//!   read by the loop through the nodes' own subscriber lane): a
//!   POSE_UPDATE outside a drag, or the pose at MOUSE_UP, moves the
//!   reference there smoothly as `~target` does (`~target_duration`).
//!   Refused feedback is logged and counted in `~status` by class.
//!
//! server_id is the node's name. The logic (the handle's look and pose,
//! when to publish, feedback checks) is `task_space_control::target_handle`.

use std::time::Instant;

use crate::experiment::ControlSession;
use crate::node::input::Refusals;
use crate::node::target_handle::{
    handle_pose, handle_spec, HandleFeedback, HandlePose, Publish, TargetHandle, DEFAULT_POSE_RATE, HANDLE_NAMESPACE,
};
use crate::node::tcpros::check_interactive_marker_feedback;
use rosrust_msg::geometry_msgs::{Point, Pose, Quaternion, Vector3 as Vector3Msg};
use rosrust_msg::std_msgs::{ColorRGBA, Header};
use rosrust_msg::visualization_msgs::{
    InteractiveMarker, InteractiveMarkerControl, InteractiveMarkerFeedback, InteractiveMarkerInit, InteractiveMarkerPose,
    InteractiveMarkerUpdate, Marker,
};

use super::tcpros::{Subscriber, Transport};

/// The `~target_handle` interactive marker server.
pub struct TargetHandleServer {
    node: &'static str,
    state: TargetHandle,
    marker: InteractiveMarker,
    server_id: String,
    init: rosrust::Publisher<InteractiveMarkerInit>,
    update: rosrust::Publisher<InteractiveMarkerUpdate>,
    feedback: Subscriber<InteractiveMarkerFeedback>,
    origin: Instant,
}

fn pose_msg(p: &HandlePose) -> Pose {
    let [x, y, z, w] = p.quaternion();
    Pose { position: Point { x: p.p.x, y: p.p.y, z: p.p.z }, orientation: Quaternion { x, y, z, w } }
}

/// The handle as a visualization_msgs/InteractiveMarker at `pose`.
fn marker_msg(pose: &HandlePose) -> InteractiveMarker {
    let spec = handle_spec();
    let controls = spec
        .controls
        .iter()
        .map(|c| {
            let [x, y, z, w] = c.orientation;
            let markers = match c.sphere {
                Some((d, [r, g, b, a])) => vec![Marker {
                    type_: Marker::SPHERE as i32,
                    action: Marker::ADD as i32,
                    pose: Pose { position: Point::default(), orientation: Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 1.0 } },
                    scale: Vector3Msg { x: d, y: d, z: d },
                    color: ColorRGBA { r, g, b, a },
                    ..Default::default()
                }],
                None => Vec::new(),
            };
            InteractiveMarkerControl {
                name: c.name.to_string(),
                orientation: Quaternion { x, y, z, w },
                orientation_mode: InteractiveMarkerControl::INHERIT,
                interaction_mode: c.interaction.mode(),
                always_visible: c.sphere.is_some(),
                markers,
                independent_marker_orientation: false,
                description: String::new(),
            }
        })
        .collect();
    InteractiveMarker {
        // Stamp 0: the latest transform of the frame.
        header: Header { seq: 0, stamp: rosrust::Time::default(), frame_id: spec.frame.to_string() },
        pose: pose_msg(pose),
        name: spec.name.to_string(),
        description: spec.description.to_string(),
        scale: spec.scale,
        menu_entries: Vec::new(),
        controls,
    }
}

impl TargetHandleServer {
    /// Advertises the server with the handle where `session` wants the end
    /// effector at time `t`, and publishes the init; the feedback comes over
    /// `transport`.
    pub fn new(node: &'static str, session: &ControlSession, t: f64, transport: Transport) -> Result<Self, String> {
        let ns = format!("~{HANDLE_NAMESPACE}");
        let start = handle_pose(session, t);
        let state = TargetHandle::new(0.0, start, DEFAULT_POSE_RATE).map_err(|e| e.to_string())?;
        let adv = |e: rosrust::error::Error, t: &str| format!("cannot advertise {ns}/{t}: {e}");
        let mut init = rosrust::publish(&format!("{ns}/update_full"), 10).map_err(|e| adv(e, "update_full"))?;
        init.set_latching(true);
        let update = rosrust::publish(&format!("{ns}/update"), 100).map_err(|e| adv(e, "update"))?;
        let feedback = Subscriber::new(&format!("{ns}/feedback"), check_interactive_marker_feedback, transport)?;
        let mut server =
            Self { node, state, marker: marker_msg(&start), server_id: rosrust::name(), init, update, feedback, origin: Instant::now() };
        server.publish_init();
        rosrust::ros_info!("{}: target handle `{}` served on {}/update_full, update, feedback", node, server.marker.name, ns);
        Ok(server)
    }

    fn publish_init(&mut self) {
        let msg =
            InteractiveMarkerInit { server_id: self.server_id.clone(), seq_num: self.state.seq(), markers: vec![self.marker.clone()] };
        if let Err(e) = self.init.send(msg) {
            rosrust::ros_warn_throttle!(5.0, "{}: cannot publish ~{}/update_full: {}", self.node, HANDLE_NAMESPACE, e);
        }
    }

    fn publish_update(&mut self, kind: u8, poses: Vec<InteractiveMarkerPose>) {
        let msg = InteractiveMarkerUpdate {
            server_id: self.server_id.clone(),
            seq_num: self.state.seq(),
            type_: kind,
            markers: Vec::new(),
            poses,
            erases: Vec::new(),
        };
        if let Err(e) = self.update.send(msg) {
            rosrust::ros_warn_throttle!(5.0, "{}: cannot publish ~{}/update: {}", self.node, HANDLE_NAMESPACE, e);
        }
    }

    /// Once per loop iteration, at the session's time `t`: takes the
    /// feedback that came (a pose given moves the reference there over
    /// `duration()` s; refusals are logged and counted in `refusals`), then
    /// publishes a pose update or keep-alive when one is due. Without
    /// feedback and between updates it reads a clock and a socket only.
    pub fn spin(&mut self, session: &mut ControlSession, t: f64, duration: impl Fn() -> f64, refusals: &mut Refusals) {
        let now = self.origin.elapsed().as_secs_f64();
        while let Some(msg) = self.feedback.try_recv() {
            let o = &msg.pose.orientation;
            let fb = HandleFeedback {
                client_id: &msg.client_id,
                marker_name: &msg.marker_name,
                frame_id: &msg.header.frame_id,
                event_type: msg.event_type,
                position: [msg.pose.position.x, msg.pose.position.y, msg.pose.position.z],
                orientation: [o.x, o.y, o.z, o.w],
            };
            let r_now = session.reference(t).orientation.R;
            match self.state.on_feedback(now, &fb, &r_now) {
                Ok(Some(pose)) => self.move_to(&pose, session, t, duration(), refusals),
                Ok(None) => {}
                Err(e) => {
                    rosrust::ros_warn_throttle!(1.0, "{}: ~{}/feedback refused: {}", self.node, HANDLE_NAMESPACE, e);
                    refusals.record(e.class, &format!("~{HANDLE_NAMESPACE}/feedback refused: {e}"));
                }
            }
        }
        if let Some(pose) = self.state.expire_drag(now) {
            rosrust::ros_warn!("{}: the target handle's drag had no feedback for 1 s (no MOUSE_UP); taking its last pose", self.node);
            self.move_to(&pose, session, t, duration(), refusals);
        }
        let [pose_update, keep_alive] = self.state.poll(now, || handle_pose(session, t));
        if let Some(Publish::Pose(p)) = pose_update {
            self.marker.pose = pose_msg(&p);
            let pose = InteractiveMarkerPose {
                header: self.marker.header.clone(),
                pose: self.marker.pose.clone(),
                name: self.marker.name.clone(),
            };
            self.publish_update(InteractiveMarkerUpdate::UPDATE, vec![pose]);
            self.publish_init();
        }
        if keep_alive.is_some() {
            self.publish_update(InteractiveMarkerUpdate::KEEP_ALIVE, Vec::new());
        }
    }

    fn move_to(&mut self, pose: &HandlePose, session: &mut ControlSession, t: f64, duration: f64, refusals: &mut Refusals) {
        match session.set_target(t, pose.p, pose.R, duration) {
            Ok(()) => {
                rosrust::ros_info!("{}: t = {:.3} s: target handle: moving to {:?} over {} s", self.node, t, pose.p.as_slice(), duration);
            }
            Err(e) => {
                rosrust::ros_warn!("{}: target handle pose refused: {}", self.node, e);
                refusals.record("handle_target", &format!("target handle pose refused: {e}"));
            }
        }
    }
}
