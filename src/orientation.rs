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
mod tests;
