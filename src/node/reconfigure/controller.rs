//! `controller_node`'s dynamic_reconfigure table ([`ControllerParams`]),
//! from the model (the joint gains per joint, by joint name) and the preset
//! in force: values from a configuration, and changed values back to the
//! runner's settings.

use std::collections::BTreeMap;

use super::description::{EnumChoice, ParamSpec, ParamValue};
use crate::control::{ControllerKind, Gains, NullSpace, PseudoInverseKind};
use crate::experiment::config::preset_names;
use crate::experiment::ExperimentConfig;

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
pub(super) const AXES: [&str; 3] = ["x", "y", "z"];

fn axis_gain(config: &ExperimentConfig, setting: &str) -> [f64; 3] {
    let g = &config.controller.gains;
    match setting {
        "kx" => g.kx,
        "dx" => g.dx,
        "ko" => g.ko,
        _ => g.do_,
    }
}

pub(crate) fn joint_gain(config: &ExperimentConfig, setting: &str, nv: usize) -> Vec<f64> {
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

pub(crate) fn pseudo_inverse_name(k: PseudoInverseKind) -> &'static str {
    match k {
        PseudoInverseKind::Damped => "damped",
        PseudoInverseKind::Svd => "svd",
    }
}

pub(crate) fn null_space_name(k: NullSpace) -> &'static str {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Model;
    use crate::node::reconfigure::ParamType;
    use crate::node::settings::apply_setting;

    fn ur5() -> Model {
        crate::model::load_model(None).unwrap()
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
}
