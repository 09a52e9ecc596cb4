#![allow(non_snake_case)]
//! Second routes to every dynamics quantity, on seeded random states of the
//! UR5, a 7-joint arm with unaligned and negative axes, a branching tree
//! with a prismatic joint, a chain of quarter-turn placements, and the
//! Franka Panda of example-robot-data (when installed): CRBA against RNEA
//! columns, ABA against RNEA,
//! h and g against RNEA, Jacobians and J̇q̇ against finite differences of
//! forward kinematics, M symmetric positive definite.

mod common;
#[path = "common/robot_data.rs"]
mod robot_data;

use common::*;
use nalgebra::{DVector, Matrix3, Matrix6xX, Vector3};
use task_space_control::algorithms::*;
use task_space_control::spatial::Se3;
use task_space_control::{Data, Model};

const ROBOTS: [&str; 3] = ["urdf/ur5.urdf", "tests/urdf/arm7.urdf", "tests/urdf/tree_prismatic.urdf"];
const STATES: usize = 30;

/// A joint with three children (revolute on an unaligned axis, prismatic,
/// and a fixed massive link), listed out of name order in the file.
const THREE_CHILDREN: &str = r#"<?xml version="1.0"?>
<robot name="three_children">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="0.01 0.02 0.1" rpy="0.1 0 0"/><mass value="2.0"/>
    <inertia ixx="0.02" iyy="0.03" izz="0.015" ixy="0.001" ixz="0" iyz="0.002"/></inertial></link>
  <link name="l2"><inertial><origin xyz="0.1 0 0.05" rpy="0 0.2 0"/><mass value="1.0"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.005" ixy="0" ixz="0.001" iyz="0"/></inertial></link>
  <link name="l3"><inertial><origin xyz="0 0.05 0" rpy="0 0 0.3"/><mass value="0.7"/>
    <inertia ixx="0.004" iyy="0.006" izz="0.005" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="l4"><inertial><origin xyz="0 0 0.2" rpy="0 0 0"/><mass value="3.0"/>
    <inertia ixx="0.05" iyy="0.05" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="l5"><inertial><origin xyz="0.03 0 0.03" rpy="0 0 0"/><mass value="0.4"/>
    <inertia ixx="0.002" iyy="0.003" izz="0.002" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="a_root" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="50" velocity="2"/></joint>
  <joint name="d_rev" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.1 0 0.2" rpy="0.3 0 0.1"/><axis xyz="0.6 0 0.8"/><limit lower="-3" upper="3" effort="50" velocity="2"/></joint>
  <joint name="c_fix" type="fixed"><parent link="l1"/><child link="l4"/>
    <origin xyz="0 0.1 0" rpy="0 0.5 0"/></joint>
  <joint name="b_pri" type="prismatic"><parent link="l1"/><child link="l3"/>
    <origin xyz="0 -0.1 0.1" rpy="0 0 0.2"/><axis xyz="1 0 0"/><limit lower="-0.3" upper="0.3" effort="50" velocity="1"/></joint>
  <joint name="e_rev" type="revolute"><parent link="l3"/><child link="l5"/>
    <origin xyz="0.05 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="50" velocity="2"/></joint>
</robot>"#;

