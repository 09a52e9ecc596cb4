//! `task_space_control dynamics`: every dynamics quantity at one state, as
//! JSON.

use nalgebra::Matrix6xX;
use serde_json::{json, Value};

use super::{load_model, parse_vector};
use crate::algorithms::{aba, compute_all_terms, frame_classical_acceleration, frame_jacobian, frame_placement, rnea, ReferenceFrame};
use crate::error::{Error, Result};
use crate::{Data, Model};

/// Parsed arguments of `dynamics`.
#[derive(Debug, Default, Clone)]
pub struct DynamicsArgs {
    /// Joint positions (required).
    pub q: Vec<f64>,
    /// Joint velocities (default 0).
    pub v: Option<Vec<f64>>,
    /// Joint accelerations: adds `rnea`.
    pub a: Option<Vec<f64>>,
    /// Joint torques: adds `aba`.
    pub tau: Option<Vec<f64>>,
    /// Frame name (default `ee_link`).
    pub frame: String,
    /// URDF file (default: the built-in UR5).
    pub urdf: Option<String>,
}

impl DynamicsArgs {
    /// Parses `--q Q [--v V] [--a A] [--tau T] [--frame NAME] [--urdf FILE]`
    /// (also `--q=Q`).
    pub fn parse(args: &[String]) -> Result<DynamicsArgs> {
        let mut out = DynamicsArgs { frame: "ee_link".into(), ..Default::default() };
        let mut q = None;
        let mut k = 0;
        while k < args.len() {
            let (key, inline) = match args[k].split_once('=') {
                Some((a, b)) if args[k].starts_with("--") => (a.to_string(), Some(b.to_string())),
                _ => (args[k].clone(), None),
            };
            let value = match inline {
                Some(v) => v,
                None => {
                    k += 1;
                    args.get(k).cloned().ok_or_else(|| Error::InvalidInput(format!("{key} needs a value")))?
                }
            };
            match key.as_str() {
                "--q" => q = Some(parse_vector("--q", &value)?),
                "--v" => out.v = Some(parse_vector("--v", &value)?),
                "--a" => out.a = Some(parse_vector("--a", &value)?),
                "--tau" => out.tau = Some(parse_vector("--tau", &value)?),
                "--frame" => out.frame = value,
                "--urdf" => out.urdf = Some(value),
                other => return Err(Error::InvalidInput(format!("unknown option `{other}` for dynamics"))),
            }
            k += 1;
        }
        out.q = q.ok_or_else(|| Error::InvalidInput("dynamics needs --q".into()))?;
        Ok(out)
    }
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
