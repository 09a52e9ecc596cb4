//! The nodes' live parameters as dynamic_reconfigure shows them, and the
//! private ROS parameters kept in step with what is in force. Plain Rust:
//! the nodes turn these into dynamic_reconfigure's messages
//! (`src/ros/dynamic_reconfigure.rs`).
//!
//! * [`ParamSpec`] / [`ParamValue`] — one dynamic_reconfigure parameter
//!   (type, min, max, default, description, the enum choices) and a value;
//!   [`ParamSpec::edit_method`] is the enum text the Python client `eval`s.
//! * [`ControllerParams`] — `controller_node`'s table, from the model (the
//!   postural gains per joint, by joint name) and the preset in force:
//!   [`ControllerParams::values`] (configuration → values) and
//!   [`ControllerParams::settings`] (changed values → the runner's
//!   `--set NAME=VALUE` settings, refused by name when out of range or of
//!   the wrong type).
//! * [`ParamSync`] — the settings the user gave (by `rosparam` or
//!   dynamic_reconfigure), validated one by one through
//!   [`crate::interface::apply_setting`], and the private parameters the
//!   node writes so that the parameter server shows the values in force
//!   without taking its own writes back as settings.
//! * [`ExternalForce`] — `sim_node`'s push (on/off, magnitude, direction).
//!
//! The names, and the runner's setting each one changes:
//!
//! | dynamic_reconfigure | `--set` / `~param` |
//! |---|---|
//! | `exercise` | `exercise` (the preset) |
//! | `controller` | `controller` |
//! | `kx_x`, `kx_y`, `kx_z` | `kx=[x,y,z]` (translation stiffness; fzi: `trans_x`…) |
//! | `dx_x`, `dx_y`, `dx_z` | `dx=[x,y,z]` (translation damping) |
//! | `ko_x`, `ko_y`, `ko_z` | `ko=[x,y,z]` (rotation stiffness; fzi: `rot_x`…) |
//! | `do_x`, `do_y`, `do_z` | `do=[x,y,z]` (rotation damping) |
//! | `kq_<joint>`, `dq_<joint>` | `kq`, `dq`, one entry per joint in model order |
//! | `kp_<joint>`, `kd_<joint>` | `kp`, `kd` (1.3's joint PD), likewise |
//! | `rho`, `pseudo_inverse`, `null_space`, `torque_limits` | the same names |
//! | `torque_rate_limit` | `torque_rate_limit` (0 = `none`) |

use std::collections::BTreeMap;

use crate::control::{ControllerKind, Gains, NullSpace, PseudoInverseKind};
use crate::error::{Error, Result};
use crate::experiment::config::preset_names;
use crate::experiment::ExperimentConfig;
use crate::interface::apply_setting;
use crate::model::Model;

/// The name of the one group every parameter is in (dynamic_reconfigure's
/// root group: id 0, parent 0).
pub const ROOT_GROUP: &str = "Default";

/// A parameter's type, as dynamic_reconfigure names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamType {
    /// `bool`
    Bool,
    /// `int` (32 bits)
    Int,
    /// `double`
    Double,
    /// `str`
    Str,
}

impl ParamType {
    /// The type's name in a ParamDescription (the Python client casts by it).
    pub fn as_str(self) -> &'static str {
        match self {
            ParamType::Bool => "bool",
            ParamType::Int => "int",
            ParamType::Double => "double",
            ParamType::Str => "str",
        }
    }
}

/// A value of a parameter.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamValue {
    /// A bool.
    Bool(bool),
    /// An int.
    Int(i32),
    /// A double.
    Double(f64),
    /// A string.
    Str(String),
}

impl ParamValue {
    /// The value's type.
    pub fn kind(&self) -> ParamType {
        match self {
            ParamValue::Bool(_) => ParamType::Bool,
            ParamValue::Int(_) => ParamType::Int,
            ParamValue::Double(_) => ParamType::Double,
            ParamValue::Str(_) => ParamType::Str,
        }
    }

    fn as_f64(&self) -> Option<f64> {
        match self {
            ParamValue::Double(x) => Some(*x),
            ParamValue::Int(i) => Some(f64::from(*i)),
            _ => None,
        }
    }
}

impl std::fmt::Display for ParamValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ParamValue::Bool(b) => write!(f, "{b}"),
            ParamValue::Int(i) => write!(f, "{i}"),
            ParamValue::Double(x) => write!(f, "{x}"),
            ParamValue::Str(s) => write!(f, "{s}"),
        }
    }
}

/// One choice of an enum parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct EnumChoice {
    /// The name (also the value: every enum here is a string).
    pub name: String,
    /// What it means.
    pub description: String,
}

/// A dynamic_reconfigure parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamSpec {
    /// Its name.
    pub name: String,
    /// Its type.
    pub kind: ParamType,
    /// What it is, with its unit.
    pub description: String,
    /// Smallest value (strings: empty).
    pub min: ParamValue,
    /// Largest value (strings: empty).
    pub max: ParamValue,
    /// The default: the preset's value.
    pub default: ParamValue,
    /// The choices of an enum (empty for other parameters). The value may
    /// still be any text the setting takes (a list of torque limits, a
    /// preset YAML file).
    pub choices: Vec<EnumChoice>,
}

/// A Python string literal of `s`.
fn py_str(s: &str) -> String {
    let mut out = String::from("'");
    for c in s.chars() {
        match c {
            '\\' => out.push_str("\\\\"),
            '\'' => out.push_str("\\'"),
            '\n' => out.push_str("\\n"),
            c => out.push(c),
        }
    }
    out.push('\'');
    out
}

impl ParamSpec {
    fn double(name: String, description: String, min: f64, max: f64, default: f64) -> Self {
        // The range always holds the default (a preset's own large gain).
        let max = if default > max { default } else { max };
        Self {
            name,
            kind: ParamType::Double,
            description,
            min: ParamValue::Double(min),
            max: ParamValue::Double(max),
            default: ParamValue::Double(default),
            choices: Vec::new(),
        }
    }

    fn text(name: &str, description: &str, default: String, choices: Vec<EnumChoice>) -> Self {
        Self {
            name: name.to_string(),
            kind: ParamType::Str,
            description: description.to_string(),
            min: ParamValue::Str(String::new()),
            max: ParamValue::Str(String::new()),
            default: ParamValue::Str(default),
            choices,
        }
    }

    /// The ParamDescription's `edit_method`: empty for a plain parameter;
    /// for an enum the Python dict literal dynamic_reconfigure's generator
    /// writes (`{'enum': [{'name': …, 'type': 'str', 'value': …, …}],
    /// 'enum_description': …}`), which the Python client `eval`s to map a
    /// name to its value.
    pub fn edit_method(&self) -> String {
        if self.choices.is_empty() {
            return String::new();
        }
        let consts: Vec<String> = self
            .choices
            .iter()
            .map(|c| {
                format!(
                    "{{'name': {n}, 'type': 'str', 'value': {n}, 'srcline': 0, 'srcfile': '', 'cconsttype': 'const char * const', 'description': {d}, 'ctype': 'std::string'}}",
                    n = py_str(&c.name),
                    d = py_str(&c.description)
                )
            })
            .collect();
        format!("{{'enum': [{}], 'enum_description': {}}}", consts.join(", "), py_str(&self.description))
    }

