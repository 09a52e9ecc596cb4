//! The settings a preset takes from outside, as data: the names
//! [`ExperimentConfig::set_value`] accepts (the runner's `--set NAME=VALUE`,
//! `controller_node`'s private parameters), what each takes and what it
//! changes. The user docs' table of settings is rendered from [`SETTINGS`]
//! (`tests/docs_tables.rs`), and the tests below hold the table to
//! `set_value`: every name in it is taken, and the list `set_value` gives
//! for an unknown name is this table's.
//!
//! [`ExperimentConfig::set_value`]: super::ExperimentConfig::set_value

/// One setting.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Setting {
    /// Its name, as `--set` and the node's parameters spell it.
    pub name: &'static str,
    /// What value it takes.
    pub takes: &'static str,
    /// A value it takes, different from preset 1.4's.
    pub example: &'static str,
    /// What it changes, with its unit.
    pub what: &'static str,
}

/// Every setting, in the order `set_value` lists them.
pub const SETTINGS: &[Setting] = &[
    Setting {
        name: "q0",
        takes: "one number per joint",
        example: "0,-1,1,0.5,0.4,0.5",
        what: "initial joint positions (rad), also the postural target q₀",
    },
    Setting { name: "kx", takes: "1 or 3 numbers (x, y, z)", example: "500", what: "translation stiffness Kx (N/m)" },
    Setting { name: "dx", takes: "1 or 3 numbers", example: "100,100,200", what: "translation damping Dx (N·s/m)" },
    Setting { name: "ko", takes: "1 or 3 numbers", example: "1600", what: "rotation stiffness Ko (N·m/rad), 6D laws" },
    Setting { name: "do", takes: "1 or 3 numbers", example: "20", what: "rotation damping Do (N·m·s/rad), 6D laws" },
    Setting { name: "kq", takes: "1 or one per joint", example: "20", what: "postural stiffness Kq (N·m/rad)" },
    Setting { name: "dq", takes: "1 or one per joint", example: "5", what: "postural damping Dq (N·m·s/rad)" },
    Setting { name: "kp", takes: "1 or one per joint", example: "200", what: "joint PD stiffness Kp of `ik_joint_pd` (N·m/rad)" },
    Setting { name: "kd", takes: "1 or one per joint", example: "20", what: "joint PD damping Kd of `ik_joint_pd` (N·m·s/rad)" },
    Setting {
        name: "rho",
        takes: "a number ≥ 0",
        example: "1e-6",
        what: "regularisation ρ of the task inverses of `id_6d` (damped: ρ²; svd: the threshold ρ·σ_max)",
    },
    Setting { name: "duration", takes: "a number > 0", example: "2", what: "simulated time (s); a run has at most 10⁷ steps" },
    Setting { name: "dt", takes: "a number > 0", example: "0.0005", what: "the integration step (s)" },
    Setting { name: "ext_force", takes: "3 numbers", example: "0,0,100", what: "external force on the controlled frame, world axes (N)" },
    Setting { name: "ext_force_start", takes: "a number", example: "2.5", what: "the force acts for t > this (s)" },
    Setting {
        name: "engine",
        takes: "`lab` or `mujoco`",
        example: "mujoco",
        what: "the simulator's engine: the lab's ABA, or MuJoCo on the same URDF (a build with the cargo feature `mujoco`)",
    },
    Setting {
        name: "torque_limits",
        takes: "`urdf`, `none`, or one number per joint",
        example: "urdf",
        what: "saturation of the commands and of the simulated actuators (N·m); `urdf`: the URDF's `<limit effort>`",
    },
    Setting {
        name: "torque_rate_limit",
        takes: "a number > 0, or `none`",
        example: "1000",
        what: "largest change of a torque per second, after the saturation (N·m/s)",
    },
    Setting { name: "controller", takes: "a law's name", example: "cartesian_id", what: "the control law" },
    Setting {
        name: "pseudo_inverse",
        takes: "`damped` or `svd`",
        example: "svd",
        what: "how `id_6d` inverts: damped least squares, or the singular values below ρ·σ_max dropped",
    },
    Setting {
        name: "null_space",
        takes: "`lab` or `dynamically_consistent`",
        example: "dynamically_consistent",
        what: "the projector of the postural task: the lab's N = I − JᵀJᵀ#, or N = I − JᵀΛJM⁻¹",
    },
    Setting { name: "frame", takes: "a link of the model", example: "wrist_3_link", what: "the controlled frame" },
    Setting {
        name: "lock_joints",
        takes: "joint names, comma separated",
        example: "wrist_3_joint",
        what: "movable joints made fixed at 0 before the model is built",
    },
];

#[cfg(test)]
mod tests {
    use super::SETTINGS;
    use crate::experiment::ExperimentConfig;
    use crate::experiment::PRESETS;

    #[test]
    fn every_setting_in_the_table_is_taken_by_every_preset_and_changes_one() {
        for s in SETTINGS {
            for (preset, _) in PRESETS {
                let mut c = ExperimentConfig::preset(preset).unwrap();
                c.set_value(s.name, s.example).unwrap_or_else(|e| panic!("{preset}: `{}` = `{}` refused: {e}", s.name, s.example));
            }
            let before = ExperimentConfig::preset("1.4").unwrap();
            let mut after = before.clone();
            after.set_value(s.name, s.example).unwrap();
            assert_ne!(after, before, "`{}` = `{}` changes nothing in preset 1.4", s.name, s.example);
        }
    }

    #[test]
    fn the_names_an_unknown_setting_lists_are_the_table() {
        let e = ExperimentConfig::preset("1.4").unwrap().set_value("no_such_setting", "1").unwrap_err().to_string();
        let listed = e.split("(known: ").nth(1).and_then(|rest| rest.strip_suffix(')')).unwrap_or_else(|| panic!("no list in `{e}`"));
        let names: Vec<&str> = SETTINGS.iter().map(|s| s.name).collect();
        assert_eq!(listed.split(' ').collect::<Vec<_>>(), names);
    }

    #[test]
    fn a_setting_is_in_the_table_once() {
        for (i, s) in SETTINGS.iter().enumerate() {
            assert!(SETTINGS[i + 1..].iter().all(|t| t.name != s.name), "`{}` twice", s.name);
        }
    }
}
