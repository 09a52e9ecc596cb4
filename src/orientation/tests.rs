//! Tests of `orientation`.

use super::*;
use std::f64::consts::{FRAC_PI_2, PI};

/// A small seeded generator (xorshift64*), so tests need no extra crate.
struct Rng(u64);
impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let u = (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
    fn vec(&mut self, lo: f64, hi: f64) -> Vector3<f64> {
        Vector3::new(self.uniform(lo, hi), self.uniform(lo, hi), self.uniform(lo, hi))
    }
    fn unit(&mut self) -> Vector3<f64> {
        loop {
            let v = self.vec(-1.0, 1.0);
            let n = v.norm();
            if n > 0.1 && n <= 1.0 {
                return v / n;
            }
        }
    }
    fn rotation(&mut self) -> Matrix3<f64> {
        let axis = self.unit();
        let angle = self.uniform(0.0, PI);
        exp_so3(&(axis * angle))
    }
}

fn max_abs(m: &Matrix3<f64>) -> f64 {
    m.iter().fold(0.0, |a, x| a.max(x.abs()))
}

fn axes() -> Vec<Vector3<f64>> {
    vec![
        Vector3::x(),
        Vector3::y(),
        Vector3::z(),
        -Vector3::y(),
        Vector3::new(1.0, 1.0, 1.0).normalize(),
        Vector3::new(1.0, -2.0, 0.5).normalize(),
        Vector3::new(-0.3, 0.2, -0.9).normalize(),
    ]
}

#[test]
fn skew_is_the_cross_product_and_unskew_inverts_it() {
    let mut rng = Rng(1);
    for _ in 0..20 {
        let (a, b) = (rng.vec(-2.0, 2.0), rng.vec(-2.0, 2.0));
        assert!((skew(&a) * b - a.cross(&b)).norm() < 1e-14);
        assert!((unskew(&skew(&a)) - a).norm() < 1e-15);
        assert!(max_abs(&(skew(&a) + skew(&a).transpose())) == 0.0);
    }
}

#[test]
fn exp_so3_matches_nalgebra_rotation() {
    let mut rng = Rng(2);
    for _ in 0..20 {
        let w = rng.vec(-2.0, 2.0);
        let R = nalgebra::Rotation3::new(w).into_inner();
        assert!(max_abs(&(exp_so3(&w) - R)) < 1e-14);
    }
    let tiny = Vector3::new(1e-9, -2e-9, 3e-9);
    let R = nalgebra::Rotation3::new(tiny).into_inner();
    assert!(max_abs(&(exp_so3(&tiny) - R)) < 1e-16);
}

#[test]
fn eul2rot_matches_the_product_of_elementary_rotations() {
    let rpy = Vector3::new(0.3, -0.7, 2.1);
    let Rx = nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), rpy[0]);
    let Ry = nalgebra::Rotation3::from_axis_angle(&Vector3::y_axis(), rpy[1]);
    let Rz = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), rpy[2]);
    let expected = (Rz * Ry * Rx).into_inner();
    assert!(max_abs(&(eul2rot(&rpy) - expected)) < 1e-15);
}

#[test]
fn euler_round_trip_for_random_angles_away_from_gimbal_lock() {
    let mut rng = Rng(3);
    for _ in 0..1000 {
        let rpy = Vector3::new(rng.uniform(-PI + 1e-9, PI), rng.uniform(-FRAC_PI_2 + 1e-3, FRAC_PI_2 - 1e-3), rng.uniform(-PI + 1e-9, PI));
        let back = rot2eul(&eul2rot(&rpy));
        assert!((back - rpy).norm() < 1e-11, "rpy {rpy:?} back {back:?}");
    }
}

#[test]
fn rot2eul_jumps_across_pitch_half_pi_while_the_rotation_is_continuous() {
    let (roll, yaw) = (0.3, 0.5);
    let d = 1e-4;
    let before = eul2rot(&Vector3::new(roll, FRAC_PI_2 - d, yaw));
    let after = eul2rot(&Vector3::new(roll, FRAC_PI_2 + d, yaw));
    // The rotation moves by about the pitch step 2d.
    assert!(max_abs(&(after - before)) < 2.1 * d);
    let e0 = rot2eul(&before);
    let e1 = rot2eul(&after);
    // Before the singularity the angles come back as they went in ...
    assert!((e0 - Vector3::new(roll, FRAC_PI_2 - d, yaw)).norm() < 1e-9);
    // ... after it pitch folds back below π/2 and roll, yaw jump by π.
    assert!((e1[1] - (FRAC_PI_2 - d)).abs() < 1e-9);
    assert!(((e1[0] - e0[0]).abs() - PI).abs() < 1e-9, "{e0:?} {e1:?}");
    assert!(((e1[2] - e0[2]).abs() - PI).abs() < 1e-9, "{e0:?} {e1:?}");
    // Both answers still describe their rotation.
    assert!(max_abs(&(eul2rot(&e1) - after)) < 1e-12);
    assert!(max_abs(&(eul2rot(&e0) - before)) < 1e-12);
    // The angle-axis distance between the two is continuous: ≈ 2d.
    let e = orientation_error(&before, &after);
    assert!((e.norm() - 2.0 * d).abs() < 1e-10);
}

