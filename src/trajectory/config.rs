//! YAML configuration of the references: serde enums tagged by `type`,
//! every field defaulting to the lab's number, unknown keys rejected.
//!
//! ```yaml
//! position:    { type: sine, amplitude: [0.1, 0.0, 0.0], frequency: [1.5, 0.0, 0.0], stop_time: 4.0 }
//! orientation: { type: roll_sine }            # rpy0 = rot2eul(R0) unless given
//! ```
//!
//! The initial pose (`p0`, `R0`) is not part of the config: it comes from
//! forward kinematics at `q0` when the experiment is built.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use super::{Constant, EulerSetpoint, FixedRotation, OrientationReference, PositionReference, RollSine, Sine, Step};
use crate::error::{Error, Result};
use crate::orientation::rot2eul;

/// Tolerance on ‖RᵀR − I‖ and |det R − 1| for a configured rotation.
const ROTATION_TOL: f64 = 1e-6;

/// Which position reference to track, with its parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum PositionReferenceConfig {
    /// Lab 1.1: [`Sine`] about p0.
    Sine(SineConfig),
    /// Lab 1.2: [`Step`] from p0.
    Step(StepConfig),
    /// Lab 2.3: [`Constant`] at p0.
    Constant(ConstantConfig),
}

/// Parameters of [`Sine`]; defaults are lab 1.1's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SineConfig {
    /// Amplitude per axis (m); default (0.1, 0, 0).
    pub amplitude: [f64; 3],
    /// Frequency per axis (Hz), ≥ 0; default (1.5, 0, 0).
    pub frequency: [f64; 3],
    /// Phase per axis (rad); default 0.
    pub phase: [f64; 3],
    /// The reference is p0 at rest from this time on (s); default 4.0;
    /// `.inf` never stops.
    pub stop_time: f64,
}

impl Default for SineConfig {
    fn default() -> Self {
        Self { amplitude: Sine::LAB_AMPLITUDE, frequency: Sine::LAB_FREQUENCY, phase: [0.0; 3], stop_time: Sine::LAB_STOP_TIME }
    }
}

/// Parameters of [`Step`]; defaults are lab 1.2's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StepConfig {
    /// Jump (m); default (0, 0, 0.1).
    pub offset: [f64; 3],
    /// Step time (s) (the jump holds for t > time); default 2.0.
    pub time: f64,
}

impl Default for StepConfig {
    fn default() -> Self {
        Self { offset: Step::LAB_OFFSET, time: Step::LAB_TIME }
    }
}

/// [`Constant`] has no parameters.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConstantConfig {}

impl Default for PositionReferenceConfig {
    fn default() -> Self {
        Self::Sine(SineConfig::default())
    }
}

/// Which orientation reference to track, with its parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum OrientationReferenceConfig {
    /// Lab 3.1: a fixed [`FixedRotation`] given as a matrix.
    FixedRotation(FixedRotationConfig),
    /// Lab 3.2: an [`EulerSetpoint`].
    EulerSetpoint(EulerSetpointConfig),
    /// Lab 3.3: a [`RollSine`].
    RollSine(RollSineConfig),
    /// Keep the initial orientation R0 (a [`FixedRotation`] at R0).
    Hold(HoldConfig),
}

/// Parameters of [`FixedRotation`]; default lab 3.1's diag(1, −1, −1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FixedRotationConfig {
    /// `w_R_d` as three **rows**; must be a rotation (orthonormal, det +1)
    /// to within 1e-6.
    pub rotation: [[f64; 3]; 3],
}

impl Default for FixedRotationConfig {
    fn default() -> Self {
        Self { rotation: [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]] }
    }
}

/// Parameters of [`EulerSetpoint`]; default lab 3.2's singular (0.8, π/2, 0)
/// (the other lab value is (0.2, 0.4, 0.8)).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EulerSetpointConfig {
    /// [roll, pitch, yaw] ZYX (rad).
    pub rpy: [f64; 3],
}

impl Default for EulerSetpointConfig {
    fn default() -> Self {
        Self { rpy: EulerSetpoint::LAB_SINGULAR }
    }
}

