//! The command-line front end of the `task_space_control` binary: argument
//! parsing and the `dynamics` report. Kept in the library so it is tested
//! like the rest; the binary only forwards `std::env::args`.

mod dynamics;
mod run;

pub use dynamics::{dynamics_report, DynamicsArgs};
pub use run::{run, RunArgs};

use crate::error::{Error, Result};

/// The UR5 description shipped with the package (`urdf/ur5.urdf`), built
/// into the binary so the commands work from any directory.
pub const UR5_URDF: &str = include_str!("../../urdf/ur5.urdf");

/// Parses a comma-separated vector such as `0,-1,1,0.5,0,0.5`.
pub fn parse_vector(what: &str, text: &str) -> Result<Vec<f64>> {
    text.split(',')
        .map(|s| s.trim())
        .enumerate()
        .map(|(k, s)| {
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| Error::InvalidInput(format!("{what}: entry {} `{s}` is not a finite number", k + 1)))
        })
        .collect()
}

/// Loads the model from `--urdf FILE`, or the built-in UR5.
pub fn load_model(urdf: Option<&str>) -> Result<crate::Model> {
    match urdf {
        Some(path) => crate::Model::from_urdf_file(path),
        None => crate::Model::from_urdf_str(UR5_URDF),
    }
}

/// Loads the model from a URDF file (or the built-in UR5) with the joints
/// named in `locked` made fixed at zero ([`crate::Model::from_urdf_locked`]).
pub fn load_model_locked(urdf: Option<&str>, locked: &[String]) -> Result<crate::Model> {
    if locked.is_empty() {
        return load_model(urdf);
    }
    let text = match urdf {
        Some(path) => std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.into(), source })?,
        None => UR5_URDF.to_string(),
    };
    let robot = urdf_rs::read_from_string(&text).map_err(|e| Error::UrdfParse(e.to_string()))?;
    crate::Model::from_urdf_locked(&robot, locked)
}

/// The usage text of the binary.
pub const USAGE: &str = "\
task_space_control — task-space motion control of a UR5 (lab 3), offline

USAGE:
  task_space_control run EXERCISE... | all [--out DIR] [--set NAME=VALUE ...] [--urdf FILE] [--strict]
  task_space_control list
  task_space_control dynamics --q Q [--v V] [--a A] [--tau T] [--frame NAME] [--urdf FILE]

  Vectors are comma separated, e.g. --q 0,-1,1,0.5,0,0.5 (negative first
  entries work as --q=-1,0,...). `dynamics` prints one JSON object with the
  pose, the world-aligned Jacobian, J̇q̇, M, h, g, the Jacobian's singular
  values and rank, and rnea (with --a) and aba (with --tau).

  `run --urdf FILE` runs on any serial arm (default: the built-in UR5; a
  preset YAML may name one with `urdf:`); give its controlled link with
  --set frame=LINK and its posture with --set q0=... (one entry per joint).
  Before a run the gains are checked against the step dt at M(q0) and
  Λ(q0): a damping or stiffness the step cannot hold is a warning naming
  the gain, joint or axis and the largest stable value; --strict makes it
  an error.
";
