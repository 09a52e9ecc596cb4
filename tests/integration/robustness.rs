#![allow(non_snake_case)]
//! A real arm's imperfections (the simulator's `payload`, `joint_damping`,
//! `joint_friction`, `armature`, `noise_q`, `noise_qd`, `seed`,
//! `delay_steps`), which the controller's model does not know: each claim
//! derived in its test's comment, then measured.
//!
//! `cargo test --release --test integration robustness::`

use nalgebra::{Complex, DMatrix, DVector, Matrix2, Matrix4, Vector3, Vector4};
use task_space_control::algorithms::{
    aba, aba_with_armature, compute_frame_jacobian, crba, frame_placement, generalized_gravity, nonlinear_effects, rnea, ReferenceFrame,
};
use task_space_control::experiment::log::LogBuffer;
use task_space_control::experiment::{Experiment, ExperimentConfig, RunOutcome};
use task_space_control::model::{load_model, Data};
use task_space_control::sim::imperfections::{payload_model, FRICTION_SMOOTHING_VELOCITY};
use task_space_control::sim::{SimConfig, SimState, Simulator};
use task_space_control::Model;

const G0: f64 = 9.81;
const DT: f64 = 1e-3;

fn model() -> Model {
    load_model(None).expect("built-in UR5")
}

fn config(name: &str, sets: &[&str]) -> ExperimentConfig {
    let mut cfg = ExperimentConfig::preset(name).unwrap();
    for s in sets {
        cfg.set(s).unwrap_or_else(|e| panic!("{name} {s}: {e}"));
    }
    cfg
}

struct Run {
    log: LogBuffer,
    outcome: RunOutcome,
}

fn run(name: &str, sets: &[&str]) -> Run {
    let mut exp = Experiment::new(model(), config(name, sets)).unwrap_or_else(|e| panic!("{name} {sets:?}: {e}"));
    let mut log = exp.new_log().unwrap();
    let outcome = exp.run(&mut log, |_, _| {});
    println!("{name} {sets:?}: {} steps, diverged {:?}", outcome.steps, outcome.diverged);
    Run { log, outcome }
}