/// Parameters of [`RollSine`]; defaults are lab 3.3's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RollSineConfig {
    /// Centre [roll, pitch, yaw] (rad); default: `rot2eul(R0)` of the
    /// initial orientation.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rpy0: Option<[f64; 3]>,
    /// Amplitude per angle (rad); default (2.2π, 0, 0).
    pub amplitude: [f64; 3],
    /// Angular frequency per angle (rad/s), ≥ 0; default (1, 0, 0).
    pub angular_frequency: [f64; 3],
}

impl Default for RollSineConfig {
    fn default() -> Self {
        Self { rpy0: None, amplitude: RollSine::LAB_AMPLITUDE, angular_frequency: RollSine::LAB_ANGULAR_FREQUENCY }
    }
}

/// `hold` has no parameters.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HoldConfig {}

impl Default for OrientationReferenceConfig {
    fn default() -> Self {
        Self::FixedRotation(FixedRotationConfig::default())
    }
}

fn config_error(kind: &str, field: &str, value: impl std::fmt::Debug, what: &str) -> Error {
    Error::Config(format!("{kind} reference: `{field}` = {value:?} {what}"))
}

fn check_finite(kind: &str, field: &str, v: &[f64]) -> Result<()> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(config_error(kind, field, v, "must be finite"))
    }
}

fn check_frequency(kind: &str, field: &str, v: &[f64; 3]) -> Result<()> {
    if v.iter().all(|x| x.is_finite() && *x >= 0.0) {
        Ok(())
    } else {
        Err(config_error(kind, field, v, "must be finite and >= 0"))
    }
}

fn check_time(kind: &str, field: &str, t: f64) -> Result<()> {
    if t.is_nan() || t == f64::NEG_INFINITY {
        Err(config_error(kind, field, t, "must be a number (finite or .inf)"))
    } else {
        Ok(())
    }
}

fn check_initial(what: &str, v: &[f64]) -> Result<()> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(Error::NonFinite { what: what.to_string() })
    }
}

impl PositionReferenceConfig {
    /// The `type` name of this variant, as in the YAML.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Sine(_) => "sine",
            Self::Step(_) => "step",
            Self::Constant(_) => "constant",
        }
    }

    /// Check every number: finite, frequencies ≥ 0, times not NaN.
    /// [`Error::Config`] names the reference and the field.
    pub fn validate(&self) -> Result<()> {
        let kind = self.kind();
        match self {
            Self::Sine(c) => {
                check_finite(kind, "amplitude", &c.amplitude)?;
                check_frequency(kind, "frequency", &c.frequency)?;
                check_finite(kind, "phase", &c.phase)?;
                check_time(kind, "stop_time", c.stop_time)
            }
            Self::Step(c) => {
                check_finite(kind, "offset", &c.offset)?;
                check_time(kind, "time", c.time)
            }
            Self::Constant(_) => Ok(()),
        }
    }

    /// Validate and build the reference about the initial position `p0`
    /// (world frame, from forward kinematics at q0).
    pub fn build(&self, p0: Vector3<f64>) -> Result<Box<dyn PositionReference>> {
        self.validate()?;
        check_initial("initial position p0", p0.as_slice())?;
        Ok(match self {
            Self::Sine(c) => Box::new(Sine {
                p0,
                amplitude: Vector3::from(c.amplitude),
                frequency: Vector3::from(c.frequency),
                phase: Vector3::from(c.phase),
                stop_time: c.stop_time,
            }),
            Self::Step(c) => Box::new(Step { p0, offset: Vector3::from(c.offset), time: c.time }),
            Self::Constant(_) => Box::new(Constant { p0 }),
        })
    }
}

impl FixedRotationConfig {
    /// The configured rows as a matrix.
    pub fn matrix(&self) -> Matrix3<f64> {
        let r = &self.rotation;
        Matrix3::new(
            r[0][0], r[0][1], r[0][2], //
            r[1][0], r[1][1], r[1][2], //
            r[2][0], r[2][1], r[2][2],
        )
    }
}

