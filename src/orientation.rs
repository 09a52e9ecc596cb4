//! Orientation maths in one tested module: skew/vee, angle-axis (acos and
//! atan2), the lab's orientation error, quaternions with the hemisphere
//! flip, Euler ZYX angles both ways, T_ω and Ṫ_ω, and angle unwrapping.
//!
//! ## Conventions
//!
//! * Rotation matrices `a_R_b` map coordinates in frame *b* to frame *a*
//!   (`w_R_e`: end effector *e* in the world *w*; `w_R_d`: desired frame).
//! * A rotation vector (angle-axis) is `Δθ·r̂` with `Δθ ∈ [0, π]` and a unit
//!   axis `r̂`; [`exp_so3`] maps it back to a matrix (Rodrigues).
//! * Quaternions are [`Quat`] = `Vector4` ordered **[w, x, y, z]** (scalar
//!   first, as locosim), Hamilton product, unit norm, `w ≥ 0` where this
//!   module produces them. Beware that `nalgebra::Quaternion::new` also
//!   takes `w` first but *stores* it last; this module does not use it.
//! * Euler angles are vectors **[roll, pitch, yaw]** of the ZYX sequence:
//!   `R = Rz(yaw)·Ry(pitch)·Rx(roll)`. Their rates map to the world-frame
//!   angular velocity by `ω = T_ω(rpy)·rpẏ`.
//! * Indices in the docs are 0-based (`R21` is row 2, column 1) unless they
//!   quote the lab, whose equations are 1-based.
//!
//! No function here allocates or panics: a matrix that is not a rotation
//! gives a finite but meaningless answer, a NaN input gives NaN out.

use nalgebra::{Matrix3, Vector3, Vector4};

/// A unit quaternion stored as **[w, x, y, z]** (scalar part first).
pub type Quat = Vector4<f64>;

/// Below this |sin Δθ·r̂| the sign of the axis near Δθ = π is taken as the
/// canonical one (largest component positive) instead of from the skew part,
/// which is then only rounding noise.
const PI_AXIS_SIGN_TOL: f64 = 1e-12;

/// The skew-symmetric (cross-product) matrix of `v`: `skew(v)·u = v × u`
/// (the spatial algebra's, re-exported here beside its inverse [`unskew`]).
pub use crate::spatial::skew;

/// The vee map of the skew-symmetric part of `S`: `unskew(S) = vee((S − Sᵀ)/2)`.
///
/// `unskew(skew(v)) = v`, and for a rotation matrix of angle Δθ about r̂,
/// `unskew(R) = sin Δθ·r̂` (half the vector of lab eq. 16's numerator).
pub fn unskew(S: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(0.5 * (S[(2, 1)] - S[(1, 2)]), 0.5 * (S[(0, 2)] - S[(2, 0)]), 0.5 * (S[(1, 0)] - S[(0, 1)]))
}

/// The exponential map of so(3) (Rodrigues' formula): the rotation of angle
/// `|w|` about `w/|w|`. The inverse of [`angle_axis_atan2`] for `|w| < π`.
pub fn exp_so3(w: &Vector3<f64>) -> Matrix3<f64> {
    let theta2 = w.norm_squared();
    let W = skew(w);
    // sin θ/θ and (1 − cos θ)/θ², with their series near 0.
    let (a, b) = if theta2 < 1e-12 {
        (1.0 - theta2 / 6.0, 0.5 - theta2 / 24.0)
    } else {
        let theta = theta2.sqrt();
        (theta.sin() / theta, (1.0 - theta.cos()) / theta2)
    };
    Matrix3::identity() + W * a + W * W * b
}

