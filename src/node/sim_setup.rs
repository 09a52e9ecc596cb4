//! What a simulator process starts from: the initial posture, the
//! controlled frame (where the external force acts), the simulator settings
//! and the joint-impedance gains applied to `/command` messages. Built from
//! an exercise preset (or the defaults) and `NAME = VALUE` settings, the way
//! the ROS `sim_node` reads its private parameters; each bad setting is
//! refused on its own, naming it, and the others still apply.

use crate::control::TorqueLimits;
use crate::error::{Error, Result};
use crate::experiment::{ExperimentConfig, LAB_Q0};
use crate::parse::parse_vector;
use crate::sim::imperfections::IMPERFECTION_SETTINGS;
use crate::sim::{Engine, JointImpedance, Scene, SimConfig};

/// The settings [`SimSetup::set_value`] knows: the simulator's, then a
/// real arm's imperfections ([`IMPERFECTION_SETTINGS`]).
pub const SIM_SETTINGS: &[&str] = &[
    "exercise",
    "q0",
    "dt",
    "ext_force",
    "ext_force_start",
    "torque_limits",
    "frame",
    "kp",
    "kd",
    "lock_joints",
    "engine",
    "payload",
    "payload_com",
    "joint_damping",
    "joint_friction",
    "armature",
    "noise_q",
    "noise_qd",
    "seed",
    "delay_steps",
];

/// The simulated arm's start and the gains of its joint impedance.
#[derive(Debug, Clone, PartialEq)]
pub struct SimSetup {
    /// The exercise the defaults came from, if any.
    pub exercise: Option<String>,
    /// Initial joint positions (the arm starts at rest there).
    pub q0: Vec<f64>,
    /// The frame the external force acts on.
    pub frame: String,
    /// dt, external force, the actuators' torque limits (`torque_limits`:
    /// urdf, none, a list, true, false).
    pub sim: SimConfig,
    /// Joint stiffness Kp of the impedance (empty: zero; one value: every joint).
    pub kp: Vec<f64>,
    /// Joint damping Kd of the impedance (empty: zero; one value: every joint).
    pub kd: Vec<f64>,
    /// The preset's robot (`urdf:`, resolved), if it names one.
    pub urdf: Option<String>,
    /// Movable joints of the URDF made fixed at zero before the model is
    /// built (the preset's `lock_joints`, or the setting's).
    pub lock_joints: Vec<String>,
    /// The preset's scene (boxes the tool touches; MuJoCo only).
    pub scene: Scene,
}

impl Default for SimSetup {
    /// The lab's q0 (0, −1, 1, 0.5, 0, 0.5), `ee_link`, dt = 1 ms, no
    /// force, zero impedance gains (pure torque commands).
    fn default() -> Self {
        Self {
            exercise: None,
            q0: LAB_Q0.to_vec(),
            frame: "ee_link".into(),
            sim: SimConfig::default(),
            kp: Vec::new(),
            kd: Vec::new(),
            urdf: None,
            lock_joints: Vec::new(),
            scene: Scene::default(),
        }
    }
}

impl SimSetup {
    /// The defaults of an exercise preset (its q0, frame, dt, force, torque
    /// limits, robot and locked joints), or [`SimSetup::default`] without one.
    pub fn new(exercise: Option<&str>) -> Result<Self> {
        let Some(name) = exercise else { return Ok(Self::default()) };
        let cfg = ExperimentConfig::preset(name)?;
        Ok(Self {
            exercise: Some(name.to_string()),
            q0: cfg.q0,
            frame: cfg.frame,
            sim: cfg.sim,
            urdf: cfg.urdf,
            lock_joints: cfg.lock_joints,
            scene: cfg.scene,
            ..Self::default()
        })
    }