    /// Whether `value` may be set: its type is this parameter's, a number
    /// is finite and within [min, max]. The error names the parameter.
    pub fn check(&self, value: &ParamValue) -> std::result::Result<(), String> {
        if value.kind() != self.kind {
            return Err(format!(
                "`{}` = `{value}` refused: it is a {}, `{}` takes a {}",
                self.name,
                value.kind().as_str(),
                self.name,
                self.kind.as_str()
            ));
        }
        if let (Some(x), Some(lo), Some(hi)) = (value.as_f64(), self.min.as_f64(), self.max.as_f64()) {
            if !x.is_finite() || x < lo || x > hi {
                return Err(format!("`{}` = {x} refused: out of range [{lo}, {hi}]", self.name));
            }
        }
        Ok(())
    }
}

/// What a controller parameter changes.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Target {
    /// A setting taken as text (`exercise`, `controller`, `pseudo_inverse`, …).
    Text(&'static str),
    /// A number setting (`rho`).
    Number(&'static str),
    /// `torque_rate_limit`: 0 is `none`.
    RateLimit,
    /// One axis (0, 1, 2) of a Cartesian gain (`kx`, `dx`, `ko`, `do`).
    Axis(&'static str, usize),
    /// One joint of a joint gain (`kq`, `dq`, `kp`, `kd`).
    Joint(&'static str, usize),
}

/// The Cartesian gains per axis: (setting, what, unit, largest value).
const AXIS_GAINS: [(&str, &str, &str, f64); 4] = [
    ("kx", "translation stiffness Kx", "N/m", 1e5),
    ("dx", "translation damping Dx", "N·s/m", 1e4),
    ("ko", "rotation stiffness Ko", "N·m/rad", 1e5),
    ("do", "rotation damping Do", "N·m·s/rad", 1e4),
];
/// The joint gains per joint: (setting, what, unit, largest value).
const JOINT_GAINS: [(&str, &str, &str, f64); 4] = [
    ("kq", "postural stiffness Kq", "N·m/rad", 1e4),
    ("dq", "postural damping Dq", "N·m·s/rad", 1e3),
    ("kp", "joint PD stiffness Kp of ik_joint_pd", "N·m/rad", 1e4),
    ("kd", "joint PD damping Kd of ik_joint_pd", "N·m·s/rad", 1e3),
];
const AXES: [&str; 3] = ["x", "y", "z"];

fn axis_gain(config: &ExperimentConfig, setting: &str) -> [f64; 3] {
    let g = &config.controller.gains;
    match setting {
        "kx" => g.kx,
        "dx" => g.dx,
        "ko" => g.ko,
        _ => g.do_,
    }
}

fn joint_gain(config: &ExperimentConfig, setting: &str, nv: usize) -> Vec<f64> {
    let g = &config.controller.gains;
    let v = match setting {
        "kq" => &g.kq,
        "dq" => &g.dq,
        "kp" => &g.kp,
        _ => &g.kd,
    };
    Gains::joint(v, nv).as_slice().to_vec()
}

fn numbers_text(v: &[f64]) -> String {
    v.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(",")
}

/// `controller_node`'s dynamic_reconfigure parameters (see the module
/// docs for the names).
#[derive(Debug, Clone)]
pub struct ControllerParams {
    specs: Vec<ParamSpec>,
    targets: Vec<Target>,
    nv: usize,
}

impl ControllerParams {
    /// The table for a robot with `joint_names` (model order); the
    /// defaults are `defaults`' values (the preset in force, with the
    /// node's own defaults such as its torque limits).
    pub fn new(joint_names: &[String], defaults: &ExperimentConfig) -> Self {
        let nv = joint_names.len();
        let mut specs = Vec::new();
        let mut targets = Vec::new();
        let mut push = |s: ParamSpec, t: Target| {
            specs.push(s);
            targets.push(t);
        };
        let exercises = preset_names()
            .into_iter()
            .map(|n| EnumChoice { name: n.to_string(), description: ExperimentConfig::preset(n).map(|c| c.title).unwrap_or_default() })
            .collect();
        push(
            ParamSpec::text(
                "exercise",
                "The lab exercise whose preset the settings start from (or a preset YAML file)",
                defaults.exercise.clone(),
                exercises,
            ),
            Target::Text("exercise"),
        );
        let laws = ControllerKind::ALL
            .iter()
            .map(|k| EnumChoice { name: k.name().to_string(), description: law_description(*k).to_string() })
            .collect();
        push(
            ParamSpec::text("controller", "The control law", defaults.controller.kind.name().to_string(), laws),
            Target::Text("controller"),
        );
        for (setting, what, unit, max) in AXIS_GAINS {
            let d = axis_gain(defaults, setting);
            for (i, axis) in AXES.iter().enumerate() {
                let desc = format!("{what}, {axis} axis ({unit}); `{setting}` entry {}", i + 1);
                push(ParamSpec::double(format!("{setting}_{axis}"), desc, 0.0, max, d[i]), Target::Axis(setting, i));
            }
        }
        for (setting, what, unit, max) in JOINT_GAINS {
            let d = joint_gain(defaults, setting, nv);
            for (i, joint) in joint_names.iter().enumerate() {
                let desc = format!("{what}, joint {joint} ({unit}); `{setting}` entry {}", i + 1);
                push(ParamSpec::double(format!("{setting}_{joint}"), desc, 0.0, max, d[i]), Target::Joint(setting, i));
            }
        }
        let c = &defaults.controller;
        push(
            ParamSpec::double(
                "rho".into(),
                "Regularisation ρ of the task inverses (id_6d; damped: ρ², svd: threshold ρ·σ_max)".into(),
                0.0,
                1.0,
                c.rho,
            ),
            Target::Number("rho"),
        );
        let pinv = vec![
            EnumChoice { name: "damped".into(), description: "Damped least squares with ρ".into() },
            EnumChoice { name: "svd".into(), description: "Singular values below ρ·σ_max dropped".into() },
        ];
        push(
            ParamSpec::text("pseudo_inverse", "How id_6d regularises its inverses", pseudo_inverse_name(c.pseudo_inverse).into(), pinv),
            Target::Text("pseudo_inverse"),
        );
        let ns = vec![
            EnumChoice { name: "lab".into(), description: "The lab's N = I - J^T J^T#".into() },
            EnumChoice { name: "dynamically_consistent".into(), description: "N = I - J^T Λ J M^-1".into() },
        ];
        push(
            ParamSpec::text("null_space", "The null-space projector of the postural task", null_space_name(c.null_space).into(), ns),
            Target::Text("null_space"),
        );
        let limits = vec![
            EnumChoice { name: "urdf".into(), description: "Saturate at the URDF's <limit effort>".into() },
            EnumChoice { name: "none".into(), description: "No saturation (the lab's runs)".into() },
        ];
        push(
            ParamSpec::text(
                "torque_limits",
                "Torque saturation of the commands: urdf, none, or one limit per joint (N·m, comma separated)",
                defaults.limits.torque_limits.to_string(),
                limits,
            ),
            Target::Text("torque_limits"),
        );
        push(
            ParamSpec::double(
                "torque_rate_limit".into(),
                "Largest torque change (N·m/s); 0: off".into(),
                0.0,
                1e6,
                defaults.limits.torque_rate_limit.unwrap_or(0.0),
            ),
            Target::RateLimit,
        );
        Self { specs, targets, nv }
    }

    /// Every parameter, in the order dynparam lists them.
    pub fn specs(&self) -> &[ParamSpec] {
        &self.specs
    }

    /// The values of `config`, by parameter.
    pub fn values(&self, config: &ExperimentConfig) -> Vec<(String, ParamValue)> {
        self.specs
            .iter()
            .zip(&self.targets)
            .map(|(s, t)| {
                let v = match *t {
                    Target::Text(name) => ParamValue::Str(setting_text(config, name)),
                    Target::Number(_) => ParamValue::Double(config.controller.rho),
                    Target::RateLimit => ParamValue::Double(config.limits.torque_rate_limit.unwrap_or(0.0)),
                    Target::Axis(name, i) => ParamValue::Double(axis_gain(config, name)[i]),
                    Target::Joint(name, i) => ParamValue::Double(joint_gain(config, name, self.nv)[i]),
                };
                (s.name.clone(), v)
            })
            .collect()
    }

    /// The runner's settings (`NAME`, `VALUE`) that give `config` the
    /// changed values `changes`: per-axis and per-joint values merged into
    /// whole vectors with the rest of `config`'s. A change with an unknown
    /// name, the wrong type, or a number out of range or not finite is
    /// refused by name (the second list) and left out.
    pub fn settings(&self, config: &ExperimentConfig, changes: &[(String, ParamValue)]) -> (Vec<(String, String)>, Vec<String>) {
        let mut refused = Vec::new();
        let mut texts: BTreeMap<&'static str, String> = BTreeMap::new();
        let mut vectors: BTreeMap<&'static str, Vec<f64>> = BTreeMap::new();
        for (name, value) in changes {
            let Some(i) = self.specs.iter().position(|s| &s.name == name) else {
                refused.push(format!("unknown parameter `{name}` refused"));
                continue;
            };
            if let Err(e) = self.specs[i].check(value) {
                refused.push(e);
                continue;
            }
            match (self.targets[i], value) {
                (Target::Text(setting), ParamValue::Str(s)) => {
                    texts.insert(setting, s.trim().to_string());
                }
                (Target::Number(setting), v) => {
                    texts.insert(setting, v.to_string());
                }
                (Target::RateLimit, v) => {
                    let x = v.as_f64().unwrap_or(0.0);
                    texts.insert("torque_rate_limit", if x > 0.0 { x.to_string() } else { "none".into() });
                }
                (Target::Axis(setting, axis), v) => {
                    let e = vectors.entry(setting).or_insert_with(|| axis_gain(config, setting).to_vec());
                    e[axis] = v.as_f64().unwrap_or(f64::NAN);
                }
                (Target::Joint(setting, joint), v) => {
                    let e = vectors.entry(setting).or_insert_with(|| joint_gain(config, setting, self.nv));
                    e[joint] = v.as_f64().unwrap_or(f64::NAN);
                }
                // The type was checked: a text target has a string.
                (Target::Text(setting), v) => refused.push(format!("`{setting}` = `{v}` refused: not a string")),
            }
        }
        let mut out: Vec<(String, String)> = texts.into_iter().map(|(k, v)| (k.to_string(), v)).collect();
        out.extend(vectors.into_iter().map(|(k, v)| (k.to_string(), numbers_text(&v))));
        (out, refused)
    }
}

fn law_description(k: ControllerKind) -> &'static str {
    match k {
        ControllerKind::IkJointPd => "1.3: IK to joint references, joint PD + inverse-dynamics feed-forward",
        ControllerKind::CartesianPd => "1.4: Cartesian PD, tau = J^T (Kx e + Dx de)",
        ControllerKind::CartesianPdPostural => "1.5: Cartesian PD + postural task in the null space",
        ControllerKind::CartesianPdGravity => "1.6: + gravity compensation",
        ControllerKind::CartesianPdFeedforward => "1.7: + acceleration feed-forward",
        ControllerKind::CartesianId => "2.1: Cartesian inverse dynamics",
        ControllerKind::CartesianIdSimplified => "2.2: simplified Cartesian inverse dynamics",
        ControllerKind::Pd6d => "3.1-3.4: 6D PD + g, angle-axis error",
        ControllerKind::Pd6dQuaternion => "3.5: 6D PD + g, quaternion error",
        ControllerKind::Id6d => "3.6: 6D inverse dynamics",
    }
}

fn pseudo_inverse_name(k: PseudoInverseKind) -> &'static str {
    match k {
        PseudoInverseKind::Damped => "damped",
        PseudoInverseKind::Svd => "svd",
    }
}

fn null_space_name(k: NullSpace) -> &'static str {
    match k {
        NullSpace::Lab => "lab",
        NullSpace::DynamicallyConsistent => "dynamically_consistent",
    }
}