/// Rotation vector `Δθ·r̂` of `R` given its angle `theta ∈ [0, π]`.
///
/// The axis comes from the skew part (lab eq. 16, normalised rather than
/// divided by 2 sin Δθ, so an inaccurate Δθ does not scale it) while
/// Δθ ≤ π/2. Beyond π/2 the skew part shrinks towards zero as Δθ → π, so
/// the axis is read from the symmetric part instead,
/// `(R + Rᵀ)/2 − cos Δθ·I = (1 − cos Δθ)·r̂ r̂ᵀ` (its largest-diagonal
/// column), and its sign taken from the skew part; when that is below
/// rounding level (Δθ = π, where r̂ and −r̂ give the same rotation) the sign
/// is chosen so that the largest-magnitude component of r̂ is positive.
fn rotation_vector(R: &Matrix3<f64>, theta: f64, cos_theta: f64) -> Vector3<f64> {
    let s = unskew(R); // sin Δθ · r̂
    if theta.is_nan() {
        return Vector3::repeat(f64::NAN);
    }
    if theta == 0.0 {
        return Vector3::zeros();
    }
    if cos_theta >= 0.0 {
        let n = s.norm();
        if n == 0.0 {
            return Vector3::zeros();
        }
        return s * (theta / n);
    }
    let B = (R + R.transpose()) * 0.5 - Matrix3::identity() * cos_theta;
    let i = if B[(0, 0)] >= B[(1, 1)] && B[(0, 0)] >= B[(2, 2)] {
        0
    } else if B[(1, 1)] >= B[(2, 2)] {
        1
    } else {
        2
    };
    let u: Vector3<f64> = B.column(i).into_owned();
    let n = u.norm();
    if n == 0.0 || !n.is_finite() {
        return Vector3::zeros();
    }
    let mut r = u / n;
    let d = r.dot(&s);
    if d.abs() > PI_AXIS_SIGN_TOL {
        if d < 0.0 {
            r = -r;
        }
    } else {
        let k = r.iamax();
        if r[k] < 0.0 {
            r = -r;
        }
    }
    r * theta
}

/// Angle-axis `Δθ·r̂` of a rotation matrix with Δθ from the **acos** of the
/// trace (lab eq. 15–16): `Δθ = acos(clamp((tr R − 1)/2, −1, 1)) ∈ [0, π]`.
///
/// Returns zero for Δθ = 0. Near π the axis is recovered from the
/// symmetric part (see the module docs); at exactly π either sign is a
/// valid answer and a deterministic one is returned. acos is ill-conditioned
/// at both ends: for Δθ ≈ 1e-6 the angle is only good to ~1e-10, and
/// angles within ~1e-8 of 0 or π collapse onto 0 or π. Prefer
/// [`angle_axis_atan2`]; this one is kept to reproduce the lab.
pub fn angle_axis_acos(R: &Matrix3<f64>) -> Vector3<f64> {
    let c = ((R.trace() - 1.0) * 0.5).clamp(-1.0, 1.0);
    rotation_vector(R, c.acos(), c)
}

/// Angle-axis `Δθ·r̂` of a rotation matrix with Δθ from **atan2** (lab
/// eq. 22): `Δθ = atan2(‖vee(R − Rᵀ)‖, tr R − 1) ∈ [0, π]`.
///
/// Accurate to rounding over the whole range, small angles included (the
/// result is then the rotation vector itself). Returns zero for the
/// identity. Near and at π the axis is handled as in [`angle_axis_acos`].
pub fn angle_axis_atan2(R: &Matrix3<f64>) -> Vector3<f64> {
    let s = unskew(R);
    let c = (R.trace() - 1.0) * 0.5;
    rotation_vector(R, s.norm().atan2(c), c)
}

/// The lab's orientation error in the **world frame** (eq. 13, 14, 17, 22):
/// `e_R_d = w_R_eᵀ·w_R_d`, `e_e_o = Δθ·r̂` of `e_R_d` (atan2 form), and
/// `e_o = w_R_e·e_e_o`.
///
/// Zero when `w_R_e = w_R_d`; if `w_R_d = exp(skew(w))·w_R_e` with `|w| < π`
/// it returns `w`. The proportional orientation term is `K_o·e_o`.
pub fn orientation_error(w_R_e: &Matrix3<f64>, w_R_d: &Matrix3<f64>) -> Vector3<f64> {
    let e_R_d = w_R_e.transpose() * w_R_d;
    w_R_e * angle_axis_atan2(&e_R_d)
}

