//! Bad URDFs give a typed error naming the joint or link that is wrong.

use task_space_control::{Error, Model};

fn robot(body: &str) -> String {
    format!(r#"<?xml version="1.0"?><robot name="bad">{body}</robot>"#)
}

const LINK_A: &str = r#"<link name="a"/>"#;
fn inertial_link(name: &str, mass: f64, ixx: f64, iyy: f64, izz: f64, ixy: f64) -> String {
    format!(
        r#"<link name="{name}"><inertial><mass value="{mass}"/><origin xyz="0 0 0" rpy="0 0 0"/>
           <inertia ixx="{ixx}" iyy="{iyy}" izz="{izz}" ixy="{ixy}" ixz="0" iyz="0"/></inertial></link>"#
    )
}
fn joint(name: &str, kind: &str, parent: &str, child: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>
           <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
           <limit lower="-1" upper="1" effort="10" velocity="1"/></joint>"#
    )
}

fn err(text: &str) -> Error {
    match Model::from_urdf_str(text) {
        Ok(_) => panic!("expected an error for {text}"),
        Err(e) => e,
    }
}

#[test]
fn floating_and_planar_joints_are_refused_by_name() {
    for kind in ["floating", "planar"] {
        let e = err(&robot(&format!("{LINK_A}<link name=\"b\"/>{}", joint("j_free", kind, "a", "b"))));
        match &e {
            Error::UnsupportedJoint { joint, kind: k } => {
                assert_eq!(joint, "j_free");
                assert_eq!(k, kind);
            }
            other => panic!("wrong error {other:?}"),
        }
        assert!(e.to_string().contains("j_free") && e.to_string().contains(kind), "{e}");
    }
}

#[test]
fn missing_parent_link_is_named() {
    let e = err(&robot(&format!("{LINK_A}<link name=\"b\"/>{}", joint("j1", "revolute", "nowhere", "b"))));
    assert!(matches!(&e, Error::MissingParent { joint, link } if joint == "j1" && link == "nowhere"), "{e:?}");
    assert!(e.to_string().contains("nowhere"));
}

#[test]
fn missing_child_link_is_named() {
    let e = err(&robot(&format!("{LINK_A}{}", joint("j1", "revolute", "a", "ghost"))));
    assert!(matches!(&e, Error::MissingChild { joint, link } if joint == "j1" && link == "ghost"), "{e:?}");
}

#[test]
fn a_link_with_two_parents_is_a_loop() {
    let text = robot(&format!(
        "{LINK_A}<link name=\"b\"/><link name=\"c\"/>{}{}{}",
        joint("j1", "revolute", "a", "b"),
        joint("j2", "revolute", "b", "c"),
        joint("j3", "revolute", "a", "c")
    ));
    let e = err(&text);
    assert!(matches!(&e, Error::KinematicLoop { link, joint, other } if link == "c" && joint == "j3" && other == "j2"), "{e:?}");
}

#[test]
fn a_cycle_detached_from_the_root_is_a_loop() {
    let text = robot(&format!(
        "{LINK_A}<link name=\"b\"/><link name=\"c\"/>{}{}",
        joint("j1", "revolute", "b", "c"),
        joint("j2", "revolute", "c", "b")
    ));
    let e = err(&text);
    assert!(matches!(&e, Error::KinematicLoop { .. }), "{e:?}");
    let msg = e.to_string();
    assert!(msg.contains('b') || msg.contains('c'), "{msg}");
}

#[test]
fn two_roots_are_refused() {
    let e = err(&robot(&format!("{LINK_A}<link name=\"z\"/>")));
    assert!(matches!(&e, Error::Root { found } if found.len() == 2), "{e:?}");
}

#[test]
fn negative_mass_is_named() {
    let text = robot(&format!("{LINK_A}{}{}", inertial_link("heavy", -1.0, 0.1, 0.1, 0.1, 0.0), joint("j1", "revolute", "a", "heavy")));
    let e = err(&text);
    assert!(matches!(&e, Error::NegativeMass { link, mass } if link == "heavy" && *mass == -1.0), "{e:?}");
}

#[test]
fn inertia_that_is_not_positive_definite_is_named() {
    // Off-diagonal larger than the diagonal: indefinite.
    let text = robot(&format!("{LINK_A}{}{}", inertial_link("wobbly", 1.0, 0.1, 0.1, 0.1, 0.5), joint("j1", "revolute", "a", "wobbly")));
    let e = err(&text);
    assert!(matches!(&e, Error::InertiaNotPositiveDefinite { link, .. } if link == "wobbly"), "{e:?}");
    // A massive link with a zero tensor is not positive definite either.
    let text = robot(&format!("{LINK_A}{}{}", inertial_link("point", 1.0, 0.0, 0.0, 0.0, 0.0), joint("j1", "revolute", "a", "point")));
    assert!(matches!(err(&text), Error::InertiaNotPositiveDefinite { link, .. } if link == "point"));
}

#[test]
fn zero_axis_and_duplicate_names_are_refused() {
    let text = robot(&format!("{LINK_A}<link name=\"b\"/>{}", joint("j1", "revolute", "a", "b").replace("0 0 1", "0 0 0")));
    assert!(matches!(err(&text), Error::BadJoint { joint, .. } if joint == "j1"));
    let text = robot(&format!("{LINK_A}<link name=\"a\"/>"));
    assert!(matches!(err(&text), Error::DuplicateName { name } if name == "a"));
}

#[test]
fn unparsable_text_and_missing_file_are_errors() {
    assert!(matches!(err("<robot name=\"x\"><link"), Error::UrdfParse(_)));
    let e = Model::from_urdf_file("no/such/file.urdf").unwrap_err();
    assert!(matches!(&e, Error::Io { .. }));
    assert!(e.to_string().contains("no/such/file.urdf"));
}

#[test]
fn unknown_frame_is_named() {
    let text = robot(&format!("{LINK_A}<link name=\"b\"/>{}", joint("j1", "continuous", "a", "b")));
    let model = Model::from_urdf_str(&text).unwrap();
    assert_eq!(model.nv, 1);
    assert!(model.limits.upper[0].is_infinite(), "continuous joints have no position limit");
    let e = model.frame_id("hand").unwrap_err();
    assert!(matches!(&e, Error::UnknownFrame { name } if name == "hand"));
    assert_eq!(model.frame_id("b").unwrap(), model.frame_id("b").unwrap());
}

#[test]
fn wrong_input_lengths_and_nan_are_errors_not_panics() {
    let model = Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/ur5.urdf")).unwrap();
    let mut data = task_space_control::Data::new(&model);
    let e = task_space_control::algorithms::rnea(&model, &mut data, &[0.0; 5], &[0.0; 6], &[0.0; 6]).unwrap_err();
    assert!(matches!(e, Error::SizeMismatch { what: "q", got: 5, expected: 6 }), "{e:?}");
    let e = task_space_control::algorithms::aba(&model, &mut data, &[0.0; 6], &[f64::NAN; 6], &[0.0; 6]).unwrap_err();
    assert!(matches!(&e, Error::NonFinite { what } if what == "v"), "{e:?}");
}
