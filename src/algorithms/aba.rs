//! Articulated Body Algorithm: forward dynamics q̈ = M(q)⁻¹(τ − h(q, q̇))
//! in O(n) (Featherstone 2008, §7.3, Table 7.1, in body coordinates).
//! Writes `data.liMi`, `data.oMi`, `data.v`, `data.a_gf` (the body
//! accelerations, with gravity), the ABA buffers and `data.ddq`.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

use crate::error::{Error, Result};
use crate::model::{Data, Model};
use crate::spatial::{skew, Motion, Se3};

/// The joint's motion subspace as a 6-vector [linear; angular].
#[inline]
fn s_vector(model: &Model, i: usize) -> Vector6<f64> {
    model.joints[i].motion_subspace().to_vector()
}

/// `F · Y · Fᵀ`, the articulated inertia Y (child frame) in the parent
/// frame, where F = [[R, 0], [t̂R, R]] is the force transform of `liMi`.
#[inline]
fn transform_inertia(liMi: &Se3, Y: &Matrix6<f64>) -> Matrix6<f64> {
    let R = liMi.rotation;
    let tR: Matrix3<f64> = skew(&liMi.translation) * R;
    let mut F = Matrix6::zeros();
    F.fixed_view_mut::<3, 3>(0, 0).copy_from(&R);
    F.fixed_view_mut::<3, 3>(3, 0).copy_from(&tR);
    F.fixed_view_mut::<3, 3>(3, 3).copy_from(&R);
    F * Y * F.transpose()
}

/// Forward dynamics: q̈ into `data.ddq`.
pub fn aba(model: &Model, data: &mut Data, q: &[f64], v: &[f64], tau: &[f64]) -> Result<()> {
    model.check_vector("q", q)?;
    model.check_vector("v", v)?;
    model.check_vector("tau", tau)?;
    // Pass 1: kinematics, bias accelerations c (kept in a_gf), body inertias.
    data.v[0] = Motion::zero();
    for i in 1..model.njoints {
        let jm = &model.joints[i];
        let liMi = jm.placement(&model.jointPlacements[i], q[i - 1]);
        let p = model.parents[i];
        data.oMi[i] = if p == 0 { liMi } else { data.oMi[p].compose(&liMi) };
        let vj = jm.motion(v[i - 1]);
        let vi = liMi.act_inv_motion(&data.v[p]) + vj;
        data.a_gf[i] = vi.cross(&vj);
        let I = &model.inertias[i];
        data.Yaba[i] = I.matrix();
        data.pA[i] = I.vxiv(&vi).to_vector();
        data.v[i] = vi;
        data.liMi[i] = liMi;
    }
    // Pass 2: articulated inertias and bias forces, leaves to root.
    for i in (1..model.njoints).rev() {
        let S = s_vector(model, i);
        let U = data.Yaba[i] * S;
        let D = S.dot(&U);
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
            let Ia = data.Yaba[i] - U * U.transpose() * Dinv;
            let c = data.a_gf[i].to_vector();
            let pa = data.pA[i] + Ia * c + U * (u * Dinv);
            let Yp = transform_inertia(&data.liMi[i], &Ia);
            data.Yaba[p] += Yp;
            let fp = data.liMi[i].act_force(&crate::spatial::Force::new(
                Vector3::new(pa[0], pa[1], pa[2]),
                Vector3::new(pa[3], pa[4], pa[5]),
            ));
            data.pA[p] += fp.to_vector();
        }
    }
    // Pass 3: accelerations, root to leaves; gravity as base acceleration −g.
    data.a_gf[0] = Motion::new(-model.gravity, Vector3::zeros());
    for i in 1..model.njoints {
        let p = model.parents[i];
        let ai = data.liMi[i].act_inv_motion(&data.a_gf[p]) + data.a_gf[i];
        let aiv = ai.to_vector();
        let qdd = data.Dinv[i] * (data.u[i] - data.U[i].dot(&aiv));
        data.ddq[i - 1] = qdd;
        data.a_gf[i] = ai + model.joints[i].motion(qdd);
    }
    Ok(())
}
