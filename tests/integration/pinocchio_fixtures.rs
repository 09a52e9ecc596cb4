#![allow(non_snake_case)]
//! The dynamics core agrees with Pinocchio 4.1 (fixtures made by
//! `tests/fixtures/make_pinocchio_fixtures.py` from the repo's own URDFs)
//! to 1e-9, on seeded random states and q = 0, for the UR5, two other
//! robots (a 7-joint arm with unaligned axes, a tree with a prismatic joint)
//! and the Franka Panda of example-robot-data (9 joints, and 7 with its
//! fingers locked as Pinocchio's reduced model).

mod common;
#[path = "common/robot_data.rs"]
mod robot_data;

use common::*;
use nalgebra::Matrix6xX;
use task_space_control::algorithms::*;
use task_space_control::{Data, Model};

const TOL: f64 = 1e-9;

fn check_robot(fixture_name: &str) {
    let fx = load_fixture(fixture_name);
    assert_eq!(fx.pinocchio_version, "4.1.0");
    // A URDF of example-robot-data is read from the installed package (the
    // version the fixture was made from is checked), or the test skips.
    let urdf = match fx.urdf.strip_prefix("example-robot-data:") {
        Some(rel) => {
            let Some(dir) = robot_data::robot_data().filter(|d| d.join(rel).is_file()) else {
                robot_data::missing(fixture_name);
                return;
            };
            let version = fx.example_robot_data_version.as_deref().expect("version recorded");
            let installed = std::fs::read_to_string(dir.join("package.xml")).unwrap();
            assert!(
                installed.contains(&format!("<version>{version}</version>")),
                "fixture made from example-robot-data {version}, another is installed"
            );
            dir.join(rel)
        }
        None => repo_path(&fx.urdf),
    };
    let text = std::fs::read_to_string(&urdf).unwrap();
    let robot = urdf_rs::read_from_string(&text).expect("urdf");
    let model = Model::from_urdf_locked(&robot, &fx.locked_joints).expect("model");
    assert_eq!(model.joint_names(), fx.joint_names.as_slice(), "joint order");
    assert_close_slice("gravity", model.gravity.as_slice(), &fx.gravity, 0.0);
    let mut data = Data::new(&model);
    let mut J = Matrix6xX::zeros(model.nv);
    let mut cases: Vec<&Case> = fx.cases.iter().collect();
    cases.extend(fx.lab_q0.iter());
    cases.extend(fx.lab_q0_current.iter());
    assert!(cases.len() >= 31, "at least 30 random states and q = 0");
    for (k, c) in cases.iter().enumerate() {
        let tag = |what: &str| format!("{fixture_name} case {k} {what}");
        // Frames: placement, Jacobians, twist.
        forward_kinematics_vel(&model, &mut data, &c.q, &c.v).unwrap();
        for name in &fx.frames {
            let fid = model.frame_id(name).unwrap();
            let f = &c.frames[name];
            let oMf = frame_placement(&model, &mut data, fid);
            assert_close_slice(&tag(&format!("{name} position")), oMf.translation.as_slice(), &f.position, TOL);
            assert_close_matrix(&tag(&format!("{name} rotation")), &oMf.rotation, &f.rotation, TOL);
            frame_jacobian(&model, &data, fid, ReferenceFrame::LocalWorldAligned, &mut J).unwrap();
            assert_close_matrix(&tag(&format!("{name} J lwa")), &J, &f.jacobian_lwa, TOL);
            frame_jacobian(&model, &data, fid, ReferenceFrame::Local, &mut J).unwrap();
            assert_close_matrix(&tag(&format!("{name} J local")), &J, &f.jacobian_local, TOL);
            let tw = frame_velocity(&model, &data, fid, ReferenceFrame::LocalWorldAligned).to_vector();
            assert_close_slice(&tag(&format!("{name} twist")), tw.as_slice(), &f.twist_lwa, TOL);
            let jdqd = frame_jdot_qdot(&model, &mut data, &c.q, &c.v, fid, ReferenceFrame::LocalWorldAligned).unwrap();
            assert_close_slice(&tag(&format!("{name} jdot_qdot")), jdqd.as_slice(), &f.jdot_qdot_lwa, TOL);
        }
        forward_kinematics_acc(&model, &mut data, &c.q, &c.v, &c.a).unwrap();
        for name in &fx.frames {
            let fid = model.frame_id(name).unwrap();
            let acc = frame_classical_acceleration(&model, &data, fid, ReferenceFrame::LocalWorldAligned).to_vector();
            assert_close_slice(&tag(&format!("{name} classical acc")), acc.as_slice(), &c.frames[name].acceleration_classical_lwa, TOL);
        }
        // Dynamics.
        crba(&model, &mut data, &c.q).unwrap();
        assert_close_matrix(&tag("M"), &data.M, &c.mass_matrix, TOL);
        nonlinear_effects(&model, &mut data, &c.q, &c.v).unwrap();
        assert_close_slice(&tag("nle"), data.nle.as_slice(), &c.nle, TOL);
        generalized_gravity(&model, &mut data, &c.q).unwrap();
        assert_close_slice(&tag("g"), data.g.as_slice(), &c.gravity, TOL);
        rnea(&model, &mut data, &c.q, &c.v, &c.a).unwrap();
        assert_close_slice(&tag("rnea"), data.tau.as_slice(), &c.rnea, TOL);
        aba(&model, &mut data, &c.q, &c.v, &c.tau).unwrap();
        assert_close_slice(&tag("aba"), data.ddq.as_slice(), &c.aba, TOL);
        // The one-pass composite gives the same M, h, g, J, J̇q̇.
        compute_all_terms(&model, &mut data, &c.q, &c.v).unwrap();
        assert_close_matrix(&tag("all_terms M"), &data.M, &c.mass_matrix, TOL);
        assert_close_slice(&tag("all_terms nle"), data.nle.as_slice(), &c.nle, TOL);
        assert_close_slice(&tag("all_terms g"), data.g.as_slice(), &c.gravity, TOL);
        for name in &fx.frames {
            let fid = model.frame_id(name).unwrap();
            frame_jacobian(&model, &data, fid, ReferenceFrame::LocalWorldAligned, &mut J).unwrap();
            assert_close_matrix(&tag(&format!("all_terms {name} J")), &J, &c.frames[name].jacobian_lwa, TOL);
            let jd = frame_classical_acceleration(&model, &data, fid, ReferenceFrame::LocalWorldAligned).to_vector();
            assert_close_slice(&tag(&format!("all_terms {name} jdot_qdot")), jd.as_slice(), &c.frames[name].jdot_qdot_lwa, TOL);
        }
    }
}

#[test]
fn ur5_matches_pinocchio() {
    check_robot("ur5_pinocchio.json");
}

#[test]
fn arm7_matches_pinocchio() {
    check_robot("arm7_pinocchio.json");
}

#[test]
fn panda_matches_pinocchio() {
    check_robot("panda_pinocchio.json");
}

#[test]
fn panda_with_locked_fingers_matches_pinocchios_reduced_model() {
    check_robot("panda_locked_pinocchio.json");
}

#[test]
fn tree_with_prismatic_joint_matches_pinocchio() {
    check_robot("tree_prismatic_pinocchio.json");
}