impl Run {
    fn col(&self, name: &str) -> &[f64] {
        self.log.column(name).unwrap_or_else(|| panic!("no column {name}"))
    }
    /// The position error p_d − p on `axis` (x, y, z).
    fn err(&self, axis: &str) -> Vec<f64> {
        self.col(&format!("{axis}_des")).iter().zip(self.col(axis)).map(|(d, p)| d - p).collect()
    }
    /// Rows with t in [t0, t1).
    fn window(&self, t0: f64, t1: f64) -> std::ops::Range<usize> {
        let t = self.col("t");
        let a = t.iter().position(|&x| x >= t0 - 1e-9).unwrap_or(t.len());
        let b = t.iter().position(|&x| x >= t1 - 1e-9).unwrap_or(t.len());
        a..b
    }
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

// ------------------------------------------------------------- the payload

/// The simulator's model with a payload has the gravity torque of the
/// payload's weight at its centre of mass c (in the frame): g_arm(q) =
/// g(q) + m g₀ J_c(q)ᵀ ẑ, J_c = J_v − [R c]× J_ω the Jacobian of the point.
#[test]
fn a_payload_adds_its_weight_at_its_centre_of_mass_to_the_simulated_arm() {
    let model = model();
    let frame = model.frame_id("ee_link").unwrap();
    let (m, com) = (1.7, [0.02, -0.03, 0.05]);
    let arm = payload_model(&model, frame, m, com).unwrap();
    let mut d = Data::new(&model);
    let mut J = nalgebra::Matrix6xX::zeros(model.nv);
    for q in [[0.0, -1.0, 1.0, 0.5, 0.0, 0.5], [0.3, -1.4, 1.9, -0.7, 1.1, 2.0]] {
        generalized_gravity(&model, &mut d, &q).unwrap();
        let g = d.g.clone();
        generalized_gravity(&arm, &mut d, &q).unwrap();
        let g_arm = d.g.clone();
        compute_frame_jacobian(&model, &mut d, &q, frame, ReferenceFrame::LocalWorldAligned, &mut J).unwrap();
        let R = frame_placement(&model, &mut d, frame).rotation;
        let r = R * Vector3::from(com);
        let Jv = J.fixed_rows::<3>(0).into_owned();
        let Jw = J.fixed_rows::<3>(3).into_owned();
        let Jc = Jv - r.cross_matrix() * Jw;
        let expected = &g + Jc.transpose() * Vector3::new(0.0, 0.0, m * G0);
        assert!((&g_arm - &expected).amax() < 1e-12, "{g_arm} vs {expected}");
        assert!((&g_arm - &g).amax() > 1.0, "the payload weighs");
    }
    // The controller's model is untouched; no payload, the same model.
    let none = payload_model(&model, frame, 0.0, com).unwrap();
    generalized_gravity(&none, &mut d, &[0.0, -1.0, 1.0, 0.5, 0.0, 0.5]).unwrap();
    assert!((d.g[1] + 39.09629).abs() < 1e-4);
}

/// 1.6's law at rest: τ = Jᵀ(K e + Jᵀ# g) + N τ₀ with N = I − Jᵀ Jᵀ#, the
/// arm's gravity g + Jᵀ(0, 0, m g₀) (a payload m at the frame's origin,
/// which the law's g does not have). Multiplying the equilibrium
/// τ = g + Jᵀ(0, 0, m g₀) by Jᵀ# (Jᵀ# Jᵀ = I, Jᵀ# N = 0) leaves
/// K e = (0, 0, m g₀): the frame rests m g₀ / K_z below its reference,
/// whatever the posture, and on x and y where it should.
#[test]
fn under_a_payload_the_steady_error_of_pd_with_gravity_compensation_is_m_g_over_kz() {
    let base = run("1.6", &["duration=10"]);
    let kz = 1000.0;
    let end = base.window(9.5, 10.0);
    assert!(mean(&base.err("z")[end.clone()]).abs() < 1e-6, "no payload, no steady error");
    for (m, kz_set) in [(0.5, None), (1.0, None), (2.0, None), (1.0, Some(2000.0))] {
        let kz = kz_set.unwrap_or(kz);
        let mut sets = vec!["duration=10".to_string(), format!("payload={m}")];
        if let Some(k) = kz_set {
            sets.push(format!("kx=1000,1000,{k}"));
        }
        let sets: Vec<&str> = sets.iter().map(String::as_str).collect();
        let r = run("1.6", &sets);
        assert!(r.outcome.diverged.is_none());
        let ez = mean(&r.err("z")[end.clone()]);
        let (ex, ey) = (mean(&r.err("x")[end.clone()]), mean(&r.err("y")[end.clone()]));
        let predicted = m * G0 / kz;
        println!("payload {m} kg, Kz {kz}: steady ez {ez:.9} m, predicted {predicted:.9} m; ex {ex:.2e}, ey {ey:.2e}");
        // measured: m g₀/K_z to 1e-9 (4.905000, 9.810000, 19.620000 mm), ex, ey below 1e-13 m
        assert!((ez - predicted).abs() < 1e-6 * predicted.max(1e-3), "ez {ez} vs m g/Kz {predicted}");
        assert!(ex.abs() < 1e-6 && ey.abs() < 1e-6, "ex {ex}, ey {ey}");
        let imp = r.outcome.imperfections.as_ref().unwrap();
        assert_eq!(imp.payload, m, "metrics report the payload");
    }
}

// ------------------------------------------------------------- the delay

/// The characteristic polynomial of one axis of 2.1's loop with d steps of
/// measurement delay, derived here.
///
/// 2.1's law with the dynamically consistent Jᵀ# makes the frame's
/// acceleration exactly F = p̈_d + K(p_d − p) + D(ṗ_d − ṗ) when it sees the
/// state it acts on. Seeing the state d steps late, per axis of the
/// deviation x = p − p_d (the reference's own motion cancels), aₖ =
/// −K xₖ₋d − D vₖ₋d, to first order (the model terms evaluated at the late
/// state differ by ∂g/∂q · d·dt·q̇, three orders of magnitude below D).
/// The lab's step, vₖ₊₁ = vₖ + aₖ dt and xₖ₊₁ = xₖ + vₖ₊₁ dt + ½aₖ dt², is
/// xₖ₊₁ = xₖ + vₖ dt + 1.5 aₖ dt². With z-transforms, V = dt A/(z − 1),
/// X = dt² A (1.5z − 0.5)/(z − 1)², A = −z⁻ᵈ(K X + D V), so
///
///   P(z) = zᵈ(z − 1)² + D dt (z − 1) + K dt² (1.5z − 0.5),
///
/// coefficients highest power first.
fn loop_polynomial(k: f64, d_gain: f64, d: usize) -> Vec<f64> {
    let mut p = vec![0.0; d + 3];
    // zᵈ(z² − 2z + 1)
    p[0] = 1.0;
    p[1] = -2.0;
    p[2] = 1.0;
    let n = p.len() - 1;
    // D dt (z − 1) + K dt² (1.5 z − 0.5): powers 1 and 0.
    p[n - 1] += d_gain * DT + 1.5 * k * DT * DT;
    p[n] += -d_gain * DT - 0.5 * k * DT * DT;
    p
}

/// The largest |root| of a polynomial (companion matrix eigenvalues).
fn spectral_radius(p: &[f64]) -> f64 {
    let n = p.len() - 1;
    let mut c = DMatrix::zeros(n, n);
    for j in 0..n {
        c[(0, j)] = -p[j + 1] / p[0];
    }
    for i in 1..n {
        c[(i, i - 1)] = 1.0;
    }
    c.complex_eigenvalues().iter().map(|z: &Complex<f64>| z.norm()).fold(0.0, f64::max)
}

/// The damping at which a root of P crosses the unit circle, and the
/// crossing's angle θ (rad per step). On z = e^{iθ}, P = 0 reads
/// D dt = −zᵈ(z − 1) − K dt² (1.5z − 0.5)/(z − 1) =: f(θ); D is real where
/// Im f(θ) = 0. With K = 0, −zᵈ(z − 1) = 2 sin(θ/2) e^{i((d + ½)θ − π/2)}
/// is real at θ = π/(2d + 1): D_crit = 2 sin(π/(2(2d + 1)))/dt (the
/// classical bound of xₖ₊₁ = xₖ − a xₖ₋d). With K > 0 the root of Im f
/// near that θ, by bisection.
fn critical_damping(k: f64, d: usize) -> (f64, f64) {
    let f = |theta: f64| {
        let z = Complex::new(theta.cos(), theta.sin());
        let one = Complex::new(1.0, 0.0);
        -z.powu(d as u32) * (z - one) - (z * 1.5 - one * 0.5) * (k * DT * DT) / (z - one)
    };
    let theta0 = std::f64::consts::PI / (2 * d + 1) as f64;
    let (mut a, mut b) = (0.5 * theta0, 1.5 * theta0);
    assert!(f(a).im * f(b).im < 0.0, "no crossing bracketed");
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if f(a).im * f(m).im <= 0.0 {
            b = m;
        } else {
            a = m;
        }
    }
    let theta = 0.5 * (a + b);
    (f(theta).re / DT, theta)
}

