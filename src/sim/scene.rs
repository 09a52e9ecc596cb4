//! The world around the arm: boxes fixed in the world (a table, a wall)
//! that the arm's tool touches. A preset's `scene:` section; only the
//! MuJoCo engine has contact, so the lab engine refuses a scene by name.
//!
//! ```yaml
//! scene:
//!   tool_radius: 0.02            # the tool's collision sphere (m), at the controlled frame's origin
//!   boxes:
//!     - { name: table, pos: [0.58, 0.19, 0.29], rpy: [0, 0, 0], size: [0.4, 0.4, 0.04], friction: 0.5 }
//! ```
//!
//! `pos` is the box's centre (m, world), `rpy` its orientation (rad,
//! roll-pitch-yaw as in a URDF `<origin>`), `size` its full extent along
//! its own axes (m, as a URDF `<box size>`), `friction` the sliding
//! friction coefficient μ of the contact with the tool.

use nalgebra::{UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// The radius of the tool's collision sphere when the scene does not say (m).
pub const DEFAULT_TOOL_RADIUS: f64 = 0.02;

/// One box fixed in the world.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneBox {
    /// Its name (unique in the scene; the marker's and MuJoCo's geom's).
    pub name: String,
    /// Its centre, world (m).
    pub pos: [f64; 3],
    /// Its orientation, roll-pitch-yaw (rad); default none.
    #[serde(default)]
    pub rpy: [f64; 3],
    /// Its full extent along its own x, y, z (m), each > 0.
    pub size: [f64; 3],
    /// The sliding friction coefficient μ (≥ 0); default 0.5.
    #[serde(default = "half")]
    pub friction: f64,
}

fn half() -> f64 {
    0.5
}

fn tool_radius() -> f64 {
    DEFAULT_TOOL_RADIUS
}

/// The boxes of a preset's `scene:` and the tool that touches them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// The radius of the tool's collision sphere, centred on the controlled
    /// frame's origin (m, > 0); default [`DEFAULT_TOOL_RADIUS`].
    #[serde(default = "tool_radius")]
    pub tool_radius: f64,
    /// The boxes.
    #[serde(default)]
    pub boxes: Vec<SceneBox>,
}

impl Default for Scene {
    fn default() -> Self {
        Self { tool_radius: DEFAULT_TOOL_RADIUS, boxes: Vec::new() }
    }
}

impl SceneBox {
    /// The orientation as a unit quaternion (roll about x, then pitch about
    /// y, then yaw about z, fixed axes: a URDF `rpy`).
    pub fn rotation(&self) -> UnitQuaternion<f64> {
        UnitQuaternion::from_euler_angles(self.rpy[0], self.rpy[1], self.rpy[2])
    }

    /// The centre as a vector.
    pub fn centre(&self) -> Vector3<f64> {
        Vector3::from(self.pos)
    }
}

impl Scene {
    /// No boxes: nothing to touch (then the arm has no contact at all).
    pub fn is_empty(&self) -> bool {
        self.boxes.is_empty()
    }

    /// Checks the values, naming the box and the field that is wrong.
    pub fn validate(&self) -> Result<()> {
        if !(self.tool_radius.is_finite() && self.tool_radius > 0.0) {
            return Err(Error::Config(format!("`scene.tool_radius` = {} must be finite and > 0", self.tool_radius)));
        }
        for (i, b) in self.boxes.iter().enumerate() {
            let name = b.name.trim();
            if name.is_empty() {
                return Err(Error::Config(format!("`scene.boxes[{i}]` has no name")));
            }
            if b.name.contains('\0') {
                return Err(Error::Config(format!("`scene.boxes[{i}]`: the name {:?} holds a NUL character", b.name)));
            }
            if self.boxes[..i].iter().any(|o| o.name == b.name) {
                return Err(Error::Config(format!("`scene`: two boxes are named `{}`", b.name)));
            }
            let bad = |what: &str, v: &[f64; 3], why: &str| Error::Config(format!("`scene` box `{}`: `{what}` = {v:?} {why}", b.name));
            if b.pos.iter().any(|x| !x.is_finite()) {
                return Err(bad("pos", &b.pos, "must be finite"));
            }
            if b.rpy.iter().any(|x| !x.is_finite()) {
                return Err(bad("rpy", &b.rpy, "must be finite"));
            }
            if b.size.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
                return Err(bad("size", &b.size, "must be finite and > 0 (the box's full extent along x, y, z, m)"));
            }
            if !(b.friction.is_finite() && b.friction >= 0.0) {
                return Err(Error::Config(format!("`scene` box `{}`: `friction` = {} must be finite and ≥ 0", b.name, b.friction)));
            }
        }
        Ok(())
    }

    /// The box `name`, if there is one.
    pub fn get(&self, name: &str) -> Option<&SceneBox> {
        self.boxes.iter().find(|b| b.name == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> SceneBox {
        SceneBox { name: "table".into(), pos: [0.5, 0.2, 0.3], rpy: [0.0; 3], size: [0.4, 0.4, 0.04], friction: 0.5 }
    }

    #[test]
    fn a_bad_box_is_refused_naming_it_and_the_field() {
        let ok = Scene { boxes: vec![table()], ..Scene::default() };
        ok.validate().unwrap();
        let with = |f: &dyn Fn(&mut SceneBox)| {
            let mut s = ok.clone();
            f(&mut s.boxes[0]);
            s.validate().unwrap_err().to_string()
        };
        let e = with(&|b| b.size[1] = -0.1);
        assert!(e.contains("box `table`") && e.contains("`size`") && e.contains("> 0"), "{e}");
        let e = with(&|b| b.size[2] = f64::NAN);
        assert!(e.contains("`size`") && e.contains("finite"), "{e}");
        assert!(with(&|b| b.size[0] = f64::INFINITY).contains("`size`"));
        assert!(with(&|b| b.size[0] = 0.0).contains("`size`"));
        assert!(with(&|b| b.pos[0] = f64::NAN).contains("`pos`"));
        assert!(with(&|b| b.rpy[2] = f64::INFINITY).contains("`rpy`"));
        assert!(with(&|b| b.friction = -0.1).contains("`friction`"));
        assert!(with(&|b| b.name = " ".into()).contains("no name"));
        assert!(with(&|b| b.name = "a\0b".into()).contains("NUL"));
        let mut twice = ok.clone();
        twice.boxes.push(table());
        assert!(twice.validate().unwrap_err().to_string().contains("two boxes are named `table`"));
        let thin = Scene { tool_radius: 0.0, ..ok };
        assert!(thin.validate().unwrap_err().to_string().contains("tool_radius"));
    }

    #[test]
    fn yaml_reads_with_defaults_and_refuses_unknown_keys() {
        let s: Scene = serde_yaml::from_str("boxes: [{ name: t, pos: [1, 2, 3], size: [1, 1, 1] }]").unwrap();
        assert_eq!((s.tool_radius, s.boxes[0].friction, s.boxes[0].rpy), (DEFAULT_TOOL_RADIUS, 0.5, [0.0; 3]));
        let e = serde_yaml::from_str::<Scene>("boxes: [{ name: t, pos: [1, 2, 3], size: [1, 1, 1], colour: red }]").unwrap_err();
        assert!(e.to_string().contains("colour"), "{e}");
        // A quarter turn about z takes x to y.
        let b = SceneBox { rpy: [0.0, 0.0, std::f64::consts::FRAC_PI_2], ..table() };
        assert!((b.rotation() * Vector3::x() - Vector3::y()).norm() < 1e-15);
    }
}
