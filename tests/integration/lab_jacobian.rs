#![allow(non_snake_case)]
//! The lab text's own check (eq. 23): at q0 = (0, −1, 1, 0.5, 0, 0.5) the
//! ee_link Jacobian (world aligned) equals the printed matrix to 1e-4 and
//! has rank 5; and the locosim numbers for the pose and g(q0).

mod common;

use common::*;
use nalgebra::Matrix6xX;
use task_space_control::algorithms::*;
use task_space_control::{Data, Model};

const EQ23: [[f64; 6]; 6] = [
    [-0.19145, 0.27456, -0.08306, -0.08306, 0.07223, 0.0],
    [0.5765, 0.0, 0.0, 0.0, 0.0, 0.0],
    [0.0, -0.5765, -0.34687, 0.04538, -0.03946, 0.0],
    [0.0, 0.0, 0.0, 0.0, -0.47943, 0.0],
    [0.0, 1.0, 1.0, 1.0, 0.0, 1.0],
    [1.0, 0.0, 0.0, 0.0, -0.87758, 0.0],
];

#[test]
fn ee_jacobian_at_lab_q0_equals_eq23_and_has_rank_5() {
    let model = Model::from_urdf_file(repo_path("urdf/ur5.urdf")).unwrap();
    let mut data = Data::new(&model);
    let q0 = [0.0, -1.0, 1.0, 0.5, 0.0, 0.5];
    let ee = model.frame_id("ee_link").unwrap();
    let mut J = Matrix6xX::zeros(6);
    compute_frame_jacobian(&model, &mut data, &q0, ee, ReferenceFrame::LocalWorldAligned, &mut J).unwrap();
    for r in 0..6 {
        for c in 0..6 {
            // The lab prints 5 decimals: agree to the printed precision.
            assert!((J[(r, c)] - EQ23[r][c]).abs() < 1e-4 + 5e-6, "J[{r},{c}] = {} vs eq. 23 {}", J[(r, c)], EQ23[r][c]);
        }
    }
    let sv = J.clone().svd(false, false).singular_values;
    let rank = sv.iter().filter(|s| **s > 1e-6).count();
    assert_eq!(rank, 5, "singular values {sv}");
    let mut sorted: Vec<f64> = sv.iter().copied().collect();
    sorted.sort_by(|a, b| b.total_cmp(a));
    let want = [2.05191, 1.44898, 0.54632, 0.52811, 0.18016, 0.0];
    for (s, w) in sorted.iter().zip(want) {
        assert!((s - w).abs() < 1e-4, "singular value {s} vs {w}");
    }
}

#[test]
fn ee_pose_and_gravity_at_lab_q0_match_locosim() {
    let model = Model::from_urdf_file(repo_path("urdf/ur5.urdf")).unwrap();
    let mut data = Data::new(&model);
    let ee = model.frame_id("ee_link").unwrap();
    forward_kinematics(&model, &mut data, &[0.0; 6]).unwrap();
    let p = frame_placement(&model, &mut data, ee).translation;
    for (a, b) in p.iter().zip([0.81725, 0.19145, -0.005491]) {
        assert!((a - b).abs() < 1e-6, "ee_link at q = 0: {p}");
    }
    let q0 = [0.0, -1.0, 1.0, 0.5, 0.0, 0.5];
    forward_kinematics(&model, &mut data, &q0).unwrap();
    let p = frame_placement(&model, &mut data, ee).translation;
    for (a, b) in p.iter().zip([0.576501, 0.19145, 0.363721]) {
        assert!((a - b).abs() < 1e-6, "ee_link at q0: {p}");
    }
    generalized_gravity(&model, &mut data, &q0).unwrap();
    for (a, b) in data.g.iter().zip([0.0, -39.09629, -15.60018, 0.08364, 0.0, 0.0]) {
        assert!((a - b).abs() < 1e-5, "g(q0) = {}", data.g);
    }
    // tool0 shares ee_link's origin, with another orientation.
    let t0 = model.frame_id("tool0").unwrap();
    let pt = frame_placement(&model, &mut data, t0);
    let pe = frame_placement(&model, &mut data, ee);
    assert!((pt.translation - pe.translation).norm() < 1e-12);
    assert!((pt.rotation - pe.rotation).norm() > 0.5);
}

#[test]
#[allow(clippy::approx_constant)] // 3.14159265: the URDF's limit as written, not π
fn ur5_limits_come_from_the_urdf() {
    let model = Model::from_urdf_file(repo_path("urdf/ur5.urdf")).unwrap();
    assert_eq!(model.nv, 6);
    assert_eq!(
        model.joint_names(),
        ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"]
    );
    assert_eq!(model.limits.effort.as_slice(), &[150.0, 150.0, 150.0, 28.0, 28.0, 28.0]);
    assert_eq!(model.limits.velocity.as_slice(), &[3.15, 3.15, 3.15, 3.2, 3.2, 3.2]);
    assert!(model.limits.upper.iter().all(|u| (*u - 3.14159265).abs() < 1e-12));
    assert!(model.limits.lower.iter().all(|l| (*l + 3.14159265).abs() < 1e-12));
}