#[test]
fn t_omega_maps_euler_rates_to_world_angular_velocity() {
    // skew⁻¹(Ṙ·Rᵀ) by central differences of R(rpy + t·rpẏ) = T_ω·rpẏ.
    let mut rng = Rng(4);
    let h = 1e-6;
    for _ in 0..100 {
        let rpy = Vector3::new(rng.uniform(-PI, PI), rng.uniform(-1.4, 1.4), rng.uniform(-PI, PI));
        let rate = rng.vec(-3.0, 3.0);
        let R = eul2rot(&rpy);
        let Rdot = (eul2rot(&(rpy + rate * h)) - eul2rot(&(rpy - rate * h))) / (2.0 * h);
        let omega_fd = unskew(&(Rdot * R.transpose()));
        let omega = t_omega(&rpy) * rate;
        assert!((omega_fd - omega).norm() < 1e-8, "{omega_fd:?} vs {omega:?}");
    }
}

#[test]
fn t_omega_dot_is_the_time_derivative_of_t_omega_along_a_path() {
    let a = Vector3::new(0.2, -0.4, 1.0);
    let b = Vector3::new(1.5, 0.9, -2.0);
    let w = Vector3::new(1.0, 2.0, 0.7);
    let rpy = |t: f64| a + b.component_mul(&(w * t).map(f64::sin));
    let rpy_dot = |t: f64| b.component_mul(&w).component_mul(&(w * t).map(f64::cos));
    let h = 1e-5;
    for k in 0..50 {
        let t = 0.1 * k as f64;
        let fd = (t_omega(&rpy(t + h)) - t_omega(&rpy(t - h))) / (2.0 * h);
        let an = t_omega_dot(&rpy(t), &rpy_dot(t));
        assert!(max_abs(&(fd - an)) < 1e-8, "t={t}: {fd} vs {an}");
    }
}

#[test]
fn angle_axis_of_the_identity_is_zero() {
    let I = Matrix3::identity();
    assert_eq!(angle_axis_acos(&I), Vector3::zeros());
    assert_eq!(angle_axis_atan2(&I), Vector3::zeros());
    assert_eq!(orientation_error(&I, &I), Vector3::zeros());
    // acos collapses an angle of 1e-9 onto 0 and returns zero.
    let R = exp_so3(&Vector3::new(1e-9, 0.0, 0.0));
    assert_eq!(angle_axis_acos(&R), Vector3::zeros());
}

#[test]
fn angle_axis_of_a_small_rotation_is_the_rotation_vector() {
    for axis in axes() {
        for &angle in &[1e-3, 1e-6, 1e-8, 1e-12] {
            let w = axis * angle;
            let R = exp_so3(&w);
            let e = angle_axis_atan2(&R);
            assert!((e - w).norm() < 1e-15 + 1e-12 * angle, "atan2 {angle}: {e:?} vs {w:?}");
        }
        // acos: good to 1e-13 at 1e-3, only to ~1e-10 at 1e-6.
        let w = axis * 1e-3;
        assert!((angle_axis_acos(&exp_so3(&w)) - w).norm() < 1e-12);
        let w = axis * 1e-6;
        let e = angle_axis_acos(&exp_so3(&w));
        assert!((e - w).norm() < 1e-9);
        assert!((e.normalize() - axis).norm() < 1e-9);
    }
}

