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
        match self {
            Engine::Lab => Ok(()),
            Engine::Mujoco if cfg!(feature = "mujoco") => Ok(()),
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
/// was built from and the joints locked (made fixed at zero) in it.
#[derive(Debug, Clone, Copy)]
pub struct RobotSource<'a> {
    /// The URDF text.
    pub urdf: &'a str,
    /// Movable joints of the URDF made fixed at zero.
    pub lock_joints: &'a [String],
}
