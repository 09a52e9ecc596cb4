//! A live node's settings and its private ROS parameters, kept in step
//! ([`ParamSync`]): the settings the user gave (by `rosparam` or
//! dynamic_reconfigure), validated one by one through
//! [`apply_setting`], and the parameters the node writes so that the
//! parameter server shows the values in force without taking its own
//! writes back as settings; how a parameter's value reads as a setting's
//! text ([`param_text`], [`param_read`]).

use std::collections::BTreeMap;

use crate::error::{Error, Result};
use crate::experiment::ExperimentConfig;
use crate::model::Model;
use crate::node::reconfigure::{joint_gain, null_space_name, pseudo_inverse_name};
use crate::node::settings::{apply_setting, settings_in_order};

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
/// others in name order ([`settings_in_order`]), through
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
        for (name, value) in settings_in_order(&settings) {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::ControllerKind;

    fn ur5() -> Model {
        crate::model::load_model(None).unwrap()
    }

    fn params(pairs: &[(&str, &str)]) -> BTreeMap<String, ParamRead> {
        pairs.iter().map(|(k, v)| (k.to_string(), Ok(v.to_string()))).collect()
    }

    /// A 7-joint chain (links l1..l7, joints j1..j7).
    fn chain7() -> Model {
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
        Model::from_urdf_str(&urdf).unwrap()
    }

    #[test]
    fn on_another_arm_the_nodes_exercise_gives_the_first_configuration() {
        // A 7-joint chain with a preset of its own, in a file; the node's
        // default exercise (2.1) is the UR5's, with six joints.
        let model = chain7();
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
    fn param_read_names_a_non_finite_entry() {
        use serde_json::json;
        assert_eq!(param_read(&json!([500, 1000.5, 1000])), Ok("500,1000.5,1000".to_string()));
        assert_eq!(param_read(&json!(null)), Err("not a finite number (NaN, Inf or empty)".to_string()));
        assert_eq!(param_read(&json!([1000, null, 1000])), Err("entry 2 is not a finite number (NaN or Inf)".to_string()));
        assert_eq!(param_read(&json!([1, [2], 3])), Err("entry 2 is a list or dictionary, not a number, boolean or string".to_string()));
        assert!(param_read(&json!({"a": 1})).unwrap_err().starts_with("a dictionary"));
    }

    #[test]
    fn a_negative_gain_is_refused_on_its_own_and_the_other_change_applies() {
        let cfg = ExperimentConfig::preset("2.1").unwrap();
        let mut sync = ParamSync::new("2.1", &ur5(), BTreeMap::new()).unwrap();
        let ch = sync.changed(&params(&[("kx", "-5"), ("dx", "123")]));
        let a = sync.apply(&ch);
        assert_eq!(a.refused.len(), 1, "{:?}", a.refused);
        assert!(a.refused[0].contains("`kx` = `-5`"), "{:?}", a.refused);
        assert_eq!((a.config.controller.gains.kx, a.config.controller.gains.dx), (cfg.controller.gains.kx, [123.0; 3]));
    }

    #[test]
    fn on_a_7_joint_arm_with_a_6_joint_preset_q0_goes_first() {
        // The settings named before q0 are not refused for the preset's q0.
        let mut sync = ParamSync::new("2.1", &chain7(), BTreeMap::new()).unwrap();
        let ch = sync.changed(&params(&[("dx", "200"), ("frame", "l7"), ("kq", "1,2,3,4,5,6,7"), ("q0", "0,0,0,0,0,0,0.5")]));
        let a = sync.apply(&ch);
        assert!(a.refused.is_empty(), "{:?}", a.refused);
        assert_eq!(
            (a.config.q0.len(), a.config.frame.as_str(), a.config.controller.gains.kq.len(), a.config.controller.gains.dx),
            (7, "l7", 7, [200.0; 3])
        );
        // A 6-entry q0 on it is refused by name, the rest taken.
        let ch = sync.changed(&params(&[("dx", "300"), ("frame", "l7"), ("kq", "1,2,3,4,5,6,7"), ("q0", "0,0,0,0,0,0")]));
        let a = sync.apply(&ch);
        assert!(a.refused.len() == 1 && a.refused[0].contains("`q0`"), "{:?}", a.refused);
        assert_eq!((a.config.q0.len(), a.config.controller.gains.dx), (7, [300.0; 3]));
    }

    #[test]
    fn live_settings_build_a_config_and_refuse_bad_ones_by_name() {
        let mut sync = ParamSync::new("2.1", &ur5(), BTreeMap::new()).unwrap();
        let mut server = params(&[("exercise", "1.4"), ("controller", "")]);
        let ch = sync.changed(&server);
        let a = sync.apply(&ch);
        assert_eq!(a.config.controller.kind.name(), "cartesian_pd");
        assert!(a.refused.is_empty());
        assert!(sync.changed(&server).is_empty(), "unchanged settings are no change");
        server.insert("controller".into(), Ok("cartesian_id".into()));
        server.insert("kx".into(), Ok("4000".into()));
        let ch = sync.changed(&server);
        let a = sync.apply(&ch);
        assert_eq!((a.config.controller.kind.name(), a.config.controller.gains.kx), ("cartesian_id", [4000.0; 3]));
        server.insert("controller".into(), Ok("bogus".into()));
        server.insert("dx".into(), Ok("1,2".into()));
        server.insert("nonsense".into(), Ok("1".into()));
        let ch = sync.changed(&server);
        let a = sync.apply(&ch);
        assert_eq!(a.refused.len(), 3, "{:?}", a.refused);
        for key in ["`controller` = `bogus`", "`dx`", "`nonsense`"] {
            assert!(a.refused.iter().any(|r| r.contains(key)), "{key}: {:?}", a.refused);
        }
        // The refused ones keep their values, the rest still applies; a
        // refusal is reported once (the next change does not repeat it).
        assert_eq!((a.config.controller.kind.name(), a.config.controller.gains.kx), ("cartesian_id", [4000.0; 3]));
        assert_eq!(a.config.controller.gains.dx, [300.0; 3]);
        server.insert("kx".into(), Ok("2000".into()));
        let ch = sync.changed(&server);
        let a = sync.apply(&ch);
        assert!(a.refused.is_empty(), "{:?}", a.refused);
        assert_eq!(a.config.controller.gains.kx, [2000.0; 3]);
        assert_eq!(a.config.controller.kind.name(), "cartesian_id", "still refused, still the last good one");
        // An unknown exercise is refused and the last good one used; a
        // removed setting goes back to the preset's value.
        server.insert("exercise".into(), Ok("9.9".into()));
        server.remove("kx");
        let ch = sync.changed(&server);
        let a = sync.apply(&ch);
        assert!(a.refused.iter().any(|r| r.contains("`exercise` = `9.9`")), "{:?}", a.refused);
        assert_eq!((a.config.exercise.as_str(), a.config.controller.gains.kx), ("1.4", [1000.0; 3]));
        assert!(ParamSync::new("9.9", &ur5(), BTreeMap::new()).is_err());
    }
}