/// As [`orientation_error`], with Δθ by acos (lab eq. 15) instead of atan2.
pub fn orientation_error_acos(w_R_e: &Matrix3<f64>, w_R_d: &Matrix3<f64>) -> Vector3<f64> {
    let e_R_d = w_R_e.transpose() * w_R_d;
    w_R_e * angle_axis_acos(&e_R_d)
}

/// The unit quaternion [w, x, y, z] of a rotation matrix by Shepperd's
/// method (the largest of 1 + tr R and 1 + 2R_ii − tr R chooses the
/// well-conditioned square root), normalised, with `w ≥ 0`.
pub fn rot2quat(R: &Matrix3<f64>) -> Quat {
    let t = R.trace();
    let (r00, r11, r22) = (R[(0, 0)], R[(1, 1)], R[(2, 2)]);
    let mut q = if t >= r00 && t >= r11 && t >= r22 {
        let w = 0.5 * (1.0 + t).max(0.0).sqrt();
        let f = 0.25 / w;
        Quat::new(w, (R[(2, 1)] - R[(1, 2)]) * f, (R[(0, 2)] - R[(2, 0)]) * f, (R[(1, 0)] - R[(0, 1)]) * f)
    } else if r00 >= r11 && r00 >= r22 {
        let x = 0.5 * (1.0 + r00 - r11 - r22).max(0.0).sqrt();
        let f = 0.25 / x;
        Quat::new((R[(2, 1)] - R[(1, 2)]) * f, x, (R[(0, 1)] + R[(1, 0)]) * f, (R[(0, 2)] + R[(2, 0)]) * f)
    } else if r11 >= r22 {
        let y = 0.5 * (1.0 - r00 + r11 - r22).max(0.0).sqrt();
        let f = 0.25 / y;
        Quat::new((R[(0, 2)] - R[(2, 0)]) * f, (R[(0, 1)] + R[(1, 0)]) * f, y, (R[(1, 2)] + R[(2, 1)]) * f)
    } else {
        let z = 0.5 * (1.0 - r00 - r11 + r22).max(0.0).sqrt();
        let f = 0.25 / z;
        Quat::new((R[(1, 0)] - R[(0, 1)]) * f, (R[(0, 2)] + R[(2, 0)]) * f, (R[(1, 2)] + R[(2, 1)]) * f, z)
    };
    let n = q.norm();
    if n > 0.0 && n.is_finite() {
        q /= n;
    }
    if q[0] < 0.0 {
        q = -q;
    }
    q
}

/// The rotation matrix of a quaternion [w, x, y, z]. The quaternion is
/// normalised first (`q` and `−q` give the same matrix); the zero
/// quaternion gives NaN entries.
pub fn quat2rot(q: &Quat) -> Matrix3<f64> {
    let s = 2.0 / q.norm_squared();
    let (w, x, y, z) = (q[0], q[1], q[2], q[3]);
    Matrix3::new(
        1.0 - s * (y * y + z * z),
        s * (x * y - w * z),
        s * (x * z + w * y),
        s * (x * y + w * z),
        1.0 - s * (x * x + z * z),
        s * (y * z - w * x),
        s * (x * z - w * y),
        s * (y * z + w * x),
        1.0 - s * (x * x + y * y),
    )
}

/// Hamilton product `a ⊗ b` of quaternions [w, x, y, z]:
/// `quat2rot(a ⊗ b) = quat2rot(a)·quat2rot(b)`.
pub fn quat_mul(a: &Quat, b: &Quat) -> Quat {
    let (aw, bw) = (a[0], b[0]);
    let av = Vector3::new(a[1], a[2], a[3]);
    let bv = Vector3::new(b[1], b[2], b[3]);
    let v = bv * aw + av * bw + av.cross(&bv);
    Quat::new(aw * bw - av.dot(&bv), v.x, v.y, v.z)
}

