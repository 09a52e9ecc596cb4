//! Composite Rigid Body Algorithm: the joint-space mass matrix M(q)
//! (Featherstone 2008, §6.2, in body coordinates as Pinocchio's
//! `crba(..., LOCAL)`). Composite inertias are accumulated leaves to root in
//! the joint frames, about the joint origin, with the rotational part kept
//! as its six distinct entries; moving one to the parent is a rotation
//! (two-component mixes for coordinate-axis joints) and an origin shift
//! (sparse when the placement translation lies along one axis or is zero).
//! A joint whose placement rotates about its own axis has one rotation,
//! Rot_K(θ + q); a placement that is a quarter turn about another axis
//! (rpy ±π/2, `JointConst::pl_quarter`: the Panda's) is a signed
//! permutation, no arithmetic. A prismatic joint without children (the
//! Panda's fingers) takes its body already turned into the parent's
//! orientation (`Model::body_pl_c`): a shift per call. In depth-first order a
//! joint's first child is processed just before it, so that child's share
//! goes straight into the carried inertia; other children's shares
//! accumulate in `data.Ycrb` (see `Model::crb_flow`).
//!
//! Fᵢ = Y꜀ᵢ·Sᵢ is a column of Y꜀ᵢ. Each joint's step reads M[k, i] = Sᵢᵀ·Fₖ
//! for every joint k of its subtree (a component, the columns being in
//! joint i's frame by then), writes it to both triangles, and carries all
//! those columns to the parent's frame in one loop, specialised at compile
//! time per joint kind (axis, placement rotation, quarter turn, translation
//! axis: `jconst`). A root joint's step needs no rotation (no sine and
//! cosine); when it turns about z, its children carry only the n_z it reads.
//!
//! [`crba`] needs only the joint placements: it writes `data.M` (both
//! triangles: M is symmetric), its scratch `data.crb_F`, `data.Ycrb` only
//! as the accumulator of a joint with several children (so after it
//! `data.Ycrb` does not hold every subtree's composite inertia; the
//! composite inertias stay in registers), and `data.liMi` only for non-root
//! joints without a fast path (not `data.jsc`, `data.oMi`). Inside
//! [`compute_all_terms`](super::compute_all_terms), where the world
//! placements exist anyway, Fᵢ goes to the world once instead and
//! M[j, i] = Sⱼᵀ·Fᵢ with the world motion subspaces (the world Jacobian
//! columns).

use nalgebra::{Matrix3, Vector3};

use super::joint_ops::{shift_inertia, with_joint, JointOps};
use crate::error::Result;
use crate::model::{crba_node_index, tree, Data, JointConst, Model, RevPath, Rot3};
use crate::spatial::{sin_cos, Force, OriginInertia, Se3};

/// A composite inertia about the joint origin with the symmetric rotational
/// part as six numbers: `I[k]` = I(k, k), `I[3 + k]` = the off-diagonal
/// entry of the two axes other than k.
#[derive(Clone, Copy)]
struct Crb {
    m: f64,
    h: [f64; 3],
    I: [f64; 6],
}

impl Crb {
    #[inline(always)]
    fn from_origin(y: &OriginInertia) -> Crb {
        let I = &y.I;
        Crb { m: y.m, h: [y.h.x, y.h.y, y.h.z], I: [I[(0, 0)], I[(1, 1)], I[(2, 2)], I[(1, 2)], I[(0, 2)], I[(0, 1)]] }
    }
    /// From `Model::body_c` / `body_pl_c`.
    #[inline(always)]
    fn from_packed(y: &[f64; 10]) -> Crb {
        Crb { m: y[0], h: [y[1], y[2], y[3]], I: [y[4], y[5], y[6], y[7], y[8], y[9]] }
    }
    #[inline(always)]
    fn origin_inertia(&self) -> OriginInertia {
        let I = &self.I;
        OriginInertia {
            m: self.m,
            h: Vector3::new(self.h[0], self.h[1], self.h[2]),
            I: Matrix3::new(I[0], I[5], I[4], I[5], I[1], I[3], I[4], I[3], I[2]),
        }
    }
    #[inline(always)]
    fn add(&mut self, o: &Crb) {
        self.m += o.m;
        for k in 0..3 {
            self.h[k] += o.h[k];
        }
        for k in 0..6 {
            self.I[k] += o.I[k];
        }
    }
    /// The entry (a, b) of the rotational part.
    #[inline(always)]
    fn at(&self, a: usize, b: usize) -> f64 {
        if a == b {
            self.I[a]
        } else {
            self.I[6 - a - b]
        }
    }
}