#[test]
fn the_critical_damping_of_the_delayed_loop_is_where_its_roots_leave_the_unit_circle() {
    for d in 1..=6 {
        // K = 0: the closed form.
        let (d0, _) = critical_damping(0.0, d);
        let closed = 2.0 * (std::f64::consts::PI / (2.0 * (2 * d + 1) as f64)).sin() / DT;
        assert!((d0 - closed).abs() < 1e-9 * closed, "d = {d}: {d0} vs {closed}");
        // The lab's K: the roots are inside just below D_crit, outside above.
        let (dc, _) = critical_damping(1000.0, d);
        let below = spectral_radius(&loop_polynomial(1000.0, dc * 0.999, d));
        let above = spectral_radius(&loop_polynomial(1000.0, dc * 1.001, d));
        println!("d = {d}: D_crit {dc:.2} N·s/m (K = 0: {closed:.2}); radius {below:.6} below, {above:.6} above");
        assert!(below < 1.0 && above > 1.0, "d = {d}: {below} {above}");
    }
}

/// The growth rate (per second) of the error norm's envelope: ln 100
/// over the time it takes to go from `lo` to 100·`lo`.
fn growth_rate(r: &Run, lo: f64) -> Option<f64> {
    let t = r.col("t");
    let (ex, ey, ez) = (r.err("x"), r.err("y"), r.err("z"));
    let norm = |i: usize| (ex[i] * ex[i] + ey[i] * ey[i] + ez[i] * ez[i]).sqrt();
    let first = |level: f64| (0..t.len()).find(|&i| norm(i) > level);
    let (a, b) = (first(lo)?, first(100.0 * lo)?);
    Some(100.0f64.ln() / (t[b] - t[a]))
}

