use nalgebra::{Matrix3, Matrix6, Vector3};

use super::{skew, Force, Motion, Se3};

/// A rigid-body spatial inertia, stored as mass `m`, centre of mass `c`
/// (in the frame the inertia is expressed in) and rotational inertia `I_c`
/// about the centre of mass, with that frame's axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertia {
    /// Mass [kg].
    pub mass: f64,
    /// Centre of mass [m].
    pub lever: Vector3<f64>,
    /// Rotational inertia about the centre of mass [kg·m²].
    pub inertia: Matrix3<f64>,
}

impl Default for Inertia {
    fn default() -> Self {
        Self::zero()
    }
}

impl Inertia {
    /// The inertia of nothing.
    #[inline]
    pub fn zero() -> Self {
        Self { mass: 0.0, lever: Vector3::zeros(), inertia: Matrix3::zeros() }
    }

    /// From mass, centre of mass and rotational inertia about the centre of
    /// mass.
    pub fn new(mass: f64, lever: Vector3<f64>, inertia: Matrix3<f64>) -> Self {
        Self { mass, lever, inertia }
    }

    /// The spatial momentum `I·v` of a body moving with twist `v`.
    #[inline]
    pub fn mul_motion(&self, v: &Motion) -> Force {
        let f = (v.v - self.lever.cross(&v.w)) * self.mass;
        Force { f, n: self.inertia * v.w + self.lever.cross(&f) }
    }

    /// `v ×* (I·v)`, the velocity-product force of RNEA.
    #[inline]
    pub fn vxiv(&self, v: &Motion) -> Force {
        v.cross_force(&self.mul_motion(v))
    }

    /// The same inertia expressed in frame a, given aMb (self is in b).
    #[inline]
    pub fn transformed(&self, aMb: &Se3) -> Inertia {
        let r = &aMb.rotation;
        Inertia {
            mass: self.mass,
            lever: r * self.lever + aMb.translation,
            inertia: r * self.inertia * r.transpose(),
        }
    }

    /// The inertia of the union of two bodies expressed in the same frame.
    pub fn add(&self, o: &Inertia) -> Inertia {
        let m = self.mass + o.mass;
        if m <= 0.0 {
            return Inertia { mass: 0.0, lever: Vector3::zeros(), inertia: self.inertia + o.inertia };
        }
        let c = (self.lever * self.mass + o.lever * o.mass) / m;
        let d1 = self.lever - c;
        let d2 = o.lever - c;
        let shift = |d: &Vector3<f64>, mass: f64| -> Matrix3<f64> {
            (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * mass
        };
        Inertia {
            mass: m,
            lever: c,
            inertia: self.inertia + o.inertia + shift(&d1, self.mass) + shift(&d2, o.mass),
        }
    }

    /// The 6×6 spatial inertia matrix at the frame origin, [linear; angular].
    pub fn matrix(&self) -> Matrix6<f64> {
        let m = self.mass;
        let cx = skew(&self.lever);
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0).copy_from(&(Matrix3::identity() * m));
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-cx * m));
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(cx * m));
        out.fixed_view_mut::<3, 3>(3, 3).copy_from(&(self.inertia - cx * cx * m));
        out
    }
}
