use nalgebra::{Matrix3, Vector3};

use crate::spatial::{Motion, Se3};

/// The axis of a joint, with fast paths for the coordinate axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Axis {
    /// +x
    X,
    /// +y
    Y,
    /// +z
    Z,
    /// Any other unit vector.
    General(Vector3<f64>),
}

impl Axis {
    /// From a unit vector; coordinate axes get the fast path.
    pub fn from_unit(a: Vector3<f64>) -> Axis {
        if a == Vector3::x() {
            Axis::X
        } else if a == Vector3::y() {
            Axis::Y
        } else if a == Vector3::z() {
            Axis::Z
        } else {
            Axis::General(a)
        }
    }

    /// The unit vector.
    #[inline]
    pub fn vector(&self) -> Vector3<f64> {
        match self {
            Axis::X => Vector3::x(),
            Axis::Y => Vector3::y(),
            Axis::Z => Vector3::z(),
            Axis::General(a) => *a,
        }
    }

    /// `R * Rot(axis, angle)` given the angle's sine and cosine.
    #[inline]
    pub fn rotate_right(&self, r: &Matrix3<f64>, s: f64, c: f64) -> Matrix3<f64> {
        let c0 = r.column(0).into_owned();
        let c1 = r.column(1).into_owned();
        let c2 = r.column(2).into_owned();
        match self {
            Axis::X => Matrix3::from_columns(&[c0, c1 * c + c2 * s, c2 * c - c1 * s]),
            Axis::Y => Matrix3::from_columns(&[c0 * c - c2 * s, c1, c0 * s + c2 * c]),
            Axis::Z => Matrix3::from_columns(&[c0 * c + c1 * s, c1 * c - c0 * s, c2]),
            Axis::General(a) => r * rodrigues(a, s, c),
        }
    }
}

/// Rotation matrix about unit axis `a` by the angle with sine `s`, cosine `c`.
#[inline]
pub fn rodrigues(a: &Vector3<f64>, s: f64, c: f64) -> Matrix3<f64> {
    let k = crate::spatial::skew(a);
    Matrix3::identity() + k * s + k * k * (1.0 - c)
}

/// What a joint does with its one coordinate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis (URDF `revolute` or `continuous`).
    Revolute,
    /// Translation along the axis (URDF `prismatic`).
    Prismatic,
}

/// A 1-DoF joint: its kind and its unit axis in the joint frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointModel {
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Unit axis, in the joint frame.
    pub axis: Axis,
}

impl JointModel {
    /// The motion subspace S (a unit twist in the joint frame).
    #[inline]
    pub fn motion_subspace(&self) -> Motion {
        match self.kind {
            JointKind::Revolute => Motion::new(Vector3::zeros(), self.axis.vector()),
            JointKind::Prismatic => Motion::new(self.axis.vector(), Vector3::zeros()),
        }
    }

    /// `Sᵀ f`: the component of wrench `f` that the joint transmits.
    #[inline]
    pub fn project(&self, f: &crate::spatial::Force) -> f64 {
        let x = match self.kind {
            JointKind::Revolute => &f.n,
            JointKind::Prismatic => &f.f,
        };
        match self.axis {
            Axis::X => x.x,
            Axis::Y => x.y,
            Axis::Z => x.z,
            Axis::General(a) => a.dot(x),
        }
    }

    /// `S * qd`.
    #[inline]
    pub fn motion(&self, qd: f64) -> Motion {
        self.motion_subspace() * qd
    }

    /// `liMi = jointPlacement * jMj(q)`: the joint frame placement in its
    /// parent frame at coordinate `q`.
    #[inline]
    pub fn placement(&self, joint_placement: &Se3, q: f64) -> Se3 {
        match self.kind {
            JointKind::Revolute => {
                let (s, c) = q.sin_cos();
                Se3::new(self.axis.rotate_right(&joint_placement.rotation, s, c), joint_placement.translation)
            }
            JointKind::Prismatic => {
                Se3::new(joint_placement.rotation, joint_placement.translation + joint_placement.rotation * (self.axis.vector() * q))
            }
        }
    }
}

