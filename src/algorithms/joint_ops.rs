//! The joint-dependent operations of the per-joint recursions (RNEA, CRBA,
//! gravity, all terms), with compile-time fast paths per kind of joint:
//! [`FastJoint`] (revolute about a coordinate axis, its placement rotation
//! the identity or about a coordinate axis), [`PrismJoint`] (prismatic
//! along a coordinate axis) and [`GenJoint`] (any joint), chosen per joint
//! by [`with_joint!`] from the kinematic code of forward kinematics
//! (`kinematics::kin_match!`).

use nalgebra::{Matrix3, Vector3};

use super::kinematics::{
    add_joint_motion, axis_matrix, cross_joint_motion, parent_point, quarter_cols, rot_cols, Kin, FK_ALL, FK_LOCAL, FK_WORLD,
};
use crate::model::Model;
use crate::spatial::{cross, sin_cos, Motion, OriginInertia, Se3};

/// The joint-dependent operations of the per-joint recursions (the rotation
/// of `liMi`, the joint motion S), implemented once with compile-time fast
/// paths ([`FastJoint`]) and once in general ([`GenJoint`]); see
/// [`with_joint!`].
pub(crate) trait JointOps {
    /// `liR · x`.
    fn rot(&self, x: &Vector3<f64>) -> Vector3<f64>;
    /// `liRᵀ · x`.
    fn rot_t(&self, x: &Vector3<f64>) -> Vector3<f64>;
    /// `m += S·q`.
    fn add_motion(&self, m: &mut Motion, q: f64);
    /// `m × (S·q)`.
    fn cross_motion(&self, m: &Motion, q: f64) -> Motion;
    /// `Sᵀ·f`.
    fn project(&self, f: &crate::spatial::Force) -> f64;
    /// The inertia `Y` (in the joint frame) rotated into the parent's axes:
    /// `h → R h`, `I → R I Rᵀ` (no shift of origin).
    fn rotate_inertia(&self, y: &OriginInertia) -> OriginInertia;
    /// `Y·S`, the momentum of the joint's unit motion.
    fn inertia_times_s(&self, y: &OriginInertia) -> crate::spatial::Force;
}

/// `R I Rᵀ` for a rotation about coordinate axis K (I symmetric).
#[inline(always)]
fn congruence_axis<const K: usize>(m: &Matrix3<f64>, s: f64, c: f64) -> Matrix3<f64> {
    let i = (K + 1) % 3;
    let j = (K + 2) % 3;
    let (ii, jj, ij, ik, jk) = (m[(i, i)], m[(j, j)], m[(i, j)], m[(i, K)], m[(j, K)]);
    let (cc, ss, cs) = (c * c, s * s, c * s);
    let cs_ij = 2.0 * cs * ij;
    let mut out = *m;
    out[(i, i)] = cc * ii - cs_ij + ss * jj;
    out[(j, j)] = ss * ii + cs_ij + cc * jj;
    let nij = cs * (ii - jj) + (cc - ss) * ij;
    out[(i, j)] = nij;
    out[(j, i)] = nij;
    let nik = c * ik - s * jk;
    let njk = s * ik + c * jk;
    out[(i, K)] = nik;
    out[(K, i)] = nik;
    out[(j, K)] = njk;
    out[(K, j)] = njk;
    out
}

/// The same inertia with its origin moved to −t: i.e. expressed in a frame
/// whose origin sees this frame's origin at `t` (axes unchanged).
#[inline(always)]
pub(crate) fn shift_inertia(y: &OriginInertia, t: &Vector3<f64>) -> OriginInertia {
    let m = y.m;
    let hr = y.h;
    let mt = t * m;
    let d = 2.0 * t.dot(&hr) + mt.dot(t);
    let a = hr + mt * 0.5;
    let I = &y.I;
    let xx = I[(0, 0)] + d - 2.0 * t.x * a.x;
    let yy = I[(1, 1)] + d - 2.0 * t.y * a.y;
    let zz = I[(2, 2)] + d - 2.0 * t.z * a.z;
    let xy = I[(0, 1)] - (t.x * a.y + a.x * t.y);
    let xz = I[(0, 2)] - (t.x * a.z + a.x * t.z);
    let yz = I[(1, 2)] - (t.y * a.z + a.y * t.z);
    OriginInertia { m, h: hr + mt, I: Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz) }
}

