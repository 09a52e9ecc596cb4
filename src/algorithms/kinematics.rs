//! Forward kinematics: joint placements, and optionally body velocities and
//! accelerations.
//!
//! Writes `data.liMi`, `data.oMi`, `data.jsc` (and `data.v`, `data.a`).
//! Velocities and accelerations are spatial, in each body's joint frame,
//! without gravity. Operational frames are not updated: call
//! [`update_frame_placements`](super::update_frame_placements) or
//! [`frame_placement`](super::frame_placement).
//!
//! Each step uses the joint's fast paths (see [`Rot3`]): with the placement
//! rotation and the joint rotation about coordinate axes, `oRi = oRp·Rpl·Rq`
//! only mixes columns, and the sine and cosine come from
//! [`sin_cos`](crate::spatial::sin_cos).

use nalgebra::{Matrix3, Vector3};

use crate::error::Result;
use crate::model::{Data, Model, Rot3};
use crate::spatial::{cross, sin_cos, Motion, OriginInertia, Se3};

/// `m · Rot(axis K)`: mixes two columns.
#[inline(always)]
pub(crate) fn rot_cols<const K: usize>(m: &Matrix3<f64>, s: f64, c: f64) -> Matrix3<f64> {
    let i = (K + 1) % 3;
    let j = (K + 2) % 3;
    let mut out = *m;
    for r in 0..3 {
        let (a, b) = (m[(r, i)], m[(r, j)]);
        out[(r, i)] = c * a + s * b;
        out[(r, j)] = c * b - s * a;
    }
    out
}

/// The rotation matrix about axis K.
#[inline(always)]
pub(crate) fn axis_matrix<const K: usize>(s: f64, c: f64) -> Matrix3<f64> {
    let i = (K + 1) % 3;
    let j = (K + 2) % 3;
    let mut out = Matrix3::zeros();
    out[(K, K)] = 1.0;
    out[(i, i)] = c;
    out[(j, j)] = c;
    out[(j, i)] = s;
    out[(i, j)] = -s;
    out
}

/// `m · Rot(axis K, ±π/2)` (sine +1, or −1 when `NEG`): moves two
/// columns, one negated.
#[inline(always)]
pub(crate) fn quarter_cols<const K: usize, const NEG: bool>(m: &Matrix3<f64>) -> Matrix3<f64> {
    let i = (K + 1) % 3;
    let j = (K + 2) % 3;
    let mut out = *m;
    for r in 0..3 {
        let (a, b) = (m[(r, i)], m[(r, j)]);
        // c = 0, s = σ: column i ← σ·column j, column j ← −σ·column i.
        out[(r, i)] = if NEG { -b } else { b };
        out[(r, j)] = if NEG { a } else { -a };
    }
    out
}

/// `oRp · t + oTp`: the joint origin in the world, with the placement
/// translation along one axis (`t_kind` 0–2) or zero (4) taking one
/// column or none.
#[inline(always)]
fn parent_point(t_kind: u8, oMp: &Se3, t: &Vector3<f64>) -> Vector3<f64> {
    let r = &oMp.rotation;
    match t_kind {
        4 => oMp.translation,
        k @ 0..=2 => {
            let k = k as usize;
            Vector3::new(r[(0, k)] * t[k], r[(1, k)] * t[k], r[(2, k)] * t[k]) + oMp.translation
        }
        _ => crate::spatial::mat3_vec(r, t) + oMp.translation,
    }
}