/// A rotation with fast paths: the identity, a rotation about a coordinate
/// axis (given by its sine and cosine), or a general matrix. Joint
/// placements and joint motions of real arms are nearly always one of the
/// first two, and then products with them only mix two columns (or rows).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rot3 {
    /// No rotation.
    Identity,
    /// About +x: (sin, cos).
    X(f64, f64),
    /// About +y: (sin, cos).
    Y(f64, f64),
    /// About +z: (sin, cos).
    Z(f64, f64),
    /// Anything else.
    General(Matrix3<f64>),
}

impl Rot3 {
    /// Recognises the identity and coordinate-axis rotations exactly (same
    /// entries, so the fast paths compute the same numbers).
    pub fn from_matrix(r: &Matrix3<f64>) -> Rot3 {
        if *r == Matrix3::identity() {
            return Rot3::Identity;
        }
        let e = |i: usize, j: usize| r[(i, j)];
        // Axis k: row k and column k are the unit vector e_k.
        let unit = |k: usize| (0..3).all(|j| e(k, j) == if j == k { 1.0 } else { 0.0 } && e(j, k) == if j == k { 1.0 } else { 0.0 });
        if unit(0) && e(1, 1) == e(2, 2) && e(2, 1) == -e(1, 2) {
            return Rot3::X(e(2, 1), e(1, 1));
        }
        if unit(1) && e(0, 0) == e(2, 2) && e(0, 2) == -e(2, 0) {
            return Rot3::Y(e(0, 2), e(0, 0));
        }
        if unit(2) && e(0, 0) == e(1, 1) && e(1, 0) == -e(0, 1) {
            return Rot3::Z(e(1, 0), e(0, 0));
        }
        Rot3::General(*r)
    }

    /// The rotation about `axis` by the angle with sine `s` and cosine `c`.
    #[inline]
    pub fn about(axis: &Axis, s: f64, c: f64) -> Rot3 {
        match axis {
            Axis::X => Rot3::X(s, c),
            Axis::Y => Rot3::Y(s, c),
            Axis::Z => Rot3::Z(s, c),
            Axis::General(a) => Rot3::General(rodrigues(a, s, c)),
        }
    }

    /// The matrix.
    #[inline]
    pub fn matrix(&self) -> Matrix3<f64> {
        match *self {
            Rot3::Identity => Matrix3::identity(),
            Rot3::X(s, c) => Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c),
            Rot3::Y(s, c) => Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c),
            Rot3::Z(s, c) => Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
            Rot3::General(r) => r,
        }
    }

    /// `m * self`: mixes two columns of `m` for an axis rotation.
    #[inline(always)]
    pub fn right_mul(&self, m: &Matrix3<f64>) -> Matrix3<f64> {
        let col = |k: usize| m.column(k).into_owned();
        match *self {
            Rot3::Identity => *m,
            Rot3::X(s, c) => {
                let (c1, c2) = (col(1), col(2));
                Matrix3::from_columns(&[col(0), c1 * c + c2 * s, c2 * c - c1 * s])
            }
            Rot3::Y(s, c) => {
                let (c0, c2) = (col(0), col(2));
                Matrix3::from_columns(&[c0 * c - c2 * s, col(1), c0 * s + c2 * c])
            }
            Rot3::Z(s, c) => {
                let (c0, c1) = (col(0), col(1));
                Matrix3::from_columns(&[c0 * c + c1 * s, c1 * c - c0 * s, col(2)])
            }
            Rot3::General(r) => crate::spatial::mat3_mul(m, &r),
        }
    }

    /// `self * v`.
    #[inline]
    pub fn mul_vec(&self, v: &Vector3<f64>) -> Vector3<f64> {
        match *self {
            Rot3::Identity => *v,
            Rot3::X(s, c) => Vector3::new(v.x, c * v.y - s * v.z, s * v.y + c * v.z),
            Rot3::Y(s, c) => Vector3::new(c * v.x + s * v.z, v.y, c * v.z - s * v.x),
            Rot3::Z(s, c) => Vector3::new(c * v.x - s * v.y, s * v.x + c * v.y, v.z),
            Rot3::General(r) => crate::spatial::mat3_vec(&r, v),
        }
    }

    /// `selfᵀ * v`.
    #[inline]
    pub fn tr_mul_vec(&self, v: &Vector3<f64>) -> Vector3<f64> {
        match *self {
            Rot3::Identity => *v,
            Rot3::X(s, c) => Vector3::new(v.x, c * v.y + s * v.z, c * v.z - s * v.y),
            Rot3::Y(s, c) => Vector3::new(c * v.x - s * v.z, v.y, s * v.x + c * v.z),
            Rot3::Z(s, c) => Vector3::new(c * v.x + s * v.y, c * v.y - s * v.x, v.z),
            Rot3::General(r) => crate::spatial::mat3_tr_vec(&r, v),
        }
    }
}