#[test]
fn angle_axis_near_and_at_pi_recovers_angle_and_matrix() {
    for axis in axes() {
        for &angle in &[PI - 1e-6, PI - 1e-9, PI] {
            let R = exp_so3(&(axis * angle));
            for (name, e) in [("acos", angle_axis_acos(&R)), ("atan2", angle_axis_atan2(&R))] {
                assert!((e.norm() - angle).abs() < 2e-8, "{name} {angle}: |e| = {}", e.norm());
                assert!(max_abs(&(exp_so3(&e) - R)) < 1e-8, "{name} {angle}");
                // Off π the axis keeps its sign, at π either sign is right.
                let cos = e.normalize().dot(&axis);
                if angle < PI {
                    assert!(cos > 1.0 - 1e-12, "{name} {angle}: {e:?} vs {axis:?}");
                } else {
                    assert!(cos.abs() > 1.0 - 1e-12, "{name} {angle}: {e:?} vs {axis:?}");
                }
            }
            // atan2 is accurate to rounding near π.
            if angle < PI {
                let e = angle_axis_atan2(&R);
                assert!((e - axis * angle).norm() < 1e-12, "{angle}: {e:?}");
            }
        }
    }
}

#[test]
fn angle_axis_at_pi_picks_a_deterministic_sign() {
    // diag(1, −1, −1): π about x, the lab's 3.1 set-point.
    let R = Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0));
    let e = angle_axis_atan2(&R);
    assert!((e - Vector3::new(PI, 0.0, 0.0)).norm() < 1e-15);
    assert_eq!(angle_axis_acos(&R), e);
    // π about −y gives +y·π, the largest component positive.
    let R = Matrix3::from_diagonal(&Vector3::new(-1.0, 1.0, -1.0));
    assert!((angle_axis_atan2(&R) - Vector3::new(0.0, PI, 0.0)).norm() < 1e-15);
}

#[test]
fn acos_and_atan2_agree_away_from_zero_and_pi() {
    let mut rng = Rng(5);
    for _ in 0..1000 {
        let w = rng.unit() * rng.uniform(0.01, PI - 0.01);
        let R = exp_so3(&w);
        let a = angle_axis_acos(&R);
        let b = angle_axis_atan2(&R);
        assert!((a - b).norm() < 1e-10, "{a:?} vs {b:?}");
        assert!((b - w).norm() < 1e-12, "{b:?} vs {w:?}");
    }
}

#[test]
fn orientation_error_is_zero_for_equal_rotations() {
    let mut rng = Rng(6);
    for _ in 0..50 {
        let R = rng.rotation();
        assert!(orientation_error(&R, &R).norm() < 1e-15);
        assert!(orientation_error_acos(&R, &R).norm() < 1e-7);
    }
}

#[test]
fn orientation_error_recovers_a_world_frame_perturbation() {
    // w_R_d = exp(skew(w))·w_R_e  ⇒  e_o = w (world frame), |w| < π.
    let mut rng = Rng(7);
    for _ in 0..500 {
        let R = rng.rotation();
        let w = rng.unit() * rng.uniform(0.0, PI - 1e-6);
        let Rd = exp_so3(&w) * R;
        let e = orientation_error(&R, &Rd);
        assert!((e - w).norm() < 1e-11, "{e:?} vs {w:?}");
    }
}

#[test]
fn rot2quat_and_quat2rot_round_trip_through_every_shepperd_branch() {
    let mut cases: Vec<Matrix3<f64>> = vec![Matrix3::identity()];
    for axis in [Vector3::x(), Vector3::y(), Vector3::z()] {
        // angle near π about each axis: that diagonal element dominates
        cases.push(exp_so3(&(axis * 3.0)));
        cases.push(exp_so3(&(axis * PI)));
    }
    let mut rng = Rng(8);
    for _ in 0..200 {
        cases.push(rng.rotation());
    }
    for R in cases {
        let q = rot2quat(&R);
        assert!(q[0] >= 0.0);
        assert!((q.norm() - 1.0).abs() < 1e-15);
        assert!(max_abs(&(quat2rot(&q) - R)) < 1e-14);
        assert!(max_abs(&(quat2rot(&(-q)) - R)) < 1e-14);
        // w = cos(θ/2), vector = sin(θ/2)·r̂
        let e = angle_axis_atan2(&R);
        assert!((q[0] - (e.norm() / 2.0).cos()).abs() < 1e-14);
    }
}

#[test]
fn quat_mul_composes_rotations_and_conj_inverts() {
    let mut rng = Rng(9);
    for _ in 0..100 {
        let (A, B) = (rng.rotation(), rng.rotation());
        let (a, b) = (rot2quat(&A), rot2quat(&B));
        assert!(max_abs(&(quat2rot(&quat_mul(&a, &b)) - A * B)) < 1e-14);
        let one = quat_mul(&quat_conj(&a), &a);
        assert!((one - Quat::new(1.0, 0.0, 0.0, 0.0)).norm() < 1e-15);
    }
}