/// 2.1 (dynamically consistent Jᵀ#, so that the task loop is the
/// derivation's) holding its pose and stepped by 1 µm in z at t = 0.2 s,
/// with d steps of delay: at 0.9 D_crit it settles, at 1.1 D_crit it
/// diverges, its error growing at the rate the roots predict, ln ρ / dt
/// (measured from 10 µm to 1 mm, where the arm is still linear).
///
/// The postural task has a delayed loop of its own: on the wrist's last
/// joint, which does not move the frame's origin, Dq q̇ acts on
/// M₆₆ = 0.0171 kg·m², the loop vₖ₊₁ = vₖ − a vₖ₋d with a = Dq dt / M₆₆;
/// stable for a < 2 sin(π / (2(2d + 1))). The lab's Dq = 10 gives
/// a = 0.58: stable with d = 1 (bound 1), barely with d = 2 (bound 0.618,
/// less through the coupling with the other joints: a run there diverges
/// after 2.8 s), unstable with d = 3 (bound 0.445) whatever Dx; Dq = 5
/// (a = 0.29) holds with d = 2 and 3.
#[test]
fn a_measurement_delay_makes_inverse_dynamics_unstable_above_the_derived_damping() {
    use task_space_control::trajectory::{PositionReferenceConfig, StepConfig};
    let step = |sets: &[&str]| {
        let mut c = config("2.1", &[&["null_space=dynamically_consistent"], sets].concat());
        c.position = PositionReferenceConfig::Step(StepConfig { offset: [0.0, 0.0, 1e-6], time: 0.2 });
        let mut exp = Experiment::new(model(), c).unwrap();
        let mut log = exp.new_log().unwrap();
        let outcome = exp.run(&mut log, |_, _| {});
        Run { log, outcome }
    };
    let mut d_m = Data::new(&model());
    crba(&model(), &mut d_m, &[0.0, -1.0, 1.0, 0.5, 0.0, 0.5]).unwrap();
    let a_postural = |dq: f64| dq * DT / d_m.M[(5, 5)];
    let bound = |d: usize| 2.0 * (std::f64::consts::PI / (2.0 * (2 * d + 1) as f64)).sin();
    for (d, dq) in [(1, 10.0), (2, 5.0), (3, 5.0)] {
        assert!(a_postural(dq) < bound(d), "d = {d}: the postural loop is stable");
        let (dc, theta) = critical_damping(1000.0, d);
        let predicted = spectral_radius(&loop_polynomial(1000.0, 1.1 * dc, d)).ln() / DT;
        let (delay, dq) = (format!("delay_steps={d}"), format!("dq={dq}"));
        let (low, high) = (format!("dx={}", 0.9 * dc), format!("dx={}", 1.1 * dc));
        let stable = step(&[&delay, &dq, &low]);
        let unstable = step(&[&delay, &dq, &high]);
        let end = stable.window(4.5, 5.0);
        let settled = stable.err("z")[end].iter().map(|e| e.abs()).fold(0.0, f64::max);
        let rate = growth_rate(&unstable, 1e-5);
        println!(
            "d = {d}: D_crit {dc:.1} N·s/m, θ {theta:.4} rad/step ({:.1} Hz); 0.9 D_crit: {} steps, final |ez| {settled:.2e} m; \
             1.1 D_crit: {} steps, diverged {:?}, growth {rate:?} /s, predicted {predicted:.1} /s",
            theta / (2.0 * std::f64::consts::PI * DT),
            stable.outcome.steps,
            unstable.outcome.steps,
            unstable.outcome.diverged
        );
        assert!(stable.outcome.diverged.is_none() && stable.outcome.steps == 5000, "d = {d}: 0.9 D_crit diverged");
        // measured 3.0e-8 m (d = 1, the slowest), of the 1 µm step
        assert!(settled < 0.1e-6, "d = {d}: 0.9 D_crit does not settle: {settled}");
        assert!(unstable.outcome.diverged.is_some(), "d = {d}: 1.1 D_crit did not diverge");
        // measured 47.5, 23.1, 17.2 /s against 47.6, 27.6, 19.5 /s (d = 1, 2, 3)
        let rate = rate.expect("the error grows through 10 µm and 1 mm");
        assert!((rate / predicted - 1.0).abs() < 0.25, "d = {d}: growth {rate} /s, predicted {predicted} /s");
    }
    // d = 3 with the lab's Dq = 10: the wrist's postural loop diverges,
    // though the task's damping is below its own bound.
    assert!(a_postural(10.0) > bound(3));
    let (dc, _) = critical_damping(1000.0, 3);
    let r = step(&["delay_steps=3", &format!("dx={}", 0.9 * dc)]);
    assert!(r.outcome.diverged.is_some(), "d = 3, Dq = 10: the postural loop holds");
}

