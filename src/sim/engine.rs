//! Which engine computes the simulated arm's accelerations, and what an
//! engine needs to load the robot.
//!
//! Both engines sit behind the one [`Simulator`](super::Simulator): the
//! same checks, the same actuators, the same external force, the same
//! integrator (the lab's, locosim's); only q̈ comes from the engine:
//!
//! * `lab` (the default): the project's own ABA on the controller's model
//!   (`lab.rs`);
//! * `mujoco`: MuJoCo's forward dynamics on the same URDF (`mujoco.rs`,
//!   cargo feature `mujoco`).

use serde::{Deserialize, Serialize};

use super::scene::Scene;
use crate::error::{Error, Result};

/// The engine of the simulator (`sim: { engine: … }`, `--set engine=…`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Engine {
    /// The project's ABA on the controller's model.
    #[default]
    Lab,
    /// MuJoCo (cargo feature `mujoco`).
    Mujoco,
}

/// What a build without the `mujoco` feature says when asked for MuJoCo.
pub const MUJOCO_NOT_BUILT: &str = "the `mujoco` engine is not in this build: it needs the cargo feature `mujoco` \
     (scripts/install_mujoco.sh installs the MuJoCo library, `source setup.bash` points the build at it, \
     then `cargo build --release --features mujoco`)";

impl Engine {
    /// Every engine, by name.
    pub const ALL: [Engine; 2] = [Engine::Lab, Engine::Mujoco];

    /// The engine's name as settings spell it.
    pub fn name(self) -> &'static str {
        match self {
            Engine::Lab => "lab",
            Engine::Mujoco => "mujoco",
        }
    }

    /// Parses the setting `name` = `value` (`lab` or `mujoco`).
    pub fn parse(name: &str, value: &str) -> Result<Self> {
        match value.trim() {
            "lab" => Ok(Engine::Lab),
            "mujoco" => Ok(Engine::Mujoco),
            v => Err(Error::Config(format!("`{name}` takes lab or mujoco, got `{v}`"))),
        }
    }

    /// The default engine (skipped when settings are written out, so a
    /// configuration without an engine reads and writes as before).
    pub fn is_lab(&self) -> bool {
        *self == Engine::Lab
    }

    /// Whether this build has the engine; `Err` names the cargo feature
    /// and the install script when it has not.
    pub fn check_built(self) -> Result<()> {
        self.check_in_build(cfg!(feature = "mujoco"))
    }

    /// [`check_built`](Self::check_built) for a build that has MuJoCo or
    /// not (`mujoco_built`), so that both answers are tested in any build.
    fn check_in_build(self, mujoco_built: bool) -> Result<()> {
        match self {
            Engine::Lab => Ok(()),
            Engine::Mujoco if mujoco_built => Ok(()),
            Engine::Mujoco => Err(Error::Config(MUJOCO_NOT_BUILT.into())),
        }
    }
}

impl std::fmt::Display for Engine {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The robot as an engine loads it: the URDF text the controller's model
/// was built from, the joints locked (made fixed at zero) in it, and the
/// scene around it.
#[derive(Debug, Clone, Copy)]
pub struct RobotSource<'a> {
    /// The URDF text.
    pub urdf: &'a str,
    /// Movable joints of the URDF made fixed at zero.
    pub lock_joints: &'a [String],
    /// The boxes the tool touches (empty: no contact); only MuJoCo has
    /// contact.
    pub scene: &'a Scene,
}

/// What the lab engine says of a scene.
pub fn lab_refuses_scene(scene: &Scene) -> Error {
    let names: Vec<&str> = scene.boxes.iter().map(|b| b.name.as_str()).collect();
    Error::Config(format!(
        "the scene (boxes {}) needs the `mujoco` engine: the `lab` engine has no contact (set `engine=mujoco`, \
         `sim: {{ engine: mujoco }}`)",
        names.join(", ")
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_build_without_mujoco_names_the_feature_and_the_install_script() {
        let err = Engine::Mujoco.check_in_build(false).unwrap_err().to_string();
        assert!(err.contains("cargo feature `mujoco`") && err.contains("scripts/install_mujoco.sh"), "{err}");
        assert!(Engine::Mujoco.check_in_build(true).is_ok());
        assert!(Engine::Lab.check_in_build(false).is_ok() && Engine::Lab.check_in_build(true).is_ok());
        // This build answers as its feature says.
        assert_eq!(Engine::Mujoco.check_built().is_ok(), cfg!(feature = "mujoco"));
    }

    #[test]
    fn names_parse_back_and_others_are_refused_by_name() {
        for e in Engine::ALL {
            assert_eq!(Engine::parse("engine", e.name()).unwrap(), e);
        }
        let err = Engine::parse("engine", "bullet").unwrap_err().to_string();
        assert!(err.contains("`engine` takes lab or mujoco, got `bullet`"), "{err}");
    }
}