/// Runs `$e` with the type `$T` the fast path of kinematic code `$code`
/// (`JointConst::kin`), or evaluates `$general`.
macro_rules! kin_match {
    ($code:expr, $T:ident => $e:expr, _ => $general:expr) => {{
        #[allow(unused_imports)]
        use $crate::algorithms::kinematics::{FastJoint, PrismJoint};
        match $code {
            1 => {
                type $T = FastJoint<0, 0, 0>;
                $e
            }
            2 => {
                type $T = FastJoint<0, 1, 1>;
                $e
            }
            3 => {
                type $T = FastJoint<0, 2, 1>;
                $e
            }
            4 => {
                type $T = FastJoint<0, 1, 2>;
                $e
            }
            5 => {
                type $T = FastJoint<0, 1, 3>;
                $e
            }
            6 => {
                type $T = FastJoint<0, 2, 2>;
                $e
            }
            7 => {
                type $T = FastJoint<0, 2, 3>;
                $e
            }
            8 => {
                type $T = FastJoint<1, 1, 0>;
                $e
            }
            9 => {
                type $T = FastJoint<1, 2, 1>;
                $e
            }
            10 => {
                type $T = FastJoint<1, 0, 1>;
                $e
            }
            11 => {
                type $T = FastJoint<1, 2, 2>;
                $e
            }
            12 => {
                type $T = FastJoint<1, 2, 3>;
                $e
            }
            13 => {
                type $T = FastJoint<1, 0, 2>;
                $e
            }
            14 => {
                type $T = FastJoint<1, 0, 3>;
                $e
            }
            15 => {
                type $T = FastJoint<2, 2, 0>;
                $e
            }
            16 => {
                type $T = FastJoint<2, 0, 1>;
                $e
            }
            17 => {
                type $T = FastJoint<2, 1, 1>;
                $e
            }
            18 => {
                type $T = FastJoint<2, 0, 2>;
                $e
            }
            19 => {
                type $T = FastJoint<2, 0, 3>;
                $e
            }
            20 => {
                type $T = FastJoint<2, 1, 2>;
                $e
            }
            21 => {
                type $T = FastJoint<2, 1, 3>;
                $e
            }
            22 => {
                type $T = PrismJoint<0, 0>;
                $e
            }
            23 => {
                type $T = PrismJoint<0, 1>;
                $e
            }
            24 => {
                type $T = PrismJoint<0, 2>;
                $e
            }
            25 => {
                type $T = PrismJoint<1, 0>;
                $e
            }
            26 => {
                type $T = PrismJoint<1, 1>;
                $e
            }
            27 => {
                type $T = PrismJoint<1, 2>;
                $e
            }
            28 => {
                type $T = PrismJoint<2, 0>;
                $e
            }
            29 => {
                type $T = PrismJoint<2, 1>;
                $e
            }
            30 => {
                type $T = PrismJoint<2, 2>;
                $e
            }
            31 => {
                type $T = FastJoint<0, 0, 1>;
                $e
            }
            32 => {
                type $T = FastJoint<1, 1, 1>;
                $e
            }
            33 => {
                type $T = FastJoint<2, 2, 1>;
                $e
            }
            _ => $general,
        }
    }};
}
pub(crate) use kin_match;

/// The placement buffers of [`Data`] borrowed apart from the rest, as
/// slices (a per-joint loop then keeps their addresses and lengths in
/// registers instead of reloading them after every store).
pub(crate) struct Kin<'a> {
    pub(crate) oMi: &'a mut [Se3],
    pub(crate) liMi: &'a mut [Se3],
    pub(crate) jsc: &'a mut [(f64, f64)],
}

impl<'a> Kin<'a> {
    /// The buffers of joints `0..n`.
    #[inline(always)]
    pub(crate) fn new(oMi: &'a mut [Se3], liMi: &'a mut [Se3], jsc: &'a mut [(f64, f64)], n: usize) -> Self {
        Kin { oMi: &mut oMi[..n], liMi: &mut liMi[..n], jsc: &mut jsc[..n] }
    }
}

/// Read-only split borrows of what [`with_joint!`] reads (`jsc`, `liMi`).
pub(crate) struct Joints<'a> {
    pub(crate) liMi: &'a [Se3],
    pub(crate) jsc: &'a [(f64, f64)],
}

/// What a forward-kinematics step writes: everything (`oMi`, `liMi`,
/// `jsc`).
pub(crate) const FK_ALL: u8 = 0;
/// Only the world placement `oMi` (the frame Jacobian).
pub(crate) const FK_WORLD: u8 = 1;
/// Only what the recursions in joint frames read (RNEA, h, g; as in
/// Pinocchio's, no `oMi`): `jsc`, the translation of `liMi`, and its
/// rotation for joints without a revolute fast path.
pub(crate) const FK_LOCAL: u8 = 2;