/// Quarter-turn placements (rpy ±π/2) about every axis other than the
/// joint's own, on joints about x, y and z, with zero, one-axis and
/// general translations, and two leaf prismatic joints (one with a general
/// placement rotation): CRBA's signed-permutation and leaf paths.
const QUARTER_TURNS: &str = r#"<?xml version="1.0"?>
<robot name="quarter_turns">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="0.01 -0.015 0.04" rpy="0.1 0.2 -0.1"/><mass value="0.8"/>
    <inertia ixx="0.012" iyy="0.013" izz="0.0095" ixy="0.001" ixz="-0.0005" iyz="0.0008"/></inertial></link>
  <link name="l2"><inertial><origin xyz="0.02 -0.010 0.05" rpy="0.2 0.2 -0.2"/><mass value="1.1"/>
    <inertia ixx="0.014" iyy="0.014" izz="0.0110" ixy="0.001" ixz="-0.0005" iyz="0.0008"/></inertial></link>
  <link name="l3"><inertial><origin xyz="0.03 -0.005 0.06" rpy="0.3 0.2 -0.3"/><mass value="1.4"/>
    <inertia ixx="0.016" iyy="0.015" izz="0.0125" ixy="0.001" ixz="-0.0005" iyz="0.0008"/></inertial></link>
  <link name="l4"><inertial><origin xyz="0.04 0.000 0.07" rpy="0.4 0.2 -0.4"/><mass value="1.7"/>
    <inertia ixx="0.018" iyy="0.016" izz="0.0140" ixy="0.001" ixz="-0.0005" iyz="0.0008"/></inertial></link>
  <link name="l5"><inertial><origin xyz="0.05 0.005 0.08" rpy="0.5 0.2 -0.5"/><mass value="2.0"/>
    <inertia ixx="0.020" iyy="0.017" izz="0.0155" ixy="0.001" ixz="-0.0005" iyz="0.0008"/></inertial></link>
  <link name="l6"><inertial><origin xyz="0.06 0.010 0.09" rpy="0.6 0.2 -0.6"/><mass value="2.3"/>
    <inertia ixx="0.022" iyy="0.018" izz="0.0170" ixy="0.001" ixz="-0.0005" iyz="0.0008"/></inertial></link>
  <link name="l7"><inertial><origin xyz="0.07 0.015 0.10" rpy="0.7 0.2 -0.7"/><mass value="2.6"/>
    <inertia ixx="0.024" iyy="0.019" izz="0.0185" ixy="0.001" ixz="-0.0005" iyz="0.0008"/></inertial></link>
  <link name="l8"><inertial><origin xyz="0.08 0.020 0.11" rpy="0.8 0.2 -0.8"/><mass value="2.9"/>
    <inertia ixx="0.026" iyy="0.020" izz="0.0200" ixy="0.001" ixz="-0.0005" iyz="0.0008"/></inertial></link>
  <link name="l9"><inertial><origin xyz="0.09 0.025 0.12" rpy="0.9 0.2 -0.9"/><mass value="3.2"/>
    <inertia ixx="0.028" iyy="0.021" izz="0.0215" ixy="0.001" ixz="-0.0005" iyz="0.0008"/></inertial></link>
  <joint name="a1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="50" velocity="2"/></joint>
  <joint name="a2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="50" velocity="2"/></joint>
  <joint name="a3" type="revolute"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.1 0 0" rpy="0 -1.5707963267948966 0"/><axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="50" velocity="2"/></joint>
  <joint name="a4" type="revolute"><parent link="l3"/><child link="l4"/>
    <origin xyz="0 0.1 0.2" rpy="0 0 1.5707963267948966"/><axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="50" velocity="2"/></joint>
  <joint name="a5" type="revolute"><parent link="l4"/><child link="l5"/>
    <origin xyz="0 0 0.1" rpy="1.5707963267948966 0 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="50" velocity="2"/></joint>
  <joint name="a6" type="revolute"><parent link="l5"/><child link="l6"/>
    <origin xyz="0 0.05 0" rpy="0 0 -1.5707963267948966"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="50" velocity="2"/></joint>
  <joint name="a7" type="revolute"><parent link="l6"/><child link="l7"/>
    <origin xyz="0.05 0 0" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="50" velocity="2"/></joint>
  <joint name="a8" type="prismatic"><parent link="l7"/><child link="l8"/>
    <origin xyz="0 0.02 0.1" rpy="0.3 0.2 0.1"/><axis xyz="0 1 0"/><limit lower="-0.1" upper="0.1" effort="50" velocity="1"/></joint>
  <joint name="a9" type="prismatic"><parent link="l7"/><child link="l9"/>
    <origin xyz="0 -0.02 0.1" rpy="0 0 -0.7853981633974483"/><axis xyz="1 0 0"/><limit lower="-0.1" upper="0.1" effort="50" velocity="1"/></joint>
</robot>"#;

fn robots() -> Vec<(String, Model)> {
    let mut out: Vec<(String, Model)> = ROBOTS.iter().map(|p| (p.to_string(), Model::from_urdf_file(repo_path(p)).expect(p))).collect();
    out.push(("three_children".into(), Model::from_urdf_str(THREE_CHILDREN).expect("three_children")));
    out.push(("quarter_turns".into(), Model::from_urdf_str(QUARTER_TURNS).expect("quarter_turns")));
    // The Franka Panda of example-robot-data (9 joints: 7 revolute, 2
    // prismatic fingers), when installed.
    if let Some(urdf) = robot_data::panda_urdf("the identities on the Panda") {
        out.push(("panda".into(), Model::from_urdf_file(urdf).expect("panda")));
    }
    out
}