/// A text setting of `config` as its `--set` value.
fn setting_text(config: &ExperimentConfig, name: &str) -> String {
    match name {
        "exercise" => config.exercise.clone(),
        "controller" => config.controller.kind.name().to_string(),
        "pseudo_inverse" => pseudo_inverse_name(config.controller.pseudo_inverse).to_string(),
        "null_space" => null_space_name(config.controller.null_space).to_string(),
        "torque_limits" => config.limits.torque_limits.to_string(),
        _ => String::new(),
    }
}

/// The private parameters `controller_node` writes so that the parameter
/// server shows the configuration in force: the runner's names, vectors
/// as lists of doubles (joint gains one per joint), switches as strings.
pub fn param_values(config: &ExperimentConfig, nv: usize) -> Vec<(&'static str, serde_json::Value)> {
    use serde_json::Value;
    let list = |v: &[f64]| Value::from(v.to_vec());
    let g = &config.controller.gains;
    let mut out = vec![
        ("exercise", Value::from(config.exercise.clone())),
        ("controller", Value::from(config.controller.kind.name())),
        ("kx", list(&g.kx)),
        ("dx", list(&g.dx)),
        ("ko", list(&g.ko)),
        ("do", list(&g.do_)),
    ];
    for name in ["kq", "dq", "kp", "kd"] {
        out.push((name, list(&joint_gain(config, name, nv))));
    }
    out.push(("rho", Value::from(config.controller.rho)));
    out.push(("pseudo_inverse", Value::from(pseudo_inverse_name(config.controller.pseudo_inverse))));
    out.push(("null_space", Value::from(null_space_name(config.controller.null_space))));
    out.push((
        "torque_limits",
        match &config.limits.torque_limits {
            crate::control::TorqueLimits::Values(v) => list(v),
            other => Value::from(other.to_string()),
        },
    ));
    out.push(("torque_rate_limit", config.limits.torque_rate_limit.map_or_else(|| Value::from("none"), Value::from)));
    out.push(("q0", list(&config.q0)));
    out.push(("frame", Value::from(config.frame.clone())));
    out
}