/// The fast path of the kinematic recursions for a joint (forward
/// kinematics and the joint operations of RNEA, gravity, all terms):
/// revolute about coordinate axis x, y or z (`Rx`: placement rotation the
/// identity; `RxAboutY`: about y by any angle; `RxQuarterY` / `…Neg`: a
/// quarter turn of sine +1 / −1 about y; `RxAboutX`: about the joint's own
/// axis, kept as two rotations: folding them into one rotation by θ + q
/// would round differently, and the lab's divergent runs amplify that),
/// prismatic along ±x, ±y or ±z with the placement rotation the identity or
/// about a coordinate axis (`PxAboutY`; the identity counts as about x), or
/// `General`. The discriminants are the byte the recursions match on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub(crate) enum KinPath {
    General = 0,
    Rx = 1,
    RxAboutY = 2,
    RxAboutZ = 3,
    RxQuarterY = 4,
    RxQuarterYNeg = 5,
    RxQuarterZ = 6,
    RxQuarterZNeg = 7,
    Ry = 8,
    RyAboutZ = 9,
    RyAboutX = 10,
    RyQuarterZ = 11,
    RyQuarterZNeg = 12,
    RyQuarterX = 13,
    RyQuarterXNeg = 14,
    Rz = 15,
    RzAboutX = 16,
    RzAboutY = 17,
    RzQuarterX = 18,
    RzQuarterXNeg = 19,
    RzQuarterY = 20,
    RzQuarterYNeg = 21,
    PxAboutX = 22,
    PxAboutY = 23,
    PxAboutZ = 24,
    PyAboutX = 25,
    PyAboutY = 26,
    PyAboutZ = 27,
    PzAboutX = 28,
    PzAboutY = 29,
    PzAboutZ = 30,
    RxAboutX = 31,
    RyAboutY = 32,
    RzAboutZ = 33,
}

impl KinPath {
    /// Every path, by discriminant.
    const ALL: [KinPath; 34] = [
        KinPath::General,
        KinPath::Rx,
        KinPath::RxAboutY,
        KinPath::RxAboutZ,
        KinPath::RxQuarterY,
        KinPath::RxQuarterYNeg,
        KinPath::RxQuarterZ,
        KinPath::RxQuarterZNeg,
        KinPath::Ry,
        KinPath::RyAboutZ,
        KinPath::RyAboutX,
        KinPath::RyQuarterZ,
        KinPath::RyQuarterZNeg,
        KinPath::RyQuarterX,
        KinPath::RyQuarterXNeg,
        KinPath::Rz,
        KinPath::RzAboutX,
        KinPath::RzAboutY,
        KinPath::RzQuarterX,
        KinPath::RzQuarterXNeg,
        KinPath::RzQuarterY,
        KinPath::RzQuarterYNeg,
        KinPath::PxAboutX,
        KinPath::PxAboutY,
        KinPath::PxAboutZ,
        KinPath::PyAboutX,
        KinPath::PyAboutY,
        KinPath::PyAboutZ,
        KinPath::PzAboutX,
        KinPath::PzAboutY,
        KinPath::PzAboutZ,
        KinPath::RxAboutX,
        KinPath::RyAboutY,
        KinPath::RzAboutZ,
    ];
}

