//! Articulated Body Algorithm: forward dynamics q̈ = M(q)⁻¹(τ − h(q, q̇))
//! in O(n) (Featherstone 2008, §7.3, Table 7.1), in the world frame as in
//! Pinocchio's `aba(..., WORLD)`: every spatial quantity is expressed at the
//! world origin, so articulated inertias and bias forces pass to the parent
//! by plain addition (no 6×6 congruence per joint), and the joint motion
//! subspaces are the world Jacobian columns.
//!
//! Writes `data.liMi`, `data.oMi`, `data.jsc`, `data.oS`, `data.ov` (body
//! velocities, world frame), `data.oa_gf` (body accelerations with gravity,
//! world frame), the ABA buffers and `data.ddq`. `data.v` and `data.a_gf`
//! (joint-frame quantities) are not touched.
//!
//! [`aba_with_armature`] adds a diagonal to the mass matrix, the motors'
//! reflected rotor inertia (Pinocchio's `model.armature`): q̈ = (M(q) +
//! diag(armature))⁻¹(τ − h(q, q̇)). Featherstone's D_i = Sᵢᵀ Iᴬᵢ Sᵢ becomes
//! Sᵢᵀ Iᴬᵢ Sᵢ + armatureᵢ, which is all the articulated recursion needs: the
//! rotor's inertia acts on its own joint's coordinate only. RNEA leaves the
//! armature out, so ABA(q, q̇, RNEA(q, q̇, q̈) + armature·q̈) = q̈.

use nalgebra::{Matrix3, Matrix6, Vector6};

use super::jacobian::fill_world_subspaces;
use super::kinematics::{fk_step_k, Kin};
use crate::error::{Error, Result};
use crate::model::{Data, Model};
use crate::spatial::{skew, Motion, OriginInertia};

#[inline(always)]
fn vec6(m: &Motion) -> Vector6<f64> {
    Vector6::new(m.v.x, m.v.y, m.v.z, m.w.x, m.w.y, m.w.z)
}

/// The 6×6 matrix [[m·1, −ĥ], [ĥ, I]] of an inertia about the origin.
#[inline(always)]
fn matrix6(y: &OriginInertia) -> Matrix6<f64> {
    let hx: Matrix3<f64> = skew(&y.h);
    let mut out = Matrix6::zeros();
    out[(0, 0)] = y.m;
    out[(1, 1)] = y.m;
    out[(2, 2)] = y.m;
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-hx));
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&hx);
    out.fixed_view_mut::<3, 3>(3, 3).copy_from(&y.I);
    out
}

/// Forward dynamics: q̈ into `data.ddq`.
pub fn aba(model: &Model, data: &mut Data, q: &[f64], v: &[f64], tau: &[f64]) -> Result<()> {
    aba_impl(model, data, q, v, tau, None)
}

/// Forward dynamics with the armature `armature` (kg·m², one entry per
/// joint, each finite and ≥ 0) added to the diagonal of M: q̈ = (M(q) +
/// diag(armature))⁻¹(τ − h(q, q̇)) into `data.ddq`. With an armature of
/// zeros it is [`aba`], bit for bit.
pub fn aba_with_armature(model: &Model, data: &mut Data, q: &[f64], v: &[f64], tau: &[f64], armature: &[f64]) -> Result<()> {
    model.check_vector("armature", armature)?;
    if let Some(j) = armature.iter().position(|a| !(*a >= 0.0)) {
        return Err(Error::InvalidInput(format!("armature of joint {} = {} must be ≥ 0", j + 1, armature[j])));
    }
    aba_impl(model, data, q, v, tau, Some(armature))
}

#[inline(always)]
fn aba_impl(model: &Model, data: &mut Data, q: &[f64], v: &[f64], tau: &[f64], armature: Option<&[f64]>) -> Result<()> {
    model.check_vector("q", q)?;
    model.check_vector("v", v)?;
    model.check_vector("tau", tau)?;
    let n = model.njoints;
    // Pass 1: kinematics, world velocities, bias accelerations c = v × Sq̇
    // (kept in oa_gf), world body inertias and bias forces v ×* (Y v).
    {
        let mut k = Kin::new(&mut data.oMi, &mut data.liMi, &mut data.jsc, n);
        let q = &q[..n - 1];
        for i in 1..n {
            fk_step_k(model, &mut k, i, q[i - 1]);
        }
    }
    fill_world_subspaces(model, data);
    data.ov[0] = Motion::zero();
    for i in 1..n {
        let p = model.parents[i];
        let vj = data.oS[i] * v[i - 1];
        let vi = data.ov[p] + vj;
        data.oa_gf[i] = vi.cross(&vj);
        let Y = model.body[i].transformed(&data.oMi[i]);
        data.Yaba[i] = matrix6(&Y);
        data.pA[i] = vi.cross_force(&Y.mul_motion(&vi)).to_vector();
        data.ov[i] = vi;
    }
    // Pass 2: articulated inertias and bias forces, leaves to root.
    for i in (1..n).rev() {
        let S = vec6(&data.oS[i]);
        let U = data.Yaba[i] * S;
        let D = match armature {
            Some(a) => S.dot(&U) + a[i - 1],
            None => S.dot(&U),
        };
        if !(D > 0.0) {
            return Err(Error::Singular { what: format!("articulated inertia of joint `{}`", model.names[i]) });
        }
        let Dinv = 1.0 / D;
        let u = tau[i - 1] - S.dot(&data.pA[i]);
        data.U[i] = U;
        data.Dinv[i] = Dinv;
        data.u[i] = u;
        let p = model.parents[i];
        if p > 0 {
            let UD = U * Dinv;
            let Ia = data.Yaba[i] - UD * U.transpose();
            let c = vec6(&data.oa_gf[i]);
            let pa = data.pA[i] + Ia * c + UD * u;
            data.Yaba[p] += Ia;
            data.pA[p] += pa;
        }
    }
    // Pass 3: accelerations, root to leaves; gravity as base acceleration −g.
    data.oa_gf[0] = Motion::new(-model.gravity, nalgebra::Vector3::zeros());
    for i in 1..n {
        let p = model.parents[i];
        let ai = data.oa_gf[p] + data.oa_gf[i];
        let qdd = data.Dinv[i] * (data.u[i] - data.U[i].dot(&vec6(&ai)));
        data.ddq[i - 1] = qdd;
        data.oa_gf[i] = ai + data.oS[i] * qdd;
    }
    Ok(())
}