/// One forward-kinematics step for joint `i` at coordinate `qi`: writes
/// `jsc[i]`, `liMi[i]`, `oMi[i]`.
#[inline(always)]
pub(crate) fn fk_step_k(model: &Model, k: &mut Kin<'_>, i: usize, qi: f64) {
    kin_match!(model.jconst[i].kin, T => T::fk::<FK_ALL>(model, k, i, qi), _ => fk_general(model, k, i, qi, true))
}

/// [`fk_step_k`] writing `oMi[i]` only (not `liMi`, `jsc`).
#[inline(always)]
pub(crate) fn fk_step_placement(model: &Model, k: &mut Kin<'_>, i: usize, qi: f64) {
    kin_match!(model.jconst[i].kin, T => T::fk::<FK_WORLD>(model, k, i, qi), _ => fk_general(model, k, i, qi, true))
}

/// The forward-kinematics step of joint `$i` at `$qi` writing what `$mode`
/// says ([`FK_ALL`], [`FK_LOCAL`]), then `$body` with `$j` bound to the
/// joint's [`JointOps`] (one dispatch on the joint kind for both; see
/// [`with_joint!`]).
macro_rules! fk_with_joint {
    ($model:expr, $k:expr, $i:expr, $qi:expr, $mode:expr, |$j:ident| $body:block) => {{
        use $crate::algorithms::kinematics::GenJoint;
        $crate::algorithms::kinematics::kin_match!($model.jconst[$i].kin, T => {
            T::fk::<{ $mode }>($model, &mut $k, $i, $qi);
            let $j = T::new($model, &$k.jsc, &$k.liMi, $i);
            $body
        }, _ => {
            $crate::algorithms::kinematics::fk_general($model, &mut $k, $i, $qi, $mode != $crate::algorithms::kinematics::FK_LOCAL);
            let $j = GenJoint::new($model, &$k.jsc, &$k.liMi, $i);
            $body
        })
    }};
}
pub(crate) use fk_with_joint;

/// Forward-kinematics step without fast paths.
/// `world = false` leaves `oMi[i]` alone.
#[inline(never)]
pub(crate) fn fk_general(model: &Model, data: &mut Kin<'_>, i: usize, qi: f64, world: bool) {
    let jc = &model.jconst[i];
    let p = model.parents[i];
    let (rq, tq, sc) = if jc.revolute {
        let (s, c) = sin_cos(qi);
        let rq = match jc.axis_k {
            0 => Rot3::X(s, c),
            1 => Rot3::Y(s, c),
            2 => Rot3::Z(s, c),
            _ => Rot3::about(&model.joints[i].axis, s, c),
        };
        (rq, None, (s, c))
    } else {
        (Rot3::Identity, Some(model.joints[i].axis.vector() * qi), (0.0, 1.0))
    };
    let (liR, liT) = match jc.pl_rot {
        Rot3::Identity => (
            rq.matrix(),
            match tq {
                None => jc.pl_t,
                Some(t) => jc.pl_t + t,
            },
        ),
        ref pl => (
            rq.right_mul(&pl.matrix()),
            match tq {
                None => jc.pl_t,
                Some(t) => jc.pl_t + pl.mul_vec(&t),
            },
        ),
    };
    if world {
        data.oMi[i] = if p == 0 {
            Se3::new(liR, liT)
        } else {
            let oMp = &data.oMi[p];
            let oR = rq.right_mul(&jc.pl_rot.right_mul(&oMp.rotation));
            Se3::new(oR, crate::spatial::mat3_vec(&oMp.rotation, &liT) + oMp.translation)
        };
    }
    data.liMi[i] = Se3::new(liR, liT);
    data.jsc[i] = sc;
}

/// Placements of every joint for configuration `q`.
pub fn forward_kinematics(model: &Model, data: &mut Data, q: &[f64]) -> Result<()> {
    model.check_vector("q", q)?;
    let n = model.njoints;
    let mut k = Kin::new(&mut data.oMi, &mut data.liMi, &mut data.jsc, n);
    let q = &q[..n - 1];
    for i in 1..n {
        fk_step_k(model, &mut k, i, q[i - 1]);
    }
    Ok(())
}

