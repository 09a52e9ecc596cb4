//! Contact on the MuJoCo engine (cargo feature `mujoco`): the exercises
//! beyond the lab and their claims, derived in docs/mujoco.md and asserted
//! here on the run's own log (the force/torque sensor's columns
//! `fx_contact … tz_contact`, the rest point from `x y z`).
//!
//! Run with `cargo test --profile ci --features mujoco --test integration
//! contact::` after `scripts/install_mujoco.sh` and `source setup.bash`.

use task_space_control::experiment::log::LogBuffer;
use task_space_control::experiment::{run_preset, Experiment, ExperimentConfig};
use task_space_control::sim::{SimState, StepOutcome};

/// The claims' tolerance (relative).
const CLAIM: f64 = 0.03;

fn ur5() -> task_space_control::Model {
    task_space_control::model::load_model(None).unwrap()
}

fn column<'a>(log: &'a LogBuffer, name: &str) -> &'a [f64] {
    log.column(name).unwrap_or_else(|| panic!("the log has no column `{name}`"))
}

/// The mean of `name` over the rows `rows`.
fn mean(log: &LogBuffer, name: &str, rows: std::ops::Range<usize>) -> f64 {
    let c = column(log, name);
    let n = rows.len() as f64;
    c[rows].iter().sum::<f64>() / n
}

