#![allow(non_snake_case)]
//! A control law of your own, run offline by the runner: a Cartesian
//! impedance on the frame's pose with a postural task in the dynamically
//! consistent null space,
//!
//! ```text
//! W   = [Kx (p_d − p) + Dx (ṗ_d − ṗ);  Ko e_o + Do (ω_d − ω)]
//! τ   = Jᵀ W + h + N τ₀,   τ₀ = Kq (q₀ − q) − Dq q̇
//! N   = I − Jᵀ Λ J M⁻¹,    Λ = (J M⁻¹ Jᵀ + ρ² I)⁻¹
//! ```
//!
//! written against the public `Controller` trait and nothing else of the
//! crate's laws (the law is in `examples/laws/cartesian_impedance.rs`,
//! shared with `examples/ros_cartesian_impedance.rs`, which runs it as a
//! ROS controller node). The gains, references, robot and start come from
//! a preset.
//!
//! ```text
//! cargo run --release --example cartesian_impedance                 # UR5, preset 3.1
//! export EXAMPLE_ROBOT_DATA=$(scripts/install_robot_data.sh)
//! cargo run --release --example cartesian_impedance config/exercises/panda/3.1.yaml
//! ```
//!
//! It prints the RMS and final position errors (mm) and the RMS
//! orientation error (rad) and exits non-zero if the run diverged; with
//! `--csv FILE` it also writes the log (the runner's `log.csv` columns).

#[path = "laws/cartesian_impedance.rs"]
mod law;

use law::CartesianImpedance;
use task_space_control::experiment::{Experiment, ExperimentConfig};
use task_space_control::model::load_model_locked;

fn main() -> std::result::Result<(), Box<dyn std::error::Error>> {
    // [PRESET] [--csv FILE]: FILE gets the run's log (the runner's columns).
    let args: Vec<String> = std::env::args().skip(1).collect();
    let csv = args.iter().position(|a| a == "--csv").map(|i| args.get(i + 1).cloned().ok_or("--csv needs a FILE")).transpose()?;
    let preset = args.first().filter(|a| *a != "--csv").cloned().unwrap_or_else(|| "3.1".into());
    let config = ExperimentConfig::preset(&preset)?;
    let model = load_model_locked(config.urdf.as_deref(), &config.lock_joints)?;
    let law = CartesianImpedance::new(&model, &config);
    let mut exp = Experiment::with_controller(model, config, Box::new(law))?;
    let mut log = exp.new_log()?;
    let outcome = exp.run(&mut log, |_, _| {});
    if let Some(path) = &csv {
        log.save_csv(std::path::Path::new(path))?;
    }

    let rms = |v: Vec<f64>| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
    let mut errors = Vec::new();
    for axis in ["x", "y", "z"] {
        let (p, d) = (log.require(axis)?, log.require(&format!("{axis}_des"))?);
        errors.push(p.iter().zip(d).map(|(p, d)| p - d).collect::<Vec<f64>>());
    }
    let eo: Vec<f64> = (0..log.len())
        .map(|k| ["eo_x", "eo_y", "eo_z"].iter().map(|c| log.column(c).map_or(0.0, |v| v[k] * v[k])).sum::<f64>().sqrt())
        .collect();
    println!("cartesian_impedance on {preset}: {} steps", outcome.steps);
    for (axis, e) in ["x", "y", "z"].iter().zip(&errors) {
        println!("  rms error {axis}: {:.3} mm, final {:.3} mm", 1e3 * rms(e.clone()), 1e3 * e.last().copied().unwrap_or(f64::NAN));
    }
    println!("  rms orientation error: {:.5} rad", rms(eo));
    if let Some(why) = outcome.diverged {
        return Err(format!("diverged: {why}").into());
    }
    Ok(())
}