/// A column Fᵢ = Y꜀ᵢ·Sᵢ on its way up the tree: force `f`, moment `n`.
#[derive(Clone, Copy)]
struct Col {
    f: [f64; 3],
    n: [f64; 3],
}

/// Rotation about coordinate axis K: `Rot·x`.
#[inline(always)]
fn rot<const K: usize>(x: [f64; 3], s: f64, c: f64) -> [f64; 3] {
    let (i, j) = ((K + 1) % 3, (K + 2) % 3);
    let mut o = x;
    o[i] = c * x[i] - s * x[j];
    o[j] = s * x[i] + c * x[j];
    o
}

/// `Rot I Rotᵀ` for a rotation about coordinate axis K.
#[inline(always)]
fn congruence<const K: usize>(I: [f64; 6], s: f64, c: f64) -> [f64; 6] {
    let (i, j) = ((K + 1) % 3, (K + 2) % 3);
    let (ii, jj, ij, ik, jk) = (I[i], I[j], I[3 + K], I[3 + j], I[3 + i]);
    let (cc, ss, cs) = (c * c, s * s, c * s);
    let cs_ij = 2.0 * cs * ij;
    let mut o = I;
    o[i] = cc * ii - cs_ij + ss * jj;
    o[j] = ss * ii + cs_ij + cc * jj;
    o[3 + K] = cs * (ii - jj) + (cc - ss) * ij;
    o[3 + j] = c * ik - s * jk;
    o[3 + i] = s * ik + c * jk;
    o
}

/// `Rot I Rotᵀ` and `Rot h` for a quarter turn about coordinate axis K,
/// sine `sg` = ±1 (a signed permutation).
#[inline(always)]
fn quarter<const K: usize>(I: [f64; 6], h: [f64; 3], sg: f64) -> ([f64; 6], [f64; 3]) {
    let (a, b) = ((K + 1) % 3, (K + 2) % 3);
    let mut o = I;
    o[a] = I[b];
    o[b] = I[a];
    o[3 + K] = -I[3 + K];
    o[3 + b] = -sg * I[3 + a];
    o[3 + a] = sg * I[3 + b];
    let mut g = h;
    g[a] = -sg * h[b];
    g[b] = sg * h[a];
    (o, g)
}

/// `Y` about the point −t (the origin moved by −t, axes kept):
/// I += (2 t·h + m|t|²)·1 − (t hᵀ + h tᵀ + m t tᵀ), h += m t.
#[inline(always)]
fn shift(Y: &Crb, t: &[f64; 3]) -> Crb {
    let (m, mut h, mut I) = (Y.m, Y.h, Y.I);
    let mt = [m * t[0], m * t[1], m * t[2]];
    let d = 2.0 * (t[0] * h[0] + t[1] * h[1] + t[2] * h[2]) + mt[0] * t[0] + mt[1] * t[1] + mt[2] * t[2];
    let a = [h[0] + 0.5 * mt[0], h[1] + 0.5 * mt[1], h[2] + 0.5 * mt[2]];
    for k in 0..3 {
        I[k] += d - 2.0 * t[k] * a[k];
        let (u, v) = ((k + 1) % 3, (k + 2) % 3);
        I[3 + k] -= t[u] * a[v] + a[u] * t[v];
        h[k] += mt[k];
    }
    Crb { m, h, I }
}

