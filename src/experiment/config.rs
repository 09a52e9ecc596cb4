//! An exercise preset: controller, references, initial posture, duration,
//! simulator settings. YAML, typed, unknown keys refused with the key named.
//! The presets of the lab live in `config/exercises/*.yaml` and are built
//! into the binary.

use serde::{Deserialize, Serialize};

use crate::control::{ControllerConfig, ControllerKind, LimitsConfig, NullSpace, PseudoInverseKind};
use crate::error::{Error, Result};
use crate::model::{FrameKind, Model};
use crate::parse::parse_vector;
use crate::sim::{Engine, SimConfig};
use crate::trajectory::{OrientationReferenceConfig, PositionReferenceConfig};

/// The most steps a run may have (duration / dt): 10⁷, 2.8 h at 1 kHz, a
/// log of about 3 GB.
pub const MAX_STEPS: f64 = 1e7;

/// The lab text's initial posture (eq. 23 belongs to it).
pub const LAB_Q0: [f64; 6] = [0.0, -1.0, 1.0, 0.5, 0.0, 0.5];
/// The current locosim lab's initial posture.
pub const LOCOSIM_Q0: [f64; 6] = [0.0, -1.0, 1.0, 0.5, 0.4, 0.5];

/// One exercise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentConfig {
    /// Exercise name (`1.4`, `3.2-random`, ...).
    pub exercise: String,
    /// A one-line description.
    #[serde(default)]
    pub title: String,
    /// The control law and its gains.
    pub controller: ControllerConfig,
    /// The position reference of the frame origin.
    #[serde(default)]
    pub position: PositionReferenceConfig,
    /// The orientation reference (6D laws); default: hold the initial one.
    #[serde(default = "hold")]
    pub orientation: OrientationReferenceConfig,
    /// Initial joint positions, also the postural target.
    #[serde(default = "lab_q0")]
    pub q0: Vec<f64>,
    /// Simulated time (s).
    #[serde(default = "five")]
    pub duration: f64,
    /// The controlled frame.
    #[serde(default = "ee_link")]
    pub frame: String,
    /// Simulator settings (dt, external force, the arm's actuator
    /// saturation `torque_limits`).
    #[serde(default)]
    pub sim: SimConfig,
    /// The limits on the controller's output (torque saturation and rate
    /// limit); default off, the lab's behaviour.
    #[serde(default)]
    pub limits: LimitsConfig,
    /// The robot's URDF; absent: the built-in UR5. In a YAML file a
    /// relative path is relative to the YAML file's folder, and `${VAR}`
    /// is replaced by the environment variable VAR (so a preset can name a
    /// robot installed elsewhere, e.g. `${EXAMPLE_ROBOT_DATA}/robots/...`).
    /// [`ExperimentConfig::preset`] resolves both.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub urdf: Option<String>,
    /// Movable joints of the URDF made fixed at their zero position before
    /// the model is built (the Panda's fingers); default none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub lock_joints: Vec<String>,
}

fn hold() -> OrientationReferenceConfig {
    OrientationReferenceConfig::Hold(Default::default())
}
fn lab_q0() -> Vec<f64> {
    LAB_Q0.to_vec()
}
fn five() -> f64 {
    5.0
}
fn ee_link() -> String {
    "ee_link".into()
}

/// The lab's presets: (name, YAML text), in lab order.
pub const PRESETS: &[(&str, &str)] = &[
    ("1.3", include_str!("../../config/exercises/1.3.yaml")),
    ("1.4", include_str!("../../config/exercises/1.4.yaml")),
    ("1.5", include_str!("../../config/exercises/1.5.yaml")),
    ("1.6", include_str!("../../config/exercises/1.6.yaml")),
    ("1.7", include_str!("../../config/exercises/1.7.yaml")),
    ("2.1", include_str!("../../config/exercises/2.1.yaml")),
    ("2.2", include_str!("../../config/exercises/2.2.yaml")),
    ("2.3", include_str!("../../config/exercises/2.3.yaml")),
    ("3.1", include_str!("../../config/exercises/3.1.yaml")),
    ("3.2", include_str!("../../config/exercises/3.2.yaml")),
    ("3.2-random", include_str!("../../config/exercises/3.2-random.yaml")),
    ("3.3", include_str!("../../config/exercises/3.3.yaml")),
    ("3.4", include_str!("../../config/exercises/3.4.yaml")),
    ("3.5", include_str!("../../config/exercises/3.5.yaml")),
    ("3.6", include_str!("../../config/exercises/3.6.yaml")),
];