impl OrientationReferenceConfig {
    /// The `type` name of this variant, as in the YAML.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::FixedRotation(_) => "fixed_rotation",
            Self::EulerSetpoint(_) => "euler_setpoint",
            Self::RollSine(_) => "roll_sine",
            Self::Hold(_) => "hold",
        }
    }

    /// Check every number: finite, frequencies ≥ 0, `rotation` a rotation
    /// matrix. [`Error::Config`] names the reference and the field.
    pub fn validate(&self) -> Result<()> {
        let kind = self.kind();
        match self {
            Self::FixedRotation(c) => {
                let flat: Vec<f64> = c.rotation.iter().flatten().copied().collect();
                check_finite(kind, "rotation", &flat)?;
                let R = c.matrix();
                let ortho = (R.transpose() * R - Matrix3::identity()).abs().max();
                let det = R.determinant();
                if ortho > ROTATION_TOL || (det - 1.0).abs() > ROTATION_TOL {
                    return Err(config_error(
                        kind,
                        "rotation",
                        c.rotation,
                        &format!("is not a rotation matrix given by rows (max |RᵀR − I| = {ortho:.3e}, det = {det:.6})"),
                    ));
                }
                Ok(())
            }
            Self::EulerSetpoint(c) => check_finite(kind, "rpy", &c.rpy),
            Self::RollSine(c) => {
                if let Some(rpy0) = &c.rpy0 {
                    check_finite(kind, "rpy0", rpy0)?;
                }
                check_finite(kind, "amplitude", &c.amplitude)?;
                check_frequency(kind, "angular_frequency", &c.angular_frequency)
            }
            Self::Hold(_) => Ok(()),
        }
    }

    /// Validate and build the reference given the initial orientation `R0`
    /// (`w_R_e` from forward kinematics at q0): `hold` keeps it, `roll_sine`
    /// oscillates about `rot2eul(R0)` unless `rpy0` is given.
    pub fn build(&self, R0: Matrix3<f64>) -> Result<Box<dyn OrientationReference>> {
        self.validate()?;
        check_initial("initial orientation R0", R0.as_slice())?;
        Ok(match self {
            Self::FixedRotation(c) => Box::new(FixedRotation { R: c.matrix() }),
            Self::EulerSetpoint(c) => Box::new(EulerSetpoint { rpy: Vector3::from(c.rpy) }),
            Self::RollSine(c) => Box::new(RollSine {
                rpy0: c.rpy0.map(Vector3::from).unwrap_or_else(|| rot2eul(&R0)),
                amplitude: Vector3::from(c.amplitude),
                angular_frequency: Vector3::from(c.angular_frequency),
            }),
            Self::Hold(_) => Box::new(FixedRotation { R: R0 }),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::orientation::eul2rot;
    use std::f64::consts::{FRAC_PI_2, PI};

    fn p0() -> Vector3<f64> {
        Vector3::new(0.576501, 0.19145, 0.363721)
    }

    fn R0() -> Matrix3<f64> {
        eul2rot(&Vector3::new(0.3, -0.4, 1.2))
    }

    fn position(yaml: &str) -> std::result::Result<PositionReferenceConfig, serde_yaml::Error> {
        serde_yaml::from_str(yaml)
    }

    fn orientation(yaml: &str) -> std::result::Result<OrientationReferenceConfig, serde_yaml::Error> {
        serde_yaml::from_str(yaml)
    }

    #[test]
    fn a_bare_type_gives_the_lab_numbers() {
        assert_eq!(
            position("type: sine").unwrap(),
            PositionReferenceConfig::Sine(SineConfig {
                amplitude: [0.1, 0.0, 0.0],
                frequency: [1.5, 0.0, 0.0],
                phase: [0.0; 3],
                stop_time: 4.0,
            })
        );
        assert_eq!(position("type: step").unwrap(), PositionReferenceConfig::Step(StepConfig { offset: [0.0, 0.0, 0.1], time: 2.0 }));
        assert_eq!(position("type: constant").unwrap(), PositionReferenceConfig::Constant(ConstantConfig {}));
        assert_eq!(
            orientation("type: fixed_rotation").unwrap(),
            OrientationReferenceConfig::FixedRotation(FixedRotationConfig {
                rotation: [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]]
            })
        );
        assert_eq!(
            orientation("type: euler_setpoint").unwrap(),
            OrientationReferenceConfig::EulerSetpoint(EulerSetpointConfig { rpy: [0.8, FRAC_PI_2, 0.0] })
        );
        assert_eq!(
            orientation("type: roll_sine").unwrap(),
            OrientationReferenceConfig::RollSine(RollSineConfig {
                rpy0: None,
                amplitude: [2.2 * PI, 0.0, 0.0],
                angular_frequency: [1.0, 0.0, 0.0],
            })
        );
        assert_eq!(orientation("type: hold").unwrap(), OrientationReferenceConfig::Hold(HoldConfig {}));
    }

    #[test]
    fn every_variant_round_trips_through_yaml() {
        let positions = [
            PositionReferenceConfig::Sine(SineConfig {
                amplitude: [0.1, -0.2, 0.3],
                frequency: [1.5, 0.5, 0.0],
                phase: [0.0, 1.0, -1.0],
                stop_time: f64::INFINITY,
            }),
            PositionReferenceConfig::default(),
            PositionReferenceConfig::Step(StepConfig { offset: [0.0, 0.05, 0.1], time: 1.5 }),
            PositionReferenceConfig::Constant(ConstantConfig {}),
        ];
        for c in positions {
            let text = serde_yaml::to_string(&c).unwrap();
            assert!(text.contains(&format!("type: {}", c.kind())), "{text}");
            assert_eq!(position(&text).unwrap(), c, "{text}");
        }
        let orientations = [
            OrientationReferenceConfig::default(),
            OrientationReferenceConfig::FixedRotation(FixedRotationConfig {
                rotation: [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
            }),
            OrientationReferenceConfig::EulerSetpoint(EulerSetpointConfig { rpy: [0.2, 0.4, 0.8] }),
            OrientationReferenceConfig::RollSine(RollSineConfig::default()),
            OrientationReferenceConfig::RollSine(RollSineConfig {
                rpy0: Some([0.1, 0.2, 0.3]),
                amplitude: [1.0, 0.0, 0.5],
                angular_frequency: [2.0, 0.0, 1.0],
            }),
            OrientationReferenceConfig::Hold(HoldConfig {}),
        ];
        for c in orientations {
            let text = serde_yaml::to_string(&c).unwrap();
            assert!(text.contains(&format!("type: {}", c.kind())), "{text}");
            assert_eq!(orientation(&text).unwrap(), c, "{text}");
        }
    }

    #[test]
    fn unknown_keys_and_types_are_rejected_by_name() {
        let cases: [(&str, &str); 5] = [
            ("type: sine\namplitud: [0.1, 0, 0]", "amplitud"),
            ("type: step\noffset: [0, 0, 0.1]\ntime: 2.0\nduration: 1.0", "duration"),
            ("type: constant\np0: [0, 0, 0]", "p0"),
            ("type: sinus", "sinus"),
            ("amplitude: [0.1, 0, 0]", "type"),
        ];
        for (yaml, key) in cases {
            let err = position(yaml).unwrap_err().to_string();
            assert!(err.contains(key), "error for {yaml:?} does not name `{key}`: {err}");
        }
        let cases: [(&str, &str); 4] = [
            ("type: roll_sine\nfrequency: [1, 0, 0]", "frequency"),
            ("type: fixed_rotation\nmatrix: [[1,0,0],[0,1,0],[0,0,1]]", "matrix"),
            ("type: hold\nrpy: [0, 0, 0]", "rpy"),
            ("type: euler_setpoint\nrpy: [0, 0, 0]\nyaw: 1", "yaw"),
        ];
        for (yaml, key) in cases {
            let err = orientation(yaml).unwrap_err().to_string();
            assert!(err.contains(key), "error for {yaml:?} does not name `{key}`: {err}");
        }
    }

    #[test]
    fn bad_numbers_are_rejected_naming_the_field() {
        let bad_positions = [
            (PositionReferenceConfig::Sine(SineConfig { frequency: [-1.0, 0.0, 0.0], ..Default::default() }), "frequency"),
            (PositionReferenceConfig::Sine(SineConfig { amplitude: [f64::NAN, 0.0, 0.0], ..Default::default() }), "amplitude"),
            (PositionReferenceConfig::Sine(SineConfig { phase: [0.0, f64::INFINITY, 0.0], ..Default::default() }), "phase"),
            (PositionReferenceConfig::Sine(SineConfig { stop_time: f64::NAN, ..Default::default() }), "stop_time"),
            (PositionReferenceConfig::Step(StepConfig { offset: [0.0, 0.0, f64::NEG_INFINITY], time: 2.0 }), "offset"),
            (PositionReferenceConfig::Step(StepConfig { offset: [0.0; 3], time: f64::NAN }), "time"),
        ];
        for (c, field) in bad_positions {
            let err = c.build(p0()).err().map(|e| e.to_string()).unwrap_or_default();
            assert!(err.contains(&format!("`{field}`")) && err.contains(c.kind()), "{c:?}: {err}");
            assert!(matches!(c.validate(), Err(Error::Config(_))));
        }
        let bad_orientations = [
            (
                OrientationReferenceConfig::RollSine(RollSineConfig { angular_frequency: [-0.5, 0.0, 0.0], ..Default::default() }),
                "angular_frequency",
            ),
            (OrientationReferenceConfig::RollSine(RollSineConfig { rpy0: Some([0.0, f64::NAN, 0.0]), ..Default::default() }), "rpy0"),
            (OrientationReferenceConfig::EulerSetpoint(EulerSetpointConfig { rpy: [f64::INFINITY, 0.0, 0.0] }), "rpy"),
            // not orthonormal
            (
                OrientationReferenceConfig::FixedRotation(FixedRotationConfig {
                    rotation: [[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 1.0]],
                }),
                "rotation",
            ),
            // a reflection (det −1)
            (
                OrientationReferenceConfig::FixedRotation(FixedRotationConfig {
                    rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]],
                }),
                "rotation",
            ),
        ];
        for (c, field) in bad_orientations {
            let err = c.build(R0()).err().map(|e| e.to_string()).unwrap_or_default();
            assert!(err.contains(&format!("`{field}`")) && err.contains(c.kind()), "{c:?}: {err}");
        }
        // a non-finite initial pose is refused, not propagated
        let nan_p0 = Vector3::new(f64::NAN, 0.0, 0.0);
        assert!(matches!(PositionReferenceConfig::default().build(nan_p0), Err(Error::NonFinite { .. })));
        let mut nan_R0 = R0();
        nan_R0[(1, 2)] = f64::NAN;
        assert!(matches!(OrientationReferenceConfig::default().build(nan_R0), Err(Error::NonFinite { .. })));
    }

    #[test]
    fn built_references_use_the_initial_pose() {
        let r = position("type: sine").unwrap().build(p0()).unwrap();
        assert!((r.sample(1.0 / 6.0).p - (p0() + Vector3::new(0.1, 0.0, 0.0))).norm() < 1e-15);
        let r = position("type: step").unwrap().build(p0()).unwrap();
        assert_eq!(r.sample(2.5).p, p0() + Vector3::new(0.0, 0.0, 0.1));
        let r = position("type: constant").unwrap().build(p0()).unwrap();
        assert_eq!(r.sample(3.0).p, p0());

        let r = orientation("type: hold").unwrap().build(R0()).unwrap();
        assert_eq!(r.sample(2.0).R, R0());
        let r = orientation("type: fixed_rotation").unwrap().build(R0()).unwrap();
        assert_eq!(r.sample(2.0).R, Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0)));
        let r = orientation("type: euler_setpoint\nrpy: [0.2, 0.4, 0.8]").unwrap().build(R0()).unwrap();
        assert_eq!(r.sample(0.0).R, eul2rot(&Vector3::new(0.2, 0.4, 0.8)));
        // roll_sine without rpy0 starts at R0 ...
        let r = orientation("type: roll_sine").unwrap().build(R0()).unwrap();
        let s = r.sample(0.0);
        assert!((s.R - R0()).norm() < 1e-14);
        assert!((s.rpy - Vector3::new(0.3, -0.4, 1.2)).norm() < 1e-14);
        // ... and with rpy0 about that
        let r = orientation("type: roll_sine\nrpy0: [0.0, 0.1, 0.2]").unwrap().build(R0()).unwrap();
        assert!((r.sample(0.0).rpy - Vector3::new(0.0, 0.1, 0.2)).norm() < 1e-15);
        // a rotation given by rows, not columns: Rz(+90°)
        let r = orientation("type: fixed_rotation\nrotation: [[0, -1, 0], [1, 0, 0], [0, 0, 1]]").unwrap().build(R0()).unwrap();
        assert!((r.sample(0.0).R * Vector3::x() - Vector3::y()).norm() < 1e-15);
    }
}