    /// From settings: `exercise` first (an empty value means none), then
    /// the others one by one. Returns the setup and one error per refused
    /// setting (the setup then keeps that setting's default).
    pub fn from_settings<'a>(settings: impl IntoIterator<Item = (&'a str, &'a str)> + Clone) -> (Self, Vec<Error>) {
        let mut refused = Vec::new();
        let exercise = settings.clone().into_iter().find(|(k, _)| *k == "exercise").map(|(_, v)| v).filter(|v| !v.is_empty());
        let mut setup = match Self::new(exercise) {
            Ok(s) => s,
            Err(e) => {
                refused.push(Error::Config(format!("`exercise`: {e}")));
                Self::default()
            }
        };
        for (name, value) in settings {
            if name == "exercise" {
                continue;
            }
            if let Err(e) = setup.set_value(name, value) {
                refused.push(e);
            }
        }
        (setup, refused)
    }

    /// Applies one setting (one of [`SIM_SETTINGS`] but `exercise`).
    pub fn set_value(&mut self, name: &str, value: &str) -> Result<()> {
        let nums = || parse_vector(name, value).map_err(|e| Error::Config(e.to_string()));
        let scalar = || -> Result<f64> {
            match nums()?.as_slice() {
                [x] => Ok(*x),
                v => Err(Error::Config(format!("`{name}` takes one number, got {}", v.len()))),
            }
        };
        let gains = || -> Result<Vec<f64>> {
            if value.trim().is_empty() {
                return Ok(Vec::new());
            }
            let g = nums()?;
            if g.iter().any(|x| *x < 0.0) {
                return Err(Error::Config(format!("`{name}` = {g:?} must be >= 0")));
            }
            Ok(g)
        };
        match name {
            "q0" => self.q0 = nums()?,
            "dt" => {
                let dt = scalar()?;
                if dt <= 0.0 {
                    return Err(Error::Config(format!("`dt` = {dt} must be > 0")));
                }
                self.sim.dt = dt;
            }
            "ext_force" => match nums()?.as_slice() {
                [x, y, z] => self.sim.ext_force = [*x, *y, *z],
                v => return Err(Error::Config(format!("`ext_force` takes 3 numbers, got {}", v.len()))),
            },
            "ext_force_start" => self.sim.ext_force_start = scalar()?,
            "torque_limits" => self.sim.torque_limits = TorqueLimits::parse(name, value)?,
            "frame" => {
                if value.trim().is_empty() {
                    return Err(Error::Config("`frame` must name a frame".into()));
                }
                self.frame = value.trim().to_string();
            }
            "kp" => self.kp = gains()?,
            "kd" => self.kd = gains()?,
            "lock_joints" => self.lock_joints = value.split(',').map(|s| s.trim().to_string()).filter(|s| !s.is_empty()).collect(),
            n if IMPERFECTION_SETTINGS.contains(&n) => {
                // Checked here, so that a bad one is refused on its own.
                let mut sim = self.sim.clone();
                sim.set_imperfection(name, value)?;
                sim.check_imperfections(None)?;
                self.sim = sim;
            }
            // An engine this build does not have is refused here, naming
            // the cargo feature: the node keeps the lab engine.
            "engine" => {
                let engine = Engine::parse(name, value)?;
                engine.check_built()?;
                self.sim.engine = engine;
            }
            _ => return Err(Error::Config(format!("unknown setting `{name}` (known: {})", SIM_SETTINGS.join(" ")))),
        }
        Ok(())
    }

    /// Checks the setup against a model with `nv` joints.
    pub fn validate(&self, nv: usize) -> Result<()> {
        self.sim.validate()?;
        self.sim.check_imperfections(Some(nv))?;
        if self.q0.len() != nv {
            return Err(Error::Config(format!("`q0` = {:?} must have {nv} entries", self.q0)));
        }
        self.impedance(nv).map(|_| ())
    }

    /// Makes the setup fit `model`, replacing what does not by a safe value
    /// and returning one error per replacement: a q0 of the wrong length by
    /// the lab's q0 (six joints) or zeros, gains of the wrong length by zero
    /// gains, a per-joint imperfection of the wrong length by 0, an unknown frame by `ee_link` or the model's last frame.
    pub fn fit(&mut self, model: &crate::Model) -> Vec<Error> {
        let mut out = Vec::new();
        let n = model.nv;
        if self.q0.len() != n {
            let q0 = if n == LAB_Q0.len() { LAB_Q0.to_vec() } else { vec![0.0; n] };
            out.push(Error::Config(format!("`q0` = {:?} must have {n} entries; using {q0:?}", self.q0)));
            self.q0 = q0;
        }
        let s = &mut self.sim;
        for (name, unit, list) in [
            ("joint_damping", "N·m·s/rad", &mut s.joint_damping),
            ("joint_friction", "N·m", &mut s.joint_friction),
            ("armature", "kg·m²", &mut s.armature),
        ] {
            if let Err(e) = list.check(name, unit, Some(n)) {
                out.push(Error::Config(format!("{e}; using 0")));
                *list = crate::sim::PerJoint::default();
            }
        }
        if let Err(e) = self.impedance(n) {
            out.push(Error::Config(format!("{e}; using zero impedance gains")));
            self.kp.clear();
            self.kd.clear();
        }
        if model.frame_id(&self.frame).is_err() {
            let fallback =
                if model.frame_id("ee_link").is_ok() { Some("ee_link".to_string()) } else { model.frames.last().map(|f| f.name.clone()) };
            if let Some(f) = fallback {
                out.push(Error::Config(format!("the model has no frame `{}`; the force acts on `{f}`", self.frame)));
                self.frame = f;
            }
        }
        out
    }

    /// The joint impedance for `n` joints: each gain list empty (zero), one
    /// value (every joint) or `n` values.
    pub fn impedance(&self, n: usize) -> Result<JointImpedance> {
        let expand = |what: &str, g: &[f64]| -> Result<Vec<f64>> {
            match g.len() {
                0 => Ok(vec![0.0; n]),
                1 => Ok(vec![g[0]; n]),
                m if m == n => Ok(g.to_vec()),
                m => Err(Error::Config(format!("`{what}` has {m} values, expected 1 or {n}"))),
            }
        };
        JointImpedance::new(&expand("kp", &self.kp)?, &expand("kd", &self.kd)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parse::parse_bool;

    #[test]
    fn an_exercise_gives_its_start_and_force_and_settings_override_it() {
        let s = SimSetup::new(Some("2.3")).unwrap();
        assert_eq!(s.sim.ext_force, [0.0, 0.0, 200.0]);
        assert_eq!(s.sim.ext_force_start, 1.0);
        assert_eq!(s.q0, LAB_Q0.to_vec());
        let (s, refused) = SimSetup::from_settings([("exercise", "2.3"), ("ext_force", "0,0,0"), ("kp", "400"), ("kd", "26")]);
        assert!(refused.is_empty(), "{refused:?}");
        assert_eq!(s.sim.ext_force, [0.0; 3]);
        let imp = s.impedance(6).unwrap();
        assert_eq!((imp.kp[5], imp.kd[0]), (400.0, 26.0));
        assert_eq!(SimSetup::default().impedance(6).unwrap(), JointImpedance::zero(6));
    }

    #[test]
    fn the_engine_is_a_setting_and_one_this_build_lacks_is_refused_naming_the_feature() {
        let (s, refused) = SimSetup::from_settings([("exercise", "2.3"), ("engine", "lab")]);
        assert!(refused.is_empty(), "{refused:?}");
        assert_eq!(s.sim.engine, Engine::Lab);
        let (s, refused) = SimSetup::from_settings([("engine", "bullet")]);
        assert_eq!((s.sim.engine, refused.len()), (Engine::Lab, 1));
        assert!(refused[0].to_string().contains("`engine` takes lab or mujoco, got `bullet`"), "{}", refused[0]);
        let (s, refused) = SimSetup::from_settings([("engine", "mujoco")]);
        if cfg!(feature = "mujoco") {
            assert!(refused.is_empty(), "{refused:?}");
            assert_eq!(s.sim.engine, Engine::Mujoco);
        } else {
            // Refused, the lab engine kept.
            assert_eq!((s.sim.engine, refused.len()), (Engine::Lab, 1));
            let e = refused[0].to_string();
            assert!(e.contains("cargo feature `mujoco`") && e.contains("scripts/install_mujoco.sh"), "{e}");
        }
    }

    #[test]
    fn bad_settings_are_refused_one_by_one_naming_them() {
        let (s, refused) = SimSetup::from_settings([("exercise", "9.9"), ("q0", "0,1,x"), ("kp", "-1"), ("dt", "0.002"), ("bogus", "1")]);
        let text: Vec<String> = refused.iter().map(|e| e.to_string()).collect();
        assert_eq!(text.len(), 4, "{text:?}");
        assert!(text[0].contains("9.9"), "{}", text[0]);
        assert!(text.iter().any(|t| t.contains("q0")), "{text:?}");
        assert!(text.iter().any(|t| t.contains("`kp`")), "{text:?}");
        assert!(text.iter().any(|t| t.contains("`bogus`")), "{text:?}");
        // The good one applied, the bad ones kept their defaults.
        assert_eq!(s.sim.dt, 0.002);
        assert_eq!(s.q0, LAB_Q0.to_vec());
        assert!(s.kp.is_empty());
        assert!(SimSetup { kp: vec![1.0, 2.0], ..SimSetup::default() }.validate(6).is_err());
        assert!(parse_bool("x", "yes").is_err());
        // torque_limits: the old bools and the new names and lists.
        let mut s = SimSetup::default();
        s.set_value("torque_limits", "true").unwrap();
        assert_eq!(s.sim.torque_limits, TorqueLimits::Urdf);
        s.set_value("torque_limits", "none").unwrap();
        assert_eq!(s.sim.torque_limits, TorqueLimits::None);
        s.set_value("torque_limits", "100,100,100,20,20,20").unwrap();
        assert_eq!(s.sim.torque_limits, TorqueLimits::Values(vec![100.0, 100.0, 100.0, 20.0, 20.0, 20.0]));
        assert!(s.set_value("torque_limits", "yes").unwrap_err().to_string().contains("`torque_limits`"));
    }

    #[test]
    fn a_real_arms_imperfections_are_settings_of_the_simulator_refused_one_by_one() {
        let (s, refused) = SimSetup::from_settings([
            ("exercise", "2.1"),
            ("payload", "1.5"),
            ("joint_friction", "2,2,2,0.5,0.5,0.5"),
            ("delay_steps", "3"),
            ("noise_qd", "-1"),
            ("seed", "1.5"),
        ]);
        let text: Vec<String> = refused.iter().map(|e| e.to_string()).collect();
        assert_eq!(text.len(), 2, "{text:?}");
        assert!(text[0].contains("`noise_qd` = -1 must be finite and ≥ 0") && text[1].contains("`seed`"), "{text:?}");
        assert_eq!((s.sim.payload, s.sim.delay_steps, s.sim.noise_qd, s.sim.seed), (1.5, 3, 0.0, 0));
        assert_eq!(s.sim.joint_friction, crate::sim::PerJoint::Each(vec![2.0, 2.0, 2.0, 0.5, 0.5, 0.5]));
        s.validate(6).unwrap();
        // A list of the wrong length for the model: none of them, said so.
        let model = crate::model::load_model(None).unwrap();
        let (mut s, _) = SimSetup::from_settings([("payload", "1"), ("armature", "1,2")]);
        assert!(s.validate(6).is_err());
        let fixes: Vec<String> = s.fit(&model).iter().map(|e| e.to_string()).collect();
        assert!(fixes.len() == 1 && fixes[0].contains("`armature` has 2 values"), "{fixes:?}");
        assert_eq!((&s.sim.armature, s.sim.payload), (&crate::sim::PerJoint::All(0.0), 1.0));
        s.validate(6).unwrap();
    }

    #[test]
    fn a_setup_that_does_not_fit_the_model_is_made_safe() {
        let model = crate::model::load_model(None).unwrap();
        let mut s = SimSetup { q0: vec![1.0; 3], kp: vec![1.0, 2.0], frame: "nope".into(), ..SimSetup::default() };
        assert_eq!(s.fit(&model).len(), 3);
        assert_eq!((s.q0, s.kp, s.frame.as_str()), (LAB_Q0.to_vec(), vec![], "ee_link"));
        assert!(SimSetup::default().fit(&model).is_empty());
    }

    #[test]
    fn the_robot_and_its_locked_joints_come_from_the_preset_or_the_setting() {
        let dir = std::env::temp_dir().join(format!("tsc_setup_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let yaml = dir.join("arm.yaml");
        std::fs::write(&yaml, "exercise: arm\ntitle: arm\ncontroller: { kind: ik_joint_pd }\nposition: { type: sine }\nurdf: arm.urdf\nframe: tool\nlock_joints: [finger1, finger2]\nq0: [0.5, 0.25]\n").unwrap();
        let (s, refused) = SimSetup::from_settings([("exercise", yaml.to_str().unwrap())]);
        assert!(refused.is_empty(), "{refused:?}");
        assert_eq!(s.urdf.as_deref(), Some(dir.join("arm.urdf").to_str().unwrap()));
        assert_eq!(
            (s.lock_joints.clone(), s.frame.as_str(), s.q0.clone()),
            (vec!["finger1".to_string(), "finger2".to_string()], "tool", vec![0.5, 0.25])
        );
        let (s, refused) = SimSetup::from_settings([("exercise", yaml.to_str().unwrap()), ("lock_joints", " finger2 ,")]);
        assert!(refused.is_empty(), "{refused:?}");
        assert_eq!(s.lock_joints, vec!["finger2".to_string()]);
        assert!(SimSetup::default().lock_joints.is_empty() && SimSetup::default().urdf.is_none());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
