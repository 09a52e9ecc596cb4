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

use super::joint_ops::{inv_motion, JointOps};
use crate::error::Result;
use crate::model::{Data, Model, Rot3, Translation};
use crate::spatial::{cross, sin_cos, Motion, Se3};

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
/// translation along one axis or zero taking one column or none.
#[inline(always)]
pub(crate) fn parent_point(t_kind: Translation, oMp: &Se3, t: &Vector3<f64>) -> Vector3<f64> {
    let r = &oMp.rotation;
    match t_kind {
        Translation::Zero => oMp.translation,
        Translation::AlongX | Translation::AlongY | Translation::AlongZ => {
            let k = t_kind as usize;
            Vector3::new(r[(0, k)] * t[k], r[(1, k)] * t[k], r[(2, k)] * t[k]) + oMp.translation
        }
        Translation::General => crate::spatial::mat3_vec(r, t) + oMp.translation,
    }
}

/// Runs `$e` with the type `$T` the fast path of kinematic code `$code`
/// (`JointConst::kin`), or evaluates `$general`.
macro_rules! kin_match {
    ($code:expr, $T:ident => $e:expr, _ => $general:expr) => {{
        #[allow(unused_imports)]
        use $crate::algorithms::joint_ops::{FastJoint, PrismJoint};
        use $crate::model::KinPath;
        match $code {
            KinPath::Rx => {
                type $T = FastJoint<0, 0, 0>;
                $e
            }
            KinPath::RxAboutY => {
                type $T = FastJoint<0, 1, 1>;
                $e
            }
            KinPath::RxAboutZ => {
                type $T = FastJoint<0, 2, 1>;
                $e
            }
            KinPath::RxQuarterY => {
                type $T = FastJoint<0, 1, 2>;
                $e
            }
            KinPath::RxQuarterYNeg => {
                type $T = FastJoint<0, 1, 3>;
                $e
            }
            KinPath::RxQuarterZ => {
                type $T = FastJoint<0, 2, 2>;
                $e
            }
            KinPath::RxQuarterZNeg => {
                type $T = FastJoint<0, 2, 3>;
                $e
            }
            KinPath::Ry => {
                type $T = FastJoint<1, 1, 0>;
                $e
            }
            KinPath::RyAboutZ => {
                type $T = FastJoint<1, 2, 1>;
                $e
            }
            KinPath::RyAboutX => {
                type $T = FastJoint<1, 0, 1>;
                $e
            }
            KinPath::RyQuarterZ => {
                type $T = FastJoint<1, 2, 2>;
                $e
            }
            KinPath::RyQuarterZNeg => {
                type $T = FastJoint<1, 2, 3>;
                $e
            }
            KinPath::RyQuarterX => {
                type $T = FastJoint<1, 0, 2>;
                $e
            }
            KinPath::RyQuarterXNeg => {
                type $T = FastJoint<1, 0, 3>;
                $e
            }
            KinPath::Rz => {
                type $T = FastJoint<2, 2, 0>;
                $e
            }
            KinPath::RzAboutX => {
                type $T = FastJoint<2, 0, 1>;
                $e
            }
            KinPath::RzAboutY => {
                type $T = FastJoint<2, 1, 1>;
                $e
            }
            KinPath::RzQuarterX => {
                type $T = FastJoint<2, 0, 2>;
                $e
            }
            KinPath::RzQuarterXNeg => {
                type $T = FastJoint<2, 0, 3>;
                $e
            }
            KinPath::RzQuarterY => {
                type $T = FastJoint<2, 1, 2>;
                $e
            }
            KinPath::RzQuarterYNeg => {
                type $T = FastJoint<2, 1, 3>;
                $e
            }
            KinPath::PxAboutX => {
                type $T = PrismJoint<0, 0>;
                $e
            }
            KinPath::PxAboutY => {
                type $T = PrismJoint<0, 1>;
                $e
            }
            KinPath::PxAboutZ => {
                type $T = PrismJoint<0, 2>;
                $e
            }
            KinPath::PyAboutX => {
                type $T = PrismJoint<1, 0>;
                $e
            }
            KinPath::PyAboutY => {
                type $T = PrismJoint<1, 1>;
                $e
            }
            KinPath::PyAboutZ => {
                type $T = PrismJoint<1, 2>;
                $e
            }
            KinPath::PzAboutX => {
                type $T = PrismJoint<2, 0>;
                $e
            }
            KinPath::PzAboutY => {
                type $T = PrismJoint<2, 1>;
                $e
            }
            KinPath::PzAboutZ => {
                type $T = PrismJoint<2, 2>;
                $e
            }
            KinPath::RxAboutX => {
                type $T = FastJoint<0, 0, 1>;
                $e
            }
            KinPath::RyAboutY => {
                type $T = FastJoint<1, 1, 1>;
                $e
            }
            KinPath::RzAboutZ => {
                type $T = FastJoint<2, 2, 1>;
                $e
            }
            KinPath::General => $general,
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
        use $crate::algorithms::joint_ops::GenJoint;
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
