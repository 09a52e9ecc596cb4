//! MuJoCo as the simulator's engine (cargo feature `mujoco`): q̈ from
//! MuJoCo's forward dynamics on the URDF the controller's model was built
//! from.
//!
//! # Loading
//!
//! MuJoCo reads the URDF itself. Before it does, the text is made what the
//! controller's model is: the locked joints (`lock_joints`) become fixed,
//! `<visual>` and `<collision>` go (meshes MuJoCo may not read; the arm has
//! no contact), and `<compiler fusestatic="false"/>` keeps the links on
//! fixed joints (`ee_link`, `panda_hand_tcp`) as bodies of their own, so
//! every frame of the controller has a body to put the force on. Then the
//! dynamics are made the lab's: contact, joint limits, friction loss,
//! equality constraints, springs and dampers off; damping, armature and
//! friction loss zero; gravity the model's; the timestep dt. A URDF MuJoCo
//! cannot load, or one it loads into something else (other joints, other
//! masses, the controlled frame elsewhere), is refused, naming the robot,
//! before anything runs.
//!
//! # One step
//!
//! * qpos, qvel ← q, q̇; qfrc_applied ← τ (the motor torques, after the
//!   actuators' limits: the URDF gives MuJoCo no actuators);
//! * the external force F (world axes) acts at the controlled frame's
//!   origin p. MuJoCo applies `xfrc_applied` of a body at the body's centre
//!   of mass c, so it is given as the force F and the moment (p − c) × F,
//!   which is F at p. p and c come from `mj_fwdPosition` at this q;
//!   `mj_forwardSkip(mjSTAGE_POS)` then finishes the forward dynamics
//!   without computing the positions again;
//! * q̈ ← qacc.
//!
//! The integration is not MuJoCo's: [`Simulator`](super::Simulator) applies
//! the lab's step, q̇ ← q̇ + q̈ dt, q ← q + q̇ dt + ½ dt² q̈, to MuJoCo's q̈ as to
//! the lab engine's. MuJoCo's Euler step (`mj_step`) leaves out the ½ dt² q̈
//! term (it does q̇ ← q̇ + q̈ dt, q ← q + q̇ dt), a difference of the order of
//! milliradians over a 5 s exercise. `mj_forward` plus the lab's update was
//! chosen over `mj_step` plus a correction because
//!
//! * the two engines then differ only in q̈: the same update, with the same
//!   rounding, is applied to both, so a MuJoCo run equals a lab run to the
//!   difference in q̈ (1e-12 rad/s² and less on the lab's exercises) rather
//!   than to that plus the rounding of a correction added afterwards;
//! * `mj_step` checks q̈ after the fact and resets the state to the model's
//!   q0 when it is bad (a warning, and the arm somewhere else); here a q̈
//!   that is not finite is refused before the state changes, as the lab
//!   engine refuses it: a refused step (a node goes on) or a diverged run
//!   (the runner stops), never a jump and never a crash.

use mujoco_rs::mujoco_c::{mjContact, mjVERSION_HEADER, mj_version, mjtCone, mjtDisableBit, mjtIntegrator};
use mujoco_rs::prelude::{MjData, MjModel, MjSpec, MjtGeomBase, MjtJoint, MjtObjBase, MjtSameFrame, MjtStage, SpecItem};
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

use super::engine::RobotSource;
use super::imperfections::JointTerms;
use super::scene::Scene;
use crate::algorithms::{forward_kinematics, frame_placement};
use crate::error::{Error, Result};
use crate::model::{Data, FrameId, FrameKind, JointKind, Model};

/// The MuJoCo version the crate `mujoco-rs` is written for (its `+mj-X.Y.Z`),
/// which `scripts/install_mujoco.sh` installs.
pub const MUJOCO_VERSION: &str = "3.17.0";

/// How far MuJoCo's placement of the controlled frame may be from the
/// controller's model at q = 0 before the URDF is refused (m).
const FRAME_TOLERANCE: f64 = 1e-9;