/// The step of a prismatic joint without children (the Panda's fingers):
/// its composite inertia is its body, already turned into the parent's
/// orientation (`Model::body_pl_c`), so with a' = R a (`JointConst::pr_dir`) and
/// t = placement translation + q a': M[i, i] = a'·(m a'), F in the parent's
/// frame = (m a', h' × a' + t × m a'), and the parent's share is that body
/// shifted by t. No rotation per call, no `liMi`.
#[inline(never)]
fn node_leaf_prismatic(model: &Model, i: usize, q: f64, up: bool, F0: &mut [f64; 6], M0: &mut f64) -> Crb {
    let Yr = Crb::from_packed(&model.body_pl_c[i]);
    let d = model.jconst[i].pr_dir;
    let a = [d.x, d.y, d.z];
    let m = Yr.m;
    let f = [m * a[0], m * a[1], m * a[2]];
    *M0 = a[0] * f[0] + a[1] * f[1] + a[2] * f[2];
    let pt = &model.jconst[i].pl_t;
    let t = [pt.x + q * a[0], pt.y + q * a[1], pt.z + q * a[2]];
    let h = Yr.h;
    // n = h' × a' + t × f.
    *F0 = [
        f[0],
        f[1],
        f[2],
        h[1] * a[2] - h[2] * a[1] + t[1] * f[2] - t[2] * f[1],
        h[2] * a[0] - h[0] * a[2] + t[2] * f[0] - t[0] * f[2],
        h[0] * a[1] - h[1] * a[0] + t[0] * f[1] - t[1] * f[0],
    ];
    if up {
        shift(&Yr, &t)
    } else {
        Crb::from_packed(&model.body_c[i])
    }
}

/// A revolute joint about coordinate axis K whose `liMi` rotation is
/// Rot_K(θ) (`D = false`: the placement rotation is the identity or about
/// K too, θ = q + its angle) or Rot_PK(placement)·Rot_K(q) (`D = true`;
/// `Q = true`: the placement is a quarter turn, `jconst.pl_quarter`),
/// and whose placement translation lies along axis TA (3: anywhere, 4:
/// zero).
struct Fast<const K: usize, const PK: usize, const D: bool, const Q: bool, const TA: usize> {
    s: f64,
    c: f64,
    /// Sine and cosine of the placement rotation; for a quarter turn ±1
    /// and 0.
    ps: f64,
    pc: f64,
    /// For a quarter turn: ps·s and ps·c.
    qs: f64,
    qc: f64,
    t: [f64; 3],
}

impl<const K: usize, const PK: usize, const D: bool, const Q: bool, const TA: usize> Fast<K, PK, D, Q, TA> {
    #[inline(always)]
    fn new(jc: &JointConst, sc: (f64, f64)) -> Self {
        let t = if TA < 3 {
            let mut t = [0.0; 3];
            t[TA] = jc.pl_t[TA];
            t
        } else if TA == 4 {
            [0.0; 3]
        } else {
            [jc.pl_t.x, jc.pl_t.y, jc.pl_t.z]
        };
        let (ps, pc) = if Q { (jc.pl_quarter, 0.0) } else { jc.pl_sc };
        Self { s: sc.0, c: sc.1, ps, pc, qs: ps * sc.0, qc: ps * sc.1, t }
    }

    #[inline(always)]
    fn rot(&self, x: [f64; 3]) -> [f64; 3] {
        if D && Q {
            // Rot_PK(±π/2)·Rot_K(q), PK ≠ K: one component is ±x_K, the
            // other two mix x_i and x_j.
            let (i, j) = ((K + 1) % 3, (K + 2) % 3);
            let mut o = [0.0; 3];
            if PK == i {
                o[i] = self.c * x[i] - self.s * x[j];
                o[j] = -self.ps * x[K];
                o[K] = self.qs * x[i] + self.qc * x[j];
            } else {
                o[j] = self.s * x[i] + self.c * x[j];
                o[K] = self.qs * x[j] - self.qc * x[i];
                o[i] = self.ps * x[K];
            }
            return o;
        }
        let y = rot::<K>(x, self.s, self.c);
        if D {
            rot::<PK>(y, self.ps, self.pc)
        } else {
            y
        }
    }

    /// `liMi · F` (from this joint's frame to its parent's).
    #[inline(always)]
    fn act(&self, F: &Col) -> Col {
        let f = self.rot(F.f);
        let mut n = self.rot(F.n);
        if TA < 3 {
            let (a1, a2) = ((TA + 1) % 3, (TA + 2) % 3);
            let ta = self.t[TA];
            n[a1] -= ta * f[a2];
            n[a2] += ta * f[a1];
        } else if TA == 3 {
            let t = &self.t;
            n[0] += t[1] * f[2] - t[2] * f[1];
            n[1] += t[2] * f[0] - t[0] * f[2];
            n[2] += t[0] * f[1] - t[1] * f[0];
        }
        Col { f, n }
    }