#[test]
fn children_are_ordered_by_joint_name_as_pinocchio_does() {
    let model = Model::from_urdf_str(THREE_CHILDREN).unwrap();
    // Depth first, a link's child joints by name: b_pri (then its child
    // e_rev) before d_rev, whatever the file order.
    assert_eq!(model.joint_names(), ["a_root", "b_pri", "e_rev", "d_rev"]);
    assert_eq!(model.parents, vec![0, 0, 1, 2, 1]);
}

#[test]
fn compute_all_terms_mass_matrix_equals_crba_on_every_robot() {
    let mut rng = Rng(8);
    for (name, model) in robots() {
        let mut data = Data::new(&model);
        for _ in 0..STATES {
            let q = random_q(&model, &mut rng);
            let v = rng.vec(model.nv, -2.0, 2.0);
            crba(&model, &mut data, &q).unwrap();
            let M = data.M.clone();
            compute_all_terms(&model, &mut data, &q, &v).unwrap();
            assert!((&data.M - &M).abs().max() < 1e-12, "{name}: all_terms M vs crba");
        }
    }
}

fn random_q(model: &Model, rng: &mut Rng) -> Vec<f64> {
    (0..model.nv)
        .map(|k| {
            let (lo, hi) = (model.limits.lower[k], model.limits.upper[k]);
            if lo.is_finite() && hi.is_finite() && hi > lo {
                rng.uniform(lo.max(-3.1), hi.min(3.1))
            } else {
                rng.uniform(-3.1, 3.1)
            }
        })
        .collect()
}

/// Frames that are not the root: every link and joint frame the model has.
fn test_frames(model: &Model) -> Vec<usize> {
    (1..model.frames.len()).collect()
}

#[test]
fn crba_equals_mass_matrix_built_from_rnea_columns() {
    let mut rng = Rng(1);
    for (name, model) in robots() {
        let mut data = Data::new(&model);
        let n = model.nv;
        for _ in 0..STATES {
            let q = random_q(&model, &mut rng);
            let zero = vec![0.0; n];
            rnea(&model, &mut data, &q, &zero, &zero).unwrap();
            let g = data.tau.clone();
            crba(&model, &mut data, &q).unwrap();
            let M = data.M.clone();
            for k in 0..n {
                let mut e = vec![0.0; n];
                e[k] = 1.0;
                rnea(&model, &mut data, &q, &zero, &e).unwrap();
                for r in 0..n {
                    let col = data.tau[r] - g[r];
                    assert!((col - M[(r, k)]).abs() < 1e-10, "{name}: M[{r},{k}] crba {} rnea {}", M[(r, k)], col);
                }
            }
        }
    }
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    let mut rng = Rng(2);
    for (name, model) in robots() {
        let mut data = Data::new(&model);
        for _ in 0..STATES {
            let q = random_q(&model, &mut rng);
            crba(&model, &mut data, &q).unwrap();
            let asym = (&data.M - data.M.transpose()).abs().max();
            assert!(asym == 0.0, "{name}: M not symmetric ({asym})");
            let eig = data.M.clone().symmetric_eigen().eigenvalues;
            assert!(eig.min() > 0.0, "{name}: M not positive definite, eigenvalues {eig}");
        }
    }
}

#[test]
fn aba_inverts_rnea() {
    let mut rng = Rng(3);
    for (name, model) in robots() {
        let mut data = Data::new(&model);
        for _ in 0..STATES {
            let q = random_q(&model, &mut rng);
            let v = rng.vec(model.nv, -2.0, 2.0);
            let a = rng.vec(model.nv, -5.0, 5.0);
            rnea(&model, &mut data, &q, &v, &a).unwrap();
            let tau = data.tau.clone();
            aba(&model, &mut data, &q, &v, tau.as_slice()).unwrap();
            for (k, ak) in a.iter().enumerate() {
                assert!((data.ddq[k] - ak).abs() < 1e-8, "{name}: ddq[{k}] {} vs a {ak}", data.ddq[k]);
            }
            // And the other way: rnea(q, v, aba(q, v, τ)) = τ.
            let t = rng.vec(model.nv, -20.0, 20.0);
            aba(&model, &mut data, &q, &v, &t).unwrap();
            let ddq = data.ddq.clone();
            rnea(&model, &mut data, &q, &v, ddq.as_slice()).unwrap();
            for (k, tk) in t.iter().enumerate() {
                assert!((data.tau[k] - tk).abs() < 1e-8 * tk.abs().max(1.0), "{name}: tau[{k}]");
            }
        }
    }
}