/// Placements and spatial velocities (`data.v`) for `q`, `v`.
pub fn forward_kinematics_vel(model: &Model, data: &mut Data, q: &[f64], v: &[f64]) -> Result<()> {
    model.check_vector("q", q)?;
    model.check_vector("v", v)?;
    let n = model.njoints;
    let Data { oMi, liMi, jsc, v: vs, .. } = data;
    let mut k = Kin::new(oMi, liMi, jsc, n);
    let vs = &mut vs[..n];
    let (parents, q, v) = (&model.parents[..n], &q[..n - 1], &v[..n - 1]);
    vs[0] = Motion::zero();
    for i in 1..n {
        let p = parents[i];
        fk_with_joint!(model, k, i, q[i - 1], FK_ALL, |j| {
            let t = k.liMi[i].translation;
            let mut vi = inv_motion(&j, &t, &vs[p]);
            j.add_motion(&mut vi, v[i - 1]);
            vs[i] = vi;
        });
    }
    Ok(())
}

/// Placements, velocities and accelerations for (q, v, a), or q̈ = 0 when
/// `a` is `None` (the bias accelerations J̇q̇ of every body).
#[inline(always)]
pub(crate) fn fk_acc_pass(model: &Model, data: &mut Data, q: &[f64], v: &[f64], a: Option<&[f64]>) {
    let n = model.njoints;
    let Data { oMi, liMi, jsc, v: vs, a: acc, .. } = data;
    let mut k = Kin::new(oMi, liMi, jsc, n);
    let (vs, acc) = (&mut vs[..n], &mut acc[..n]);
    let (parents, q, v) = (&model.parents[..n], &q[..n - 1], &v[..n - 1]);
    vs[0] = Motion::zero();
    acc[0] = Motion::zero();
    for i in 1..n {
        let p = parents[i];
        let qd = v[i - 1];
        fk_with_joint!(model, k, i, q[i - 1], FK_ALL, |j| {
            let t = k.liMi[i].translation;
            let mut vi = inv_motion(&j, &t, &vs[p]);
            j.add_motion(&mut vi, qd);
            let mut ai = inv_motion(&j, &t, &acc[p]) + j.cross_motion(&vi, qd);
            if let Some(a) = a {
                j.add_motion(&mut ai, a[i - 1]);
            }
            vs[i] = vi;
            acc[i] = ai;
        });
    }
}

/// Placements, spatial velocities (`data.v`) and spatial accelerations
/// without gravity (`data.a`) for `q`, `v`, `a`.
pub fn forward_kinematics_acc(model: &Model, data: &mut Data, q: &[f64], v: &[f64], a: &[f64]) -> Result<()> {
    model.check_vector("q", q)?;
    model.check_vector("v", v)?;
    model.check_vector("a", a)?;
    fk_acc_pass(model, data, q, v, Some(a));
    Ok(())
}

/// `x × (q·e_k)` for a coordinate axis k, or `x × (q·a)` for a general axis.
#[inline(always)]
pub(crate) fn cross_axis(model: &Model, i: usize, x: &Vector3<f64>, q: f64) -> Vector3<f64> {
    match model.jconst[i].axis_k {
        0 => Vector3::new(0.0, x.z * q, -x.y * q),
        1 => Vector3::new(-x.z * q, 0.0, x.x * q),
        2 => Vector3::new(x.y * q, -x.x * q, 0.0),
        _ => cross(x, &(model.joints[i].axis.vector() * q)),
    }
}

/// `m × (S·q)`: the motion cross product with joint i's motion at rate q.
#[inline(always)]
pub(crate) fn cross_joint_motion(model: &Model, i: usize, m: &Motion, q: f64) -> Motion {
    if model.jconst[i].revolute {
        Motion { v: cross_axis(model, i, &m.v, q), w: cross_axis(model, i, &m.w, q) }
    } else {
        Motion { v: cross_axis(model, i, &m.w, q), w: Vector3::zeros() }
    }
}

/// `m + S·q`.
#[inline(always)]
pub(crate) fn add_joint_motion(model: &Model, i: usize, m: &mut Motion, q: f64) {
    let jc = &model.jconst[i];
    let x = if jc.revolute { &mut m.w } else { &mut m.v };
    match jc.axis_k {
        k @ 0..=2 => x[k] += q,
        _ => *x += model.joints[i].axis.vector() * q,
    }
}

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
        use $crate::algorithms::kinematics::GenJoint;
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
