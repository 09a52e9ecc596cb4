//! The locosim interface without ROS types: matching joint states by name,
//! and the markers the nodes draw (`/ee_ref`, `/arrow`), as plain data. The
//! ROS nodes only convert these to and from messages.

use nalgebra::{Matrix3, Vector3};

use crate::error::{Error, Result};

/// Where each model joint sits in a message's name list.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct JointMap {
    names: Vec<String>,
    index: Vec<usize>,
}

impl JointMap {
    /// Matches `model_names` (coordinate order) in `msg_names`; an absent
    /// joint is an error naming it. Extra names in the message are ignored.
    pub fn new(model_names: &[String], msg_names: &[String]) -> Result<Self> {
        let index = model_names
            .iter()
            .map(|n| {
                msg_names
                    .iter()
                    .position(|m| m == n)
                    .ok_or_else(|| Error::InvalidInput(format!("joint state has no joint `{n}` (names: {msg_names:?})")))
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Self { names: msg_names.to_vec(), index })
    }

    /// Whether a message with `msg_names` can reuse this map.
    pub fn matches(&self, msg_names: &[String]) -> bool {
        self.names == msg_names
    }

    /// `dst[i] = src[index[i]]`: the message's values in model order. A
    /// message field shorter than the name list is an error naming it.
    pub fn gather(&self, what: &str, src: &[f64], dst: &mut [f64]) -> Result<()> {
        if src.len() != self.names.len() {
            return Err(Error::InvalidInput(format!("joint state `{what}` has {} entries for {} names", src.len(), self.names.len())));
        }
        for (d, &i) in dst.iter_mut().zip(&self.index) {
            let v = src[i];
            if !v.is_finite() {
                return Err(Error::NonFinite { what: format!("joint state `{what}` of `{}`", self.names[i]) });
            }
            *d = v;
        }
        Ok(())
    }
}

/// An RGBA colour.
pub type Rgba = [f32; 4];

/// What a marker looks like.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MarkerShape {
    /// A sphere of diameter `scale[0]` at `points[0]`.
    Sphere,
    /// An arrow from `points[0]` to `points[1]`; scale = (shaft diameter,
    /// head diameter, head length).
    Arrow,
}

/// One marker, in `frame`.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerSpec {
    /// Marker id within its namespace.
    pub id: i32,
    /// Namespace.
    pub ns: &'static str,
    /// Shape.
    pub shape: MarkerShape,
    /// Sphere centre, or arrow start and end (m).
    pub points: [Vector3<f64>; 2],
    /// Scale as in visualization_msgs/Marker.
    pub scale: [f64; 3],
    /// Colour.
    pub color: Rgba,
}

/// The frame markers are expressed in (locosim's `/vis` uses `world`).
pub const MARKER_FRAME: &str = "world";

/// `/ee_ref`: the actual end-effector position (red, id 0), the desired
/// one (blue, id 1), as locosim draws them (scale 0.1, alpha 0.5), and for
/// orientation tasks the desired frame's axes (x red, y green, z blue
/// arrows of 0.1 m from the desired position).
pub fn ee_markers(p: &Vector3<f64>, p_des: &Vector3<f64>, R_des: Option<&Matrix3<f64>>) -> Vec<MarkerSpec> {
    let mut out = vec![
        MarkerSpec { id: 0, ns: "ee", shape: MarkerShape::Sphere, points: [*p, *p], scale: [0.1; 3], color: [1.0, 0.0, 0.0, 0.5] },
        MarkerSpec { id: 1, ns: "ee", shape: MarkerShape::Sphere, points: [*p_des, *p_des], scale: [0.1; 3], color: [0.0, 0.0, 1.0, 0.5] },
    ];
    if let Some(R) = R_des {
        let colors: [Rgba; 3] = [[1.0, 0.0, 0.0, 1.0], [0.0, 1.0, 0.0, 1.0], [0.0, 0.0, 1.0, 1.0]];
        for k in 0..3 {
            let tip = p_des + R.column(k) * 0.1;
            out.push(MarkerSpec { id: 2 + k as i32, ns: "ee_des_axes", shape: MarkerShape::Arrow, points: [*p_des, tip], scale: [0.01, 0.02, 0.02], color: colors[k] });
        }
    }
    out
}

/// `/arrow`: the external force as locosim draws it, a green arrow from the
/// end effector to p + F/100 (scale 0.02, 0.04, 0.02). None when F = 0.
pub fn force_arrow(p: &Vector3<f64>, force: &Vector3<f64>) -> Option<MarkerSpec> {
    if force.norm() == 0.0 {
        return None;
    }
    Some(MarkerSpec { id: 0, ns: "force", shape: MarkerShape::Arrow, points: [*p, p + force / 100.0], scale: [0.02, 0.04, 0.02], color: [0.0, 1.0, 0.0, 1.0] })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn joint_states_in_another_order_are_matched_by_name() {
        let model = names(&["a", "b", "c"]);
        let msg = names(&["c", "extra", "a", "b"]);
        let map = JointMap::new(&model, &msg).unwrap();
        let mut q = [0.0; 3];
        map.gather("position", &[3.0, 9.0, 1.0, 2.0], &mut q).unwrap();
        assert_eq!(q, [1.0, 2.0, 3.0]);
        assert!(map.matches(&msg));
        assert!(map.gather("position", &[1.0, 2.0], &mut q).is_err());
        assert!(map.gather("velocity", &[f64::NAN, 0.0, 0.0, 0.0], &mut q).is_err());
        let e = JointMap::new(&model, &names(&["a", "b"])).unwrap_err();
        assert!(e.to_string().contains("`c`"), "{e}");
    }

    #[test]
    fn markers_follow_locosim() {
        let p = Vector3::new(0.1, 0.2, 0.3);
        let m = ee_markers(&p, &Vector3::zeros(), None);
        assert_eq!(m.len(), 2);
        assert_eq!((m[0].id, m[0].color), (0, [1.0, 0.0, 0.0, 0.5]));
        assert_eq!((m[1].id, m[1].color), (1, [0.0, 0.0, 1.0, 0.5]));
        assert_eq!(ee_markers(&p, &p, Some(&Matrix3::identity())).len(), 5);
        let a = force_arrow(&p, &Vector3::new(0.0, 0.0, 200.0)).unwrap();
        assert!((a.points[1] - Vector3::new(0.1, 0.2, 2.3)).norm() < 1e-12);
        assert!(force_arrow(&p, &Vector3::zeros()).is_none());
    }
}
