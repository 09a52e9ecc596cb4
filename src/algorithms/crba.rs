//! Composite Rigid Body Algorithm: the joint-space mass matrix M(q)
//! (Featherstone 2008, §6.2, in body coordinates as Pinocchio's
//! `crba(..., LOCAL)`). Composite inertias are accumulated leaves to root in
//! the joint frames, stored about the joint origin
//! ([`OriginInertia`](crate::spatial::OriginInertia)), so moving one to the
//! parent is a rotation (two-component mixes for coordinate-axis joints and
//! placements) and an origin shift; Fᵢ = Y꜀ᵢ·Sᵢ is a column of Y꜀ᵢ and is
//! carried up the ancestor chain with the same cheap transforms, each
//! ancestor j reading M[j, i] = Sⱼᵀ·F as one component.
//!
//! [`crba`] needs only the joint placements: it writes `data.liMi`,
//! `data.jsc`, `data.Ycrb` and `data.M` (both triangles: M is symmetric),
//! not `data.oMi`. Inside [`compute_all_terms`](super::compute_all_terms),
//! where the world placements exist anyway, Fᵢ goes to the world once
//! instead and M[j, i] = Sⱼᵀ·Fᵢ with the world motion subspaces (the world
//! Jacobian columns).

use super::kinematics::{act_force_sparse, li_step, shift_inertia, shift_inertia_sparse, with_joint, JointOps};
use crate::error::Result;
use crate::model::{Data, Model};

/// M(q) into `data.M`.
pub fn crba(model: &Model, data: &mut Data, q: &[f64]) -> Result<()> {
    model.check_vector("q", q)?;
    let n = model.njoints;
    let nv = model.nv;
    for i in 1..n {
        li_step(model, data, i, q[i - 1]);
    }
    data.Ycrb[1..].copy_from_slice(&model.body[1..]);
    for i in (1..n).rev() {
        let p = model.parents[i];
        let t = data.liMi[i].translation;
        let Y = data.Ycrb[i];
        let ci = i - 1;
        let (mut F, mii) = with_joint!(model, data, i, |jo| {
            let F = jo.inertia_times_s(&Y);
            if p > 0 {
                data.Ycrb[p].add_assign(&shift_inertia_sparse(&jo.rotate_inertia(&Y), &t, model.jconst[i].t_axis));
                (act_force_sparse(&jo, &t, &F), jo.project(&F))
            } else {
                (F, jo.project(&F))
            }
        });
        data.M.as_mut_slice()[ci * nv + ci] = mii;
        // Up the chain: F in joint j's frame gives M[j, i] = Sⱼᵀ F.
        let mut j = p;
        while j > 0 {
            let pj = model.parents[j];
            let tj = data.liMi[j].translation;
            let (mji, Fp) = with_joint!(model, data, j, |jo| {
                let mji = jo.project(&F);
                (mji, if pj > 0 { act_force_sparse(&jo, &tj, &F) } else { F })
            });
            let M = data.M.as_mut_slice();
            M[ci * nv + j - 1] = mji;
            M[(j - 1) * nv + ci] = mji;
            F = Fp;
            j = pj;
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