#[test]
fn nle_and_gravity_are_rnea_at_zero_acceleration_and_velocity() {
    let mut rng = Rng(4);
    for (name, model) in robots() {
        let mut data = Data::new(&model);
        let zero = vec![0.0; model.nv];
        for _ in 0..STATES {
            let q = random_q(&model, &mut rng);
            let v = rng.vec(model.nv, -2.0, 2.0);
            rnea(&model, &mut data, &q, &v, &zero).unwrap();
            let h = data.tau.clone();
            rnea(&model, &mut data, &q, &zero, &zero).unwrap();
            let g = data.tau.clone();
            nonlinear_effects(&model, &mut data, &q, &v).unwrap();
            generalized_gravity(&model, &mut data, &q).unwrap();
            assert!((&data.nle - &h).abs().max() < 1e-12, "{name}: nle");
            assert!((&data.g - &g).abs().max() < 1e-12, "{name}: g");
            compute_all_terms(&model, &mut data, &q, &v).unwrap();
            assert!((&data.nle - &h).abs().max() < 1e-12, "{name}: all_terms nle");
            assert!((&data.g - &g).abs().max() < 1e-12, "{name}: all_terms g");
        }
    }
}

fn placement(model: &Model, data: &mut Data, q: &[f64], frame: usize) -> Se3 {
    forward_kinematics(model, data, q).unwrap();
    frame_placement(model, data, frame)
}

/// vee(R_plus · R_minusᵀ) / 2ε ≈ ω (world) for a central difference.
fn angular_fd(rp: &Matrix3<f64>, rm: &Matrix3<f64>, eps: f64) -> Vector3<f64> {
    let d = rp * rm.transpose();
    let w = Vector3::new(d[(2, 1)] - d[(1, 2)], d[(0, 2)] - d[(2, 0)], d[(1, 0)] - d[(0, 1)]) * 0.5;
    w / (2.0 * eps)
}

#[test]
fn frame_jacobians_match_finite_differences_of_forward_kinematics() {
    let mut rng = Rng(5);
    let eps = 1e-6;
    for (name, model) in robots() {
        let mut data = Data::new(&model);
        let mut J = Matrix6xX::zeros(model.nv);
        let mut Jl = Matrix6xX::zeros(model.nv);
        for _ in 0..10 {
            let q = random_q(&model, &mut rng);
            for fid in test_frames(&model) {
                let oMf = placement(&model, &mut data, &q, fid);
                frame_jacobian(&model, &data, fid, ReferenceFrame::LocalWorldAligned, &mut J).unwrap();
                frame_jacobian(&model, &data, fid, ReferenceFrame::Local, &mut Jl).unwrap();
                for k in 0..model.nv {
                    let mut qp = q.clone();
                    qp[k] += eps;
                    let mut qm = q.clone();
                    qm[k] -= eps;
                    let p = placement(&model, &mut data, &qp, fid);
                    let m = placement(&model, &mut data, &qm, fid);
                    let lin = (p.translation - m.translation) / (2.0 * eps);
                    let ang = angular_fd(&p.rotation, &m.rotation, eps);
                    for r in 0..3 {
                        assert!((J[(r, k)] - lin[r]).abs() < 1e-7, "{name} frame {fid} J lin [{r},{k}]");
                        assert!((J[(r + 3, k)] - ang[r]).abs() < 1e-7, "{name} frame {fid} J ang [{r},{k}]");
                    }
                    // Local = world-aligned rotated into the frame.
                    let ll = oMf.rotation.transpose() * lin;
                    let la = oMf.rotation.transpose() * ang;
                    for r in 0..3 {
                        assert!((Jl[(r, k)] - ll[r]).abs() < 1e-7, "{name} frame {fid} J local lin");
                        assert!((Jl[(r + 3, k)] - la[r]).abs() < 1e-7, "{name} frame {fid} J local ang");
                    }
                }
            }
        }
    }
}