/// The placement translation of a joint, as its fast paths read it: along
/// one coordinate axis only, zero, or anywhere.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub(crate) enum Translation {
    /// Along x only.
    AlongX = 0,
    /// Along y only.
    AlongY = 1,
    /// Along z only.
    AlongZ = 2,
    /// Anywhere.
    General = 3,
    /// Zero.
    Zero = 4,
}

/// CRBA's kind of revolute joint: about coordinate axis x, y or z, with
/// the placement rotation about x, y or z (`XAboutY`: the joint about x,
/// its placement about y) or the identity (`XIdentity`); `General` for any
/// other joint. The discriminant is the code [`crba_node_index`] takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub(crate) enum RevPath {
    General = 0,
    XAboutX = 1,
    XAboutY = 2,
    XAboutZ = 3,
    XIdentity = 4,
    YAboutX = 5,
    YAboutY = 6,
    YAboutZ = 7,
    YIdentity = 8,
    ZAboutX = 9,
    ZAboutY = 10,
    ZAboutZ = 11,
    ZIdentity = 12,
}

impl RevPath {
    /// Every path, by discriminant.
    const ALL: [RevPath; 13] = [
        RevPath::General,
        RevPath::XAboutX,
        RevPath::XAboutY,
        RevPath::XAboutZ,
        RevPath::XIdentity,
        RevPath::YAboutX,
        RevPath::YAboutY,
        RevPath::YAboutZ,
        RevPath::YIdentity,
        RevPath::ZAboutX,
        RevPath::ZAboutY,
        RevPath::ZAboutZ,
        RevPath::ZIdentity,
    ];
}

/// Per-joint constants derived from `Model::joints` and
/// `Model::jointPlacements` when the model is built.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct JointConst {
    /// Rotation of the joint placement, with fast paths.
    pub(crate) pl_rot: Rot3,
    /// Translation of the joint placement.
    pub(crate) pl_t: Vector3<f64>,
    /// Coordinate index of the joint axis (0, 1, 2), or 3 for a general axis.
    pub(crate) axis_k: usize,
    /// Revolute (true) or prismatic.
    pub(crate) revolute: bool,
    /// CRBA's kind of revolute joint.
    pub(crate) code: RevPath,
    /// Sine and cosine of the placement rotation when it is about a
    /// coordinate axis.
    pub(crate) pl_sc: (f64, f64),
    /// The placement translation of a revolute joint (`General` for a
    /// prismatic one).
    pub(crate) t_axis: Translation,
    /// ±1 when the placement rotation is a quarter turn about a coordinate
    /// axis (sine ±1 and |cosine| < QUARTER_TOL, as parsed from rpy ±π/2), its
    /// sine's sign; otherwise 0. CRBA then rotates by a signed permutation
    /// (the cosine taken as 0: the rotation differs by at most QUARTER_TOL rad, far
    /// below the 1e-9 to which the dynamics match Pinocchio; rpy ±π/2 parses
    /// to cos ≈ 6e-17).
    pub(crate) pl_quarter: f64,
    /// The fast path of the kinematic recursions.
    pub(crate) kin: KinPath,
    /// The placement translation.
    pub(crate) t_kind: Translation,
    /// Prismatic joint: the sign of its axis (±e_k) and its direction in
    /// the parent joint frame (placement rotation times the axis).
    pub(crate) pr_sign: f64,
    /// See `pr_sign`.
    pub(crate) pr_dir: Vector3<f64>,
    /// CRBA's fast path for this joint, the byte its dispatch matches on:
    /// [`crba_node_index`] of `code`, quarter turn and `t_axis`, or 0
    /// (none) when `code` is `General`.
    pub(crate) crba_node: u8,
}

