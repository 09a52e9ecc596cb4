use nalgebra::{DMatrix, DVector, Matrix6, Matrix6xX, Vector6};

use super::Model;
use crate::spatial::{Force, Motion, OriginInertia, Se3};

/// Every buffer and result of the algorithms, sized once for a [`Model`].
/// No algorithm allocates: they read and write these fields.
///
/// Per-joint quantities are indexed by joint (0 = universe) and expressed
/// in that joint's frame unless the name starts with `o` (world frame).
#[derive(Debug, Clone)]
pub struct Data {
    /// Placement of each joint in its parent joint frame (kept by the
    /// forward-kinematics functions, `compute_all_terms` and `aba`; `rnea`,
    /// `nonlinear_effects` and `generalized_gravity` write it only in part).
    pub liMi: Vec<Se3>,
    /// Placement of each joint in the world (kept by the forward-kinematics
    /// functions, `compute_all_terms` and `aba`; `compute_frame_jacobian`
    /// writes the frame's supporting joints only).
    pub oMi: Vec<Se3>,
    /// Placement of each frame in the world (see `update_frame_placements`).
    pub oMf: Vec<Se3>,
    /// Spatial velocity of each body, in its joint frame.
    pub v: Vec<Motion>,
    /// Spatial acceleration of each body (without gravity), in its joint frame.
    pub a: Vec<Motion>,
    /// Spatial acceleration of each body with gravity (a − a_g).
    pub a_gf: Vec<Motion>,
    /// Net spatial force transmitted by each joint, in its joint frame.
    pub f: Vec<Force>,
    /// Second force buffer (the gravity pass of `compute_all_terms`).
    pub f_g: Vec<Force>,
    /// Composite rigid-body inertia of each subtree, in its joint frame
    /// (about the joint origin), after `compute_all_terms`; `crba` uses it
    /// only to accumulate the children of a joint with several.
    pub Ycrb: Vec<OriginInertia>,
    /// Sine and cosine of each revolute joint's angle (the part of `liMi`
    /// that depends on q); (0, 1) for prismatic joints.
    pub jsc: Vec<(f64, f64)>,
    /// CRBA: the column Y꜀ᵢ·Sᵢ of each joint as [force; moment], carried
    /// from frame to frame up the tree.
    pub(crate) crb_F: Vec<[f64; 6]>,
    /// Motion subspace S of each joint in the world frame (at the world
    /// origin): the columns of `J`.
    pub oS: Vec<Motion>,
    /// Joint torques (RNEA).
    pub tau: DVector<f64>,
    /// Nonlinear effects h = C(q, v)v + g(q).
    pub nle: DVector<f64>,
    /// Generalized gravity g(q).
    pub g: DVector<f64>,
    /// Joint accelerations (ABA).
    pub ddq: DVector<f64>,
    /// Joint-space mass matrix (CRBA), both triangles filled.
    pub M: DMatrix<f64>,
    /// Joint Jacobian in the world frame (Pinocchio's WORLD convention: the
    /// linear rows are the velocity of the point at the world origin).
    pub J: Matrix6xX<f64>,
    /// Spatial velocity of each body in the world frame, at the world origin
    /// (ABA).
    pub ov: Vec<Motion>,
    /// Spatial acceleration of each body with gravity, in the world frame at
    /// the world origin (ABA).
    pub oa_gf: Vec<Motion>,
    /// ABA: articulated inertia of each body, in the world frame.
    pub Yaba: Vec<Matrix6<f64>>,
    /// ABA: bias force of each body.
    pub pA: Vec<Vector6<f64>>,
    /// ABA: U = Yaba·S.
    pub U: Vec<Vector6<f64>>,
    /// ABA: 1 / (Sᵀ U).
    pub Dinv: Vec<f64>,
    /// ABA: τ − Sᵀ pA.
    pub u: Vec<f64>,
}

impl Data {
    /// A workspace for `model`. This is the only place that allocates.
    pub fn new(model: &Model) -> Data {
        let nj = model.njoints;
        let nv = model.nv;
        Data {
            liMi: vec![Se3::identity(); nj],
            oMi: vec![Se3::identity(); nj],
            oMf: vec![Se3::identity(); model.frames.len()],
            v: vec![Motion::zero(); nj],
            a: vec![Motion::zero(); nj],
            a_gf: vec![Motion::zero(); nj],
            f: vec![Force::zero(); nj],
            f_g: vec![Force::zero(); nj],
            Ycrb: vec![OriginInertia::zero(); nj],
            jsc: vec![(0.0, 1.0); nj],
            crb_F: vec![[0.0; 6]; nj],
            oS: vec![Motion::zero(); nj],
            tau: DVector::zeros(nv),
            nle: DVector::zeros(nv),
            g: DVector::zeros(nv),
            ddq: DVector::zeros(nv),
            M: DMatrix::zeros(nv, nv),
            J: Matrix6xX::zeros(nv),
            ov: vec![Motion::zero(); nj],
            oa_gf: vec![Motion::zero(); nj],
            Yaba: vec![Matrix6::zeros(); nj],
            pA: vec![Vector6::zeros(); nj],
            U: vec![Vector6::zeros(); nj],
            Dinv: vec![0.0; nj],
            u: vec![0.0; nj],
        }
    }
}
