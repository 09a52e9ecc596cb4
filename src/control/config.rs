//! Typed controller configuration: which law, its gains, the regularisation
//! of its inverses. Unknown keys are refused with the key named.

use nalgebra::{DVector, Vector3};
use serde::{Deserialize, Serialize};

use super::laws::NullSpace;
use super::linalg::PseudoInverse;
use super::{CartesianId, CartesianIdSimplified, CartesianPd, CartesianPdVariant, Controller, Id6d, IkJointPd, OrientationErrorKind, Pd6d};
use crate::error::{Error, Result};
use crate::model::Model;

/// The lab's control laws, by config name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// 1.3
    IkJointPd,
    /// 1.4
    CartesianPd,
    /// 1.5
    CartesianPdPostural,
    /// 1.6
    CartesianPdGravity,
    /// 1.7
    CartesianPdFeedforward,
    /// 2.1
    CartesianId,
    /// 2.2
    CartesianIdSimplified,
    /// 3.1–3.4
    #[serde(rename = "pd_6d")]
    Pd6d,
    /// 3.5
    #[serde(rename = "pd_6d_quaternion")]
    Pd6dQuaternion,
    /// 3.6
    #[serde(rename = "id_6d")]
    Id6d,
}

impl ControllerKind {
    /// Every law, in lab order.
    pub const ALL: [ControllerKind; 10] = [
        Self::IkJointPd,
        Self::CartesianPd,
        Self::CartesianPdPostural,
        Self::CartesianPdGravity,
        Self::CartesianPdFeedforward,
        Self::CartesianId,
        Self::CartesianIdSimplified,
        Self::Pd6d,
        Self::Pd6dQuaternion,
        Self::Id6d,
    ];

    /// The config name.
    pub fn name(&self) -> &'static str {
        match self {
            Self::IkJointPd => "ik_joint_pd",
            Self::CartesianPd => "cartesian_pd",
            Self::CartesianPdPostural => "cartesian_pd_postural",
            Self::CartesianPdGravity => "cartesian_pd_gravity",
            Self::CartesianPdFeedforward => "cartesian_pd_feedforward",
            Self::CartesianId => "cartesian_id",
            Self::CartesianIdSimplified => "cartesian_id_simplified",
            Self::Pd6d => "pd_6d",
            Self::Pd6dQuaternion => "pd_6d_quaternion",
            Self::Id6d => "id_6d",
        }
    }

    /// Parses a config name, or refuses it listing the valid ones.
    pub fn from_name(name: &str) -> Result<Self> {
        Self::ALL.iter().copied().find(|k| k.name() == name).ok_or_else(|| {
            let names: Vec<&str> = Self::ALL.iter().map(|k| k.name()).collect();
            Error::Config(format!("unknown controller `{name}` (known: {})", names.join(", ")))
        })
    }

    /// Whether the law controls the orientation too (a 6D task).
    pub fn is_6d(&self) -> bool {
        matches!(self, Self::Pd6d | Self::Pd6dQuaternion | Self::Id6d)
    }
}

/// Gains; 3-vectors are diagonal matrices, joint gains have one entry per
/// joint (or one number for all). Defaults are the lab's (L3_conf).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Gains {
    /// Cartesian stiffness Kx (N/m); default 1000.
    pub kx: [f64; 3],
    /// Cartesian damping Dx (N·s/m); default 300.
    pub dx: [f64; 3],
    /// Orientation stiffness Ko (N·m/rad); default 800.
    pub ko: [f64; 3],
    /// Orientation damping Do (N·m·s/rad); default 30.
    #[serde(rename = "do")]
    pub do_: [f64; 3],
    /// Postural stiffness Kq (N·m/rad); default 50.
    pub kq: Vec<f64>,
    /// Postural damping Dq (N·m·s/rad); default 10.
    pub dq: Vec<f64>,
    /// Joint PD stiffness of 1.3 (N·m/rad); default 400 (locosim's UR5).
    pub kp: Vec<f64>,
    /// Joint PD damping of 1.3 (N·m·s/rad); default 26.
    pub kd: Vec<f64>,
}

impl Default for Gains {
    fn default() -> Self {
        Self {
            kx: [1000.0; 3],
            dx: [300.0; 3],
            ko: [800.0; 3],
            do_: [30.0; 3],
            kq: vec![50.0],
            dq: vec![10.0],
            kp: vec![400.0],
            kd: vec![26.0],
        }
    }
}

impl Gains {
    /// Checks every gain is finite and ≥ 0, and joint gains have 1 or nv
    /// entries.
    pub fn validate(&self, nv: usize) -> Result<()> {
        for (name, g) in [("kx", &self.kx), ("dx", &self.dx), ("ko", &self.ko), ("do", &self.do_)] {
            if g.iter().any(|x| !x.is_finite() || *x < 0.0) {
                return Err(Error::Config(format!("gain `{name}` = {g:?} must be finite and >= 0")));
            }
        }
        for (name, g) in [("kq", &self.kq), ("dq", &self.dq), ("kp", &self.kp), ("kd", &self.kd)] {
            if g.len() != 1 && g.len() != nv {
                return Err(Error::Config(format!("gain `{name}` has {} entries, expected 1 or {nv}", g.len())));
            }
            if g.iter().any(|x| !x.is_finite() || *x < 0.0) {
                return Err(Error::Config(format!("gain `{name}` = {g:?} must be finite and >= 0")));
            }
        }
        Ok(())
    }

