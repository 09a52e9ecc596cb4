//! `sim_node`'s external force as dynamic_reconfigure sets it
//! ([`ExternalForce`]: on/off, magnitude, direction).

use super::controller::AXES;
use super::description::{ParamSpec, ParamType, ParamValue};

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
    use std::collections::BTreeMap;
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
}