/// The contributions MuJoCo's forward dynamics must leave out to be the
/// lab's: contact, joint limits, friction loss, equality constraints,
/// springs and dampers.
const DISABLED: i32 = mjtDisableBit::mjDSBL_CONTACT as i32
    | mjtDisableBit::mjDSBL_LIMIT as i32
    | mjtDisableBit::mjDSBL_FRICTIONLOSS as i32
    | mjtDisableBit::mjDSBL_EQUALITY as i32
    | mjtDisableBit::mjDSBL_SPRING as i32
    | mjtDisableBit::mjDSBL_DAMPER as i32;

/// The name of the tool's collision sphere in MuJoCo's model.
pub(super) const TOOL_GEOM: &str = "tsc_tool";

/// MuJoCo's model and data of the robot, and where the controller's joints
/// and frame are in them.
#[derive(Debug, Clone)]
pub(super) struct MujocoEngine {
    data: MjData<Box<MjModel>>,
    /// Whether the model has a scene (then contact is on and the sensor
    /// reads the contact wrench).
    contact: bool,
    /// For each body: whether it is the controlled frame's body or below it
    /// (the contacts the sensor at the frame measures).
    sensed: Vec<bool>,
    /// The contact wrench at the controlled frame's origin of the last
    /// [`MujocoEngine::acceleration`]: force then moment, world axes.
    wrench: [f64; 6],
    /// `qpos` index of each joint of the controller's model (its order).
    qpos_adr: Vec<usize>,
    /// `qvel` index of each joint of the controller's model.
    dof_adr: Vec<usize>,
    /// The body whose origin is the controlled frame.
    body: usize,
    /// That body's own inertia as loaded (mass, centre of mass, principal
    /// axes, principal moments), which a payload adds to.
    own: BodyInertia,
    /// That body's `body_sameframe` as loaded.
    own_sameframe: MjtSameFrame,
    /// Whether `dof_armature` holds a step's diagonal (else zeros).
    armature_set: bool,
}

/// A body's inertia as MuJoCo keeps it: `body_mass`, `body_ipos`,
/// `body_iquat` (w, x, y, z), `body_inertia` (principal moments about the
/// centre of mass).
#[derive(Debug, Clone, Copy, PartialEq)]
struct BodyInertia {
    mass: f64,
    com: [f64; 3],
    quat: [f64; 4],
    moments: [f64; 3],
}

impl BodyInertia {
    /// The inertia with a point mass `m` at `p` (the body's frame) added:
    /// the mass summed, the centre of mass weighted, the inertia about the
    /// new centre by the parallel-axis theorem, then its principal axes.
    fn with_point_mass(&self, m: f64, p: [f64; 3]) -> Self {
        if m == 0.0 {
            return *self;
        }
        let (c, p) = (Vector3::from(self.com), Vector3::from(p));
        let total = self.mass + m;
        let c_new = (c * self.mass + p * m) / total;
        let [w, x, y, z] = self.quat;
        let r = UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z)).to_rotation_matrix().into_inner();
        let shift = |mass: f64, d: Vector3<f64>| (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * mass;
        let inertia =
            r * Matrix3::from_diagonal(&Vector3::from(self.moments)) * r.transpose() + shift(self.mass, c - c_new) + shift(m, p - c_new);
        let eig = inertia.symmetric_eigen();
        let mut axes = eig.eigenvectors;
        if axes.determinant() < 0.0 {
            axes.column_mut(2).neg_mut();
        }
        let q = UnitQuaternion::from_matrix(&axes);
        Self {
            mass: total,
            com: c_new.into(),
            quat: [q.w, q.i, q.j, q.k],
            moments: [eig.eigenvalues[0].max(0.0), eig.eigenvalues[1].max(0.0), eig.eigenvalues[2].max(0.0)],
        }
    }
}