/// Conjugate [w, −x, −y, −z]; the inverse of a unit quaternion.
pub fn quat_conj(q: &Quat) -> Quat {
    Quat::new(q[0], -q[1], -q[2], -q[3])
}

/// Vector part of `q_e⁻¹ ⊗ q_d` after the hemisphere flip (negated if its
/// scalar part is negative, so the shorter of the two rotations is taken):
/// `sin(Δθ/2)·r̂`, expressed in the frame of `q_e`. `q` and `−q` give the
/// same answer for either argument.
pub fn quat_error(q_e: &Quat, q_d: &Quat) -> Vector3<f64> {
    let mut q = quat_mul(&quat_conj(q_e), q_d);
    if q[0] < 0.0 {
        q = -q;
    }
    Vector3::new(q[1], q[2], q[3])
}

/// Quaternion orientation error (lab 3.5, as locosim computes it) in the
/// **end-effector frame**: the vector part of `q_e⁻¹ ⊗ q_d` with the
/// hemisphere flip, which is **`sin(Δθ/2)·r̂`** where `Δθ·r̂` is the
/// angle-axis of `e_R_d = w_R_eᵀ·w_R_d` (Δθ ≤ π).
///
/// Its norm is at most 1, and for small errors it is about *half* the
/// angle-axis error: with the same `K_o` the loop is half as stiff. See
/// [`quaternion_error_world_scaled`] for `2·sin(Δθ/2)·r̂ ≈ Δθ·r̂`.
pub fn quaternion_error_local(w_R_e: &Matrix3<f64>, w_R_d: &Matrix3<f64>) -> Vector3<f64> {
    quat_error(&rot2quat(w_R_e), &rot2quat(w_R_d))
}

/// [`quaternion_error_local`] rotated into the **world frame**:
/// `w_R_e·sin(Δθ/2)·r̂`, parallel to [`orientation_error`]. This plain
/// (unscaled) vector part is the default, as in locosim's lab.
pub fn quaternion_error_world(w_R_e: &Matrix3<f64>, w_R_d: &Matrix3<f64>) -> Vector3<f64> {
    w_R_e * quaternion_error_local(w_R_e, w_R_d)
}

/// `2·`[`quaternion_error_world`] `= 2 sin(Δθ/2)·r̂` in the world frame:
/// equal to the angle-axis error to first order, so a controller tuned
/// with `K_o` on [`orientation_error`] behaves the same for small errors.
pub fn quaternion_error_world_scaled(w_R_e: &Matrix3<f64>, w_R_d: &Matrix3<f64>) -> Vector3<f64> {
    quaternion_error_world(w_R_e, w_R_d) * 2.0
}

