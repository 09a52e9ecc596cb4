use nalgebra::{Matrix3, Rotation3, Vector3};

use super::{cross, mat3_mul, mat3_tr_vec, mat3_vec, Force, Motion};

/// A rigid transform `aMb`: the placement of frame *b* in frame *a*.
/// `rotation` maps *b* coordinates to *a* coordinates and `translation` is
/// the origin of *b* expressed in *a*, so a point maps as `p_a = R p_b + t`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Se3 {
    /// Rotation matrix, b to a.
    pub rotation: Matrix3<f64>,
    /// Origin of b in a \[m\].
    pub translation: Vector3<f64>,
}

impl Default for Se3 {
    fn default() -> Self {
        Self::identity()
    }
}

impl Se3 {
    /// The identity transform.
    #[inline]
    pub fn identity() -> Self {
        Self { rotation: Matrix3::identity(), translation: Vector3::zeros() }
    }

    /// From a rotation matrix and a translation.
    #[inline]
    pub fn new(rotation: Matrix3<f64>, translation: Vector3<f64>) -> Self {
        Self { rotation, translation }
    }

    /// From a translation and URDF roll-pitch-yaw angles
    /// (R = Rz(yaw)·Ry(pitch)·Rx(roll)).
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        let r = Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]);
        Self { rotation: *r.matrix(), translation: Vector3::new(xyz[0], xyz[1], xyz[2]) }
    }

    /// Composition `self * other` (aMb · bMc = aMc).
    #[inline]
    pub fn compose(&self, other: &Se3) -> Se3 {
        Se3 {
            rotation: mat3_mul(&self.rotation, &other.rotation),
            translation: mat3_vec(&self.rotation, &other.translation) + self.translation,
        }
    }

    /// The inverse transform (bMa).
    #[inline]
    pub fn inverse(&self) -> Se3 {
        let rt = self.rotation.transpose();
        Se3 { rotation: rt, translation: -(rt * self.translation) }
    }

    /// Maps a point from b to a.
    #[inline]
    pub fn act_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        mat3_vec(&self.rotation, p) + self.translation
    }

    /// Motion expressed in b → the same motion expressed in a.
    #[inline]
    pub fn act_motion(&self, m: &Motion) -> Motion {
        let w = mat3_vec(&self.rotation, &m.w);
        Motion { v: mat3_vec(&self.rotation, &m.v) + cross(&self.translation, &w), w }
    }

    /// Motion expressed in a → the same motion expressed in b.
    #[inline]
    pub fn act_inv_motion(&self, m: &Motion) -> Motion {
        let r = &self.rotation;
        Motion { v: mat3_tr_vec(r, &(m.v - cross(&self.translation, &m.w))), w: mat3_tr_vec(r, &m.w) }
    }

    /// Force expressed in b → the same force expressed in a.
    #[inline]
    pub fn act_force(&self, f: &Force) -> Force {
        let lin = mat3_vec(&self.rotation, &f.f);
        Force { f: lin, n: mat3_vec(&self.rotation, &f.n) + cross(&self.translation, &lin) }
    }

    /// Force expressed in a → the same force expressed in b.
    #[inline]
    pub fn act_inv_force(&self, f: &Force) -> Force {
        let r = &self.rotation;
        Force { f: mat3_tr_vec(r, &f.f), n: mat3_tr_vec(r, &(f.n - cross(&self.translation, &f.f))) }
    }
}

impl std::ops::Mul for Se3 {
    type Output = Se3;
    #[inline]
    fn mul(self, o: Se3) -> Se3 {
        self.compose(&o)
    }
}