    /// `Y` (in this joint's frame) in the parent's frame, about its origin.
    #[inline(always)]
    fn to_parent(&self, Y: &Crb) -> Crb {
        let mut h = rot::<K>(Y.h, self.s, self.c);
        let mut I = congruence::<K>(Y.I, self.s, self.c);
        if D && Q {
            (I, h) = quarter::<PK>(I, h, self.ps);
        } else if D {
            h = rot::<PK>(h, self.ps, self.pc);
            I = congruence::<PK>(I, self.ps, self.pc);
        }
        let m = Y.m;
        if TA < 3 {
            // Origin moved by −t: I += (2 t·h + m|t|²)·1 − (t hᵀ + h tᵀ + m t tᵀ),
            // which for t = t_A e_A leaves I(A, A) and touches row A only.
            let (a1, a2) = ((TA + 1) % 3, (TA + 2) % 3);
            let ta = self.t[TA];
            let mta = m * ta;
            let d = ta * (2.0 * h[TA] + mta);
            I[a1] += d;
            I[a2] += d;
            I[3 + a2] -= ta * h[a1];
            I[3 + a1] -= ta * h[a2];
            h[TA] += mta;
        } else if TA == 3 {
            return shift(&Crb { m, h, I }, &self.t);
        }
        Crb { m, h, I }
    }

    /// Y·S: f = −h × e_K, n = I e_K.
    #[inline(always)]
    fn column(Y: &Crb) -> Col {
        let (i, j) = ((K + 1) % 3, (K + 2) % 3);
        let mut f = [0.0; 3];
        f[i] = -Y.h[j];
        f[j] = Y.h[i];
        Col { f, n: [Y.at(0, K), Y.at(1, K), Y.at(2, K)] }
    }
}

#[inline(always)]
fn col_of(x: &[f64; 6]) -> Col {
    Col { f: [x[0], x[1], x[2]], n: [x[3], x[4], x[5]] }
}

#[inline(always)]
fn col_to(F: &Col) -> [f64; 6] {
    [F.f[0], F.f[1], F.f[2], F.n[0], F.n[1], F.n[2]]
}

/// Where joint i's entries of M go: `col` is column i from the diagonal
/// down (rows `i..subtree_end[i]`), `row` starts at M[i, i + 1] (row i,
/// read with stride `nv`: the upper triangle).
struct MOut<'a> {
    col: &'a mut [f64],
    row: &'a mut [f64],
    nv: usize,
}

impl MOut<'_> {
    /// The diagonal entry and, zipped, the pairs (M[k, i], M[i, k]) for the
    /// joints k of the subtree after i.
    #[inline(always)]
    fn split(&mut self) -> (&mut f64, impl Iterator<Item = (&mut f64, &mut f64)>) {
        let (M0, Mk) = self.col.split_first_mut().expect("joint i is in its subtree");
        (M0, Mk.iter_mut().zip(self.row.iter_mut().step_by(self.nv)))
    }
}

/// Joint `i`'s step of the backward pass, given its composite inertia `Y`:
/// `Fs` holds the columns of the joints `i..subtree_end[i]` (`Fs[0]` is
/// written here, the others are in joint i's frame) and `out` receives
/// M[k, i] = M[i, k] for those joints. When the joint has a parent (`up`), the
/// columns go to the parent's frame and Y's share of the parent's composite
/// inertia is returned. Not inlined: one copy per joint kind keeps the
/// column loop in registers (inlined into `crba`, 37 copies of it made the
/// loop bookkeeping spill).
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn node_fast<const K: usize, const PK: usize, const D: bool, const Q: bool, const TA: usize>(
    jc: &JointConst,
    sc: (f64, f64),
    Y: &Crb,
    up: bool,
    zr: bool,
    Fs: &mut [[f64; 6]],
    mut out: MOut,
    yp: &mut Crb,
) {
    let F = Fast::<K, PK, D, Q, TA>::column(Y);
    let (F0, Fk) = Fs.split_first_mut().expect("joint i is in its subtree");
    let (M0, Mk) = out.split();
    *M0 = Y.I[K];
    if !up {
        *F0 = col_to(&F);
        for ((m, r), x) in Mk.zip(Fk.iter()) {
            *m = x[3 + K];
            *r = *m;
        }
        return;
    }
    let jo = Fast::<K, PK, D, Q, TA>::new(jc, sc);
    if zr {
        // The parent is a root joint about z: its step reads only n_z.
        F0[5] = jo.act(&F).n[2];
        for ((m, r), x) in Mk.zip(Fk.iter_mut()) {
            *m = x[3 + K];
            *r = *m;
            x[5] = jo.act(&col_of(x)).n[2];
        }
        *yp = jo.to_parent(Y);
        return;
    }
    *F0 = col_to(&jo.act(&F));
    for ((m, r), x) in Mk.zip(Fk.iter_mut()) {
        *m = x[3 + K];
        *r = *m;
        *x = col_to(&jo.act(&col_of(x)));
    }
    *yp = jo.to_parent(Y);
}

