//! The seeded random states of the dynamics benchmarks, shared by
//! `benches/dynamics.rs` and `examples/op_counts.rs` (included by `#[path]`),
//! so that instruction counts and timings are taken on the same inputs.

/// `n` states of an arm with `nv` joints.
pub struct States {
    /// Positions, uniform in [−π, π].
    pub q: Vec<Vec<f64>>,
    /// Velocities, uniform in [−2, 2].
    pub v: Vec<Vec<f64>>,
    /// Accelerations, uniform in [−5, 5].
    pub a: Vec<Vec<f64>>,
    /// Torques, uniform in [−20, 20].
    pub tau: Vec<Vec<f64>>,
}

/// The states, from a splitmix64 sequence seeded with 42.
pub fn states(n: usize, nv: usize) -> States {
    let mut s: u64 = 42;
    let mut next = move |lo: f64, hi: f64| {
        s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = s;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        lo + (hi - lo) * ((z >> 11) as f64 / (1u64 << 53) as f64)
    };
    let mut gen = |lo: f64, hi: f64| -> Vec<Vec<f64>> { (0..n).map(|_| (0..nv).map(|_| next(lo, hi)).collect()).collect() };
    let pi = std::f64::consts::PI;
    States { q: gen(-pi, pi), v: gen(-2.0, 2.0), a: gen(-5.0, 5.0), tau: gen(-20.0, 20.0) }
}
