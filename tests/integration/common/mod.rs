//! Shared helpers of the integration tests: fixture loading and
//! tolerance-aware comparisons.
#![allow(dead_code)]

use std::path::PathBuf;

use serde::Deserialize;

pub fn repo_path(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(rel)
}

#[derive(Debug, Deserialize)]
pub struct FrameFixture {
    pub position: Vec<f64>,
    pub rotation: Vec<Vec<f64>>,
    pub jacobian_lwa: Vec<Vec<f64>>,
    pub jacobian_local: Vec<Vec<f64>>,
    pub jdot_qdot_lwa: Vec<f64>,
    pub twist_lwa: Vec<f64>,
    pub acceleration_classical_lwa: Vec<f64>,
}

#[derive(Debug, Deserialize)]
pub struct Case {
    pub q: Vec<f64>,
    pub v: Vec<f64>,
    pub a: Vec<f64>,
    pub tau: Vec<f64>,
    pub frames: std::collections::BTreeMap<String, FrameFixture>,
    pub mass_matrix: Vec<Vec<f64>>,
    pub nle: Vec<f64>,
    pub gravity: Vec<f64>,
    pub rnea: Vec<f64>,
    pub aba: Vec<f64>,
}

#[derive(Debug, Deserialize)]
pub struct Fixture {
    pub pinocchio_version: String,
    pub urdf: String,
    pub gravity: Vec<f64>,
    pub joint_names: Vec<String>,
    pub frames: Vec<String>,
    pub cases: Vec<Case>,
    pub lab_q0: Option<Case>,
    pub lab_q0_current: Option<Case>,
    /// Joints Pinocchio's reduced model locked at 0 (the runner's `lock_joints`).
    #[serde(default)]
    pub locked_joints: Vec<String>,
    /// For a URDF read from example-robot-data: the package's version.
    #[serde(default)]
    pub example_robot_data_version: Option<String>,
}

pub fn load_fixture(name: &str) -> Fixture {
    let path = repo_path(&format!("tests/fixtures/{name}"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// |a − b| ≤ tol·max(1, |b|): absolute for small values, relative for large.
pub fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * b.abs().max(1.0)
}

#[track_caller]
pub fn assert_close_slice(what: &str, got: &[f64], want: &[f64], tol: f64) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(close(*g, *w, tol), "{what}[{k}]: got {g:.15e}, want {w:.15e} (diff {:.3e}, tol {tol:e})", g - w);
    }
}

/// Compares a row-major nested Vec with an nalgebra matrix.
#[track_caller]
pub fn assert_close_matrix<R: nalgebra::Dim, C: nalgebra::Dim, S: nalgebra::RawStorage<f64, R, C>>(
    what: &str,
    got: &nalgebra::Matrix<f64, R, C, S>,
    want: &[Vec<f64>],
    tol: f64,
) {
    assert_eq!(got.nrows(), want.len(), "{what}: rows");
    for (r, row) in want.iter().enumerate() {
        assert_eq!(got.ncols(), row.len(), "{what}: cols");
        for (c, w) in row.iter().enumerate() {
            let g = got[(r, c)];
            assert!(close(g, *w, tol), "{what}[{r},{c}]: got {g:.15e}, want {w:.15e} (diff {:.3e})", g - w);
        }
    }
}

/// A small deterministic generator (SplitMix64) for seeded random states.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let u = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
    pub fn vec(&mut self, n: usize, lo: f64, hi: f64) -> Vec<f64> {
        (0..n).map(|_| self.uniform(lo, hi)).collect()
    }
}