/// Names of the presets.
pub fn preset_names() -> Vec<&'static str> {
    PRESETS.iter().map(|(n, _)| *n).collect()
}

impl ExperimentConfig {
    /// Parses YAML; `source` names it in errors.
    pub fn from_yaml(text: &str, source: &str) -> Result<Self> {
        let cfg: ExperimentConfig = serde_yaml::from_str(text).map_err(|e| Error::Config(format!("{source}: {e}")))?;
        Ok(cfg)
    }

    /// A built-in preset, or a YAML file if `name` is a path that exists.
    pub fn preset(name: &str) -> Result<Self> {
        if let Some((_, text)) = PRESETS.iter().find(|(n, _)| *n == name) {
            return Self::from_yaml(text, &format!("preset {name}"));
        }
        let path = std::path::Path::new(name);
        if path.extension().is_some_and(|e| e == "yaml" || e == "yml") {
            let text = std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
            let mut cfg = Self::from_yaml(&text, name)?;
            if let Some(urdf) = cfg.urdf.take() {
                let expanded = expand_env(&urdf).map_err(|e| Error::Config(format!("{name}: `urdf`: {e}")))?;
                let urdf_path = std::path::Path::new(&expanded);
                let resolved = match path.parent() {
                    Some(dir) if urdf_path.is_relative() => dir.join(urdf_path),
                    _ => urdf_path.to_path_buf(),
                };
                cfg.urdf = Some(resolved.to_string_lossy().into_owned());
            }
            return Ok(cfg);
        }
        Err(Error::Config(format!("unknown exercise `{name}` (known: {}, or a .yaml file)", preset_names().join(" "))))
    }

    /// Checks values that serde cannot.
    pub fn validate(&self, nv: usize) -> Result<()> {
        self.controller.validate(nv)?;
        self.position.validate()?;
        self.orientation.validate()?;
        self.sim.validate()?;
        self.limits.validate(nv)?;
        self.sim.actuator_limits().validate(nv)?;
        if self.q0.len() != nv || self.q0.iter().any(|x| !x.is_finite()) {
            return Err(Error::Config(format!("`q0` = {:?} must have {nv} finite entries", self.q0)));
        }
        if !(self.duration.is_finite() && self.duration > 0.0) {
            return Err(Error::Config(format!("`duration` = {} must be finite and > 0", self.duration)));
        }
        if !(self.duration / self.sim.dt <= MAX_STEPS) {
            return Err(Error::Config(format!(
                "`duration` / `dt` = {:?} / {:?} is more than {MAX_STEPS:e} steps",
                self.duration, self.sim.dt
            )));
        }
        Ok(())
    }

    /// Checks the configuration against the robot it will run on: every
    /// joint vector (`q0`, `kq`, `dq`, `kp`, `kd`) sized by the model (the
    /// error names the setting, its length and the model's joints), the
    /// controlled `frame` known (the error names it and lists the model's
    /// links), then [`ExperimentConfig::validate`].
    pub fn check_model(&self, model: &Model) -> Result<()> {
        let n = model.nv;
        let names = model.joint_names().join(" ");
        let sized = |what: &str, len: usize, one_allowed: bool| -> Result<()> {
            if len == n || (one_allowed && len == 1) {
                return Ok(());
            }
            let expected = if one_allowed { format!("1 or {n}") } else { n.to_string() };
            Err(Error::Config(format!(
                "`{what}` has {len} entries, expected {expected}: the model `{}` has the joints {names}",
                model.name
            )))
        };
        sized("q0", self.q0.len(), false)?;
        let g = &self.controller.gains;
        for (what, v) in [("kq", &g.kq), ("dq", &g.dq), ("kp", &g.kp), ("kd", &g.kd)] {
            sized(what, v.len(), true)?;
        }
        if model.frame_id(&self.frame).is_err() {
            let links: Vec<&str> = model.frames.iter().filter(|f| f.kind == FrameKind::Body).map(|f| f.name.as_str()).collect();
            return Err(Error::Config(format!(
                "`frame`: the model `{}` has no frame `{}` (its links: {})",
                model.name,
                self.frame,
                links.join(" ")
            )));
        }
        self.validate(n)
    }

    /// Number of simulation steps.
    pub fn steps(&self) -> usize {
        (self.duration / self.sim.dt).round() as usize
    }