/// The URDF text MuJoCo loads: `robot` with `lock_joints` fixed, without
/// visuals and collisions, and with the compiler option that keeps the
/// links on fixed joints.
fn mujoco_urdf(robot: &urdf_rs::Robot, lock_joints: &[String]) -> Result<String> {
    let mut robot = robot.clone();
    for link in &mut robot.links {
        link.visual.clear();
        link.collision.clear();
    }
    for name in lock_joints {
        let joint = robot
            .joints
            .iter_mut()
            .find(|j| &j.name == name && !matches!(j.joint_type, urdf_rs::JointType::Fixed))
            .ok_or_else(|| Error::Config(format!("`lock_joints`: the URDF `{}` has no movable joint `{name}`", robot.name)))?;
        joint.joint_type = urdf_rs::JointType::Fixed;
    }
    let xml = urdf_rs::write_to_string(&robot).map_err(|e| Error::UrdfParse(e.to_string()))?;
    let open = xml.find("<robot").and_then(|s| xml[s..].find('>').map(|e| s + e + 1));
    let Some(open) = open else {
        return Err(Error::UrdfParse(format!("the URDF `{}` written back has no <robot> element", robot.name)));
    };
    Ok(format!("{}<mujoco><compiler fusestatic=\"false\"/></mujoco>{}", &xml[..open], &xml[open..]))
}

/// MuJoCo's model of the URDF text `xml` with the scene's boxes fixed in
/// the world and the tool's collision sphere on body `link` (MjSpec: the
/// URDF parsed, the geoms added, then compiled). The boxes have the higher
/// contact priority, so a contact takes the box's friction; the sphere has
/// no mass (the URDF's inertias stay the model's). `Err` is MuJoCo's reason.
fn with_scene(xml: &str, scene: &Scene, link: &str) -> std::result::Result<MjModel, String> {
    scene.validate().map_err(|e| e.to_string())?;
    let mut spec = MjSpec::from_xml_string(xml).map_err(|e| e.to_string())?;
    let world = spec.world_body_mut();
    for b in &scene.boxes {
        let q = b.rotation();
        world
            .add_geom()
            .with_name(&b.name)
            .with_type(MjtGeomBase::mjGEOM_BOX)
            .with_size([0.5 * b.size[0], 0.5 * b.size[1], 0.5 * b.size[2]])
            .with_pos(b.pos)
            .with_quat([q.w, q.i, q.j, q.k])
            .with_friction([b.friction, 0.005, 0.0001])
            .with_priority(1);
    }
    let body = spec.body_mut(link).ok_or_else(|| format!("MuJoCo has no body `{link}` for the tool"))?;
    body.add_geom()
        .with_name(TOOL_GEOM)
        .with_type(MjtGeomBase::mjGEOM_SPHERE)
        .with_size([scene.tool_radius, 0.0, 0.0])
        .with_density(0.0)
        .with_priority(0);
    spec.compile().map_err(|e| e.to_string())
}

/// The URDF link whose origin is frame `frame` of `model`: the link of
/// that name, or the child link of the joint of that name.
fn frame_link(model: &Model, robot: &urdf_rs::Robot, frame: FrameId) -> Result<String> {
    let f = model.frames.get(frame).ok_or_else(|| Error::UnknownFrame { name: format!("#{frame}") })?;
    match f.kind {
        FrameKind::Body => Ok(f.name.clone()),
        FrameKind::Joint | FrameKind::FixedJoint => robot
            .joints
            .iter()
            .find(|j| j.name == f.name)
            .map(|j| j.child.link.clone())
            .ok_or_else(|| Error::UnknownFrame { name: f.name.clone() }),
    }
}

