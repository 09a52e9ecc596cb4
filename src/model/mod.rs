//! The robot [`Model`] (what the robot *is*, immutable, built from a URDF)
//! and the [`Data`] workspace (every buffer the algorithms need).
//!
//! Joints are indexed as in Pinocchio: joint 0 is the *universe* (the URDF
//! root link, fixed in the world), movable joints are 1..`njoints`, in
//! depth-first order of the URDF tree (a link's child joints by name, as
//! Pinocchio orders them through urdfdom), and each
//! joint's parent has a smaller index. Every movable joint has one degree
//! of freedom: joint *i* owns coordinate `i - 1` of `q`, `v`, `tau`.
//!
//! Fixed joints are not joints of the model: the links behind them are
//! merged into the body of the nearest movable ancestor (their inertias are
//! added) and remain addressable as [`Frame`]s.

mod builtin;
mod data;
mod joint;
mod urdf;

pub use builtin::{load_model, load_model_locked, urdf_text, UR5_URDF};
pub use data::Data;
pub(crate) use joint::{crba_node_index, JointConst, KinPath, RevPath, Translation};
pub use joint::{Axis, JointKind, JointModel, Rot3};

use nalgebra::{DVector, Vector3};

use crate::error::{Error, Result};
use crate::spatial::{Inertia, OriginInertia, Se3};

/// Index of a joint in [`Model`] (0 = universe).
pub type JointId = usize;
/// Index of a frame in [`Model::frames`].
pub type FrameId = usize;

/// What a frame stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameKind {
    /// A URDF link.
    Body,
    /// A movable joint (its frame is the joint frame).
    Joint,
    /// A fixed URDF joint.
    FixedJoint,
}

/// An operational frame: a link or joint of the URDF, rigidly attached to
/// the body of joint `parent`.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// The URDF name of the link or joint.
    pub name: String,
    /// The joint whose body carries the frame (0 = universe).
    pub parent: JointId,
    /// Placement of the frame in the parent joint's frame (`jMf`).
    pub placement: Se3,
    /// Link, movable joint or fixed joint.
    pub kind: FrameKind,
}

/// Joint limits from the URDF, one entry per degree of freedom.
#[derive(Debug, Clone, PartialEq)]
pub struct Limits {
    /// Lower position limit [rad or m] (−∞ for continuous joints).
    pub lower: DVector<f64>,
    /// Upper position limit [rad or m] (+∞ for continuous joints).
    pub upper: DVector<f64>,
    /// Velocity limit [rad/s or m/s].
    pub velocity: DVector<f64>,
    /// Effort limit [N·m or N].
    pub effort: DVector<f64>,
}

/// A kinematic tree of 1-DoF joints with rigid bodies: what the robot is.
/// Built once (usually from a URDF, see [`Model::from_urdf_file`]) and never
/// mutated by an algorithm.
#[derive(Debug, Clone)]
pub struct Model {
    /// The URDF robot name.
    pub name: String,
    /// Number of position coordinates (= `nv`: all joints are 1-DoF).
    pub nq: usize,
    /// Number of velocity coordinates.
    pub nv: usize,
    /// Number of joints including the universe (`nv + 1`).
    pub njoints: usize,
    /// Joint names, `names[0] == "universe"`.
    pub names: Vec<String>,
    /// Parent joint of each joint (`parents[0] == 0`).
    pub parents: Vec<JointId>,
    /// Motion model of each joint (`joints[0]` is unused).
    pub joints: Vec<JointModel>,
    /// Placement of each joint frame in its parent joint frame at q = 0.
    pub jointPlacements: Vec<Se3>,
    /// Spatial inertia of each joint's body, in the joint frame.
    pub inertias: Vec<Inertia>,
    /// Operational frames: every link and joint of the URDF.
    pub frames: Vec<Frame>,
    /// Gravity acceleration in the world frame [m/s²]; default (0, 0, −9.81).
    pub gravity: Vector3<f64>,
    /// Joint limits.
    pub limits: Limits,
    /// For each joint, the movable joints from the root down to it
    /// (inclusive), in increasing order. `supports[0]` is empty.
    pub supports: Vec<Vec<JointId>>,
    /// Derived from `joints` and `jointPlacements` (fast paths for the
    /// algorithms); see [`Model::update_derived`].
    pub(crate) jconst: Vec<JointConst>,
    /// Derived from `inertias`: each body's inertia about its joint origin.
    pub(crate) body: Vec<OriginInertia>,
    /// Derived: `body` packed for CRBA as
    /// [m, h, I(0,0), I(1,1), I(2,2), I(1,2), I(0,2), I(0,1)].
    pub(crate) body_c: Vec<[f64; 10]>,
    /// Derived: `body` turned into the parent's orientation by the joint
    /// placement's rotation R (R I Rᵀ, R h; the origin stays at the joint),
    /// packed as `body_c`, for CRBA's leaf prismatic joints (whose axis in
    /// that orientation is `jconst[i].pr_dir`).
    pub(crate) body_pl_c: Vec<[f64; 10]>,
    /// Derived from `parents`: how each joint's subtree inertia reaches its
    /// parent in CRBA's backward pass (`tree::*` flags).
    pub(crate) crb_flow: Vec<u8>,
    /// Derived from `parents`: joint i's subtree is the joints
    /// `i..subtree_end[i]` (depth-first order).
    pub(crate) subtree_end: Vec<usize>,
}