/// Rotation about axis K of a vector: `Rot·x` (`TR = false`) or `Rotᵀ·x`.
#[inline(always)]
fn rot_axis<const K: usize, const TR: bool>(x: &Vector3<f64>, s: f64, c: f64) -> Vector3<f64> {
    let i = (K + 1) % 3;
    let j = (K + 2) % 3;
    let s = if TR { -s } else { s };
    let mut out = *x;
    out[i] = c * x[i] - s * x[j];
    out[j] = s * x[i] + c * x[j];
    out
}

/// The placement rotation of a [`FastJoint`] applied to a vector (`TR`:
/// its transpose): none (`Q = 0`), about axis PK by (ps, pc) (`Q = 1`), or
/// a quarter turn about PK of sine +1 (`Q = 2`) or −1 (`Q = 3`).
#[inline(always)]
fn rot_pl<const PK: usize, const Q: u8, const TR: bool>(x: &Vector3<f64>, ps: f64, pc: f64) -> Vector3<f64> {
    match Q {
        0 => *x,
        1 => rot_axis::<PK, TR>(x, ps, pc),
        _ => {
            let i = (PK + 1) % 3;
            let j = (PK + 2) % 3;
            let mut out = *x;
            // c = 0, s = σ: out_i = −σ x_j, out_j = σ x_i.
            if (Q == 3) != TR {
                out[i] = x[j];
                out[j] = -x[i];
            } else {
                out[i] = -x[j];
                out[j] = x[i];
            }
            out
        }
    }
}

/// `R I Rᵀ` for a quarter turn about axis K of sine +1 or −1 (`NEG`): moves
/// entries, some negated.
#[inline(always)]
fn congruence_quarter<const K: usize, const NEG: bool>(m: &Matrix3<f64>) -> Matrix3<f64> {
    let i = (K + 1) % 3;
    let j = (K + 2) % 3;
    let (ii, jj, ij, ik, jk) = (m[(i, i)], m[(j, j)], m[(i, j)], m[(i, K)], m[(j, K)]);
    let mut out = *m;
    out[(i, i)] = jj;
    out[(j, j)] = ii;
    out[(i, j)] = -ij;
    out[(j, i)] = -ij;
    let (nik, njk) = if NEG { (jk, -ik) } else { (-jk, ik) };
    out[(i, K)] = nik;
    out[(K, i)] = nik;
    out[(j, K)] = njk;
    out[(K, j)] = njk;
    out
}

/// A revolute joint about coordinate axis K whose `liMi` rotation is
/// Rot_K(q) (`Q = 0`: the placement rotation is the identity) or
/// Rot_PK(placement)·Rot_K(q), the placement rotation about axis PK by any
/// angle (`Q = 1`; PK may be K) or a quarter turn about PK ≠ K of sine +1
/// (`Q = 2`) or −1 (`Q = 3`).
#[derive(Clone, Copy)]
pub(crate) struct FastJoint<const K: usize, const PK: usize, const Q: u8> {
    s: f64,
    c: f64,
    ps: f64,
    pc: f64,
}

impl<const K: usize, const PK: usize, const Q: u8> FastJoint<K, PK, Q> {
    #[inline(always)]
    pub(crate) fn new(model: &Model, jsc: &[(f64, f64)], _liMi: &[Se3], i: usize) -> Self {
        let (s, c) = jsc[i];
        let (ps, pc) = model.jconst[i].pl_sc;
        Self { s, c, ps, pc }
    }