impl MujocoEngine {
    /// MuJoCo's model of `source` (the URDF `model` was built from), set up
    /// to compute the lab's dynamics, with the external force at frame
    /// `frame` and timestep `dt`. Refused, naming the robot, when MuJoCo
    /// cannot load the URDF or loads it into another robot than `model`.
    pub(super) fn new(model: &Model, source: RobotSource<'_>, frame: FrameId, dt: f64) -> Result<Self> {
        // SAFETY: mj_version only reads a constant of the library.
        let linked = unsafe { mj_version() } as u32;
        if linked != mjVERSION_HEADER {
            return Err(Error::Config(format!(
                "the MuJoCo library found at run time is version {linked}, this build needs {mjVERSION_HEADER} \
                 ({MUJOCO_VERSION}, which scripts/install_mujoco.sh installs)"
            )));
        }
        let robot = urdf_rs::read_from_string(source.urdf).map_err(|e| Error::UrdfParse(e.to_string()))?;
        let refuse = |why: String| Error::Config(format!("the mujoco engine cannot use the URDF `{}`: {why}", robot.name));
        let xml = mujoco_urdf(&robot, source.lock_joints)?;
        let link = frame_link(model, &robot, frame)?;
        let contact = !source.scene.is_empty();
        let mut m = if contact {
            with_scene(&xml, source.scene, &link).map_err(refuse)?
        } else {
            MjModel::from_xml_string(&xml).map_err(|e| refuse(e.to_string()))?
        };
        {
            let opt = m.opt_mut();
            opt.timestep = dt;
            opt.integrator = mjtIntegrator::mjINT_EULER as i32;
            opt.gravity = [model.gravity.x, model.gravity.y, model.gravity.z];
            if contact {
                // Contact on; each step's solution from scratch (no warm
                // start from an earlier step: a step depends on its state
                // alone); |f_t| ≤ μ f_n in every tangential direction.
                opt.disableflags |= (DISABLED & !(mjtDisableBit::mjDSBL_CONTACT as i32)) | mjtDisableBit::mjDSBL_WARMSTART as i32;
                opt.cone = mjtCone::mjCONE_ELLIPTIC as i32;
            } else {
                opt.disableflags |= DISABLED;
            }
        }
        m.dof_damping_mut().fill(0.0);
        m.dof_armature_mut().fill(0.0);
        m.dof_frictionloss_mut().fill(0.0);

        let nv = m.ffi().nv as usize;
        if nv != model.nv || m.ffi().nq as usize != model.nq {
            return Err(refuse(format!("MuJoCo made {nv} degrees of freedom of it, the controller's model has {}", model.nv)));
        }
        let (mut qpos_adr, mut dof_adr) = (Vec::with_capacity(nv), Vec::with_capacity(nv));
        for (j, name) in model.names.iter().enumerate().skip(1) {
            let id = m.name_to_id(MjtObjBase::mjOBJ_JOINT, name).ok_or_else(|| refuse(format!("MuJoCo has no joint `{name}`")))?;
            let want = match model.joints[j].kind {
                JointKind::Revolute => MjtJoint::mjJNT_HINGE,
                JointKind::Prismatic => MjtJoint::mjJNT_SLIDE,
            };
            if m.jnt_type()[id] != want {
                return Err(refuse(format!("MuJoCo made joint `{name}` a {:?}", m.jnt_type()[id])));
            }
            qpos_adr.push(m.jnt_qposadr()[id] as usize);
            dof_adr.push(m.jnt_dofadr()[id] as usize);
        }
        let body = m.name_to_id(MjtObjBase::mjOBJ_BODY, &link).ok_or_else(|| refuse(format!("MuJoCo has no body `{link}`")))?;
        let parents = m.body_parentid();
        let sensed: Vec<bool> = (0..parents.len())
            .map(|b| {
                let mut a = b;
                while a != 0 && a != body {
                    a = parents[a] as usize;
                }
                a == body
            })
            .collect();

        // The moving mass (bodies welded to the world do not count: the
        // controller's model merges them into the universe).
        let mass: f64 = m.body_mass().iter().zip(m.body_weldid()).filter(|(_, w)| **w != 0).map(|(m, _)| m).sum();
        let ours: f64 = model.inertias.iter().map(|i| i.mass).sum();
        if (mass - ours).abs() > 1e-9 * ours.max(1.0) {
            return Err(refuse(format!("MuJoCo's moving bodies weigh {mass} kg, the controller's model's {ours} kg")));
        }

        let own = BodyInertia {
            mass: m.body_mass()[body],
            com: m.body_ipos()[body],
            quat: m.body_iquat()[body],
            moments: m.body_inertia()[body],
        };
        let own_sameframe = m.body_sameframe()[body];
        let mut engine = Self {
            data: MjData::new(Box::new(m)),
            contact,
            sensed,
            wrench: [0.0; 6],
            qpos_adr,
            dof_adr,
            body,
            own,
            own_sameframe,
            armature_set: false,
        };
        // The controlled frame where the controller's model has it, at q = 0.
        let q0 = vec![0.0; model.nq];
        let mut data = Data::new(model);
        forward_kinematics(model, &mut data, &q0)?;
        let p = frame_placement(model, &mut data, frame).translation;
        engine.data.qpos_mut().fill(0.0);
        engine.data.fwd_position();
        let mp = Vector3::from(engine.data.xpos()[body]);
        if (mp - p).amax() > FRAME_TOLERANCE {
            return Err(refuse(format!(
                "MuJoCo puts `{link}` at {:?} at q = 0, the controller's model at {:?}",
                mp.as_slice(),
                p.as_slice()
            )));
        }
        Ok(engine)
    }