#[test]
fn jdot_qdot_matches_finite_difference_of_jacobian_along_the_motion() {
    let mut rng = Rng(6);
    let eps = 1e-6;
    for (name, model) in robots() {
        let mut data = Data::new(&model);
        let mut Jp = Matrix6xX::zeros(model.nv);
        let mut Jm = Matrix6xX::zeros(model.nv);
        for _ in 0..10 {
            let q = random_q(&model, &mut rng);
            let v = rng.vec(model.nv, -2.0, 2.0);
            let vv = DVector::from_vec(v.clone());
            for fid in test_frames(&model) {
                let qp: Vec<f64> = q.iter().zip(&v).map(|(a, b)| a + eps * b).collect();
                let qm: Vec<f64> = q.iter().zip(&v).map(|(a, b)| a - eps * b).collect();
                compute_frame_jacobian(&model, &mut data, &qp, fid, ReferenceFrame::LocalWorldAligned, &mut Jp).unwrap();
                compute_frame_jacobian(&model, &mut data, &qm, fid, ReferenceFrame::LocalWorldAligned, &mut Jm).unwrap();
                let fd = (&Jp - &Jm) * &vv / (2.0 * eps);
                let jd = frame_jdot_qdot(&model, &mut data, &q, &v, fid, ReferenceFrame::LocalWorldAligned).unwrap();
                for r in 0..6 {
                    assert!((jd[r] - fd[r]).abs() < 1e-6, "{name} frame {fid} jdot_qdot[{r}]: {} vs fd {}", jd[r], fd[r]);
                }
                // The twist is J q̇.
                let tw = frame_velocity(&model, &data, fid, ReferenceFrame::LocalWorldAligned).to_vector();
                compute_frame_jacobian(&model, &mut data, &q, fid, ReferenceFrame::LocalWorldAligned, &mut Jp).unwrap();
                let jv = &Jp * &vv;
                for r in 0..6 {
                    assert!((tw[r] - jv[r]).abs() < 1e-12, "{name} frame {fid} twist[{r}]");
                }
            }
        }
    }
}

#[test]
fn world_jacobian_is_the_spatial_velocity_at_the_world_origin() {
    let mut rng = Rng(7);
    for (name, model) in robots() {
        let mut data = Data::new(&model);
        let mut J = Matrix6xX::zeros(model.nv);
        let q = random_q(&model, &mut rng);
        let v = rng.vec(model.nv, -2.0, 2.0);
        compute_joint_jacobians(&model, &mut data, &q).unwrap();
        let Jw = data.J.clone();
        forward_kinematics_vel(&model, &mut data, &q, &v).unwrap();
        let vv = DVector::from_vec(v.clone());
        for fid in test_frames(&model) {
            frame_jacobian(&model, &data, fid, ReferenceFrame::World, &mut J).unwrap();
            let tw = frame_velocity(&model, &data, fid, ReferenceFrame::World).to_vector();
            let jv = &J * &vv;
            for r in 0..6 {
                assert!((tw[r] - jv[r]).abs() < 1e-12, "{name} frame {fid} world twist");
            }
            // Columns of supporting joints equal the world joint Jacobian.
            let parent = model.frames[fid].parent;
            for &j in &model.supports[parent] {
                for r in 0..6 {
                    assert!((J[(r, j - 1)] - Jw[(r, j - 1)]).abs() < 1e-12, "{name} frame {fid} J world col {j}");
                }
            }
        }
    }
}

#[test]
fn gravity_is_a_model_parameter() {
    let model = Model::from_urdf_file(repo_path("urdf/ur5.urdf")).unwrap();
    assert_eq!(model.gravity, Vector3::new(0.0, 0.0, -9.81));
    let q = [0.0, -1.0, 1.0, 0.5, 0.0, 0.5];
    let mut data = Data::new(&model);
    generalized_gravity(&model, &mut data, &q).unwrap();
    let g1 = data.g.clone();
    let moon = model.clone().with_gravity(Vector3::new(0.0, 0.0, -1.62));
    let mut data2 = Data::new(&moon);
    generalized_gravity(&moon, &mut data2, &q).unwrap();
    for k in 0..6 {
        assert!((data2.g[k] - g1[k] * 1.62 / 9.81).abs() < 1e-12);
    }
    let free = model.with_gravity(Vector3::zeros());
    let mut data3 = Data::new(&free);
    generalized_gravity(&free, &mut data3, &q).unwrap();
    assert!(data3.g.abs().max() == 0.0);
}
