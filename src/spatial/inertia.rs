use nalgebra::{Matrix3, Matrix6, Vector3};

use super::{cross, mat3_mul, mat3_vec, skew, Force, Motion, Se3};

/// A rigid-body spatial inertia, stored as mass `m`, centre of mass `c`
/// (in the frame the inertia is expressed in) and rotational inertia `I_c`
/// about the centre of mass, with that frame's axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertia {
    /// Mass \[kg\].
    pub mass: f64,
    /// Centre of mass \[m\].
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
        Inertia { mass: self.mass, lever: r * self.lever + aMb.translation, inertia: r * self.inertia * r.transpose() }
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
        let shift = |d: &Vector3<f64>, mass: f64| -> Matrix3<f64> { (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * mass };
        Inertia { mass: m, lever: c, inertia: self.inertia + o.inertia + shift(&d1, self.mass) + shift(&d2, o.mass) }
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

/// A rigid-body (or composite) spatial inertia in the form the algorithms
/// use: mass `m`, first moment `h = m·c` and rotational inertia `I` about
/// the **frame origin** (not the centre of mass). In this form inertias of
/// bodies expressed in the same frame add entry by entry, and `I·v` needs no
/// centre-of-mass shift.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OriginInertia {
    /// Mass \[kg\].
    pub m: f64,
    /// First moment of mass m·c [kg·m].
    pub h: Vector3<f64>,
    /// Rotational inertia about the frame origin [kg·m²] (symmetric).
    pub I: Matrix3<f64>,
}

impl Default for OriginInertia {
    fn default() -> Self {
        Self::zero()
    }
}

impl From<&Inertia> for OriginInertia {
    fn from(y: &Inertia) -> Self {
        let c = y.lever;
        let m = y.mass;
        let I = y.inertia + (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * m;
        OriginInertia { m, h: c * m, I }
    }
}

impl OriginInertia {
    /// The inertia of nothing.
    #[inline]
    pub fn zero() -> Self {
        Self { m: 0.0, h: Vector3::zeros(), I: Matrix3::zeros() }
    }

    /// The momentum `Y·v`: linear `m·v − h × ω`, angular `I·ω + h × v`.
    #[inline]
    pub fn mul_motion(&self, v: &Motion) -> Force {
        Force { f: v.v * self.m - cross(&self.h, &v.w), n: mat3_vec(&self.I, &v.w) + cross(&self.h, &v.v) }
    }

    /// `Y·a + v ×* (Y·v)`, the body force of RNEA, in six cross products
    /// instead of seven: with v = (v, ω), a = (a, α) and u = a + ω × v,
    /// f = m u − h × α − ω × (h × ω) and n = I α + ω × (I ω) + h × u
    /// (v × m v = 0, and ω × (h × v) − v × (h × ω) = h × (ω × v) by the
    /// Jacobi identity).
    #[inline(always)]
    pub fn rnea_force(&self, a: &Motion, v: &Motion) -> Force {
        let w = &v.w;
        let u = a.v + cross(w, &v.v);
        let hw = cross(&self.h, w);
        Force {
            f: u * self.m - cross(&self.h, &a.w) - cross(w, &hw),
            n: mat3_vec(&self.I, &a.w) + cross(w, &mat3_vec(&self.I, w)) + cross(&self.h, &u),
        }
    }

    /// The same inertia in frame a, given aMb (self is in b):
    /// h' = R h + m t, I' = R I Rᵀ + (2 t·Rh + m|t|²)·1 − (t (Rh)ᵀ + Rh tᵀ + m t tᵀ).
    #[inline]
    pub fn transformed(&self, aMb: &Se3) -> OriginInertia {
        let r = &aMb.rotation;
        let t = &aMb.translation;
        let m = self.m;
        let hr = mat3_vec(r, &self.h);
        // R I Rᵀ, symmetric: T = R·I, then the upper triangle of T·Rᵀ.
        let T = mat3_mul(r, &self.I);
        let rr = |i: usize, j: usize| T[(i, 0)] * r[(j, 0)] + T[(i, 1)] * r[(j, 1)] + T[(i, 2)] * r[(j, 2)];
        let mt = t * m;
        let d = 2.0 * t.dot(&hr) + mt.dot(t);
        let a = hr + mt * 0.5; // t aᵀ + a tᵀ = t hrᵀ + hr tᵀ + m t tᵀ
        let xx = rr(0, 0) + d - 2.0 * t.x * a.x;
        let yy = rr(1, 1) + d - 2.0 * t.y * a.y;
        let zz = rr(2, 2) + d - 2.0 * t.z * a.z;
        let xy = rr(0, 1) - (t.x * a.y + a.x * t.y);
        let xz = rr(0, 2) - (t.x * a.z + a.x * t.z);
        let yz = rr(1, 2) - (t.y * a.z + a.y * t.z);
        OriginInertia { m, h: hr + mt, I: Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz) }
    }

    /// Adds `o` (expressed in the same frame).
    #[inline]
    pub fn add_assign(&mut self, o: &OriginInertia) {
        self.m += o.m;
        self.h += o.h;
        self.I += o.I;
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::{Matrix3, Vector3};

    use super::OriginInertia;
    use crate::spatial::Motion;

    #[test]
    fn rnea_force_is_y_a_plus_bias() {
        let y = OriginInertia {
            m: 2.3,
            h: Vector3::new(0.4, -0.7, 0.25),
            I: Matrix3::new(0.9, 0.05, -0.02, 0.05, 1.1, 0.03, -0.02, 0.03, 0.7),
        };
        let v = Motion::new(Vector3::new(0.3, -1.2, 0.8), Vector3::new(-0.6, 0.9, 1.7));
        let a = Motion::new(Vector3::new(1.5, 0.2, -9.81), Vector3::new(0.4, -2.0, 0.1));
        let want = y.mul_motion(&a) + v.cross_force(&y.mul_motion(&v));
        let got = y.rnea_force(&a, &v);
        assert!((got.f - want.f).norm() < 1e-13 && (got.n - want.n).norm() < 1e-13, "{got:?} vs {want:?}");
        // Not trivially equal: the bias alone is non-zero here.
        assert!(v.cross_force(&y.mul_motion(&v)).n.norm() > 0.1);
    }
}