/// Rotation matrix of ZYX Euler angles `rpy = [roll, pitch, yaw]`:
/// `R = Rz(yaw)·Ry(pitch)·Rx(roll)` (locosim's `eul2Rot`, lab 3.2).
pub fn eul2rot(rpy: &Vector3<f64>) -> Matrix3<f64> {
    let (sr, cr) = rpy[0].sin_cos();
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    Matrix3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

/// ZYX Euler angles `[roll, pitch, yaw]` of a rotation matrix (locosim's
/// `rot2eul`, lab 3.2): `roll = atan2(R21, R22)`,
/// `pitch = atan2(−R20, √(R21² + R22²))`, `yaw = atan2(R10, R00)`.
///
/// Roll and yaw are in (−π, π], pitch in [−π/2, π/2]. At pitch = ±π/2
/// (gimbal lock) roll and yaw are not defined separately and the answer
/// jumps by π in both when a path crosses it, although the rotation is
/// continuous.
pub fn rot2eul(R: &Matrix3<f64>) -> Vector3<f64> {
    let roll = R[(2, 1)].atan2(R[(2, 2)]);
    let pitch = (-R[(2, 0)]).atan2(R[(2, 1)].hypot(R[(2, 2)]));
    let yaw = R[(1, 0)].atan2(R[(0, 0)]);
    Vector3::new(roll, pitch, yaw)
}

/// The map from ZYX Euler rates to the **world-frame** angular velocity,
/// `ω = T_ω(rpy)·rpẏ` (lab 3.3):
/// `[[cp·cy, −sy, 0], [cp·sy, cy, 0], [−sp, 0, 1]]` (p = pitch, y = yaw).
/// Singular at cos(pitch) = 0.
pub fn t_omega(rpy: &Vector3<f64>) -> Matrix3<f64> {
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    #[rustfmt::skip]
    let T = Matrix3::new(
        cp * cy, -sy, 0.0,
        cp * sy,  cy, 0.0,
        -sp,     0.0, 1.0,
    );
    T
}

/// The time derivative of [`t_omega`] along `rpy(t)` with rates `rpy_dot`
/// (lab eq. 25, `ω̇ = T_ω·rpÿ + Ṫ_ω·rpẏ`):
/// `[[−sp·cy·ṗ − cp·sy·ẏ, −cy·ẏ, 0], [−sp·sy·ṗ + cp·cy·ẏ, −sy·ẏ, 0], [−cp·ṗ, 0, 0]]`.
pub fn t_omega_dot(rpy: &Vector3<f64>, rpy_dot: &Vector3<f64>) -> Matrix3<f64> {
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    let (pd, yd) = (rpy_dot[1], rpy_dot[2]);
    Matrix3::new(-sp * cy * pd - cp * sy * yd, -cy * yd, 0.0, -sp * sy * pd + cp * cy * yd, -sy * yd, 0.0, -cp * pd, 0.0, 0.0)
}

/// Angle unwrapping of Euler angles (lab 3.4): each component is moved by
/// multiples of 2π to within π of the previous output, so a signal that
/// [`rot2eul`] wraps into (−π, π] becomes continuous again.
///
/// `Default` starts from `rpy_old = 0`, as the lab's loop does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unwrapper {
    old: Vector3<f64>,
}

impl Default for Unwrapper {
    fn default() -> Self {
        Self::new(Vector3::zeros())
    }
}

impl Unwrapper {
    /// At most this many 2π steps per call and component in the lab's
    /// loops; a larger jump is first reduced in one step (see [`Self::unwrap`]).
    const MAX_STEPS: usize = 64;

    /// Start from a previous value `initial` (`rpy_old` of the lab).
    pub fn new(initial: Vector3<f64>) -> Self {
        Self { old: initial }
    }

    /// The last output (the lab's `rpy_old`).
    pub fn previous(&self) -> Vector3<f64> {
        self.old
    }

    /// Unwrap one sample, exactly the lab's loop per component:
    /// `while x < old − π: x += 2π; while x > old + π: x −= 2π; old = x`.
    ///
    /// Never hangs: a non-finite component is passed through and not
    /// stored; a jump larger than 32π is first reduced by the nearest
    /// multiple of 2π in one step, and each loop is capped.
    pub fn unwrap(&mut self, rpy: &Vector3<f64>) -> Vector3<f64> {
        let two_pi = 2.0 * std::f64::consts::PI;
        let pi = std::f64::consts::PI;
        let mut out = *rpy;
        for i in 0..3 {
            let old = self.old[i];
            let mut x = rpy[i];
            if !x.is_finite() {
                continue;
            }
            if !old.is_finite() {
                self.old[i] = x;
                continue;
            }
            if (x - old).abs() > 16.0 * two_pi {
                x += two_pi * ((old - x) / two_pi).round();
            }
            let mut n = 0;
            while x < old - pi && n < Self::MAX_STEPS {
                x += two_pi;
                n += 1;
            }
            let mut n = 0;
            while x > old + pi && n < Self::MAX_STEPS {
                x -= two_pi;
                n += 1;
            }
            self.old[i] = x;
            out[i] = x;
        }
        out
    }
}

#[cfg(test)]
mod tests {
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
            let rpy =
                Vector3::new(rng.uniform(-PI + 1e-9, PI), rng.uniform(-FRAC_PI_2 + 1e-3, FRAC_PI_2 - 1e-3), rng.uniform(-PI + 1e-9, PI));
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
}
