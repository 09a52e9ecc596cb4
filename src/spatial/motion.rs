use nalgebra::{Vector3, Vector6};

use super::{cross, Force};

/// A spatial motion vector (twist or spatial acceleration): linear part `v`
/// at the origin of the frame it is expressed in, angular part `w`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Motion {
    /// Linear velocity (or acceleration) of the frame origin [m/s].
    pub v: Vector3<f64>,
    /// Angular velocity (or acceleration) [rad/s].
    pub w: Vector3<f64>,
}

impl Motion {
    /// The zero motion.
    #[inline]
    pub fn zero() -> Self {
        Self { v: Vector3::zeros(), w: Vector3::zeros() }
    }

    /// From its linear and angular parts.
    #[inline]
    pub fn new(v: Vector3<f64>, w: Vector3<f64>) -> Self {
        Self { v, w }
    }

    /// Motion cross product `self × m` (Featherstone's crm).
    #[inline]
    pub fn cross(&self, m: &Motion) -> Motion {
        Motion { v: cross(&self.w, &m.v) + cross(&self.v, &m.w), w: cross(&self.w, &m.w) }
    }

    /// Force cross product `self ×* f` (Featherstone's crf).
    #[inline]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force { f: cross(&self.w, &f.f), n: cross(&self.w, &f.n) + cross(&self.v, &f.f) }
    }

    /// Power pairing `self · f`.
    #[inline]
    pub fn dot(&self, f: &Force) -> f64 {
        self.v.dot(&f.f) + self.w.dot(&f.n)
    }

    /// As a 6-vector [linear; angular].
    #[inline]
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(self.v.x, self.v.y, self.v.z, self.w.x, self.w.y, self.w.z)
    }
}

impl std::ops::Add for Motion {
    type Output = Motion;
    #[inline]
    fn add(self, o: Motion) -> Motion {
        Motion { v: self.v + o.v, w: self.w + o.w }
    }
}

impl std::ops::AddAssign for Motion {
    #[inline]
    fn add_assign(&mut self, o: Motion) {
        self.v += o.v;
        self.w += o.w;
    }
}

impl std::ops::Sub for Motion {
    type Output = Motion;
    #[inline]
    fn sub(self, o: Motion) -> Motion {
        Motion { v: self.v - o.v, w: self.w - o.w }
    }
}

impl std::ops::Mul<f64> for Motion {
    type Output = Motion;
    #[inline]
    fn mul(self, s: f64) -> Motion {
        Motion { v: self.v * s, w: self.w * s }
    }
}
