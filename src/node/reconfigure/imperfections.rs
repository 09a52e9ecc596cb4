//! `sim_node`'s real arm's imperfections as dynamic_reconfigure sets them
//! ([`ArmImperfections`]): the runner's names and meanings
//! (`crate::sim::imperfections`), each change checked against the model
//! and refused by name, the simulator keeping what it had.

use super::description::{ParamSpec, ParamValue};
use crate::sim::imperfections::{IMPERFECTION_SETTINGS, MAX_DELAY_STEPS};
use crate::sim::SimConfig;

/// The largest payload dynamic_reconfigure offers (kg).
pub const MAX_PAYLOAD: f64 = 100.0;

/// The largest measurement noise offered: positions (rad), velocities
/// (rad/s).
pub const MAX_NOISE: (f64, f64) = (1.0, 10.0);

/// The largest seed offered: the last whole number a double holds exactly
/// (2⁵³).
pub const MAX_SEED: f64 = 9_007_199_254_740_992.0;

/// The imperfections of a running simulator as dynamic_reconfigure
/// parameters, for a model of `nv` joints.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmImperfections {
    nv: usize,
    specs: Vec<ParamSpec>,
}

/// Text of a value as `--set` takes it.
fn text(value: &ParamValue) -> String {
    match value {
        ParamValue::Double(x) => x.to_string(),
        v => v.to_string(),
    }
}

impl ArmImperfections {
    /// The parameters, with `defaults`' values as defaults (the preset's
    /// and the node's `~` params), for a model of `nv` joints.
    pub fn new(defaults: &SimConfig, nv: usize) -> Self {
        let c = defaults;
        let per_joint = |name: &str, what: &str, value: String| {
            ParamSpec::text(name, &format!("{what}: one value, or one per joint, comma separated"), value, Vec::new())
        };
        let com = format!("{},{},{}", c.payload_com[0], c.payload_com[1], c.payload_com[2]);
        let specs = vec![
            ParamSpec::double("payload".into(), "A payload at the controlled frame's origin (kg)".into(), 0.0, MAX_PAYLOAD, c.payload),
            ParamSpec::text("payload_com", "The payload's centre of mass in the controlled frame (m): x,y,z", com, Vec::new()),
            per_joint("joint_damping", "Viscous joint damping (N·m·s/rad)", c.joint_damping.to_string()),
            per_joint("joint_friction", "Coulomb joint friction, smoothed (N·m)", c.joint_friction.to_string()),
            per_joint("armature", "Rotor inertia on M's diagonal (kg·m²)", c.armature.to_string()),
            ParamSpec::double(
                "noise_q".into(),
                "Noise on the measured positions, standard deviation (rad)".into(),
                0.0,
                MAX_NOISE.0,
                c.noise_q,
            ),
            ParamSpec::double(
                "noise_qd".into(),
                "Noise on the measured velocities, standard deviation (rad/s)".into(),
                0.0,
                MAX_NOISE.1,
                c.noise_qd,
            ),
            ParamSpec::double("seed".into(), "Seed of the measurement noise (a whole number)".into(), 0.0, MAX_SEED, c.seed as f64),
            ParamSpec::double(
                "delay_steps".into(),
                "The measurement's delay (a whole number of steps)".into(),
                0.0,
                MAX_DELAY_STEPS as f64,
                c.delay_steps as f64,
            ),
        ];
        debug_assert!(specs.iter().map(|s| s.name.as_str()).eq(IMPERFECTION_SETTINGS.iter().copied()));
        Self { nv, specs }
    }

    /// The parameters.
    pub fn specs(&self) -> &[ParamSpec] {
        &self.specs
    }

    /// Whether `name` is one of these parameters.
    pub fn knows(&self, name: &str) -> bool {
        self.specs.iter().any(|s| s.name == name)
    }

    /// The values of `config`, by parameter.
    pub fn values(&self, config: &SimConfig) -> Vec<(String, ParamValue)> {
        let c = config;
        let d = ParamValue::Double;
        let s = |x: String| ParamValue::Str(x);
        vec![
            ("payload".into(), d(c.payload)),
            ("payload_com".into(), s(format!("{},{},{}", c.payload_com[0], c.payload_com[1], c.payload_com[2]))),
            ("joint_damping".into(), s(c.joint_damping.to_string())),
            ("joint_friction".into(), s(c.joint_friction.to_string())),
            ("armature".into(), s(c.armature.to_string())),
            ("noise_q".into(), d(c.noise_q)),
            ("noise_qd".into(), d(c.noise_qd)),
            ("seed".into(), d(c.seed as f64)),
            ("delay_steps".into(), d(c.delay_steps as f64)),
        ]
    }