// ------------------------------------------------------------- the noise

/// The stationary variance of x under xₖ₊₁ = A xₖ + B nₖ, n of unit
/// variance: P = A P Aᵀ + B Bᵀ, solved as (I − A⊗A) vec P = vec(B Bᵀ).
fn stationary_variance(A: Matrix2<f64>, B: nalgebra::Vector2<f64>) -> f64 {
    let mut kron = Matrix4::zeros();
    for i in 0..2 {
        for j in 0..2 {
            for k in 0..2 {
                for l in 0..2 {
                    kron[(2 * i + k, 2 * j + l)] = A[(i, j)] * A[(k, l)];
                }
            }
        }
    }
    let bb = B * B.transpose();
    let rhs = Vector4::new(bb[(0, 0)], bb[(0, 1)], bb[(1, 0)], bb[(1, 1)]);
    let p = (Matrix4::identity() - kron).lu().solve(&rhs).unwrap();
    p[0]
}

/// Velocity noise δ (σ per joint, white) on 2.1's law (dynamically
/// consistent): the measured frame velocity is ṗ + J δ, so per axis the
/// loop of the delay's derivation (d = 0) gets the input −D nₖ,
/// nₖ = (J δₖ)ᵢ of variance σ² (J Jᵀ)ᵢᵢ; the model terms see the exact q
/// and are quadratic in δ, the postural task's share stays in the null
/// space. With s = (xₖ, vₖ), A = [[1 − 1.5K dt², dt − 1.5D dt²],
/// [−K dt, 1 − D dt]], B = −D [1.5 dt², dt], the deviation the noise
/// adds to the noise-free run has the stationary standard deviation
/// σ √((J Jᵀ)ᵢᵢ P₁₁). Measured over 60 s, after the first second.
#[test]
fn velocity_noise_raises_the_tracking_error_by_the_derived_amount() {
    let sigma = 0.01;
    let (k, dg) = (1000.0, 300.0);
    let A = Matrix2::new(1.0 - 1.5 * k * DT * DT, DT - 1.5 * dg * DT * DT, -k * DT, 1.0 - dg * DT);
    let B = nalgebra::Vector2::new(-1.5 * dg * DT * DT, -dg * DT);
    let p11 = stationary_variance(A, B);
    let sets = ["null_space=dynamically_consistent", "duration=60"];
    let clean = run("2.1", &sets);
    let noisy = run("2.1", &["null_space=dynamically_consistent", "duration=60", "noise_qd=0.01", "seed=11"]);
    assert!(noisy.outcome.diverged.is_none());
    // (J Jᵀ)ᵢᵢ along the run (the sine moves the arm by 0.1 m).
    let model = model();
    let frame = model.frame_id("ee_link").unwrap();
    let mut d = Data::new(&model);
    let mut J = nalgebra::Matrix6xX::zeros(6);
    let w = clean.window(1.0, 60.0);
    let mut jj = [0.0; 3];
    let qs: Vec<&[f64]> = (1..=6).map(|j| clean.col(&format!("q{j}"))).collect();
    for i in w.clone().step_by(50) {
        let q: Vec<f64> = qs.iter().map(|c| c[i]).collect();
        compute_frame_jacobian(&model, &mut d, &q, frame, ReferenceFrame::LocalWorldAligned, &mut J).unwrap();
        for (a, s) in jj.iter_mut().enumerate() {
            *s += J.row(a).norm_squared();
        }
    }
    let samples = w.clone().step_by(50).count() as f64;
    let (mut total_pred, mut total_meas) = (0.0, 0.0);
    for (a, axis) in ["x", "y", "z"].iter().enumerate() {
        let predicted = sigma * (jj[a] / samples * p11).sqrt();
        let (ec, en) = (clean.err(axis), noisy.err(axis));
        let dev: Vec<f64> = w.clone().map(|i| en[i] - ec[i]).collect();
        let measured = mean(&dev.iter().map(|x| x * x).collect::<Vec<_>>()).sqrt();
        let rms = |e: &[f64]| mean(&e[w.clone()].iter().map(|x| x * x).collect::<Vec<_>>()).sqrt();
        println!(
            "{axis}: noise adds {:.2} µm rms (predicted {:.2} µm); rms error {:.2} → {:.2} µm",
            measured * 1e6,
            predicted * 1e6,
            rms(&ec) * 1e6,
            rms(&en) * 1e6
        );
        total_pred += predicted * predicted;
        total_meas += measured * measured;
        // measured 42.6, 63.7, 81.5 µm against 43.8, 70.6, 82.1 µm (x, y, z)
        assert!((measured / predicted - 1.0).abs() < 0.25, "{axis}: {measured} vs {predicted}");
    }
    assert!((total_meas / total_pred).sqrt() - 1.0 < 0.15 && 1.0 - (total_meas / total_pred).sqrt() < 0.15);
}

