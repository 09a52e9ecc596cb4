//! A fast `sin_cos` for joint angles.
//!
//! `f64::sin_cos` goes through libm's general `sincos` (about 120
//! instructions a call on x86-64), which was a quarter of the forward
//! kinematics. Joint angles are moderate, so a short Cody–Waite reduction by
//! π/2 and two Taylor polynomials on [−π/4, π/4] give the same values to a
//! couple of ulps in a third of the work. Arguments beyond ±10⁶ rad (and
//! non-finite ones) fall back to `f64::sin_cos`.

/// π/2 = P1 + P2 + P3: P1 and P2 have 33 significant bits, so `k·P1` and
/// `k·P2` are exact for |k| < 2²⁰.
const P1: f64 = 1.570_796_326_734_125_6;
const P2: f64 = 6.077_100_506_303_966e-11;
const P3: f64 = 2.022_266_248_795_950_6e-21;
/// Adding and subtracting 1.5·2⁵² rounds a double to the nearest integer.
const ROUND: f64 = 6_755_399_441_055_744.0;

// Taylor coefficients ±1/n!.
const S3: f64 = -1.0 / 6.0;
const S5: f64 = 1.0 / 120.0;
const S7: f64 = -1.0 / 5040.0;
const S9: f64 = 1.0 / 362_880.0;
const S11: f64 = -1.0 / 39_916_800.0;
const S13: f64 = 1.0 / 6_227_020_800.0;
const S15: f64 = -1.0 / 1_307_674_368_000.0;
const C4: f64 = 1.0 / 24.0;
const C6: f64 = -1.0 / 720.0;
const C8: f64 = 1.0 / 40_320.0;
const C10: f64 = -1.0 / 3_628_800.0;
const C12: f64 = 1.0 / 479_001_600.0;
const C14: f64 = -1.0 / 87_178_291_200.0;
const C16: f64 = 1.0 / 20_922_789_888_000.0;

/// `(sin x, cos x)`. Truncation error of the polynomials on |r| ≤ π/4 is
/// below 7·10⁻¹⁷ (the first omitted terms, r¹⁷/17! and r¹⁸/18!).
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if !(x.abs() < 1.0e6) {
        return x.sin_cos();
    }
    let shifted = x * std::f64::consts::FRAC_2_PI + ROUND;
    // The quadrant k mod 4: the low bits of the rounded sum's mantissa
    // (its unit is 1 there), without a float-to-integer conversion.
    let k = shifted.to_bits();
    let kf = shifted - ROUND;
    let r = ((x - kf * P1) - kf * P2) - kf * P3;
    let z = r * r;
    // Both polynomials in z side by side (two lanes of one vector register).
    let step = |p: [f64; 2], a: f64, b: f64| [p[0] * z + a, p[1] * z + b];
    let mut p = [S15, C16];
    p = step(p, S13, C14);
    p = step(p, S11, C12);
    p = step(p, S9, C10);
    p = step(p, S7, C8);
    p = step(p, S5, C6);
    p = step(p, S3, C4);
    let s = r + r * z * p[0];
    let c = 1.0 - 0.5 * z + z * z * p[1];
    // Quadrant k: (s, c), (c, −s), (−s, −c), (−c, s). Without branches
    // (k is as random as the angle, so a jump on it mispredicts): swap for
    // odd k, then flip the sine's sign bit when bit 1 of k is set and the
    // cosine's when bit 1 of k + 1 is.
    let (a, b) = if k & 1 == 1 { (c, s) } else { (s, c) };
    let sa = (k & 2) << 62;
    let sb = (k.wrapping_add(1) & 2) << 62;
    (f64::from_bits(a.to_bits() ^ sa), f64::from_bits(b.to_bits() ^ sb))
}

#[cfg(test)]
mod tests {
    #[test]
    fn matches_libm() {
        let mut x = -40.0;
        while x < 40.0 {
            let (s, c) = super::sin_cos(x);
            let (s0, c0) = x.sin_cos();
            assert!((s - s0).abs() < 4e-16, "sin {x}: {s} vs {s0}");
            assert!((c - c0).abs() < 4e-16, "cos {x}: {c} vs {c0}");
            x += 0.000_37;
        }
        for x in [0.0, -0.0, 1e5, -123_456.7, 2e6, f64::MAX, f64::MIN_POSITIVE] {
            let (s, c) = super::sin_cos(x);
            let (s0, c0) = x.sin_cos();
            assert!((s - s0).abs() < 1e-12 && (c - c0).abs() < 1e-12, "{x}");
        }
    }
}
