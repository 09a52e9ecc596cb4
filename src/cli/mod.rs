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

/// The usage text of the binary.
pub const USAGE: &str = "\
task_space_control — task-space motion control of a UR5 (lab 3), offline

USAGE:
  task_space_control run EXERCISE... | all [--out DIR] [--set NAME=VALUE ...]
  task_space_control list
  task_space_control dynamics --q Q [--v V] [--a A] [--tau T] [--frame NAME] [--urdf FILE]

  Vectors are comma separated, e.g. --q 0,-1,1,0.5,0,0.5 (negative first
  entries work as --q=-1,0,...). `dynamics` prints one JSON object with the
  pose, the world-aligned Jacobian, J̇q̇, M, h, g, the Jacobian's singular
  values and rank, and rnea (with --a) and aba (with --tau).
";
