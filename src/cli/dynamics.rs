//! `task_space_control dynamics`: every dynamics quantity at one state, as
//! JSON.

use nalgebra::Matrix6xX;
use serde_json::{json, Value};

use crate::algorithms::{aba, compute_all_terms, frame_classical_acceleration, frame_jacobian, frame_placement, rnea, ReferenceFrame};
use crate::error::{Error, Result};
use crate::model::load_model;
use crate::{Data, Model};

/// The arguments of `dynamics`. Vectors are comma separated, one entry per
/// joint (`--q 0,-1,1,0.5,0,0.5`); a first entry may be negative
/// (`--q -1,0,0,0,0,0`).
#[derive(Debug, Clone, clap::Args)]
pub struct DynamicsArgs {
    /// Joint positions.
    #[arg(long = "q", value_name = "Q", allow_hyphen_values = true, value_parser = crate::parse::vector_entries)]
    pub q: ::std::vec::Vec<f64>,
    /// Joint velocities [default: zeros].
    #[arg(long = "v", value_name = "V", allow_hyphen_values = true, value_parser = crate::parse::vector_entries)]
    pub v: Option<::std::vec::Vec<f64>>,
    /// Joint accelerations: adds `rnea`, the torques that give them.
    #[arg(long = "a", value_name = "A", allow_hyphen_values = true, value_parser = crate::parse::vector_entries)]
    pub a: Option<::std::vec::Vec<f64>>,
    /// Joint torques: adds `aba`, the accelerations they give.
    #[arg(long = "tau", value_name = "T", allow_hyphen_values = true, value_parser = crate::parse::vector_entries)]
    pub tau: Option<::std::vec::Vec<f64>>,
    /// The frame (a link or joint name).
    #[arg(long, value_name = "NAME", default_value = "ee_link")]
    pub frame: String,
    /// The robot's URDF [default: the built-in UR5].
    #[arg(long, value_name = "FILE", value_hint = clap::ValueHint::FilePath)]
    pub urdf: Option<String>,
}

fn rows<R: nalgebra::Dim, C: nalgebra::Dim, S: nalgebra::RawStorage<f64, R, C>>(m: &nalgebra::Matrix<f64, R, C, S>) -> Vec<Vec<f64>> {
    (0..m.nrows()).map(|r| (0..m.ncols()).map(|c| m[(r, c)]).collect()).collect()
}

fn check_len(model: &Model, what: &'static str, x: &[f64]) -> Result<()> {
    if x.len() != model.nv {
        return Err(Error::SizeMismatch { what, got: x.len(), expected: model.nv });
    }
    Ok(())
}

/// The JSON report of `dynamics`.
pub fn dynamics_report(args: &DynamicsArgs) -> Result<Value> {
    let model = load_model(args.urdf.as_deref())?;
    let frame = model.frame_id(&args.frame)?;
    let n = model.nv;
    check_len(&model, "--q", &args.q)?;
    let v = args.v.clone().unwrap_or_else(|| vec![0.0; n]);
    check_len(&model, "--v", &v)?;
    let mut data = Data::new(&model);
    compute_all_terms(&model, &mut data, &args.q, &v)?;
    let oMf = frame_placement(&model, &mut data, frame);
    let mut J = Matrix6xX::zeros(n);
    frame_jacobian(&model, &data, frame, ReferenceFrame::LocalWorldAligned, &mut J)?;
    let jdqd = frame_classical_acceleration(&model, &data, frame, ReferenceFrame::LocalWorldAligned).to_vector();
    let svd = J.clone().svd(false, false);
    let mut sv: Vec<f64> = svd.singular_values.iter().copied().collect();
    sv.sort_by(|a, b| b.total_cmp(a));
    sv.resize(6, 0.0);
    let rank = sv.iter().filter(|s| **s > 1e-6).count();
    let mut out = json!({
        "frame": args.frame,
        "joint_names": model.joint_names(),
        "q": args.q,
        "v": v,
        "position": oMf.translation.as_slice(),
        "rotation": rows(&oMf.rotation),
        "jacobian": rows(&J),
        "jdot_qdot": jdqd.as_slice(),
        "mass_matrix": rows(&data.M),
        "nle": data.nle.as_slice(),
        "gravity": data.g.as_slice(),
        "singular_values": sv,
        "rank": rank,
    });
    if let Some(a) = &args.a {
        check_len(&model, "--a", a)?;
        rnea(&model, &mut data, &args.q, &v, a)?;
        out["rnea"] = json!(data.tau.as_slice());
    }
    if let Some(tau) = &args.tau {
        check_len(&model, "--tau", tau)?;
        aba(&model, &mut data, &args.q, &v, tau)?;
        out["aba"] = json!(data.ddq.as_slice());
    }
    Ok(out)
}