/// A parameter value as the text a setting takes: numbers as serde_json
/// prints them, lists comma separated, booleans `true`/`false`; None for
/// nested values. (The nodes read the parameter server this way.)
pub fn param_text(v: &serde_json::Value) -> Option<String> {
    use serde_json::Value;
    match v {
        Value::String(s) => Some(s.clone()),
        Value::Bool(b) => Some(b.to_string()),
        Value::Number(n) => Some(n.to_string()),
        Value::Array(items) => {
            let parts: Option<Vec<String>> = items
                .iter()
                .map(|x| match x {
                    Value::Number(n) => Some(n.to_string()),
                    Value::String(s) => Some(s.clone()),
                    Value::Bool(b) => Some(b.to_string()),
                    _ => None,
                })
                .collect();
            parts.map(|p| p.join(","))
        }
        Value::Null | Value::Object(_) => None,
    }
}

/// A parameter as read from the server: its text, or why it cannot be a
/// setting (NaN reads as null, a dictionary, …).
pub type ParamRead = std::result::Result<String, String>;

/// [`param_text`], or why the value cannot be a setting, in words a user
/// can act on: an XML-RPC double NaN or Inf (`rosparam set ... .nan`, or
/// `[.nan, 1, 2]`) reads as null, so a null, alone or as a list's element
/// (counted from 1), is named as not a finite number.
pub fn param_read(v: &serde_json::Value) -> ParamRead {
    use serde_json::Value;
    if let Some(text) = param_text(v) {
        return Ok(text);
    }
    Err(match v {
        Value::Null => "not a finite number (NaN, Inf or empty)".to_string(),
        Value::Array(items) => {
            let (k, x) = items
                .iter()
                .enumerate()
                .find(|(_, x)| !matches!(x, Value::Number(_) | Value::String(_) | Value::Bool(_)))
                .map(|(k, x)| (k + 1, x))
                .unwrap_or((0, &Value::Null));
            if x.is_null() {
                format!("entry {k} is not a finite number (NaN or Inf)")
            } else {
                format!("entry {k} is a list or dictionary, not a number, boolean or string")
            }
        }
        _ => "a dictionary, not a number, list, boolean or string".to_string(),
    })
}

/// What [`ParamSync::apply`] did.
#[derive(Debug, Clone)]
pub struct Applied {
    /// The configuration the accepted settings describe (the one in force
    /// when nothing was accepted).
    pub config: ExperimentConfig,
    /// Refusals, each naming the setting and why.
    pub refused: Vec<String>,
}

/// The settings of a live node and its private parameters, kept in step.
///
/// The settings are the user's: each changed parameter (by `rosparam
/// set`, or a dynamic_reconfigure set turned into settings) is checked on
/// its own by building the whole configuration with it (the exercise's
/// preset, the node's defaults, then every setting, `q0` first and the
/// others in name order ([`crate::interface::settings_in_order`]), through
/// [`apply_setting`], then [`ExperimentConfig::check_model`]); a bad one is
/// refused by name and never kept, so the settings always build.
///
/// The node then writes the values in force back ([`ParamSync::to_write`]),
/// and remembers what it wrote: a parameter whose text is what the node
/// wrote (or what it last read) is not a change. So the preset's values the
/// node shows are never taken as the user's settings, and `rosparam set
/// exercise 2.3` still gives 2.3's gains; only what the user changed
/// stays. `rosparam delete` of a parameter (or an empty value) drops the
/// user's setting: the preset's value is back, and written again.
#[derive(Debug, Clone)]
pub struct ParamSync {
    model: Model,
    default_exercise: String,
    node_defaults: BTreeMap<String, String>,
    overrides: BTreeMap<String, String>,
    config: ExperimentConfig,
    previous: Option<(BTreeMap<String, String>, ExperimentConfig)>,
    seen: BTreeMap<String, ParamRead>,
    written: BTreeMap<String, String>,
}

impl ParamSync {
    /// No settings yet: `default_exercise`'s preset with `node_defaults`
    /// (settings the node applies under the user's, such as its torque
    /// limits), on `model`.
    pub fn new(default_exercise: &str, model: &Model, node_defaults: BTreeMap<String, String>) -> Result<Self> {
        let mut s = Self {
            model: model.clone(),
            default_exercise: default_exercise.to_string(),
            node_defaults,
            overrides: BTreeMap::new(),
            config: ExperimentConfig::preset(default_exercise)?,
            previous: None,
            seen: BTreeMap::new(),
            written: BTreeMap::new(),
        };
        // The bare preset may not fit the model (another arm's q0, so the
        // node's defaults cannot be checked with it either): then it stays
        // as it is until the node's `exercise` (applied first by
        // `ParamSync::start`) gives one that fits; the node reports a
        // first configuration that does not build.
        if let Ok(config) = s.build_unchecked(&BTreeMap::new()) {
            s.config = config;
        }
        Ok(s)
    }

    /// The configuration the settings describe.
    pub fn config(&self) -> &ExperimentConfig {
        &self.config
    }

    /// The user's settings in force (name → text).
    pub fn overrides(&self) -> &BTreeMap<String, String> {
        &self.overrides
    }

    /// The configuration without any user setting: the preset of the
    /// exercise in force with the node's defaults (dynamic_reconfigure's
    /// defaults).
    pub fn defaults(&self) -> ExperimentConfig {
        let mut exercise = BTreeMap::new();
        if let Some(e) = self.overrides.get("exercise") {
            exercise.insert("exercise".to_string(), e.clone());
        }
        self.build_unchecked(&exercise).unwrap_or_else(|_| self.config.clone())
    }

    fn build_unchecked(&self, overrides: &BTreeMap<String, String>) -> std::result::Result<ExperimentConfig, (String, Error)> {
        let exercise = overrides.get("exercise").map(String::as_str).unwrap_or(&self.default_exercise);
        let mut config = ExperimentConfig::preset(exercise).map_err(|e| ("exercise".to_string(), e))?;
        let mut settings = self.node_defaults.clone();
        settings.extend(overrides.iter().map(|(k, v)| (k.clone(), v.clone())));
        for (name, value) in crate::interface::settings_in_order(&settings) {
            if name == "exercise" {
                continue;
            }
            apply_setting(&mut config, self.model.nv, name, value).map_err(|e| (name.clone(), e))?;
        }
        Ok(config)
    }

    fn build(&self, overrides: &BTreeMap<String, String>) -> std::result::Result<ExperimentConfig, (String, Error)> {
        let config = self.build_unchecked(overrides)?;
        config.check_model(&self.model).map_err(|e| (String::new(), e))?;
        Ok(config)
    }

    /// The first settings, from the parameters a node starts with: the
    /// exercise first, then every other parameter whose value is not the
    /// one the node would write for that exercise's preset. So a node
    /// started again over its predecessor's parameters takes the user's
    /// settings back, not the preset values it had written (which would
    /// then stay across a later exercise change).
    pub fn start(&mut self, params: &BTreeMap<String, ParamRead>) -> Applied {
        let mut refused = Vec::new();
        // The exercise alone may not fit the model (a preset of another
        // arm, with q0 and frame among the params): then it goes with them.
        let mut exercise_later = None;
        if let Some(e) = params.get("exercise") {
            let mut alone = self.clone();
            if alone.apply(&[("exercise".to_string(), e.clone())]).refused.is_empty() {
                *self = alone;
            } else {
                exercise_later = Some(("exercise".to_string(), e.clone()));
            }
        }
        for (name, value) in param_values(&self.config, self.model.nv) {
            if let Some(text) = param_text(&value) {
                self.written.insert(name.to_string(), text);
            }
        }
        let mut changes: Vec<(String, ParamRead)> = exercise_later.into_iter().collect();
        changes.extend(self.changed(params).into_iter().filter(|(n, _)| n != "exercise"));
        let mut applied = self.apply(&changes);
        refused.append(&mut applied.refused);
        applied.refused = refused;
        applied
    }