/// Flags of [`Model::crb_flow`]. In depth-first order a joint's first child
/// is the next joint, so walking backwards it is handled just before its
/// parent and its composite inertia can be carried over in registers; the
/// other children accumulate in `Data::Ycrb` of the parent.
pub(crate) mod tree {
    /// The parent is the previous joint (and not the universe): carried.
    pub const CARRY_OUT: u8 = 1;
    /// Not carried, and the parent's last child: starts the accumulator.
    pub const MEM_FIRST: u8 = 2;
    /// Not carried, not the last child: adds to the accumulator.
    pub const MEM_ADD: u8 = 4;
    /// The next joint is a child (its inertia arrives carried).
    pub const CARRY_IN: u8 = 8;
    /// Some child other than the next joint (the accumulator is set).
    pub const MEM_IN: u8 = 16;
    /// The parent is a root joint (its parent is the universe).
    pub const TO_ROOT: u8 = 32;
    /// The parent is a root revolute joint about z (set by
    /// `Model::update_derived`, which knows the joints).
    pub const TO_ROOT_Z: u8 = 64;

    /// The flags of every joint from the parent indices (depth-first order).
    pub fn flows(parents: &[usize]) -> Vec<u8> {
        let n = parents.len();
        let mut out = vec![0u8; n];
        for i in 1..n {
            let p = parents[i];
            if p == 0 {
                continue;
            }
            if parents[p] == 0 {
                out[i] |= TO_ROOT;
            }
            if p + 1 == i {
                out[i] |= CARRY_OUT;
                out[p] |= CARRY_IN;
            } else {
                out[p] |= MEM_IN;
                let last = !(i + 1..n).any(|k| parents[k] == p);
                out[i] |= if last { MEM_FIRST } else { MEM_ADD };
            }
        }
        out
    }

    /// One past the last joint of each joint's subtree.
    pub fn ends(parents: &[usize]) -> Vec<usize> {
        let n = parents.len();
        (0..n).map(|i| if i == 0 { n } else { (i + 1..n).find(|&k| parents[k] < i).unwrap_or(n) }).collect()
    }
}

impl Model {
    /// Builds a model from URDF text. See [`Model::from_urdf_file`].
    pub fn from_urdf_str(text: &str) -> Result<Model> {
        let robot = urdf_rs::read_from_string(text).map_err(|e| Error::UrdfParse(e.to_string()))?;
        Model::from_urdf(&robot)
    }