    /// The timestep (used by MuJoCo's constraint solver only: the
    /// integration is the simulator's).
    pub(super) fn set_timestep(&mut self, dt: f64) {
        self.data.model_opt_mut().timestep = dt;
    }

    /// A payload of `mass` kg at `com` (the controlled frame) on the
    /// controlled frame's body, added to the body's own inertia (0: the
    /// body as loaded). The values are checked by the settings.
    pub(super) fn set_payload(&mut self, mass: f64, com: [f64; 3]) {
        let b = self.own.with_point_mass(mass, com);
        // SAFETY: values of the model's arrays change, not their sizes.
        let m = unsafe { self.data.model_mut() };
        m.body_mass_mut()[self.body] = b.mass;
        m.body_ipos_mut()[self.body] = b.com;
        m.body_iquat_mut()[self.body] = b.quat;
        m.body_inertia_mut()[self.body] = b.moments;
        // MuJoCo takes a body whose inertia frame was its own frame when it
        // was compiled (`body_sameframe`) to have its centre of mass at its
        // origin, whatever `body_ipos` says: the payload's centre of mass
        // would be ignored. Loaded as it was for no payload, else computed.
        m.body_sameframe_mut()[self.body] = if mass == 0.0 { self.own_sameframe } else { MjtSameFrame::mjSAMEFRAME_NONE };
    }