    /// Forward-kinematics step writing what `MODE` says ([`FK_ALL`],
    /// [`FK_WORLD`], [`FK_LOCAL`]).
    #[inline(always)]
    pub(crate) fn fk<const MODE: u8>(model: &Model, data: &mut Kin<'_>, i: usize, qi: f64) {
        let jc = &model.jconst[i];
        let (s, c) = sin_cos(qi);
        let (ps, pc) = jc.pl_sc;
        let t = jc.pl_t;
        if MODE != FK_LOCAL {
            let oMp = &data.oMi[model.parents[i]];
            let oRpl = match Q {
                0 => oMp.rotation,
                1 => rot_cols::<PK>(&oMp.rotation, ps, pc),
                2 => quarter_cols::<PK, false>(&oMp.rotation),
                _ => quarter_cols::<PK, true>(&oMp.rotation),
            };
            let oR = rot_cols::<K>(&oRpl, s, c);
            let oT = parent_point(jc.t_kind, oMp, &t);
            data.oMi[i] = Se3::new(oR, oT);
        }
        if MODE == FK_LOCAL {
            // The recursions read the rotation through `jsc`.
            data.liMi[i].translation = t;
            data.jsc[i] = (s, c);
        }
        if MODE == FK_ALL {
            let liR = match Q {
                0 => axis_matrix::<K>(s, c),
                1 => rot_cols::<K>(&axis_matrix::<PK>(ps, pc), s, c),
                2 => rot_cols::<K>(&quarter_cols::<PK, false>(&Matrix3::identity()), s, c),
                _ => rot_cols::<K>(&quarter_cols::<PK, true>(&Matrix3::identity()), s, c),
            };
            data.liMi[i] = Se3::new(liR, t);
            data.jsc[i] = (s, c);
        }
    }
}

impl<const K: usize, const PK: usize, const Q: u8> JointOps for FastJoint<K, PK, Q> {
    #[inline(always)]
    fn rot(&self, x: &Vector3<f64>) -> Vector3<f64> {
        let y = rot_axis::<K, false>(x, self.s, self.c);
        rot_pl::<PK, Q, false>(&y, self.ps, self.pc)
    }
    #[inline(always)]
    fn rot_t(&self, x: &Vector3<f64>) -> Vector3<f64> {
        let y = rot_pl::<PK, Q, true>(x, self.ps, self.pc);
        rot_axis::<K, true>(&y, self.s, self.c)
    }
    #[inline(always)]
    fn add_motion(&self, m: &mut Motion, q: f64) {
        m.w[K] += q;
    }
    #[inline(always)]
    fn cross_motion(&self, m: &Motion, q: f64) -> Motion {
        // x × (q e_K) has components i: x_j q, j: −x_i q.
        let i = (K + 1) % 3;
        let j = (K + 2) % 3;
        let mut v = Vector3::zeros();
        let mut w = Vector3::zeros();
        v[i] = m.v[j] * q;
        v[j] = -m.v[i] * q;
        w[i] = m.w[j] * q;
        w[j] = -m.w[i] * q;
        Motion { v, w }
    }
    #[inline(always)]
    fn project(&self, f: &crate::spatial::Force) -> f64 {
        f.n[K]
    }
    #[inline(always)]
    fn rotate_inertia(&self, y: &OriginInertia) -> OriginInertia {
        let h = rot_axis::<K, false>(&y.h, self.s, self.c);
        let I = congruence_axis::<K>(&y.I, self.s, self.c);
        let (h, I) = match Q {
            0 => (h, I),
            1 => (rot_axis::<PK, false>(&h, self.ps, self.pc), congruence_axis::<PK>(&I, self.ps, self.pc)),
            2 => (rot_pl::<PK, Q, false>(&h, 0.0, 0.0), congruence_quarter::<PK, false>(&I)),
            _ => (rot_pl::<PK, Q, false>(&h, 0.0, 0.0), congruence_quarter::<PK, true>(&I)),
        };
        OriginInertia { m: y.m, h, I }
    }
    #[inline(always)]
    fn inertia_times_s(&self, y: &OriginInertia) -> crate::spatial::Force {
        // f = −h × e_K, n = I e_K.
        let i = (K + 1) % 3;
        let j = (K + 2) % 3;
        let mut f = Vector3::zeros();
        f[i] = -y.h[j];
        f[j] = y.h[i];
        crate::spatial::Force { f, n: y.I.column(K).into_owned() }
    }
}