    /// Applies one `NAME=VALUE` override (the runner's `--set`, the
    /// controller node's params). 3-vector gains accept one number.
    pub fn set(&mut self, assignment: &str) -> Result<()> {
        let (name, value) = assignment.split_once('=').ok_or_else(|| Error::Config(format!("`{assignment}` is not NAME=VALUE")))?;
        self.set_value(name.trim(), value.trim())
    }

    /// Applies one override given as name and text value.
    pub fn set_value(&mut self, name: &str, value: &str) -> Result<()> {
        let nums = || parse_vector(name, value).map_err(|e| Error::Config(e.to_string()));
        let v3 = || -> Result<[f64; 3]> {
            let v = nums()?;
            match v.len() {
                1 => Ok([v[0]; 3]),
                3 => Ok([v[0], v[1], v[2]]),
                n => Err(Error::Config(format!("`{name}` takes 1 or 3 numbers, got {n}"))),
            }
        };
        let scalar = || -> Result<f64> {
            let v = nums()?;
            if v.len() != 1 {
                return Err(Error::Config(format!("`{name}` takes one number, got {}", v.len())));
            }
            Ok(v[0])
        };
        let g = &mut self.controller.gains;
        match name {
            "q0" => self.q0 = nums()?,
            "kx" => g.kx = v3()?,
            "dx" => g.dx = v3()?,
            "ko" => g.ko = v3()?,
            "do" => g.do_ = v3()?,
            "kq" => g.kq = nums()?,
            "dq" => g.dq = nums()?,
            "kp" => g.kp = nums()?,
            "kd" => g.kd = nums()?,
            "rho" => self.controller.rho = scalar()?,
            "duration" => self.duration = scalar()?,
            "dt" => self.sim.dt = scalar()?,
            "ext_force" => {
                let f = nums()?;
                if f.len() != 3 {
                    return Err(Error::Config(format!("`ext_force` takes 3 numbers, got {}", f.len())));
                }
                self.sim.ext_force = [f[0], f[1], f[2]];
            }
            "ext_force_start" => self.sim.ext_force_start = scalar()?,
            // A build without the engine refuses it when the simulator is built.
            "engine" => self.sim.engine = Engine::parse(name, value)?,
            // The controller's limits and the arm's actuators alike.
            "torque_limits" => {
                self.limits.set_value(name, value)?;
                self.sim.torque_limits = self.limits.torque_limits.clone();
            }
            "torque_rate_limit" => self.limits.set_value(name, value)?,
            "controller" => self.controller.kind = ControllerKind::from_name(value)?,
            "pseudo_inverse" => {
                self.controller.pseudo_inverse = match value {
                    "damped" => PseudoInverseKind::Damped,
                    "svd" => PseudoInverseKind::Svd,
                    _ => return Err(Error::Config(format!("`pseudo_inverse` takes damped or svd, got `{value}`"))),
                }
            }
            "null_space" => {
                self.controller.null_space = match value {
                    "lab" => NullSpace::Lab,
                    "dynamically_consistent" => NullSpace::DynamicallyConsistent,
                    _ => return Err(Error::Config(format!("`null_space` takes lab or dynamically_consistent, got `{value}`"))),
                }
            }
            "frame" => self.frame = value.to_string(),
            "lock_joints" => self.lock_joints = value.split(',').map(|s| s.trim().to_string()).filter(|s| !s.is_empty()).collect(),
            _ => {
                return Err(Error::Config(format!(
                    "unknown setting `{name}` (known: q0 kx dx ko do kq dq kp kd rho duration dt ext_force ext_force_start engine torque_limits torque_rate_limit controller pseudo_inverse null_space frame lock_joints)"
                )))
            }
        }
        Ok(())
    }
}

/// Replaces every `${VAR}` in `text` by the environment variable VAR; an
/// unset variable or an unclosed `${` is an error naming it.
fn expand_env(text: &str) -> std::result::Result<String, String> {
    let mut out = String::new();
    let mut rest = text;
    while let Some(start) = rest.find("${") {
        out.push_str(&rest[..start]);
        let after = &rest[start + 2..];
        let end = after.find('}').ok_or_else(|| format!("`{text}` has an unclosed `${{`"))?;
        let var = &after[..end];
        let value = std::env::var(var).map_err(|_| format!("`{text}` names the environment variable `{var}`, which is not set"))?;
        out.push_str(&value);
        rest = &after[end + 1..];
    }
    out.push_str(rest);
    Ok(out)
}