    /// The parameters (the node's settings part, by name) that changed
    /// since the last call and are not what the node wrote: the user's
    /// changes. A parameter that is gone is a change to "" (back to the
    /// preset's value).
    pub fn changed(&mut self, params: &BTreeMap<String, ParamRead>) -> Vec<(String, ParamRead)> {
        let names: Vec<String> =
            params.keys().chain(self.seen.keys()).cloned().collect::<std::collections::BTreeSet<_>>().into_iter().collect();
        let mut out = Vec::new();
        for name in names {
            let now = params.get(&name);
            if now == self.seen.get(&name) {
                continue;
            }
            match now {
                Some(v) => self.seen.insert(name.clone(), v.clone()),
                None => self.seen.remove(&name),
            };
            let echo = matches!((now, self.written.get(&name)), (Some(Ok(t)), Some(w)) if t == w);
            if !echo {
                out.push((name, now.cloned().unwrap_or_else(|| Ok(String::new()))));
            }
        }
        out
    }

    /// Takes the settings `changes`: all of them if the configuration
    /// builds with them together, else one by one (`exercise` first, then
    /// `q0`), each kept if the configuration builds with it and refused by
    /// name if not. An empty value drops the setting (the preset's value is
    /// back).
    pub fn apply(&mut self, changes: &[(String, ParamRead)]) -> Applied {
        self.previous = Some((self.overrides.clone(), self.config.clone()));
        // All at once first: settings that only fit together (another arm's
        // exercise, q0 and frame) are taken together.
        let mut all = self.overrides.clone();
        let mut readable = true;
        for (name, value) in changes {
            match value {
                Ok(v) if v.trim().is_empty() => {
                    all.remove(name);
                }
                Ok(v) => {
                    all.insert(name.clone(), v.trim().to_string());
                }
                Err(_) => readable = false,
            }
        }
        if readable {
            if let Ok(config) = self.build(&all) {
                self.overrides = all;
                self.config = config;
                return Applied { config: self.config.clone(), refused: Vec::new() };
            }
        }
        // Then one by one, each refused by name if the configuration does
        // not build with it: the exercise, q0, the others by name.
        let mut refused = Vec::new();
        let mut ordered: Vec<&(String, ParamRead)> = changes.iter().filter(|(n, _)| n == "exercise").collect();
        ordered.extend(changes.iter().filter(|(n, _)| n == "q0"));
        ordered.extend(changes.iter().filter(|(n, _)| n != "exercise" && n != "q0"));
        for (name, value) in ordered {
            let value = match value {
                Ok(v) => v.trim(),
                Err(e) => {
                    refused.push(format!("`{name}` refused: {e}"));
                    continue;
                }
            };
            let mut trial = self.overrides.clone();
            if value.is_empty() {
                if trial.remove(name).is_none() {
                    continue;
                }
            } else {
                if trial.get(name).map(String::as_str) == Some(value) {
                    continue;
                }
                trial.insert(name.clone(), value.to_string());
            }
            match self.build(&trial) {
                Ok(config) => {
                    self.overrides = trial;
                    self.config = config;
                }
                Err((other, e)) if other.is_empty() || &other == name => refused.push(format!("`{name}` = `{value}` refused: {e}")),
                Err((other, e)) => refused.push(format!("`{name}` = `{value}` refused: with it `{other}` fails: {e}")),
            }
        }
        Applied { config: self.config.clone(), refused }
    }

    /// After the node tried to switch to [`ParamSync::config`]: if what is
    /// in force is not it (the switch failed), the settings go back to what
    /// they were before the last [`ParamSync::apply`].
    pub fn settled(&mut self, in_force: &ExperimentConfig) {
        if &self.config != in_force {
            if let Some((overrides, config)) = self.previous.take() {
                self.overrides = overrides;
                self.config = config;
            }
        }
        self.previous = None;
    }

    /// The parameters to write so the server shows `in_force`: those of
    /// [`param_values`] whose text on the server (`params`) differs. They
    /// are remembered as written, so reading them back is no change.
    pub fn to_write(&mut self, in_force: &ExperimentConfig, params: &BTreeMap<String, ParamRead>) -> Vec<(String, serde_json::Value)> {
        let mut out = Vec::new();
        for (name, value) in param_values(in_force, self.model.nv) {
            let Some(text) = param_text(&value) else { continue };
            let on_server = params.get(name).and_then(|r| r.as_ref().ok());
            self.written.insert(name.to_string(), text.clone());
            if on_server != Some(&text) {
                out.push((name.to_string(), value));
            }
        }
        out
    }
}

/// `sim_node`'s external force as dynamic_reconfigure sets it: on or off,
/// a magnitude (N) and a direction (any length, normalised when applied),
/// in the world frame, at the end effector.
#[derive(Debug, Clone, PartialEq)]
pub struct ExternalForce {
    /// Whether the force acts.
    pub on: bool,
    /// Its magnitude (N).
    pub magnitude: f64,
    /// Its direction (not normalised; not zero when the magnitude is not).
    pub direction: [f64; 3],
}

/// The force parameters' names.
pub const FORCE_PARAMS: [&str; 5] = ["force_on", "force_magnitude", "force_direction_x", "force_direction_y", "force_direction_z"];

impl ExternalForce {
    /// The force `f` (on when not zero; a zero force points along +z).
    pub fn from_force(f: [f64; 3]) -> Self {
        let n = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
        if n > 0.0 && n.is_finite() {
            Self { on: true, magnitude: n, direction: [f[0] / n, f[1] / n, f[2] / n] }
        } else {
            Self { on: false, magnitude: 0.0, direction: [0.0, 0.0, 1.0] }
        }
    }

    /// The force vector (N): zero when off.
    pub fn force(&self) -> [f64; 3] {
        let d = self.direction;
        let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        if !self.on || self.magnitude == 0.0 || n == 0.0 {
            return [0.0; 3];
        }
        let s = self.magnitude / n;
        [d[0] * s, d[1] * s, d[2] * s]
    }

    /// The parameters, with `defaults`' values as defaults; the magnitude
    /// goes up to `max_wrench` (N, the node's bound on any force).
    pub fn specs(defaults: &ExternalForce, max_wrench: f64) -> Vec<ParamSpec> {
        let mut specs = vec![ParamSpec {
            name: FORCE_PARAMS[0].into(),
            kind: ParamType::Bool,
            description: "The external force on the end effector acts (from now on)".into(),
            min: ParamValue::Bool(false),
            max: ParamValue::Bool(true),
            default: ParamValue::Bool(defaults.on),
            choices: Vec::new(),
        }];
        specs.push(ParamSpec::double(
            FORCE_PARAMS[1].into(),
            format!("Its magnitude (N), at most ~max_wrench = {max_wrench}"),
            0.0,
            max_wrench,
            defaults.magnitude,
        ));
        for (i, axis) in AXES.iter().enumerate() {
            let desc = format!("Its direction, world {axis} (any length: normalised)");
            specs.push(ParamSpec::double(FORCE_PARAMS[2 + i].into(), desc, -1.0, 1.0, defaults.direction[i]));
        }
        specs
    }