/// A prismatic joint along ±e_A whose placement rotation is about axis P
/// (the identity: P = 0 with angle 0): `liMi` = (Rot_P, t + q·d), with d
/// the axis in the parent frame (`JointConst::pr_dir`).
#[derive(Clone, Copy)]
pub(crate) struct PrismJoint<const A: usize, const P: usize> {
    ps: f64,
    pc: f64,
    sign: f64,
}

impl<const A: usize, const P: usize> PrismJoint<A, P> {
    #[inline(always)]
    pub(crate) fn new(model: &Model, _jsc: &[(f64, f64)], _liMi: &[Se3], i: usize) -> Self {
        let jc = &model.jconst[i];
        Self { ps: jc.pl_sc.0, pc: jc.pl_sc.1, sign: jc.pr_sign }
    }

    /// Forward-kinematics step writing what `MODE` says ([`FK_ALL`],
    /// [`FK_WORLD`], [`FK_LOCAL`]).
    #[inline(always)]
    pub(crate) fn fk<const MODE: u8>(model: &Model, data: &mut Kin<'_>, i: usize, qi: f64) {
        let jc = &model.jconst[i];
        let (ps, pc) = jc.pl_sc;
        let t = jc.pl_t + jc.pr_dir * qi;
        if MODE != FK_LOCAL {
            let oMp = &data.oMi[model.parents[i]];
            let oR = rot_cols::<P>(&oMp.rotation, ps, pc);
            let oT = crate::spatial::mat3_vec(&oMp.rotation, &t) + oMp.translation;
            data.oMi[i] = Se3::new(oR, oT);
        }
        if MODE != FK_WORLD {
            data.liMi[i] = Se3::new(axis_matrix::<P>(ps, pc), t);
            data.jsc[i] = (0.0, 1.0);
        }
    }
}

impl<const A: usize, const P: usize> JointOps for PrismJoint<A, P> {
    #[inline(always)]
    fn rot(&self, x: &Vector3<f64>) -> Vector3<f64> {
        rot_axis::<P, false>(x, self.ps, self.pc)
    }
    #[inline(always)]
    fn rot_t(&self, x: &Vector3<f64>) -> Vector3<f64> {
        rot_axis::<P, true>(x, self.ps, self.pc)
    }
    #[inline(always)]
    fn add_motion(&self, m: &mut Motion, q: f64) {
        m.v[A] += self.sign * q;
    }
    #[inline(always)]
    fn cross_motion(&self, m: &Motion, q: f64) -> Motion {
        // (v, w) × (σq e_A, 0) = (w × σq e_A, 0).
        let i = (A + 1) % 3;
        let j = (A + 2) % 3;
        let sq = self.sign * q;
        let mut v = Vector3::zeros();
        v[i] = m.w[j] * sq;
        v[j] = -m.w[i] * sq;
        Motion { v, w: Vector3::zeros() }
    }
    #[inline(always)]
    fn project(&self, f: &crate::spatial::Force) -> f64 {
        self.sign * f.f[A]
    }
    #[inline(always)]
    fn rotate_inertia(&self, y: &OriginInertia) -> OriginInertia {
        OriginInertia { m: y.m, h: rot_axis::<P, false>(&y.h, self.ps, self.pc), I: congruence_axis::<P>(&y.I, self.ps, self.pc) }
    }
    #[inline(always)]
    fn inertia_times_s(&self, y: &OriginInertia) -> crate::spatial::Force {
        // f = m σ e_A, n = h × σ e_A.
        let i = (A + 1) % 3;
        let j = (A + 2) % 3;
        let mut f = Vector3::zeros();
        let mut n = Vector3::zeros();
        f[A] = y.m * self.sign;
        n[i] = y.h[j] * self.sign;
        n[j] = -y.h[i] * self.sign;
        crate::spatial::Force { f, n }
    }
}