/// [`node_fast`] for a prismatic joint along the unit axis `a` (any
/// direction) whose placement rotation is about coordinate axis K by
/// (s, c) (the identity: s = 0, c = 1), with `t` the translation of
/// `liMi` (placement translation + q·a in the parent's frame): F = Y·S =
/// (m a, h × a), M[k, i] = a·f_k, and the columns and Y go up by the
/// same rotation and shift as a revolute fast path (the Panda's fingers).
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn node_prismatic<const K: usize>(
    a: [f64; 3],
    t: [f64; 3],
    (s, c): (f64, f64),
    Y: &Crb,
    up: bool,
    Fs: &mut [[f64; 6]],
    mut out: MOut,
    yp: &mut Crb,
) {
    let h = Y.h;
    let F = Col {
        f: [Y.m * a[0], Y.m * a[1], Y.m * a[2]],
        n: [h[1] * a[2] - h[2] * a[1], h[2] * a[0] - h[0] * a[2], h[0] * a[1] - h[1] * a[0]],
    };
    let proj = |x: &[f64; 6]| a[0] * x[0] + a[1] * x[1] + a[2] * x[2];
    let (F0, Fk) = Fs.split_first_mut().expect("joint i is in its subtree");
    let (M0, Mk) = out.split();
    *M0 = a[0] * F.f[0] + a[1] * F.f[1] + a[2] * F.f[2];
    if !up {
        *F0 = col_to(&F);
        for ((m, r), x) in Mk.zip(Fk.iter()) {
            *m = proj(x);
            *r = *m;
        }
        return;
    }
    let jo = Fast::<K, 0, false, false, 3> { s, c, ps: 0.0, pc: 1.0, qs: 0.0, qc: 0.0, t };
    *F0 = col_to(&jo.act(&F));
    for ((m, r), x) in Mk.zip(Fk.iter_mut()) {
        *m = proj(x);
        *r = *m;
        *x = col_to(&jo.act(&col_of(x)));
    }
    *yp = jo.to_parent(Y);
}

/// A joint without a revolute fast path: [`node_prismatic`] for a
/// prismatic joint whose placement rotation is about a coordinate axis,
/// else [`node_general`]; `liMi[i]` was set by `set_rotation`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn node_other(model: &Model, liMi: &[Se3], i: usize, Y: &Crb, up: bool, Fs: &mut [[f64; 6]], out: MOut, yp: &mut Crb) {
    let jc = &model.jconst[i];
    if jc.revolute {
        return node_general(model, liMi, i, Y, up, Fs, out, yp);
    }
    let S = model.joints[i].motion_subspace();
    let a = [S.v.x, S.v.y, S.v.z];
    let tr = liMi[i].translation;
    let t = [tr.x, tr.y, tr.z];
    match jc.pl_rot {
        Rot3::Identity => node_prismatic::<0>(a, t, (0.0, 1.0), Y, up, Fs, out, yp),
        Rot3::X(s, c) => node_prismatic::<0>(a, t, (s, c), Y, up, Fs, out, yp),
        Rot3::Y(s, c) => node_prismatic::<1>(a, t, (s, c), Y, up, Fs, out, yp),
        Rot3::Z(s, c) => node_prismatic::<2>(a, t, (s, c), Y, up, Fs, out, yp),
        Rot3::General(_) => node_general(model, liMi, i, Y, up, Fs, out, yp),
    }
}

