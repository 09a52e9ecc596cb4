//! A setting changed while a node runs (`NAME = VALUE`, the runner's
//! `--set` names): the one validation path ([`apply_setting`]: parse, then
//! the whole configuration checked), the order settings are applied in
//! ([`settings_in_order`]), and the robot's joints kept as the node was
//! started ([`keep_locked_joints`]).

use std::collections::BTreeMap;

use crate::error::Result;
use crate::experiment::ExperimentConfig;

/// Settings in the order to apply them one by one with [`apply_setting`]:
/// `q0` first, then the others by name. Each is checked with the whole
/// configuration for the model's joints, so on an arm other than the
/// preset's (another joint count) a setting applied before `q0` would be
/// refused for the preset's q0.
pub fn settings_in_order(settings: &BTreeMap<String, String>) -> impl Iterator<Item = (&String, &String)> {
    let q0 = settings.iter().filter(|(n, _)| n.as_str() == "q0");
    q0.chain(settings.iter().filter(|(n, _)| n.as_str() != "q0"))
}

/// A node's robot cannot change while it runs: when `config` asks for
/// other `lock_joints` than the running model was built with (`locked`),
/// they are put back and the refusal, naming the setting, is returned.
pub fn keep_locked_joints(config: &mut ExperimentConfig, locked: &[String]) -> Option<String> {
    if config.lock_joints == locked {
        return None;
    }
    let msg = format!(
        "`lock_joints` = {:?} refused: the robot's joints cannot change while the node runs (it runs with {:?}); restart it to change them",
        config.lock_joints, locked
    );
    config.lock_joints = locked.to_vec();
    Some(msg)
}

/// The one validation path of a controller setting (`NAME = VALUE`, the
/// runner's `--set` names), for the node's parameters and anything else
/// that changes settings while it runs: the value is parsed
/// ([`ExperimentConfig::set_value`]: NaN, Inf, a wrong count and an unknown
/// name are refused there) and the whole configuration checked with it for
/// `nv` joints ([`ExperimentConfig::validate`]: negative gains, joint gains
/// of the wrong length, `dt` ≤ 0 …). Only if both pass is `config`
/// changed; the error names the setting.
pub fn apply_setting(config: &mut ExperimentConfig, nv: usize, name: &str, value: &str) -> Result<()> {
    let mut trial = config.clone();
    trial.set_value(name, value)?;
    trial.validate(nv)?;
    *config = trial;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_are_validated_on_one_path_and_refused_by_name() {
        let cfg = ExperimentConfig::preset("2.1").unwrap();
        for (name, value, says) in [
            ("kx", "nan", "`kx`"),
            ("kx", "inf", "`kx`"),
            ("dx", "-1", "`dx`"),
            ("kq", "1,2,3", "`kq`"),
            ("kx", "1,2", "`kx`"),
            ("rho", "-0.1", "`rho`"),
            ("dt", "0", "`dt`"),
            ("q0", "0,0,0", "`q0`"),
            ("bogus", "1", "`bogus`"),
        ] {
            let mut c = cfg.clone();
            let e = apply_setting(&mut c, 6, name, value).unwrap_err().to_string();
            assert!(e.contains(says.trim_matches('`')), "{name} = {value}: {e}");
            assert_eq!(c, cfg, "{name} = {value} changed the configuration");
        }
        let mut c = cfg.clone();
        apply_setting(&mut c, 6, "kq", "1,2,3,4,5,6").unwrap();
        assert_eq!(c.controller.gains.kq, vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        // The locked joints stay those of the model.
        let locked = vec!["f1".to_string(), "f2".to_string()];
        let mut c = cfg.clone();
        c.lock_joints = locked.clone();
        assert_eq!(keep_locked_joints(&mut c, &locked), None);
        c.lock_joints = vec!["f1".into()];
        let msg = keep_locked_joints(&mut c, &locked).unwrap();
        assert!(msg.contains("`lock_joints`") && msg.contains("cannot change"), "{msg}");
        assert_eq!(c.lock_joints, locked);
    }

    #[test]
    fn settings_go_q0_first_then_by_name() {
        let s: BTreeMap<String, String> =
            [("dx", "200"), ("q0", "0,0,0,0,0,0"), ("frame", "tool")].iter().map(|(a, b)| (a.to_string(), b.to_string())).collect();
        let order: Vec<&str> = settings_in_order(&s).map(|(n, _)| n.as_str()).collect();
        assert_eq!(order, ["q0", "dx", "frame"]);
    }
}