    /// A joint gain as an nv-vector.
    pub fn joint(g: &[f64], nv: usize) -> DVector<f64> {
        if g.len() == 1 {
            DVector::from_element(nv, g[0])
        } else {
            DVector::from_column_slice(g)
        }
    }

    /// A Cartesian gain as a vector.
    pub fn v3(g: &[f64; 3]) -> Vector3<f64> {
        Vector3::new(g[0], g[1], g[2])
    }
}

/// How the task inverses are regularised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum PseudoInverseKind {
    /// Damped least squares with ρ (lab eq. 24, 29).
    #[default]
    Damped,
    /// Singular values below ρ·σ_max dropped (np.linalg.pinv with rcond = ρ).
    Svd,
}

/// A controller: its law and parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerConfig {
    /// Which law.
    pub kind: ControllerKind,
    /// Gains.
    #[serde(default)]
    pub gains: Gains,
    /// Regularisation ρ of the 6D inverse dynamics (3.6); default 1e-4.
    #[serde(default = "default_rho")]
    pub rho: f64,
    /// Damped (default) or SVD-threshold inverses in 3.6.
    #[serde(default)]
    pub pseudo_inverse: PseudoInverseKind,
    /// Null-space projector of the postural task.
    #[serde(default)]
    pub null_space: NullSpace,
}

fn default_rho() -> f64 {
    1e-4
}

impl ControllerConfig {
    /// The lab's defaults for a law.
    pub fn new(kind: ControllerKind) -> Self {
        Self {
            kind,
            gains: Gains::default(),
            rho: default_rho(),
            pseudo_inverse: PseudoInverseKind::default(),
            null_space: NullSpace::default(),
        }
    }

    /// The regularisation of the 6D law.
    pub fn pseudo_inverse(&self) -> PseudoInverse {
        match self.pseudo_inverse {
            PseudoInverseKind::Damped => PseudoInverse::Damped(self.rho),
            PseudoInverseKind::Svd => PseudoInverse::Svd(self.rho),
        }
    }

    /// Checks the values.
    pub fn validate(&self, nv: usize) -> Result<()> {
        self.gains.validate(nv)?;
        if !self.rho.is_finite() || self.rho < 0.0 {
            return Err(Error::Config(format!("`rho` = {} must be finite and >= 0", self.rho)));
        }
        Ok(())
    }

    /// Builds the controller for `model`; `q_posture` is the postural
    /// target q₀ (also the IK's preferred posture).
    pub fn build(&self, model: &Model, q_posture: &[f64]) -> Result<Box<dyn Controller>> {
        self.validate(model.nv)?;
        model.check_vector("postural q0", q_posture)?;
        let g = &self.gains;
        let n = model.nv;
        let q0 = DVector::from_column_slice(q_posture);
        let postural =
            super::laws::Postural { kq: Gains::joint(&g.kq, n), dq: Gains::joint(&g.dq, n), q0: q0.clone(), null_space: self.null_space };
        let (kx, dx) = (Gains::v3(&g.kx), Gains::v3(&g.dx));
        Ok(match self.kind {
            ControllerKind::IkJointPd => Box::new(IkJointPd::new(model, Gains::joint(&g.kp, n), Gains::joint(&g.kd, n), q0)),
            ControllerKind::CartesianPd => Box::new(CartesianPd::new(model, CartesianPdVariant::Plain, kx, dx, postural)),
            ControllerKind::CartesianPdPostural => Box::new(CartesianPd::new(model, CartesianPdVariant::Postural, kx, dx, postural)),
            ControllerKind::CartesianPdGravity => Box::new(CartesianPd::new(model, CartesianPdVariant::Gravity, kx, dx, postural)),
            ControllerKind::CartesianPdFeedforward => Box::new(CartesianPd::new(model, CartesianPdVariant::Feedforward, kx, dx, postural)),
            ControllerKind::CartesianId => Box::new(CartesianId::new(model, kx, dx, postural)),
            ControllerKind::CartesianIdSimplified => Box::new(CartesianIdSimplified::new(model, kx, dx, postural)),
            ControllerKind::Pd6d | ControllerKind::Pd6dQuaternion => {
                let kind =
                    if self.kind == ControllerKind::Pd6d { OrientationErrorKind::AngleAxis } else { OrientationErrorKind::Quaternion };
                Box::new(Pd6d::new(model, kind, kx, dx, Gains::v3(&g.ko), Gains::v3(&g.do_)))
            }
            ControllerKind::Id6d => {
                Box::new(Id6d::new(model, kx, dx, Gains::v3(&g.ko), Gains::v3(&g.do_), self.pseudo_inverse(), postural))
            }
        })
    }
}