// ------------------------------------------------- damping, friction, armature

/// ABA with the armature a inverts RNEA plus a·q̈, and M + diag(a) (CRBA)
/// maps its q̈ back to τ − h; an armature of zeros is ABA bit for bit.
#[test]
fn aba_with_armature_inverts_rnea_plus_armature_times_acceleration() {
    let model = model();
    let mut d = Data::new(&model);
    let armature = [0.4, 0.3, 0.2, 0.05, 0.02, 0.01];
    let mut seed = 12345u64;
    let mut rnd = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    for _ in 0..20 {
        let q: Vec<f64> = (0..6).map(|_| 3.0 * rnd()).collect();
        let v: Vec<f64> = (0..6).map(|_| 2.0 * rnd()).collect();
        let a: Vec<f64> = (0..6).map(|_| 5.0 * rnd()).collect();
        rnea(&model, &mut d, &q, &v, &a).unwrap();
        let tau: Vec<f64> = (0..6).map(|i| d.tau[i] + armature[i] * a[i]).collect();
        aba_with_armature(&model, &mut d, &q, &v, &tau, &armature).unwrap();
        let err = (0..6).map(|i| (d.ddq[i] - a[i]).abs()).fold(0.0, f64::max);
        assert!(err < 1e-9, "ABA(q, v, RNEA + armature·a) − a = {err}");
        crba(&model, &mut d, &q).unwrap();
        let mut M = d.M.clone();
        for i in 0..6 {
            for j in 0..i {
                M[(i, j)] = M[(j, i)];
            }
            M[(i, i)] += armature[i];
        }
        nonlinear_effects(&model, &mut d, &q, &v).unwrap();
        let h = d.nle.clone();
        aba_with_armature(&model, &mut d, &q, &v, &tau, &armature).unwrap();
        let back = &M * &d.ddq + &h;
        assert!((back - DVector::from_vec(tau.clone())).amax() < 1e-9);
        aba(&model, &mut d, &q, &v, &tau).unwrap();
        let plain = d.ddq.clone();
        aba_with_armature(&model, &mut d, &q, &v, &tau, &[0.0; 6]).unwrap();
        assert_eq!(plain, d.ddq, "zero armature is ABA");
    }
    assert!(aba_with_armature(&model, &mut d, &[0.0; 6], &[0.0; 6], &[0.0; 6], &[0.0, 0.0, -1.0, 0.0, 0.0, 0.0]).is_err());
}

/// Steps `sim` from rest at `q` for `steps` under τ = h(q, q̇) + τ_e
/// (the arm's own model: every force but τ_e and the joints' own
/// damping and friction cancelled); the final state.
fn drive(sim: &mut Simulator, model: &Model, q: &[f64], tau_e: &[f64], steps: usize) -> SimState {
    let mut d = Data::new(model);
    let mut state = SimState::at_rest(q);
    let mut tau = vec![0.0; model.nv];
    for _ in 0..steps {
        nonlinear_effects(model, &mut d, state.q.as_slice(), state.v.as_slice()).unwrap();
        for i in 0..model.nv {
            tau[i] = d.nle[i] + tau_e[i];
        }
        sim.step(model, &mut state, &tau).unwrap();
    }
    state
}