/// The largest |value| of `name` over the rows `rows`.
fn max_abs(log: &LogBuffer, name: &str, rows: std::ops::Range<usize>) -> f64 {
    column(log, name)[rows].iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

/// The last `seconds` of the log, as rows.
fn last(log: &LogBuffer, seconds: f64, dt: f64) -> std::ops::Range<usize> {
    let n = log.len();
    n - (seconds / dt).round() as usize..n
}

#[test]
fn pressing_on_a_table_the_normal_force_is_k_z_times_the_reference_depth() {
    // 2.4: 1.6's law, τ = Jᵀ(K(p_d − p) − D ṗ + Jᵀ# g) + N τ₀ with
    // N = I − Jᵀ Jᵀ#, presses the tool (a sphere centred on the frame's
    // origin) on a table. At rest (ṗ = 0, q̈ = 0), with the contact wrench
    // (F, M) at the frame's origin: τ + Jᵀ F + J_ωᵀ M = g. Jᵀ# times it, with
    // Jᵀ# Jᵀ = I and Jᵀ# N = 0: K(p_d − p) + F + Jᵀ# J_ωᵀ M = 0. The normal
    // force passes through the sphere's centre (M = 0 but for friction's
    // r × F_t), so F_z = K_z (p_z − p_d,z): K_z times the distance between
    // where the tool rests and the reference.
    let (exp, log, outcome) = run_preset("2.4", &[], ur5()).unwrap();
    assert_eq!(outcome.diverged, None);
    let cfg = exp.config();
    let dt = cfg.sim.dt;
    let rest = last(&log, 0.5, dt);
    assert!(max_abs(&log, "vz", rest.clone()) < 1e-5, "not at rest: |vz| up to {}", max_abs(&log, "vz", rest.clone()));
    let (z, z_des, fz) = (mean(&log, "z", rest.clone()), mean(&log, "z_des", rest.clone()), mean(&log, "fz_contact", rest.clone()));
    let kz = cfg.controller.gains.kx[2];
    let claim = kz * (z - z_des);
    let rel = (fz - claim).abs() / claim;
    eprintln!(
        "2.4: at rest z = {z:.6} m, z_des = {z_des:.6} m, K_z (z − z_des) = {claim:.4} N, fz_contact = {fz:.4} N: {:.3} %",
        rel * 100.0
    );
    assert!(rel <= CLAIM, "F_z {fz} N vs K_z (z − z_des) {claim} N: {:.2} % off", rel * 100.0);
    // The tool rests on the table (its sphere's bottom at the surface, to
    // MuJoCo's soft contact's penetration), pressing with tens of newtons.
    let table = cfg.scene.get("table").unwrap();
    let surface = table.pos[2] + table.size[2] / 2.0;
    let gap = z - cfg.scene.tool_radius - surface;
    assert!((-2e-3..=0.0).contains(&gap), "the tool's bottom is {gap} m from the surface");
    assert!(fz > 30.0, "{fz}");
    // Before it reaches the table the sensor reads nothing, exactly.
    let t = column(&log, "t");
    let before = t.iter().position(|&t| t > 0.25).unwrap();
    for c in ["fx_contact", "fy_contact", "fz_contact", "tx_contact", "ty_contact", "tz_contact"] {
        assert_eq!(max_abs(&log, c, 0..before), 0.0, "{c} before the contact");
    }
    let first = column(&log, "fz_contact").iter().position(|&f| f > 0.0).unwrap();
    eprintln!("2.4: first contact at t = {:.3} s, max F_z {:.1} N", t[first], max_abs(&log, "fz_contact", 0..log.len()));
}

#[test]
fn sliding_on_a_table_the_friction_is_mu_times_the_normal_force() {
    // 2.5: the tool slides along x under a normal force. MuJoCo's elliptic
    // friction cone: |F_t| ≤ μ F_n, with equality while the contact slips;
    // the friction opposes the sliding velocity. So wherever the tool
    // slides (|ẋ| above 2 cm/s, in contact), |F_t| = μ F_n and
    // sign(F_x) = −sign(ẋ).
    let (exp, log, outcome) = run_preset("2.5", &[], ur5()).unwrap();
    assert_eq!(outcome.diverged, None);
    let mu = exp.config().scene.get("table").unwrap().friction;
    let (vx, fx, fy, fz) = (column(&log, "vx"), column(&log, "fx_contact"), column(&log, "fy_contact"), column(&log, "fz_contact"));
    let t = column(&log, "t");
    let (mut worst, mut n, mut sum) = (0.0f64, 0usize, 0.0);
    for i in 0..log.len() {
        if t[i] < 1.0 || vx[i].abs() < 0.02 || fz[i] < 10.0 {
            continue;
        }
        let ratio = (fx[i] * fx[i] + fy[i] * fy[i]).sqrt() / fz[i];
        worst = worst.max((ratio - mu).abs() / mu);
        sum += ratio;
        n += 1;
        assert!(fx[i] * vx[i] < 0.0, "step {i}: the friction {} N does not oppose ẋ = {} m/s", fx[i], vx[i]);
    }
    eprintln!("2.5: {n} sliding steps, |F_t|/F_n mean {:.4} (μ = {mu}), worst {:.3} % off", sum / n as f64, worst * 100.0);
    assert!(n > 1000, "the tool slid for only {n} steps");
    assert!(worst <= CLAIM, "|F_t| / F_n is up to {:.2} % off μ = {mu}", worst * 100.0);
}

#[test]
fn touching_a_wall_with_the_orientation_held_the_wrench_balances_the_6d_spring() {
    // 3.7: 3.1's 6D PD, τ = J₆ᵀ(K_x(p_d − p) − D_x ṗ ; K_o e_o − D_o ω) + g,
    // J₆ square (six joints), pushes the tool into a wall. At rest:
    // J₆ᵀ(K_x(p_d − p) + F ; K_o e_o + M) = 0, so F = −K_x(p_d − p) and
    // M = −K_o e_o: the normal force is K_x times the depth of the
    // reference behind where the tool rests, and the orientation error is
    // the contact moment over K_o, which only friction makes (the normal
    // force passes through the sphere's centre): the orientation is held.
    let (exp, log, outcome) = run_preset("3.7", &[], ur5()).unwrap();
    assert_eq!(outcome.diverged, None);
    let cfg = exp.config();
    let rest = last(&log, 0.5, cfg.sim.dt);
    assert!(max_abs(&log, "vx", rest.clone()) < 1e-5, "not at rest");
    let (x, x_des, fx) = (mean(&log, "x", rest.clone()), mean(&log, "x_des", rest.clone()), mean(&log, "fx_contact", rest.clone()));
    let claim = -cfg.controller.gains.kx[0] * (x_des - x);
    let rel = (fx - claim).abs() / claim.abs();
    eprintln!(
        "3.7: at rest x = {x:.6} m, x_des = {x_des:.6} m, −K_x (x_des − x) = {claim:.4} N, fx_contact = {fx:.4} N: {:.3} %",
        rel * 100.0
    );
    assert!(rel <= CLAIM, "F_x {fx} N vs −K_x (x_des − x) {claim} N: {:.2} % off", rel * 100.0);
    assert!(fx < -30.0, "{fx}");
    // M = −K_o e_o, axis by axis (within 3 % of the largest moment), and
    // both small: the orientation held.
    let ko = cfg.controller.gains.ko;
    let axes = [("tx_contact", "eo_x"), ("ty_contact", "eo_y"), ("tz_contact", "eo_z")];
    let moments: Vec<(f64, f64)> = axes.iter().map(|(t, e)| (mean(&log, t, rest.clone()), mean(&log, e, rest.clone()))).collect();
    let largest = moments.iter().fold(0.0f64, |m, (t, _)| m.max(t.abs()));
    assert!(largest > 1e-3, "friction makes a moment: {moments:?}");
    let mut eo_max = 0.0f64;
    for (k, ((t, e), (m, eo))) in axes.iter().zip(&moments).enumerate() {
        eprintln!("3.7: {t} = {m:.3e} N·m, −K_o {e} = {:.3e} N·m", -ko[k] * eo);
        assert!((m + ko[k] * eo).abs() <= CLAIM * largest, "{t} {m} vs −K_o {e} {}", -ko[k] * eo);
        eo_max = eo_max.max(max_abs(&log, e, rest.clone()));
    }
    assert!(eo_max < 2e-3, "the orientation moved by {eo_max} rad at rest");
}

#[test]
fn the_lab_engine_refuses_a_scene_by_name() {
    let mut cfg = ExperimentConfig::preset("2.4").unwrap();
    cfg.set("engine=lab").unwrap();
    let e = Experiment::new(ur5(), cfg).err().expect("refused").to_string();
    assert!(e.contains("boxes table") && e.contains("`lab` engine has no contact"), "{e}");
}

#[test]
fn a_bad_box_is_refused_by_name_before_anything_runs() {
    for (what, set) in [
        ("negative size", (|c: &mut ExperimentConfig| c.scene.boxes[0].size[0] = -0.4) as fn(&mut ExperimentConfig)),
        ("NaN size", |c| c.scene.boxes[0].size[2] = f64::NAN),
        ("infinite size", |c| c.scene.boxes[0].size[1] = f64::INFINITY),
        ("negative friction", |c| c.scene.boxes[0].friction = -1.0),
        ("NaN position", |c| c.scene.boxes[0].pos[0] = f64::NAN),
    ] {
        let mut cfg = ExperimentConfig::preset("2.4").unwrap();
        set(&mut cfg);
        let e = Experiment::new(ur5(), cfg).err().unwrap_or_else(|| panic!("{what}: not refused")).to_string();
        assert!(e.contains("box `table`"), "{what}: {e}");
    }
}

#[test]
fn without_a_scene_the_sensor_reads_zero_and_the_lab_columns_are_the_lab_runs() {
    // A MuJoCo run with no scene has no contact: the sensor's columns are
    // zero, and the lab's columns those of the lab engine's run (to the
    // engines' agreement, mujoco_engine::).
    let (_, mj, _) = run_preset("2.3", &["engine=mujoco".into(), "duration=1.5".into()], ur5()).unwrap();
    let (_, lab, _) = run_preset("2.3", &["duration=1.5".into()], ur5()).unwrap();
    assert_eq!(&mj.header()[..lab.n_columns()], lab.header());
    assert_eq!(mj.n_columns(), lab.n_columns() + 6);
    for c in ["fx_contact", "fy_contact", "fz_contact", "tx_contact", "ty_contact", "tz_contact"] {
        assert_eq!(max_abs(&mj, c, 0..mj.len()), 0.0, "{c}");
    }
    for name in ["q2", "z", "tau3"] {
        let d = column(&mj, name).iter().zip(column(&lab, name)).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(d < 1e-8, "{name}: {d}");
    }
}

#[test]
fn an_unstable_step_in_contact_is_refused_never_a_crash() {
    // The tool on the table, then torques no arm has: MuJoCo's q̈ (its
    // contact solver included) overflows within a few steps; those steps
    // are refused and the state kept; the process goes on, and a good step
    // is taken again after.
    let model = ur5();
    let mut exp = Experiment::new(model.clone(), ExperimentConfig::preset("2.4").unwrap()).unwrap();
    for _ in 0..1500 {
        exp.advance().unwrap();
    }
    assert!(exp.sim.contact_wrench().unwrap()[2] > 10.0, "{:?}", exp.sim.contact_wrench());
    let mut state: SimState = exp.state.clone();
    let (mut refused, mut stepped) = (0, 0);
    for _ in 0..50 {
        match exp.sim.try_step(&model, &mut state, &[1e300; 6]).unwrap() {
            StepOutcome::Stepped => stepped += 1,
            StepOutcome::Refused(_) => refused += 1,
        }
        assert!(state.q.iter().chain(state.v.iter()).all(|x| x.is_finite()));
    }
    eprintln!("1e300 N·m in contact: {stepped} steps taken, {refused} refused");
    assert!(refused > 0);
    let mut back = exp.state.clone();
    assert_eq!(exp.sim.try_step(&model, &mut back, &[0.0; 6]).unwrap(), StepOutcome::Stepped);
}
