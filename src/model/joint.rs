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
            JointKind::Prismatic => Se3::new(
                joint_placement.rotation,
                joint_placement.translation + joint_placement.rotation * (self.axis.vector() * q),
            ),
        }
    }
}