/// With every other force cancelled, M q̈ = τ_e − c(q̇)∘q̇: the joint
/// settles where its damping or friction balances τ_e. Viscous d: q̇ =
/// τ_e/d. Smoothed Coulomb f·tanh(q̇/ε) with τ_e < f: q̇ = ε atanh(τ_e/f), a
/// creep of 0.55 mrad/s for τ_e = f/2. The implicit step has these as
/// exact fixed points.
#[test]
fn a_joint_settles_where_its_damping_or_its_friction_balances_the_torque() {
    let model = model();
    let frame = model.frame_id("ee_link").unwrap();
    let q0 = [0.0, -1.0, 1.0, 0.5, 0.0, 0.5];
    let tau_e = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let cfg = SimConfig { joint_damping: task_space_control::sim::PerJoint::All(20.0), ..SimConfig::default() };
    let mut sim = Simulator::new(&model, frame, cfg).unwrap();
    let s = drive(&mut sim, &model, &q0, &tau_e, 3000);
    println!("damping 20: q̇₁ = {:.9} rad/s (τ/d = 0.05), the others {:.2e}", s.v[0], s.v.rows(1, 5).amax());
    assert!((s.v[0] - 0.05).abs() < 1e-9 && s.v.rows(1, 5).amax() < 1e-7);
    let cfg = SimConfig { joint_friction: task_space_control::sim::PerJoint::All(2.0), ..SimConfig::default() };
    let mut sim = Simulator::new(&model, frame, cfg).unwrap();
    let s = drive(&mut sim, &model, &q0, &tau_e, 3000);
    let creep = FRICTION_SMOOTHING_VELOCITY * 0.5f64.atanh();
    println!("friction 2: q̇₁ = {:.9} rad/s (ε atanh(1/2) = {creep:.9})", s.v[0]);
    assert!((s.v[0] / creep - 1.0).abs() < 1e-6 && s.v.rows(1, 5).amax() < 1e-7, "{}", s.v);
    // Above the friction the joint accelerates: (τ_e − f)/M₁₁ at the start.
    let s = drive(&mut sim, &model, &q0, &[3.0, 0.0, 0.0, 0.0, 0.0, 0.0], 100);
    assert!(s.v[0] > 0.01, "q̇₁ {}", s.v[0]);
}

/// Damping far beyond what an explicit step holds (d dt > 2 M_ii: the
/// UR5's M₆₆ is 0.0171 kg·m², an explicit bound of 34 N·m·s/rad, so
/// d = 1000 is 29 times it), and friction of 50 N·m: the implicit step
/// (M + dt C) Δq̇ = −dt C q̇ gives q̇ₖ₊₁ᵀ M (q̇ₖ₊₁ − q̇ₖ) = −dt q̇ₖ₊₁ᵀ C q̇ₖ₊₁ ≤ 0,
/// so the kinetic energy ½ q̇ᵀ M q̇ never grows: the arm slows down, where
/// an explicit step would blow up.
#[test]
fn heavy_damping_and_friction_slow_the_arm_where_an_explicit_step_would_blow_up() {
    let model = model();
    let frame = model.frame_id("ee_link").unwrap();
    let mut d = Data::new(&model);
    crba(&model, &mut d, &[0.0, -1.0, 1.0, 0.5, 0.0, 0.5]).unwrap();
    let m66 = d.M[(5, 5)];
    println!("M₆₆ = {m66:.5} kg·m²: explicit damping bound 2 M/dt = {:.0}", 2.0 * m66 / DT);
    assert!(1000.0 > 20.0 * 2.0 * m66 / DT);
    let energy = |d: &mut Data, s: &SimState| {
        crba(&model, d, s.q.as_slice()).unwrap();
        let M = d.M.clone();
        let Ms = DMatrix::from_fn(6, 6, |i, j| if i <= j { M[(i, j)] } else { M[(j, i)] });
        0.5 * s.v.dot(&(Ms * &s.v))
    };
    for cfg in [
        SimConfig { joint_damping: task_space_control::sim::PerJoint::All(1000.0), ..SimConfig::default() },
        SimConfig { joint_friction: task_space_control::sim::PerJoint::All(50.0), ..SimConfig::default() },
    ] {
        let mut sim = Simulator::new(&model, frame, cfg).unwrap();
        let mut state = SimState::at_rest(&[0.0, -1.0, 1.0, 0.5, 0.0, 0.5]);
        state.v.fill(1.0);
        let mut last = energy(&mut d, &state);
        let first = last;
        for k in 0..200 {
            nonlinear_effects(&model, &mut d, state.q.as_slice(), state.v.as_slice()).unwrap();
            let tau: Vec<f64> = d.nle.iter().copied().collect();
            sim.step(&model, &mut state, &tau).unwrap();
            let e = energy(&mut d, &state);
            assert!(e <= last * (1.0 + 1e-9) + 1e-20, "step {k}: kinetic energy {last} → {e}");
            last = e;
        }
        println!("kinetic energy {first:.3} J → {last:.3e} J in 0.2 s");
        assert!(last < 1e-3 * first, "{last} of {first}");
    }
}