    /// The values by parameter.
    pub fn values(&self) -> Vec<(String, ParamValue)> {
        let mut out = vec![
            (FORCE_PARAMS[0].to_string(), ParamValue::Bool(self.on)),
            (FORCE_PARAMS[1].to_string(), ParamValue::Double(self.magnitude)),
        ];
        for i in 0..3 {
            out.push((FORCE_PARAMS[2 + i].to_string(), ParamValue::Double(self.direction[i])));
        }
        out
    }

    /// This force with `changes`: each checked against `specs` (type,
    /// range) and refused by name when bad; a change that would leave a
    /// non-zero magnitude without a direction is refused too.
    pub fn with_changes(&self, specs: &[ParamSpec], changes: &[(String, ParamValue)]) -> (ExternalForce, Vec<String>) {
        let mut f = self.clone();
        let mut refused = Vec::new();
        for (name, value) in changes {
            let Some(spec) = specs.iter().find(|s| &s.name == name) else {
                refused.push(format!("unknown parameter `{name}` refused"));
                continue;
            };
            if let Err(e) = spec.check(value) {
                refused.push(e);
                continue;
            }
            let mut trial = f.clone();
            match value {
                ParamValue::Bool(b) => trial.on = *b,
                v => {
                    let x = v.as_f64().unwrap_or(f64::NAN);
                    match name.as_str() {
                        "force_magnitude" => trial.magnitude = x,
                        "force_direction_x" => trial.direction[0] = x,
                        "force_direction_y" => trial.direction[1] = x,
                        _ => trial.direction[2] = x,
                    }
                }
            }
            if trial.magnitude > 0.0 && trial.direction.iter().all(|d| *d == 0.0) {
                refused.push(format!("`{name}` = {value} refused: the force's direction would be zero"));
                continue;
            }
            f = trial;
        }
        (f, refused)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ur5() -> Model {
        crate::cli::load_model(None).unwrap()
    }

    fn params(pairs: &[(&str, &str)]) -> BTreeMap<String, ParamRead> {
        pairs.iter().map(|(k, v)| (k.to_string(), Ok(v.to_string()))).collect()
    }

    #[test]
    fn the_table_has_every_gain_per_axis_and_joint_with_the_presets_defaults() {
        let model = ur5();
        let preset = ExperimentConfig::preset("3.1").unwrap();
        let t = ControllerParams::new(model.joint_names(), &preset);
        let names: Vec<&str> = t.specs().iter().map(|s| s.name.as_str()).collect();
        for n in [
            "exercise",
            "controller",
            "kx_x",
            "kx_y",
            "kx_z",
            "dx_z",
            "ko_x",
            "do_z",
            "rho",
            "pseudo_inverse",
            "null_space",
            "torque_limits",
            "torque_rate_limit",
        ] {
            assert!(names.contains(&n), "{n} missing from {names:?}");
        }
        for j in model.joint_names() {
            for g in ["kq", "dq", "kp", "kd"] {
                assert!(names.contains(&format!("{g}_{j}").as_str()), "{g}_{j}");
            }
        }
        // 2 enums + 12 axis gains + 4 x 6 joint gains + rho, 3 switches, rate limit.
        assert_eq!(names.len(), 2 + 12 + 24 + 5);
        let spec = |n: &str| t.specs().iter().find(|s| s.name == n).unwrap().clone();
        assert_eq!(spec("ko_y").default, ParamValue::Double(800.0));
        assert_eq!(spec("do_x").default, ParamValue::Double(30.0));
        assert_eq!(spec("controller").default, ParamValue::Str("pd_6d".into()));
        assert_eq!(spec("kq_shoulder_pan_joint").default, ParamValue::Double(50.0));
        assert_eq!(spec("kx_x").kind, ParamType::Double);
        assert!(spec("kx_x").description.contains("N/m"));
        // The values of a config are its own, the defaults the preset's.
        let mut c = preset.clone();
        c.controller.gains.kx = [1.0, 2.0, 3.0];
        let v: BTreeMap<String, ParamValue> = t.values(&c).into_iter().collect();
        assert_eq!(
            (v["kx_x"].clone(), v["kx_y"].clone(), v["kx_z"].clone()),
            (ParamValue::Double(1.0), ParamValue::Double(2.0), ParamValue::Double(3.0))
        );
        assert_eq!(v.len(), names.len());
    }

    #[test]
    fn the_enum_edit_method_is_the_python_literal_the_client_evaluates() {
        let t = ControllerParams::new(ur5().joint_names(), &ExperimentConfig::preset("2.1").unwrap());
        let c = t.specs().iter().find(|s| s.name == "controller").unwrap();
        let e = c.edit_method();
        assert!(e.starts_with("{'enum': [{'name': 'ik_joint_pd', 'type': 'str', 'value': 'ik_joint_pd', 'srcline': 0, 'srcfile': '', 'cconsttype': 'const char * const', 'description': '1.3"), "{e}");
        assert!(e.ends_with("'enum_description': 'The control law'}"), "{e}");
        assert_eq!(e.matches("'name': ").count(), ControllerKind::ALL.len());
        let kx = t.specs().iter().find(|s| s.name == "kx_x").unwrap();
        assert_eq!(kx.edit_method(), "");
        assert_eq!(py_str("it's a\\b"), "'it\\'s a\\\\b'");
    }

    #[test]
    fn values_become_settings_merged_into_whole_vectors_and_bad_ones_are_refused_by_name() {
        let model = ur5();
        let c = ExperimentConfig::preset("2.1").unwrap();
        let t = ControllerParams::new(model.joint_names(), &c);
        let d = |x| ParamValue::Double(x);
        let changes = vec![
            ("kx_y".to_string(), d(500.0)),
            ("kx_z".to_string(), d(600.0)),
            ("kq_elbow_joint".to_string(), d(20.0)),
            ("controller".to_string(), ParamValue::Str("pd_6d".into())),
            ("torque_rate_limit".to_string(), d(0.0)),
            ("dx_x".to_string(), d(-1.0)),
            ("dx_y".to_string(), d(2e4)),
            ("rho".to_string(), ParamValue::Str("big".into())),
            ("kz".to_string(), d(1.0)),
        ];
        let (settings, refused) = t.settings(&c, &changes);
        let s: BTreeMap<String, String> = settings.into_iter().collect();
        assert_eq!(s["kx"], "1000,500,600");
        assert_eq!(s["kq"], "50,50,20,50,50,50");
        assert_eq!(s["controller"], "pd_6d");
        assert_eq!(s["torque_rate_limit"], "none");
        assert!(!s.contains_key("dx") && !s.contains_key("rho"), "{s:?}");
        assert_eq!(refused.len(), 4, "{refused:?}");
        assert!(refused[0].contains("`dx_x` = -1 refused: out of range [0, 10000]"), "{refused:?}");
        assert!(refused[1].contains("`dx_y` = 20000 refused: out of range"), "{refused:?}");
        assert!(refused[2].contains("`rho` = `big` refused: it is a str, `rho` takes a double"), "{refused:?}");
        assert!(refused[3].contains("unknown parameter `kz`"), "{refused:?}");
        // NaN is out of any range.
        let (_, r) = t.settings(&c, &[("kx_x".into(), d(f64::NAN))]);
        assert!(r[0].contains("`kx_x` = NaN refused"), "{r:?}");
        // The settings give the values back.
        let mut c2 = c.clone();
        for (k, v) in &s {
            apply_setting(&mut c2, 6, k, v).unwrap();
        }
        let v: BTreeMap<String, ParamValue> = t.values(&c2).into_iter().collect();
        assert_eq!(v["kx_y"], d(500.0));
        assert_eq!(v["kq_elbow_joint"], d(20.0));
        assert_eq!(v["kq_wrist_1_joint"], d(50.0));
        assert_eq!(v["controller"], ParamValue::Str("pd_6d".into()));
    }

    #[test]
    fn on_another_arm_the_nodes_exercise_gives_the_first_configuration() {
        // A 7-joint chain with a preset of its own, in a file; the node's
        // default exercise (2.1) is the UR5's, with six joints.
        let mut urdf = String::from("<robot name='chain7'><link name='base'/>");
        for i in 1..=7 {
            let parent = if i == 1 { "base".to_string() } else { format!("l{}", i - 1) };
            let axis = if i % 2 == 0 { "0 1 0" } else { "0 0 1" };
            urdf += &format!(
                "<link name='l{i}'><inertial><mass value='1'/><inertia ixx='0.01' iyy='0.01' izz='0.01' ixy='0' ixz='0' iyz='0'/></inertial></link>\
                 <joint name='j{i}' type='revolute'><parent link='{parent}'/><child link='l{i}'/><origin xyz='0 0 0.1'/><axis xyz='{axis}'/>\
                 <limit effort='100' velocity='2' lower='-3' upper='3'/></joint>"
            );
        }
        urdf += "</robot>";
        let model = Model::from_urdf_str(&urdf).unwrap();
        let dir = std::env::temp_dir().join(format!("tsc_paramsync_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let yaml = dir.join("chain7.yaml");
        std::fs::write(
            &yaml,
            "exercise: chain7-2.1\ntitle: chain\nframe: l7\ncontroller:\n  kind: cartesian_id\n  gains: { kx: [100, 100, 100], dx: [20, 20, 20], kq: [1], dq: [0.1] }\nposition: { type: sine }\nq0: [0, 0.3, 0, 0.3, 0, 0.3, 0]\nduration: 1.0\n",
        )
        .unwrap();
        let defaults = [("torque_limits".to_string(), "urdf".to_string())].into();
        let mut sync = ParamSync::new("2.1", &model, defaults).unwrap();
        let params: BTreeMap<String, ParamRead> =
            [("exercise", yaml.to_str().unwrap()), ("dx", "30")].iter().map(|(k, v)| (k.to_string(), Ok(v.to_string()))).collect();
        let applied = sync.start(&params);
        std::fs::remove_dir_all(&dir).ok();
        assert!(applied.refused.is_empty(), "{:?}", applied.refused);
        assert_eq!((applied.config.q0.len(), applied.config.frame.as_str(), applied.config.controller.gains.dx), (7, "l7", [30.0; 3]));
        // The UR5's exercise with this arm's q0 and frame: they fit only
        // together, and are taken together.
        let mut sync = ParamSync::new("2.1", &model, BTreeMap::new()).unwrap();
        let params: BTreeMap<String, ParamRead> =
            [("exercise", "2.1"), ("q0", "0,0.3,0,0.3,0,0.3,0"), ("frame", "l7"), ("kq", "1,2,3,4,5,6,7")]
                .iter()
                .map(|(k, v)| (k.to_string(), Ok(v.to_string())))
                .collect();
        let both = sync.start(&params);
        assert!(both.refused.is_empty(), "{:?}", both.refused);
        assert_eq!((both.config.q0.len(), both.config.frame.as_str(), both.config.controller.gains.kq.len()), (7, "l7", 7));
        // One bad setting among them is refused by name, the rest taken.
        let bad: Vec<(String, ParamRead)> = vec![("dx".into(), Ok("-1".into())), ("kx".into(), Ok("321".into()))];
        let a = sync.apply(&bad);
        assert_eq!(a.refused.len(), 1, "{:?}", a.refused);
        assert!(a.refused[0].contains("`dx`"), "{:?}", a.refused);
        assert_eq!(a.config.controller.gains.kx, [321.0; 3]);
        assert_eq!(
            applied.config.limits,
            ExperimentConfig::preset("2.1")
                .map(|mut c| {
                    c.set("torque_limits=urdf").unwrap();
                    c.limits
                })
                .unwrap()
        );
    }

    #[test]
    fn the_nodes_own_writes_are_not_settings_and_an_exercise_change_gets_the_new_presets_gains() {
        let model = ur5();
        let defaults: BTreeMap<String, String> = [("torque_limits".to_string(), "none".to_string())].into();
        let mut sync = ParamSync::new("2.1", &model, defaults).unwrap();
        // The launch file's params.
        let mut server = params(&[("exercise", "1.4"), ("controller", "")]);
        let ch = sync.changed(&server);
        let a = sync.apply(&ch);
        assert!(a.refused.is_empty(), "{:?}", a.refused);
        assert_eq!(a.config.controller.kind, ControllerKind::CartesianPd);
        // The node writes the values in force, and reads them back.
        let w = sync.to_write(&a.config, &server);
        let names: Vec<&str> = w.iter().map(|(n, _)| n.as_str()).collect();
        assert!(
            names.contains(&"kx") && names.contains(&"controller") && names.contains(&"kq") && !names.contains(&"exercise"),
            "{names:?}"
        );
        for (n, v) in &w {
            server.insert(n.clone(), Ok(param_text(v).unwrap()));
        }
        assert_eq!(server["kx"], Ok("1000.0,1000.0,1000.0".to_string()));
        assert_eq!(server["torque_limits"], Ok("none".to_string()));
        assert!(sync.changed(&server).is_empty(), "its own writes are no change");
        // The user's change is one.
        server.insert("kx".into(), Ok("4000".into()));
        let ch = sync.changed(&server);
        assert_eq!(ch, vec![("kx".to_string(), Ok("4000".to_string()))]);
        let a = sync.apply(&ch);
        sync.settled(&a.config);
        assert_eq!(a.config.controller.gains.kx, [4000.0; 3]);
        for (n, v) in sync.to_write(&a.config, &server) {
            server.insert(n, Ok(param_text(&v).unwrap()));
        }
        assert_eq!(server["kx"], Ok("4000.0,4000.0,4000.0".to_string()));
        assert!(sync.changed(&server).is_empty());
        // A new exercise: its preset's values, but the user's kx stays;
        // the written dx (1.4's) is not taken as a setting.
        server.insert("exercise".into(), Ok("3.1".into()));
        let ch = sync.changed(&server);
        assert_eq!(ch, vec![("exercise".to_string(), Ok("3.1".to_string()))]);
        let a = sync.apply(&ch);
        assert_eq!(a.config.controller.kind, ControllerKind::Pd6d, "3.1's law, not the written cartesian_pd");
        assert_eq!(a.config.controller.gains.kx, [4000.0; 3]);
        assert_eq!(sync.overrides().keys().collect::<Vec<_>>(), vec!["exercise", "kx"]);
        // Deleting a parameter drops the user's setting.
        let mut sync2 = sync.clone();
        server.remove("kx");
        let ch = sync2.changed(&server);
        assert_eq!(ch, vec![("kx".to_string(), Ok(String::new()))]);
        let a = sync2.apply(&ch);
        assert_eq!(a.config.controller.gains.kx, [1000.0; 3]);
        assert_eq!(sync2.defaults().exercise, "3.1");
    }

    #[test]
    fn a_node_started_again_over_its_predecessors_params_keeps_only_the_users_settings() {
        let model = ur5();
        // What the first node left: 1.4's values in force, kx set by the user.
        let mut first = ParamSync::new("2.1", &model, BTreeMap::new()).unwrap();
        let mut server = params(&[("exercise", "1.4")]);
        let a = first.start(&server);
        assert!(a.refused.is_empty(), "{:?}", a.refused);
        server.insert("kx".into(), Ok("500".into()));
        let ch = first.changed(&server);
        let a = first.apply(&ch);
        for (n, v) in first.to_write(&a.config, &server) {
            server.insert(n, Ok(param_text(&v).unwrap()));
        }
        assert_eq!(server["controller"], Ok("cartesian_pd".to_string()));
        // The second one.
        let mut second = ParamSync::new("2.1", &model, BTreeMap::new()).unwrap();
        let a = second.start(&server);
        assert!(a.refused.is_empty(), "{:?}", a.refused);
        assert_eq!(a.config, first.config().clone());
        assert_eq!(second.overrides().keys().collect::<Vec<_>>(), vec!["exercise", "kx"], "the preset's values are not taken as settings");
        assert_eq!(second.overrides()["kx"], "500.0,500.0,500.0");
        server.insert("exercise".into(), Ok("3.1".into()));
        let ch = second.changed(&server);
        let a = second.apply(&ch);
        assert_eq!(a.config.controller.kind, ControllerKind::Pd6d, "3.1's law");
        assert_eq!(a.config.controller.gains.kx, [500.0; 3], "the user's kx");
        // A bad exercise at start is refused by name, the default kept.
        let mut third = ParamSync::new("2.1", &model, BTreeMap::new()).unwrap();
        let a = third.start(&params(&[("exercise", "9.9"), ("dx", "100")]));
        assert_eq!(a.refused.len(), 1, "{:?}", a.refused);
        assert!(a.refused[0].starts_with("`exercise` = `9.9` refused"), "{:?}", a.refused);
        assert_eq!((a.config.exercise.as_str(), a.config.controller.gains.dx), ("2.1", [100.0; 3]));
    }

    #[test]
    fn a_bad_setting_is_refused_by_name_never_kept_and_the_server_gets_the_value_in_force_back() {
        let model = ur5();
        let mut sync = ParamSync::new("2.1", &model, BTreeMap::new()).unwrap();
        let mut server = BTreeMap::new();
        let ch = sync.changed(&server);
        let a = sync.apply(&ch);
        for (n, v) in sync.to_write(&a.config, &server) {
            server.insert(n, Ok(param_text(&v).unwrap()));
        }
        sync.changed(&server);
        let before = sync.config().clone();
        for (name, bad) in [
            ("kx", Ok("nan")),
            ("kx", Err("not a finite number")),
            ("kq", Ok("1,2")),
            ("controller", Ok("bogus")),
            ("frame", Ok("no_such_link")),
            ("exercise", Ok("9.9")),
        ] {
            let mut s = server.clone();
            s.insert(name.to_string(), bad.map(String::from).map_err(String::from));
            let mut sy = sync.clone();
            let ch = sy.changed(&s);
            let a = sy.apply(&ch);
            assert_eq!(a.refused.len(), 1, "{name}: {:?}", a.refused);
            assert!(a.refused[0].starts_with(&format!("`{name}`")), "{:?}", a.refused);
            assert_eq!(a.config, before, "{name}: the configuration stays");
            assert!(sy.overrides().is_empty(), "{name}: never kept");
            let w = sy.to_write(&a.config, &s);
            assert_eq!(w.len(), 1, "{name}: {w:?}");
            assert_eq!(w[0].0, name, "the refused one is written back");
            assert_eq!(Ok(param_text(&w[0].1).unwrap()), server[name]);
        }
        // A failed switch puts the settings back.
        let ch = vec![("dx".to_string(), Ok("100".to_string()))];
        let a = sync.apply(&ch);
        assert_eq!(a.config.controller.gains.dx, [100.0; 3]);
        sync.settled(&before);
        assert_eq!(sync.config(), &before);
        assert!(sync.overrides().is_empty());
    }

    #[test]
    fn the_external_force_takes_magnitude_direction_and_switch_and_refuses_bad_values() {
        let f = ExternalForce::from_force([0.0, 0.0, 200.0]);
        assert_eq!(f, ExternalForce { on: true, magnitude: 200.0, direction: [0.0, 0.0, 1.0] });
        let specs = ExternalForce::specs(&f, 500.0);
        let d = ParamValue::Double;
        let (g, r) = f.with_changes(
            &specs,
            &[("force_direction_x".into(), d(1.0)), ("force_direction_z".into(), d(0.0)), ("force_magnitude".into(), d(50.0))],
        );
        assert!(r.is_empty(), "{r:?}");
        assert_eq!(g.force(), [50.0, 0.0, 0.0]);
        let (h, r) = g.with_changes(&specs, &[("force_on".into(), ParamValue::Bool(false))]);
        assert!(r.is_empty());
        assert_eq!(h.force(), [0.0; 3]);
        assert_eq!(h.magnitude, 50.0, "off keeps the magnitude for the next on");
        let (k, r) = g.with_changes(
            &specs,
            &[
                ("force_magnitude".into(), d(501.0)),
                ("force_direction_x".into(), d(0.0)),
                ("force_on".into(), d(1.0)),
                ("force_x".into(), d(1.0)),
            ],
        );
        assert_eq!(k, g, "nothing changed");
        assert_eq!(r.len(), 4, "{r:?}");
        assert!(r[0].contains("`force_magnitude` = 501 refused: out of range [0, 500]"), "{r:?}");
        assert!(r[1].contains("direction would be zero"), "{r:?}");
        assert!(r[2].contains("`force_on`") && r[2].contains("takes a bool"), "{r:?}");
        let v: BTreeMap<String, ParamValue> = g.values().into_iter().collect();
        assert_eq!(v["force_direction_x"], d(1.0));
        assert_eq!(v["force_on"], ParamValue::Bool(true));
        assert_eq!(ExternalForce::from_force([0.0; 3]).force(), [0.0; 3]);
    }

    #[test]
    fn param_read_names_a_non_finite_entry() {
        use serde_json::json;
        assert_eq!(param_read(&json!([500, 1000.5, 1000])), Ok("500,1000.5,1000".to_string()));
        assert_eq!(param_read(&json!(null)), Err("not a finite number (NaN, Inf or empty)".to_string()));
        assert_eq!(param_read(&json!([1000, null, 1000])), Err("entry 2 is not a finite number (NaN or Inf)".to_string()));
        assert_eq!(param_read(&json!([1, [2], 3])), Err("entry 2 is a list or dictionary, not a number, boolean or string".to_string()));
        assert!(param_read(&json!({"a": 1})).unwrap_err().starts_with("a dictionary"));
    }
}