/// [`node_fast`] for any joint, through `liMi[i]`.
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn node_general(model: &Model, liMi: &[Se3], i: usize, Y: &Crb, up: bool, Fs: &mut [[f64; 6]], mut out: MOut, yp: &mut Crb) {
    let jm = &model.joints[i];
    let y = Y.origin_inertia();
    let X = &liMi[i];
    let F = y.mul_motion(&jm.motion_subspace());
    let (F0, Fk) = Fs.split_first_mut().expect("joint i is in its subtree");
    let (M0, Mk) = out.split();
    *M0 = jm.project(&F);
    *F0 = col_to(&from_force(&if up { X.act_force(&F) } else { F }));
    for ((m, r), x) in Mk.zip(Fk.iter_mut()) {
        let f = to_force(&col_of(x));
        *m = jm.project(&f);
        *r = *m;
        *x = col_to(&from_force(&if up { X.act_force(&f) } else { f }));
    }
    if up {
        *yp = Crb::from_origin(&y.transformed(X));
    }
}

fn to_force(F: &Col) -> Force {
    Force { f: Vector3::new(F.f[0], F.f[1], F.f[2]), n: Vector3::new(F.n[0], F.n[1], F.n[2]) }
}

fn from_force(F: &Force) -> Col {
    Col { f: [F.f.x, F.f.y, F.f.z], n: [F.n.x, F.n.y, F.n.z] }
}

/// The fast-path index of code C, quarter turn Q and translation axis T
/// as a constant pattern (`crba_node_index`).
struct Idx<const C: u8, const Q: bool, const T: u8>;

impl<const C: u8, const Q: bool, const T: u8> Idx<C, Q, T> {
    const V: u8 = crba_node_index(C, Q, T) as u8;
}

/// Calls `$f::<K, PK, D, Q, TA>$args` for the fast path of
/// [`JointConst::crba_node`] `$node` (one match on one byte), or
/// evaluates `$general`.
macro_rules! dispatch {
    ($node:expr, $f:ident $args:tt, $general:expr) => {
        dispatch!(@ $node, $f $args, $general,
            (1, 0, 0, false, false) (2, 0, 1, true, false) (3, 0, 2, true, false) (4, 0, 0, false, false)
            (5, 1, 0, true, false) (6, 1, 1, false, false) (7, 1, 2, true, false) (8, 1, 1, false, false)
            (9, 2, 0, true, false) (10, 2, 1, true, false) (11, 2, 2, false, false) (12, 2, 2, false, false)
            (2, 0, 1, true, true) (3, 0, 2, true, true) (5, 1, 0, true, true)
            (7, 1, 2, true, true) (9, 2, 0, true, true) (10, 2, 1, true, true))
    };
    (@ $node:expr, $f:ident $args:tt, $general:expr, $(($c:literal, $K:literal, $PK:literal, $D:literal, $Q:literal))*) => {
        match $node {
            $(
                Idx::<$c, $Q, 0>::V => $f::<$K, $PK, $D, $Q, 0> $args,
                Idx::<$c, $Q, 1>::V => $f::<$K, $PK, $D, $Q, 1> $args,
                Idx::<$c, $Q, 2>::V => $f::<$K, $PK, $D, $Q, 2> $args,
                Idx::<$c, $Q, 3>::V => $f::<$K, $PK, $D, $Q, 3> $args,
                Idx::<$c, $Q, 4>::V => $f::<$K, $PK, $D, $Q, 4> $args,
            )*
            _ => $general,
        }
    };
}

/// `liMi` of a joint without a fast path, given sin and cos of q.
#[inline(never)]
fn placement_general(model: &Model, i: usize, q: f64, s: f64, c: f64) -> Se3 {
    let (jm, pl) = (&model.joints[i], &model.jointPlacements[i]);
    match jm.kind {
        crate::model::JointKind::Revolute => Se3::new(jm.axis.rotate_right(&pl.rotation, s, c), pl.translation),
        crate::model::JointKind::Prismatic => jm.placement(pl, q),
    }
}

/// The joint rotation of joint i at coordinate q: for a fast path, the
/// sine and cosine of its angle about the axis; else `liMi[i]` is set
/// (and the sine and cosine of q returned, (0, 1) for a prismatic joint).
#[inline(always)]
fn joint_rotation(model: &Model, liMi: &mut [Se3], i: usize, jc: &JointConst, q: f64) -> (f64, f64) {
    match jc.code {
        RevPath::General => {
            let (s, c) = if jc.revolute { sin_cos(q) } else { (0.0, 1.0) };
            liMi[i] = placement_general(model, i, q, s, c);
            (s, c)
        }
        // Rot_K(θ)·Rot_K(q) = Rot_K(θ + q).
        RevPath::XAboutX | RevPath::YAboutY | RevPath::ZAboutZ => {
            let (s, c) = sin_cos(q);
            (jc.pl_sc.0 * c + jc.pl_sc.1 * s, jc.pl_sc.1 * c - jc.pl_sc.0 * s)
        }
        _ => sin_cos(q),
    }
}