// ------------------------------------------------------------- seeds, input

#[test]
fn the_same_seed_gives_the_same_run_bit_for_bit_and_another_seed_another() {
    let sets = ["noise_q=1e-4", "noise_qd=1e-2", "delay_steps=1", "payload=0.5", "joint_friction=1", "armature=0.01"];
    let a = run("2.1", &[&sets[..], &["seed=3"]].concat());
    let b = run("2.1", &[&sets[..], &["seed=3"]].concat());
    let c = run("2.1", &[&sets[..], &["seed=4"]].concat());
    assert_eq!(a.outcome.steps, 5000);
    for name in a.log.header().to_vec() {
        assert_eq!(a.col(&name), b.col(&name), "column {name}");
    }
    assert_ne!(a.col("x"), c.col("x"));
    // With no imperfection, the lab's run.
    let lab = run("3.1", &[]);
    let none = run("3.1", &["payload=0", "joint_damping=0", "joint_friction=0", "armature=0", "noise_q=0", "noise_qd=0", "delay_steps=0"]);
    for name in lab.log.header().to_vec() {
        assert_eq!(lab.col(&name), none.col(&name), "column {name}");
    }
}

#[test]
fn bad_imperfections_are_refused_by_name_before_anything_runs() {
    let model = model();
    for (set, needle) in [
        ("payload=-1", "`payload` = -1 must be finite and ≥ 0"),
        ("joint_friction=-2", "`joint_friction` = -2 must be finite and ≥ 0"),
        ("joint_damping=1,1,-1,1,1,1", "`joint_damping` = [1.0, 1.0, -1.0, 1.0, 1.0, 1.0]: each value must be finite and ≥ 0"),
        ("armature=0.1,0.2", "`armature` has 2 values, expected 1 or 6"),
        ("noise_q=-0.1", "`noise_q` = -0.1 must be finite and ≥ 0"),
    ] {
        let mut c = ExperimentConfig::preset("2.1").unwrap();
        c.set(set).unwrap();
        let e = c.check_model(&model).unwrap_err().to_string();
        assert!(e.contains(needle), "{set}: {e}");
        assert!(Experiment::new(model.clone(), c).is_err(), "{set}");
    }
    for (set, needle) in [
        ("delay_steps=1.5", "`delay_steps` takes a whole number of steps ≥ 0, got `1.5`"),
        ("delay_steps=-2", "`delay_steps` takes a whole number of steps"),
        ("payload=nan", "payload: entry 1 `nan` is not a finite number"),
        ("noise_qd=inf", "noise_qd: entry 1 `inf` is not a finite number"),
        ("payload_com=0,0", "`payload_com` takes 3 numbers"),
        ("seed=-1", "`seed` takes a whole number ≥ 0"),
    ] {
        let e = ExperimentConfig::preset("2.1").unwrap().set(set).unwrap_err().to_string();
        assert!(e.contains(needle), "{set}: {e}");
    }
    // A preset's sim: section, with the same names.
    let yaml = |sim: &str| format!("exercise: x\ncontroller: {{ kind: cartesian_id }}\nsim: {sim}\n");
    let c = ExperimentConfig::from_yaml(
        &yaml("{ payload: 1, payload_com: [0, 0, 0.1], joint_friction: [1, 1, 1, 0.2, 0.2, 0.2], delay_steps: 2, seed: 5 }"),
        "t",
    )
    .unwrap();
    c.check_model(&model).unwrap();
    assert_eq!((c.sim.payload, c.sim.delay_steps, c.sim.seed), (1.0, 2, 5));
    let e = ExperimentConfig::from_yaml(&yaml("{ delay_steps: 1.5 }"), "t").unwrap_err().to_string();
    assert!(e.contains("`delay_steps` = 1.5 must be a whole number of steps"), "{e}");
    let c = ExperimentConfig::from_yaml(&yaml("{ joint_damping: .nan }"), "t").unwrap();
    assert!(c.check_model(&model).unwrap_err().to_string().contains("`joint_damping` = NaN"));
    let e = ExperimentConfig::from_yaml(&yaml("{ payload_mass: 1 }"), "t").unwrap_err().to_string();
    assert!(e.contains("payload_mass"), "{e}");
}