    /// q̈ into `ddq` (the controller's joint order) at (q, q̇) under the motor
    /// torques `tau` and the force `f` (world axes) at the controlled
    /// frame's origin, with the joints' armature, damping and friction
    /// `joints` as the lab engine takes them (step `dt`): their diagonal as
    /// MuJoCo's `dof_armature`, their torque off `qfrc_applied`.
    /// Allocation-free; the inputs are finite (the simulator checks them),
    /// the output may not be.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn acceleration(
        &mut self,
        q: &[f64],
        v: &[f64],
        tau: &[f64],
        f: &Vector3<f64>,
        joints: &mut JointTerms,
        dt: f64,
        ddq: &mut [f64],
    ) {
        let d = &mut self.data;
        let qpos = d.qpos_mut();
        for (&a, &x) in self.qpos_adr.iter().zip(q) {
            qpos[a] = x;
        }
        let qvel = d.qvel_mut();
        for (&a, &x) in self.dof_adr.iter().zip(v) {
            qvel[a] = x;
        }
        if joints.has_diagonal() {
            let (diag, dissipation) = joints.prepare(v, dt);
            // SAFETY: values of the model's array change, not its size.
            let armature = unsafe { d.model_mut() }.dof_armature_mut();
            for (&a, &x) in self.dof_adr.iter().zip(diag) {
                armature[a] = x;
            }
            let applied = d.qfrc_applied_mut();
            for ((&a, &x), &c) in self.dof_adr.iter().zip(tau).zip(dissipation) {
                applied[a] = x - c;
            }
            self.armature_set = true;
        } else {
            if self.armature_set {
                // SAFETY: as above.
                unsafe { d.model_mut() }.dof_armature_mut().fill(0.0);
                self.armature_set = false;
            }
            let applied = d.qfrc_applied_mut();
            for (&a, &x) in self.dof_adr.iter().zip(tau) {
                applied[a] = x;
            }
        }
        d.fwd_position();
        let p = Vector3::from(d.xpos()[self.body]);
        let c = Vector3::from(d.xipos()[self.body]);
        let moment = (p - c).cross(f);
        d.xfrc_applied_mut()[self.body] = [f.x, f.y, f.z, moment.x, moment.y, moment.z];
        d.forward_skip(MjtStage::mjSTAGE_POS, false);
        let qacc = d.qacc();
        for (&a, out) in self.dof_adr.iter().zip(ddq.iter_mut()) {
            *out = qacc[a];
        }
        if self.contact {
            self.wrench = self.sensed_wrench(&p);
        }
    }

    /// The wrench the contacts exert on the controlled frame's body and
    /// the bodies below it, at the frame's origin `p`: force, then moment
    /// about `p`, world axes. A contact's force in its frame (normal, then
    /// two tangents) acts on its second geom's body; its opposite on the
    /// first's. Allocation-free.
    fn sensed_wrench(&self, p: &Vector3<f64>) -> [f64; 6] {
        let d = &self.data;
        let geom_body = d.model().geom_bodyid();
        let ffi = d.ffi();
        let contacts: &[mjContact] = if ffi.ncon > 0 && !ffi.contact.is_null() {
            // SAFETY: MuJoCo keeps `ncon` contacts at `contact` until the next
            // forward; `d` is borrowed for the slice's life.
            unsafe { std::slice::from_raw_parts(ffi.contact, ffi.ncon as usize) }
        } else {
            &[]
        };
        let (mut force, mut moment) = (Vector3::zeros(), Vector3::zeros());
        for (i, c) in contacts.iter().enumerate() {
            let on = |g: i32| usize::try_from(g).ok().and_then(|g| geom_body.get(g)).is_some_and(|&b| self.sensed[b as usize]);
            let sign = match (on(c.geom[0]), on(c.geom[1])) {
                (false, true) => 1.0,
                (true, false) => -1.0,
                _ => continue,
            };
            let Ok(local) = d.try_contact_force(i) else { continue };
            let rows = |v: &[f64]| {
                let f = &c.frame;
                Vector3::new(
                    f[0] * v[0] + f[3] * v[1] + f[6] * v[2],
                    f[1] * v[0] + f[4] * v[1] + f[7] * v[2],
                    f[2] * v[0] + f[5] * v[1] + f[8] * v[2],
                ) * sign
            };
            let f = rows(&local[..3]);
            force += f;
            moment += (Vector3::from(c.pos) - p).cross(&f) + rows(&local[3..]);
        }
        [force.x, force.y, force.z, moment.x, moment.y, moment.z]
    }

    /// The contact wrench at the controlled frame's origin of the last
    /// [`MujocoEngine::acceleration`] (force, moment; world axes; zero with
    /// no contact).
    pub(super) fn contact_wrench(&self) -> [f64; 6] {
        self.wrench
    }

    /// The world position of the controlled frame at the last
    /// [`MujocoEngine::acceleration`].
    #[allow(dead_code)]
    pub(super) fn frame_position(&self) -> Vector3<f64> {
        Vector3::from(self.data.xpos()[self.body])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algorithms::aba;

    const UR5: &str = include_str!("../../urdf/ur5.urdf");
    const Q0: [f64; 6] = [0.0, -1.0, 1.0, 0.5, 0.0, 0.5];

    /// No damping, friction or armature.
    fn none() -> JointTerms {
        JointTerms::new(6, &crate::sim::SimConfig::default()).unwrap()
    }

    fn ur5(frame: &str) -> (Model, MujocoEngine) {
        let model = Model::from_urdf_str(UR5).unwrap();
        let frame = model.frame_id(frame).unwrap();
        let engine = MujocoEngine::new(&model, RobotSource { urdf: UR5, lock_joints: &[], scene: &Scene::default() }, frame, 1e-3).unwrap();
        (model, engine)
    }

    #[test]
    fn mujocos_acceleration_is_the_lab_aba_with_the_force_at_the_frame_origin() {
        let (model, mut engine) = ur5("ee_link");
        let mut data = Data::new(&model);
        let v = [0.3, -0.2, 0.5, 1.0, -0.7, 0.4];
        let tau = [1.0, -20.0, -5.0, 0.5, 0.2, -0.1];
        let f = Vector3::new(20.0, -10.0, 30.0);
        // The lab's route: τ + J_linᵀ F, then ABA.
        let mut J = nalgebra::Matrix6xX::zeros(6);
        crate::algorithms::compute_frame_jacobian(
            &model,
            &mut data,
            &Q0,
            model.frame_id("ee_link").unwrap(),
            crate::algorithms::ReferenceFrame::LocalWorldAligned,
            &mut J,
        )
        .unwrap();
        let mut t = nalgebra::DVector::from_column_slice(&tau);
        t.gemv_tr(1.0, &J.fixed_rows::<3>(0), &f, 1.0);
        aba(&model, &mut data, &Q0, &v, t.as_slice()).unwrap();
        let mut ddq = [0.0; 6];
        engine.acceleration(&Q0, &v, &tau, &f, &mut none(), 1e-3, &mut ddq);
        let diff = (nalgebra::DVector::from_column_slice(&ddq) - &data.ddq).amax();
        assert!(diff < 1e-10, "q̈ differs by {diff}: {ddq:?} vs {}", data.ddq);
        // The force counts: without it q̈ moves by more than 1 rad/s².
        let mut free = [0.0; 6];
        engine.acceleration(&Q0, &v, &tau, &Vector3::zeros(), &mut none(), 1e-3, &mut free);
        assert!(free.iter().zip(&ddq).any(|(a, b)| (a - b).abs() > 1.0), "{free:?} vs {ddq:?}");
        // A frame named by its joint is the joint's child link.
        let (_, mut by_joint) = ur5("wrist_3_joint");
        by_joint.acceleration(&Q0, &v, &tau, &Vector3::zeros(), &mut none(), 1e-3, &mut ddq);
        let wrist = frame_placement(&model, &mut data, model.frame_id("wrist_3_link").unwrap()).translation;
        forward_kinematics(&model, &mut data, &Q0).unwrap();
        let wrist_q0 = frame_placement(&model, &mut data, model.frame_id("wrist_3_link").unwrap()).translation;
        assert!((by_joint.frame_position() - wrist_q0).amax() < 1e-12, "{} vs {wrist_q0} ({wrist})", by_joint.frame_position());
    }

    #[test]
    fn mujocos_euler_step_leaves_out_half_dt_squared_qacc() {
        // From rest, one step of dt: MuJoCo's Euler gives q1 = q0 + q̈ dt²
        // (q̇1 = q̈ dt, q1 = q0 + q̇1 dt); the lab's step q1 = q0 + q̇1 dt +
        // ½ dt² q̈ = q0 + 1.5 q̈ dt². The simulator applies the lab's step to
        // MuJoCo's q̈, so the difference is that of the integrators alone.
        let (_, mut engine) = ur5("ee_link");
        let dt = 1e-3;
        let mut ddq = [0.0; 6];
        engine.acceleration(&Q0, &[0.0; 6], &[0.0; 6], &Vector3::zeros(), &mut none(), 1e-3, &mut ddq);
        let d = &mut engine.data;
        d.qfrc_applied_mut().fill(0.0);
        d.xfrc_applied_mut()[engine.body] = [0.0; 6];
        d.qvel_mut().fill(0.0);
        for (&a, &q) in engine.qpos_adr.iter().zip(&Q0) {
            d.qpos_mut()[a] = q;
        }
        d.step();
        for i in 0..6 {
            let moved = d.qpos()[engine.qpos_adr[i]] - Q0[i];
            let (euler, lab) = (ddq[i] * dt * dt, 1.5 * ddq[i] * dt * dt);
            // Up to the rounding of q0 + a step of 1e-5 (|q0| ≤ 1: 2.2e-16).
            assert!((moved - euler).abs() <= 1e-15, "joint {i}: moved {moved}, q̈ dt² {euler}");
            assert!((moved - lab).abs() >= 0.5 * euler.abs() - 1e-15, "joint {i}: moved {moved}, 1.5 q̈ dt² {lab}");
        }
        // Joint 2 falls under gravity: 1.5 q̈ dt² and q̈ dt² differ by 0.5 q̈ dt².
        assert!(ddq[1].abs() > 1.0, "{ddq:?}");
    }

    #[test]
    fn a_urdf_mujoco_cannot_load_is_refused_naming_the_robot() {
        // A moving link without mass: the controller's model takes it (it
        // just adds nothing), MuJoCo refuses a moving body without inertia.
        let urdf = r#"<robot name="ghost_arm">
            <link name="base"/>
            <link name="arm"/>
            <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/>
              <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
        </robot>"#;
        let model = Model::from_urdf_str(urdf).unwrap();
        let frame = model.frame_id("arm").unwrap();
        let e = MujocoEngine::new(&model, RobotSource { urdf, lock_joints: &[], scene: &Scene::default() }, frame, 1e-3)
            .unwrap_err()
            .to_string();
        assert!(e.contains("the mujoco engine cannot use the URDF `ghost_arm`") && e.contains("mass"), "{e}");
        // The UR5 with a wrist inertia no body can have (izz > ixx + iyy):
        // positive definite, so the controller's model takes it; MuJoCo's
        // compiler does not.
        let at = UR5.find("<link name=\"wrist_3_link\"").unwrap();
        let impossible = format!("{}{}", &UR5[..at], UR5[at..].replacen(r#"izz="0.033822""#, r#"izz="0.33822""#, 1));
        let model = Model::from_urdf_str(&impossible).unwrap();
        let e = MujocoEngine::new(&model, RobotSource { urdf: &impossible, lock_joints: &[], scene: &Scene::default() }, 0, 1e-3)
            .unwrap_err()
            .to_string();
        assert!(e.contains("the mujoco engine cannot use the URDF `ur5`") && e.contains("inertia"), "{e}");
        // A locked joint that is not in the URDF is named.
        let e = MujocoEngine::new(
            &Model::from_urdf_str(UR5).unwrap(),
            RobotSource { urdf: UR5, lock_joints: &["elbow".into()], scene: &Scene::default() },
            0,
            1e-3,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("`elbow`"), "{e}");
    }

    #[test]
    fn a_model_that_is_not_the_controllers_is_refused() {
        // The controller's model with the elbow locked has 5 joints; MuJoCo
        // loading the whole URDF has 6.
        let robot = urdf_rs::read_from_string(UR5).unwrap();
        let model = Model::from_urdf_locked(&robot, &["elbow_joint".into()]).unwrap();
        let e = MujocoEngine::new(&model, RobotSource { urdf: UR5, lock_joints: &[], scene: &Scene::default() }, 0, 1e-3)
            .unwrap_err()
            .to_string();
        assert!(e.contains("6 degrees of freedom") && e.contains("has 5"), "{e}");
        // With the same joints locked they agree.
        assert!(MujocoEngine::new(
            &model,
            RobotSource { urdf: UR5, lock_joints: &["elbow_joint".into()], scene: &Scene::default() },
            0,
            1e-3
        )
        .is_ok());
    }
}
