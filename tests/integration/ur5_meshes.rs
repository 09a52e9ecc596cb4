//! urdf/ur5_meshes.urdf, the UR5 with ur_description's meshes that the
//! launch files load when example-robot-data is installed, is the same robot
//! as urdf/ur5.urdf (the model the nodes build from robot_description, so a
//! lockstep run stays equal to the offline one), and its visuals are the
//! meshes ur_description draws, where ur_description puts them.

mod common;
#[path = "common/robot_data.rs"]
mod robot_data;

use common::{repo_path, Rng};
use nalgebra::Matrix6xX;
use robot_data::robot_data;
use task_space_control::algorithms::{
    aba, compute_all_terms, frame_classical_acceleration, frame_jacobian, rnea, update_frame_placements, ReferenceFrame,
};
use task_space_control::{Data, Model};

fn primitives() -> Model {
    Model::from_urdf_file(repo_path("urdf/ur5.urdf")).expect("urdf/ur5.urdf")
}

fn meshes() -> Model {
    Model::from_urdf_file(repo_path("urdf/ur5_meshes.urdf")).expect("urdf/ur5_meshes.urdf")
}

#[test]
fn the_mesh_description_has_the_same_joints_placements_inertias_and_limits() {
    let (a, b) = (primitives(), meshes());
    assert_eq!(a.name, b.name);
    assert_eq!((a.nq, a.nv, a.njoints), (b.nq, b.nv, b.njoints));
    assert_eq!(a.nv, 6);
    assert_eq!(a.names, b.names);
    assert_eq!(a.parents, b.parents);
    assert_eq!(a.joints, b.joints, "joint kinds and axes");
    assert_eq!(a.jointPlacements, b.jointPlacements);
    assert_eq!(a.inertias, b.inertias);
    assert_eq!(a.limits, b.limits);
    assert_eq!(a.gravity, b.gravity);
    assert_eq!(a.supports, b.supports);
    // Every frame (links, fixed joints, ee_link, tool0) with the same parent and placement.
    assert_eq!(a.frames.len(), b.frames.len());
    for (fa, fb) in a.frames.iter().zip(&b.frames) {
        assert_eq!(fa, fb, "frame {}", fa.name);
    }
    assert!(a.frame_id("ee_link").is_ok() && a.frame_id("tool0").is_ok());
}

#[test]
fn the_mesh_description_gives_the_same_kinematics_and_dynamics_at_random_states() {
    let (a, b) = (primitives(), meshes());
    let (mut da, mut db) = (Data::new(&a), Data::new(&b));
    let n = a.nv;
    let ee = a.frame_id("ee_link").unwrap();
    let mut rng = Rng(10);
    let (mut ja, mut jb) = (Matrix6xX::zeros(n), Matrix6xX::zeros(n));
    for _ in 0..20 {
        let q = rng.vec(n, -3.0, 3.0);
        let v = rng.vec(n, -2.0, 2.0);
        let acc = rng.vec(n, -5.0, 5.0);
        let tau = rng.vec(n, -20.0, 20.0);
        compute_all_terms(&a, &mut da, &q, &v).unwrap();
        compute_all_terms(&b, &mut db, &q, &v).unwrap();
        update_frame_placements(&a, &mut da);
        update_frame_placements(&b, &mut db);
        // Same numbers from the same model: equal to the bit, not to a tolerance.
        assert_eq!(da.oMf, db.oMf, "frame placements at q = {q:?}");
        assert_eq!(da.M, db.M);
        assert_eq!(da.nle, db.nle);
        assert_eq!(da.g, db.g);
        frame_jacobian(&a, &da, ee, ReferenceFrame::LocalWorldAligned, &mut ja).unwrap();
        frame_jacobian(&b, &db, ee, ReferenceFrame::LocalWorldAligned, &mut jb).unwrap();
        assert_eq!(ja, jb);
        let (ca, cb) = (
            frame_classical_acceleration(&a, &da, ee, ReferenceFrame::LocalWorldAligned),
            frame_classical_acceleration(&b, &db, ee, ReferenceFrame::LocalWorldAligned),
        );
        assert_eq!(ca.to_vector(), cb.to_vector());
        rnea(&a, &mut da, &q, &v, &acc).unwrap();
        rnea(&b, &mut db, &q, &v, &acc).unwrap();
        assert_eq!(da.tau, db.tau);
        aba(&a, &mut da, &q, &v, &tau).unwrap();
        aba(&b, &mut db, &q, &v, &tau).unwrap();
        assert_eq!(da.ddq, db.ddq);
    }
}

const OURS: &str = "package://example_robot_descriptions/";

#[test]
fn the_visuals_are_ur_descriptions_meshes_placed_as_ur_description_places_them() {
    let Some(data) = robot_data() else {
        robot_data::missing("visuals against ur_description");
        return;
    };
    let theirs = urdf_rs::read_file(data.join("robots/ur_description/urdf/ur5_robot.urdf")).expect("ur_description's ur5_robot.urdf");
    let ours = urdf_rs::read_file(repo_path("urdf/ur5_meshes.urdf")).unwrap();
    let mut meshes = 0;
    for link in &theirs.links {
        let mine = ours.links.iter().find(|l| l.name == link.name);
        let their_visuals = &link.visual;
        let my_visuals = mine.map(|l| l.visual.as_slice()).unwrap_or_default();
        assert_eq!(my_visuals.len(), their_visuals.len(), "link {}: number of visuals", link.name);
        for (mv, tv) in my_visuals.iter().zip(their_visuals) {
            assert_eq!(*mv.origin.xyz, *tv.origin.xyz, "link {}: visual xyz", link.name);
            assert_eq!(*mv.origin.rpy, *tv.origin.rpy, "link {}: visual rpy", link.name);
            let (urdf_rs::Geometry::Mesh { filename: mf, scale: ms }, urdf_rs::Geometry::Mesh { filename: tf, scale: ts }) =
                (&mv.geometry, &tv.geometry)
            else {
                panic!("link {}: a mesh visual in both, got {:?} and {:?}", link.name, mv.geometry, tv.geometry);
            };
            assert_eq!(ms.as_ref().map(|s| s.0), ts.as_ref().map(|s| s.0), "link {}: mesh scale", link.name);
            // Theirs: package://example-robot-data/<path>, which ROS 1 does not
            // resolve; ours: the same <path> in the package example_robot_descriptions.
            let path = mf.strip_prefix(OURS).unwrap_or_else(|| panic!("link {}: `{mf}` is not under {OURS}", link.name));
            assert_eq!(tf.rsplit_once("example-robot-data/").map(|(_, p)| p), Some(path), "link {}", link.name);
            assert!(data.join(path).is_file(), "link {}: {} not installed", link.name, data.join(path).display());
            meshes += 1;
        }
    }
    assert_eq!(meshes, 7, "base, shoulder, upper arm, forearm and three wrists");
    // No visual of ours on a link ur_description has none for.
    for link in &ours.links {
        if !link.visual.is_empty() {
            assert!(
                theirs.links.iter().any(|l| l.name == link.name && !l.visual.is_empty()),
                "link {} has a visual ur_description lacks",
                link.name
            );
        }
    }
}

#[test]
fn the_package_xml_of_robot_data_names_the_package_the_description_uses() {
    let Some(data) = robot_data() else {
        robot_data::missing("package.xml of example-robot-data");
        return;
    };
    let xml = std::fs::read_to_string(data.join("package.xml")).unwrap();
    assert!(xml.contains("<name>example_robot_descriptions</name>"), "{xml}");
}