    /// Builds a model from a URDF file.
    pub fn from_urdf_file(path: impl AsRef<std::path::Path>) -> Result<Model> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
        Model::from_urdf_str(&text)
    }

    /// Builds a model from a parsed URDF. Errors name the offending joint or
    /// link: unsupported joint types, missing links, loops, several roots,
    /// negative masses, inertias that are not positive definite.
    pub fn from_urdf(robot: &urdf_rs::Robot) -> Result<Model> {
        urdf::build(robot)
    }

    /// Builds a model from a parsed URDF with the movable joints named in
    /// `locked` made fixed at their zero position (Pinocchio's reduced
    /// model at q = 0): the links behind them are merged into the body of
    /// their parent and stay addressable as frames. A name that is not a
    /// movable joint of the URDF is an error naming it.
    pub fn from_urdf_locked(robot: &urdf_rs::Robot, locked: &[String]) -> Result<Model> {
        if locked.is_empty() {
            return Model::from_urdf(robot);
        }
        let mut robot = robot.clone();
        for name in locked {
            let joint = robot
                .joints
                .iter_mut()
                .find(|j| &j.name == name && !matches!(j.joint_type, urdf_rs::JointType::Fixed))
                .ok_or_else(|| Error::Config(format!("`lock_joints`: the URDF `{}` has no movable joint `{name}`", robot.name)))?;
            joint.joint_type = urdf_rs::JointType::Fixed;
        }
        Model::from_urdf(&robot)
    }

    /// Recomputes the constants the algorithms derive from `joints`,
    /// `jointPlacements` and `inertias`. The URDF builder calls it; call it
    /// again after editing those fields by hand.
    pub fn update_derived(&mut self) {
        self.jconst = self.joints.iter().zip(&self.jointPlacements).map(|(j, p)| JointConst::new(j, p)).collect();
        self.body = self.inertias.iter().map(OriginInertia::from).collect();
        let body_pl: Vec<OriginInertia> =
            self.body.iter().zip(&self.jointPlacements).map(|(b, pl)| b.transformed(&Se3::new(pl.rotation, Vector3::zeros()))).collect();
        let pack = |y: &OriginInertia| {
            let I = &y.I;
            [y.m, y.h.x, y.h.y, y.h.z, I[(0, 0)], I[(1, 1)], I[(2, 2)], I[(1, 2)], I[(0, 2)], I[(0, 1)]]
        };
        self.body_c = self.body.iter().map(pack).collect();
        self.body_pl_c = body_pl.iter().map(pack).collect();
        self.crb_flow = tree::flows(&self.parents);
        for (flow, &p) in self.crb_flow.iter_mut().zip(&self.parents) {
            if *flow & tree::TO_ROOT != 0 && self.jconst[p].revolute && self.jconst[p].axis_k == 2 {
                *flow |= tree::TO_ROOT_Z;
            }
        }
        self.subtree_end = tree::ends(&self.parents);
    }

    /// The same model with another gravity vector.
    pub fn with_gravity(mut self, gravity: Vector3<f64>) -> Model {
        self.gravity = gravity;
        self
    }

    /// Index of the frame named `name` (a URDF link or joint name).
    pub fn frame_id(&self, name: &str) -> Result<FrameId> {
        self.frames.iter().position(|f| f.name == name).ok_or_else(|| Error::UnknownFrame { name: name.to_string() })
    }

    /// Index of the movable joint named `name`.
    pub fn joint_id(&self, name: &str) -> Option<JointId> {
        self.names.iter().skip(1).position(|n| n == name).map(|i| i + 1)
    }

    /// Names of the movable joints, in coordinate order.
    pub fn joint_names(&self) -> &[String] {
        &self.names[1..]
    }

    /// Index in `q`/`v` of joint `j` (j ≥ 1).
    #[inline]
    pub fn idx_v(&self, j: JointId) -> usize {
        j - 1
    }

    /// Checks that a vector has `nv` entries, all finite.
    pub fn check_vector(&self, what: &'static str, x: &[f64]) -> Result<()> {
        if x.len() != self.nv {
            return Err(Error::SizeMismatch { what, got: x.len(), expected: self.nv });
        }
        if x.iter().any(|v| !v.is_finite()) {
            return Err(Error::NonFinite { what: what.to_string() });
        }
        Ok(())
    }
}
