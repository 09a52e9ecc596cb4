//! The built-in robot and loading a model by the runner's rules: the UR5
//! description shipped with the package (`urdf/ur5.urdf`), built into the
//! library so every command and node works from any directory, or a URDF
//! file of the user's.

use super::Model;
use crate::error::{Error, Result};

/// The UR5 description shipped with the package (`urdf/ur5.urdf`).
pub const UR5_URDF: &str = include_str!("../../urdf/ur5.urdf");

/// The text of the URDF file at `path`, or of the built-in UR5 without
/// one: the robot a preset's `urdf:` names, as an engine that loads the
/// URDF itself (MuJoCo) reads it.
pub fn urdf_text(path: Option<&str>) -> Result<std::borrow::Cow<'static, str>> {
    match path {
        Some(p) => std::fs::read_to_string(p).map(Into::into).map_err(|source| Error::Io { path: p.into(), source }),
        None => Ok(UR5_URDF.into()),
    }
}

/// Loads the model from a URDF file (`--urdf FILE`), or the built-in UR5.
pub fn load_model(urdf: Option<&str>) -> Result<Model> {
    match urdf {
        Some(path) => Model::from_urdf_file(path),
        None => Model::from_urdf_str(UR5_URDF),
    }
}

/// Loads the model from a URDF file (or the built-in UR5) with the joints
/// named in `locked` made fixed at zero ([`Model::from_urdf_locked`]).
pub fn load_model_locked(urdf: Option<&str>, locked: &[String]) -> Result<Model> {
    if locked.is_empty() {
        return load_model(urdf);
    }
    let text = match urdf {
        Some(path) => std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.into(), source })?,
        None => UR5_URDF.to_string(),
    };
    let robot = urdf_rs::read_from_string(&text).map_err(|e| Error::UrdfParse(e.to_string()))?;
    Model::from_urdf_locked(&robot, locked)
}