#[test]
fn quaternion_error_points_along_the_angle_axis_error_with_norm_sin_half_angle() {
    let mut rng = Rng(10);
    for _ in 0..500 {
        let Re = rng.rotation();
        let Rd = rng.rotation();
        let e = orientation_error(&Re, &Rd);
        let theta = e.norm();
        let qw = quaternion_error_world(&Re, &Rd);
        assert!((qw.norm() - (theta / 2.0).sin()).abs() < 1e-14);
        if theta > 1e-6 {
            assert!((qw.normalize() - e.normalize()).norm() < 1e-10, "{qw:?} vs {e:?}");
        }
        // local = w_R_eᵀ · world
        let ql = quaternion_error_local(&Re, &Rd);
        assert!((Re * ql - qw).norm() < 1e-15);
        let qs = quaternion_error_world_scaled(&Re, &Rd);
        assert!((qs - qw * 2.0).norm() < 1e-15);
    }
    // For small errors the scaled one equals the angle-axis error.
    let R = rng.rotation();
    let w = Vector3::new(1e-4, -2e-4, 0.5e-4);
    let Rd = exp_so3(&w) * R;
    assert!((quaternion_error_world_scaled(&R, &Rd) - w).norm() < 1e-12);
    assert_eq!(quaternion_error_world(&R, &R), Vector3::zeros());
}

#[test]
fn quaternion_error_takes_the_short_way_round() {
    // e at +170°, d at −170° about z: the raw product is −340°, i.e. w < 0;
    // the flip gives +20° about z, error sin(10°)·ẑ.
    let Re = exp_so3(&(Vector3::z() * 170f64.to_radians()));
    let Rd = exp_so3(&(Vector3::z() * (-170f64).to_radians()));
    let (qe, qd) = (rot2quat(&Re), rot2quat(&Rd));
    assert!(quat_mul(&quat_conj(&qe), &qd)[0] < 0.0);
    let e = quaternion_error_local(&Re, &Rd);
    assert!((e - Vector3::z() * 10f64.to_radians().sin()).norm() < 1e-15);
    // q and −q give the same error, for either argument.
    let mut rng = Rng(11);
    for _ in 0..100 {
        let a = rot2quat(&rng.rotation());
        let b = rot2quat(&rng.rotation());
        let e = quat_error(&a, &b);
        assert!((quat_error(&a, &(-b)) - e).norm() < 1e-15);
        assert!((quat_error(&(-a), &b) - e).norm() < 1e-15);
        assert!((quat_error(&(-a), &(-b)) - e).norm() < 1e-15);
    }
}

#[test]
fn unwrap_restores_a_wrapped_roll_of_amplitude_two_point_two_pi() {
    let mut unwrapper = Unwrapper::default();
    let mut max_err: f64 = 0.0;
    let mut wrapped_jumps = 0;
    let mut prev_wrapped = 0.0;
    for k in 0..10_000 {
        let t = k as f64 * 1e-3;
        let roll = 2.2 * PI * t.sin();
        let wrapped = roll.sin().atan2(roll.cos());
        if (wrapped - prev_wrapped).abs() > PI {
            wrapped_jumps += 1;
        }
        prev_wrapped = wrapped;
        let out = unwrapper.unwrap(&Vector3::new(wrapped, 0.0, -wrapped));
        max_err = max_err.max((out[0] - roll).abs()).max((out[2] + roll).abs());
        assert_eq!(out[1], 0.0);
    }
    assert!(wrapped_jumps >= 4, "the test signal must actually wrap");
    assert!(max_err < 1e-12, "max error {max_err}");
}

#[test]
fn unwrap_follows_the_lab_loop_and_never_hangs() {
    let mut u = Unwrapper::new(Vector3::new(10.0, 0.0, 0.0));
    let out = u.unwrap(&Vector3::new(10.0 - 2.0 * PI + 0.1, 3.5, -3.5));
    assert!((out - Vector3::new(10.1, 3.5 - 2.0 * PI, -3.5 + 2.0 * PI)).norm() < 1e-14);
    assert_eq!(u.previous(), out);
    // Non-finite values pass through and are not stored.
    let out = u.unwrap(&Vector3::new(f64::NAN, f64::INFINITY, 1e300));
    assert!(out[0].is_nan() && out[1] == f64::INFINITY);
    assert!(u.previous()[0] == 10.1 && u.previous()[1] == 3.5 - 2.0 * PI);
    assert!(u.previous()[2].is_finite());
    // A jump of many turns is reduced to the nearest branch.
    let mut u = Unwrapper::default();
    let out = u.unwrap(&Vector3::new(1000.0 * PI + 0.25, 0.0, 0.0));
    assert!((out[0] - 0.25).abs() < 1e-9);
}
