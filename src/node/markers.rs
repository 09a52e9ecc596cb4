//! The markers the nodes draw (`/ee_ref`, `/arrow`), as locosim draws them,
//! as plain data: the ROS side only turns them into visualization_msgs.

use nalgebra::{Matrix3, Vector3};

use crate::sim::Scene;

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
    /// A box centred at `points[0]`, turned by the unit quaternion `quat`
    /// (x, y, z, w); scale = its full extent along its own x, y, z.
    Cube {
        /// The orientation (x, y, z, w).
        quat: [f64; 4],
    },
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
        for (k, color) in colors.into_iter().enumerate() {
            let tip = p_des + R.column(k) * 0.1;
            out.push(MarkerSpec {
                id: 2 + k as i32,
                ns: "ee_des_axes",
                shape: MarkerShape::Arrow,
                points: [*p_des, tip],
                scale: [0.01, 0.02, 0.02],
                color,
            });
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
    Some(MarkerSpec {
        id: 0,
        ns: "force",
        shape: MarkerShape::Arrow,
        points: [*p, p + force / 100.0],
        scale: [0.02, 0.04, 0.02],
        color: [0.0, 1.0, 0.0, 1.0],
    })
}

/// `/scene`: the scene's boxes, grey, half transparent (ids in scene order).
pub fn scene_markers(scene: &Scene) -> Vec<MarkerSpec> {
    scene
        .boxes
        .iter()
        .zip(0..)
        .map(|(b, id)| {
            let q = b.rotation();
            MarkerSpec {
                id,
                ns: "scene",
                shape: MarkerShape::Cube { quat: [q.i, q.j, q.k, q.w] },
                points: [b.centre(), b.centre()],
                scale: b.size,
                color: [0.6, 0.6, 0.6, 0.6],
            }
        })
        .collect()
}

/// How many metres of arrow a newton of contact force draws: 1/200, so
/// that the 56 N of 2.4's press is a 28 cm arrow beside the arm.
pub const WRENCH_ARROW_SCALE: f64 = 1.0 / 200.0;

/// `/ee_wrench_arrow`: the contact force the sensor at the controlled frame
/// reads, an orange arrow from the frame's origin p to p + F/200. None when
/// F = 0 (no contact).
pub fn wrench_arrow(p: &Vector3<f64>, force: &Vector3<f64>) -> Option<MarkerSpec> {
    if force.norm() == 0.0 {
        return None;
    }
    Some(MarkerSpec {
        id: 0,
        ns: "ee_wrench",
        shape: MarkerShape::Arrow,
        points: [*p, p + force * WRENCH_ARROW_SCALE],
        scale: [0.015, 0.03, 0.02],
        color: [1.0, 0.5, 0.0, 1.0],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let w = wrench_arrow(&p, &Vector3::new(0.0, 0.0, 50.0)).unwrap();
        assert!((w.points[1] - Vector3::new(0.1, 0.2, 0.55)).norm() < 1e-12);
        assert!(wrench_arrow(&p, &Vector3::zeros()).is_none());
    }

    #[test]
    fn scene_boxes_are_cubes_where_the_scene_puts_them() {
        let scene: Scene = serde_yaml::from_str(
            "boxes: [{ name: table, pos: [0.5, 0.2, 0.3], size: [0.4, 0.3, 0.04] }, \
             { name: wall, pos: [1, 0, 0], rpy: [0, 0, 1.5707963267948966], size: [0.1, 1, 1] }]",
        )
        .unwrap();
        let m = scene_markers(&scene);
        assert_eq!(m.len(), 2);
        assert_eq!((m[0].id, m[0].points[0], m[0].scale), (0, Vector3::new(0.5, 0.2, 0.3), [0.4, 0.3, 0.04]));
        assert_eq!(m[0].shape, MarkerShape::Cube { quat: [0.0, 0.0, 0.0, 1.0] });
        let MarkerShape::Cube { quat } = m[1].shape else { panic!("{:?}", m[1].shape) };
        let h = std::f64::consts::FRAC_1_SQRT_2;
        assert!((quat[2] - h).abs() < 1e-15 && (quat[3] - h).abs() < 1e-15, "{quat:?}");
    }
}