/// The index of CRBA's fast path for fast-path code `code` (1..=12),
/// quarter turn `quarter` and translation axis `t_axis` (0..=4).
pub(crate) const fn crba_node_index(code: u8, quarter: bool, t_axis: u8) -> usize {
    (code as usize * 2 + quarter as usize) * 5 + t_axis as usize
}

/// A placement rotation whose cosine is below this (and sine ±1 within
/// it) is taken as an exact quarter turn: rpy ±π/2 in a URDF gives a cosine
/// of 6·10⁻¹⁷, and treating it as 0 changes results by that much. A URDF
/// angle written to 9 digits (1.570796325, cosine 1.8·10⁻⁹) stays general.
pub(crate) const QUARTER_TOL: f64 = 1e-15;

impl JointConst {
    /// From the joint model and its placement.
    pub(crate) fn new(jm: &JointModel, placement: &Se3) -> JointConst {
        let pl_rot = Rot3::from_matrix(&placement.rotation);
        let (pl, pl_sc) = match pl_rot {
            Rot3::Identity => (Some(3u8), (0.0, 1.0)),
            Rot3::X(s, c) => (Some(0), (s, c)),
            Rot3::Y(s, c) => (Some(1), (s, c)),
            Rot3::Z(s, c) => (Some(2), (s, c)),
            Rot3::General(_) => (None, (0.0, 1.0)),
        };
        let k = match jm.axis {
            Axis::X => Some(0u8),
            Axis::Y => Some(1),
            Axis::Z => Some(2),
            Axis::General(_) => None,
        };
        let code = match (jm.kind, k, pl) {
            (JointKind::Revolute, Some(k), Some(pl)) => RevPath::ALL[usize::from(1 + 4 * k + pl)],
            _ => RevPath::General,
        };
        let t = placement.translation;
        let nz: Vec<usize> = (0..3).filter(|&k| t[k] != 0.0).collect();
        let along = [Translation::AlongX, Translation::AlongY, Translation::AlongZ];
        let t_kind = match nz.len() {
            0 => Translation::Zero,
            1 => along[nz[0]],
            _ => Translation::General,
        };
        let t_axis = if jm.kind == JointKind::Revolute { t_kind } else { Translation::General };
        let pl_quarter = match pl {
            Some(k) if k < 3 && pl_sc.1.abs() < QUARTER_TOL && (pl_sc.0.abs() - 1.0).abs() < QUARTER_TOL => pl_sc.0.signum(),
            _ => 0.0,
        };
        let kin = KinPath::ALL[usize::from(Self::kin_code(jm, &pl_rot))];
        let av = jm.axis.vector();
        let pr_sign = av.iter().copied().find(|x| x.abs() == 1.0).unwrap_or(1.0);
        let crba_node = if code == RevPath::General { 0 } else { crba_node_index(code as u8, pl_quarter != 0.0, t_axis as u8) as u8 };
        JointConst {
            pl_quarter,
            crba_node,
            code,
            pl_sc,
            t_axis,
            kin,
            t_kind,
            pr_sign,
            pr_dir: placement.rotation * jm.axis.vector(),
            pl_rot,
            pl_t: placement.translation,
            axis_k: match jm.axis {
                Axis::X => 0,
                Axis::Y => 1,
                Axis::Z => 2,
                Axis::General(_) => 3,
            },
            revolute: jm.kind == JointKind::Revolute,
        }
    }