    /// `config` with `changes` (names not of these parameters are left
    /// for others and ignored): each checked on its own (type, range, a
    /// whole number of steps, a list's length against the model) and
    /// refused by name when bad, the others still applied.
    pub fn with_changes(&self, config: &SimConfig, changes: &[(String, ParamValue)]) -> (SimConfig, Vec<String>) {
        let mut out = config.clone();
        let mut refused = Vec::new();
        for (name, value) in changes {
            let Some(spec) = self.specs.iter().find(|s| &s.name == name) else {
                continue;
            };
            if let Err(e) = spec.check(value) {
                refused.push(e);
                continue;
            }
            let t = text(value);
            let mut trial = out.clone();
            match trial.set_imperfection(name, &t).and_then(|()| trial.check_imperfections(Some(self.nv))) {
                Ok(()) => out = trial,
                Err(e) => refused.push(format!("`{name}` = `{value}` refused: {e}")),
            }
        }
        (out, refused)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::PerJoint;
    use std::collections::BTreeMap;

    fn table() -> (ArmImperfections, SimConfig) {
        let c = SimConfig::default();
        (ArmImperfections::new(&c, 6), c)
    }

    #[test]
    fn the_imperfections_take_the_runners_values_and_each_bad_one_is_refused_by_name() {
        let (t, c) = table();
        let d = ParamValue::Double;
        let s = |x: &str| ParamValue::Str(x.into());
        let (g, r) = t.with_changes(
            &c,
            &[
                ("payload".into(), d(2.0)),
                ("payload_com".into(), s("0,0,0.05")),
                ("joint_friction".into(), s("2,2,2,0.5,0.5,0.5")),
                ("armature".into(), s("0.1")),
                ("delay_steps".into(), d(3.0)),
                ("seed".into(), d(42.0)),
                ("force_on".into(), ParamValue::Bool(true)),
            ],
        );
        assert!(r.is_empty(), "{r:?}");
        assert_eq!((g.payload, g.payload_com, g.delay_steps, g.seed), (2.0, [0.0, 0.0, 0.05], 3, 42));
        assert_eq!(g.joint_friction, PerJoint::Each(vec![2.0, 2.0, 2.0, 0.5, 0.5, 0.5]));
        assert_eq!(g.armature, PerJoint::All(0.1));
        let v: BTreeMap<String, ParamValue> = t.values(&g).into_iter().collect();
        assert_eq!((&v["payload"], &v["joint_friction"], &v["delay_steps"]), (&d(2.0), &s("2,2,2,0.5,0.5,0.5"), &d(3.0)));

        // The bad input: each refused by name, nothing of it kept,
        // the good change among them applied.
        let (h, r) = t.with_changes(
            &g,
            &[
                ("payload".into(), d(-1.0)),
                ("joint_friction".into(), s("-1")),
                ("joint_damping".into(), s("1,2")),
                ("delay_steps".into(), d(1.5)),
                ("seed".into(), d(0.5)),
                ("payload_com".into(), s("0,0")),
                ("noise_q".into(), s("0.1")),
                ("noise_qd".into(), d(0.2)),
            ],
        );
        assert_eq!(h, SimConfig { noise_qd: 0.2, ..g.clone() }, "only noise_qd changed");
        assert_eq!(r.len(), 7, "{r:?}");
        assert!(r[0].contains("`payload` = -1 refused: out of range [0, 100]"), "{r:?}");
        assert!(r[1].contains("`joint_friction`") && r[1].contains("≥ 0"), "{r:?}");
        assert!(r[2].contains("`joint_damping` has 2 values, expected 1 or 6"), "{r:?}");
        assert!(r[3].contains("`delay_steps` = `1.5` refused") && r[3].contains("whole number of steps"), "{r:?}");
        assert!(r[4].contains("`seed`") && r[4].contains("whole number"), "{r:?}");
        assert!(r[5].contains("`payload_com` takes 3 numbers"), "{r:?}");
        assert!(r[6].contains("`noise_q`") && r[6].contains("takes a double"), "{r:?}");
        assert!(!t.knows("force_on") && t.knows("delay_steps"));
    }

    #[test]
    fn the_parameters_are_the_runners_settings_with_the_presets_defaults() {
        let c = SimConfig { payload: 1.5, joint_damping: PerJoint::Each(vec![1.0; 6]), delay_steps: 2, ..SimConfig::default() };
        let t = ArmImperfections::new(&c, 6);
        let names: Vec<&str> = t.specs().iter().map(|s| s.name.as_str()).collect();
        assert_eq!(names, IMPERFECTION_SETTINGS);
        let default = |n: &str| t.specs().iter().find(|s| s.name == n).unwrap().default.clone();
        assert_eq!(default("payload"), ParamValue::Double(1.5));
        assert_eq!(default("joint_damping"), ParamValue::Str("1,1,1,1,1,1".into()));
        assert_eq!(default("delay_steps"), ParamValue::Double(2.0));
        // What the table shows reads back as the same configuration.
        let (back, r) = t.with_changes(&SimConfig::default(), &t.values(&c));
        assert!(r.is_empty(), "{r:?}");
        assert_eq!(back, c);
    }
}