/// M(q) into `data.M`.
pub fn crba(model: &Model, data: &mut Data, q: &[f64]) -> Result<()> {
    model.check_vector("q", q)?;
    let nv = model.nv;
    let mut carry = Crb { m: 0.0, h: [0.0; 3], I: [0.0; 6] };
    let mut share = carry;
    let M = data.M.as_mut_slice();
    let joints = model.crb_flow.iter().zip(&model.parents).zip(&model.jconst).zip(&model.subtree_end);
    for (i, (((&flow, &p), jc), &end)) in joints.enumerate().skip(1).rev() {
        let up = p > 0;
        let ci = i - 1;
        // Y's share of the parent's composite inertia: straight into `carry`
        // when the parent is the next joint.
        let carried = flow & tree::CARRY_OUT != 0;
        if !jc.revolute && end == i + 1 {
            // A leaf prismatic joint: its inertia is its body's.
            *(if carried { &mut carry } else { &mut share }) =
                node_leaf_prismatic(model, i, q[ci], up, &mut data.crb_F[i], &mut M[ci * nv + ci]);
        } else {
            let mut Y = Crb::from_packed(&model.body_c[i]);
            if flow & tree::CARRY_IN != 0 {
                Y.add(&carry);
            }
            if flow & tree::MEM_IN != 0 {
                Y.add(&Crb::from_origin(&data.Ycrb[i]));
            }
            // A root joint's columns stay in its frame: no rotation needed.
            let sc = if up { joint_rotation(model, &mut data.liMi, i, jc, q[ci]) } else { (0.0, 1.0) };
            // Column i of M from the diagonal down, and row i right of it.
            let (left, right) = M.split_at_mut((ci + 1) * nv);
            let out = MOut { col: &mut left[ci * nv + ci..ci * nv + end - 1], row: right.get_mut(ci..).unwrap_or(&mut []), nv };
            let Fs = &mut data.crb_F[i..end];
            let yp = if carried { &mut carry } else { &mut share };
            let zr = flow & tree::TO_ROOT_Z != 0;
            dispatch!(jc.crba_node, node_fast(jc, sc, &Y, up, zr, Fs, out, yp), node_other(model, &data.liMi, i, &Y, up, Fs, out, yp));
        }
        if !up || carried {
            continue;
        }
        if flow & tree::MEM_FIRST != 0 {
            data.Ycrb[p] = share.origin_inertia();
        } else {
            data.Ycrb[p].add_assign(&share.origin_inertia());
        }
    }
    Ok(())
}

/// CRBA proper, given the placements and `data.oS` for the current q.
pub(crate) fn crba_from_placements(model: &Model, data: &mut Data) {
    data.Ycrb[1..].copy_from_slice(&model.body[1..]);
    crba_backward(model, data);
}

/// The backward pass, with `data.Ycrb` holding the body inertias.
#[inline(always)]
fn crba_backward(model: &Model, data: &mut Data) {
    let n = model.njoints;
    let nv = model.nv;
    for i in (1..n).rev() {
        let p = model.parents[i];
        let t = data.liMi[i].translation;
        let Y = data.Ycrb[i];
        let ci = i - 1;
        let (F, mii, Yp) = with_joint!(model, data, i, |jo| {
            let F = jo.inertia_times_s(&Y);
            let Yp = if p > 0 { Some(shift_inertia(&jo.rotate_inertia(&Y), &t)) } else { None };
            (F, jo.project(&F), Yp)
        });
        let M = data.M.as_mut_slice();
        M[ci * nv + ci] = mii;
        if let Some(Yp) = Yp {
            data.Ycrb[p].add_assign(&Yp);
            let oF = data.oMi[i].act_force(&F);
            let mut j = p;
            while j > 0 {
                let mji = data.oS[j].dot(&oF);
                M[ci * nv + j - 1] = mji;
                M[(j - 1) * nv + ci] = mji;
                j = model.parents[j];
            }
        }
    }
}