    /// The discriminant of [`KinPath`]. Revolute about coordinate axis K:
    /// `1 + 7K + v`, with v = 0 when the placement rotation is the
    /// identity, 1 or 2 when it is about axis (K + 1) % 3 or (K + 2) % 3 by
    /// any angle, 3/4 (5/6) for a quarter turn of sine +1/−1 about
    /// (K + 1) % 3 ((K + 2) % 3); `31 + K` when it is about K itself (two
    /// rotations about K, as the general angle: folding them into one
    /// rotation by θ + q would round differently, and the lab's divergent
    /// runs amplify that). Prismatic along ±e_A with the placement rotation
    /// the identity or about axis P: `22 + 3A + P`. Anything else: 0.
    pub(crate) fn kin_code(jm: &JointModel, pl_rot: &Rot3) -> u8 {
        let about = match *pl_rot {
            Rot3::Identity => Some((0usize, 0.0, 1.0)),
            Rot3::X(s, c) => Some((0, s, c)),
            Rot3::Y(s, c) => Some((1, s, c)),
            Rot3::Z(s, c) => Some((2, s, c)),
            Rot3::General(_) => None,
        };
        let Some((pk, s, c)) = about else { return 0 };
        let unit_axis = |a: &Vector3<f64>| (0..3).find(|&k| a[k].abs() == 1.0 && (0..3).all(|j| j == k || a[j] == 0.0));
        match jm.kind {
            JointKind::Revolute => {
                let k = match jm.axis {
                    Axis::X => 0usize,
                    Axis::Y => 1,
                    Axis::Z => 2,
                    Axis::General(_) => return 0,
                };
                let base = 1 + 7 * k as u8;
                if *pl_rot == Rot3::Identity {
                    return base;
                }
                if pk == k {
                    return 31 + k as u8;
                }
                let second = u8::from(pk != (k + 1) % 3);
                if c.abs() < QUARTER_TOL && (s.abs() - 1.0).abs() < QUARTER_TOL {
                    base + 3 + 2 * second + u8::from(s < 0.0)
                } else {
                    base + 1 + second
                }
            }
            JointKind::Prismatic => match unit_axis(&jm.axis.vector()) {
                Some(a) => 22 + 3 * a as u8 + pk as u8,
                None => 0,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_path_tables_are_in_discriminant_order() {
        // JointConst::new looks a path up by its discriminant.
        assert!(KinPath::ALL.iter().enumerate().all(|(i, p)| *p as usize == i), "{:?}", KinPath::ALL);
        assert!(RevPath::ALL.iter().enumerate().all(|(i, p)| *p as usize == i), "{:?}", RevPath::ALL);
        assert_eq!((KinPath::RyQuarterXNeg as u8, KinPath::PzAboutY as u8, RevPath::ZIdentity as u8), (14, 29, 12));
    }

    #[test]
    fn a_ur5_shoulder_pan_joint_takes_the_revolute_z_path() {
        // The UR5's first joint: about z, its placement a translation
        // along z only.
        let jm = JointModel { kind: JointKind::Revolute, axis: Axis::Z };
        let jc = JointConst::new(&jm, &Se3::new(Matrix3::identity(), Vector3::new(0.0, 0.0, 0.089159)));
        assert_eq!((jc.kin, jc.code, jc.t_kind, jc.t_axis), (KinPath::Rz, RevPath::ZIdentity, Translation::AlongZ, Translation::AlongZ));
        // The same about x with a quarter turn about y: its own paths.
        let quarter = Matrix3::new(0.0, 0.0, 1.0, 0.0, 1.0, 0.0, -1.0, 0.0, 0.0);
        let jm = JointModel { kind: JointKind::Revolute, axis: Axis::X };
        let jc = JointConst::new(&jm, &Se3::new(quarter, Vector3::new(0.1, 0.2, 0.0)));
        assert_eq!((jc.kin, jc.code, jc.t_kind), (KinPath::RxQuarterY, RevPath::XAboutY, Translation::General));
        assert_eq!(jc.crba_node as usize, crba_node_index(RevPath::XAboutY as u8, true, Translation::General as u8));
    }
}