/// Any joint, through `data.liMi[i]` and the joint model.
pub(crate) struct GenJoint<'a> {
    model: &'a Model,
    r: Matrix3<f64>,
    i: usize,
}

impl<'a> GenJoint<'a> {
    #[inline(always)]
    pub(crate) fn new(model: &'a Model, _jsc: &[(f64, f64)], liMi: &[Se3], i: usize) -> Self {
        Self { model, r: liMi[i].rotation, i }
    }
}

impl JointOps for GenJoint<'_> {
    #[inline(always)]
    fn rot(&self, x: &Vector3<f64>) -> Vector3<f64> {
        crate::spatial::mat3_vec(&self.r, x)
    }
    #[inline(always)]
    fn rot_t(&self, x: &Vector3<f64>) -> Vector3<f64> {
        crate::spatial::mat3_tr_vec(&self.r, x)
    }
    #[inline(always)]
    fn add_motion(&self, m: &mut Motion, q: f64) {
        add_joint_motion(self.model, self.i, m, q)
    }
    #[inline(always)]
    fn cross_motion(&self, m: &Motion, q: f64) -> Motion {
        cross_joint_motion(self.model, self.i, m, q)
    }
    #[inline(always)]
    fn project(&self, f: &crate::spatial::Force) -> f64 {
        self.model.joints[self.i].project(f)
    }
    #[inline(always)]
    fn rotate_inertia(&self, y: &OriginInertia) -> OriginInertia {
        y.transformed(&Se3::new(self.r, Vector3::zeros()))
    }
    #[inline(always)]
    fn inertia_times_s(&self, y: &OriginInertia) -> crate::spatial::Force {
        y.mul_motion(&self.model.joints[self.i].motion_subspace())
    }
}

/// Runs `$body` with `$j` bound to the [`JointOps`] of joint `$i`: a
/// [`FastJoint`] or [`PrismJoint`] specialised at compile time when the
/// joint has a fast path (`jconst[i].kin`, see [`kin_match!`]), else a
/// [`GenJoint`]. Needs `data.jsc[i]` and `data.liMi[i]` for the current q.
macro_rules! with_joint {
    ($model:expr, $data:expr, $i:expr, |$j:ident| $body:block) => {{
        use $crate::algorithms::joint_ops::GenJoint;
        $crate::algorithms::kinematics::kin_match!($model.jconst[$i].kin, T => { let $j = T::new($model, &$data.jsc, &$data.liMi, $i); $body }, _ => { let $j = GenJoint::new($model, &$data.jsc, &$data.liMi, $i); $body })
    }};
}
pub(crate) use with_joint;

/// `liMi⁻¹ · m` through the joint's operations.
#[inline(always)]
pub(crate) fn inv_motion<J: JointOps>(j: &J, t: &Vector3<f64>, m: &Motion) -> Motion {
    Motion { v: j.rot_t(&(m.v - cross(t, &m.w))), w: j.rot_t(&m.w) }
}

/// `liMi · f` through the joint's operations.
#[inline(always)]
pub(crate) fn act_force<J: JointOps>(j: &J, t: &Vector3<f64>, f: &crate::spatial::Force) -> crate::spatial::Force {
    let lin = j.rot(&f.f);
    crate::spatial::Force { f: lin, n: j.rot(&f.n) + cross(t, &lin) }
}
