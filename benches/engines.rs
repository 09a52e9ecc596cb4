//! The simulator's engines side by side: steps per second of
//! `Simulator::step` on the lab engine (the project's ABA) and, in a build
//! with the `mujoco` feature, on MuJoCo, for the UR5 (exercise 2.2) and the
//! Panda (its 2.1, when example-robot-data is installed). Each engine
//! replays the same 1000 recorded (state, torque) pairs of a lab run, so
//! both compute the same steps; criterion prints the throughput as
//! elements (steps) per second.
//!
//!   cargo bench --bench engines                       # the lab engine only
//!   cargo bench --features mujoco --bench engines     # both

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use nalgebra::DVector;
use task_space_control::experiment::{Experiment, ExperimentConfig};
use task_space_control::sim::{Engine, SimState, Simulator};
use task_space_control::Model;

/// Steps recorded and replayed per iteration.
const STEPS: usize = 1000;

/// A lab run's first [`STEPS`] (state, commanded torque) pairs.
fn record(model: &Model, cfg: &ExperimentConfig) -> Vec<(SimState, DVector<f64>)> {
    let mut exp = Experiment::new(model.clone(), cfg.clone()).expect("exercise");
    let mut out = Vec::with_capacity(STEPS);
    for _ in 0..STEPS {
        let state = exp.state.clone();
        exp.session.tick(state.t, state.q.as_slice(), state.v.as_slice()).expect("tick");
        out.push((state, exp.session.torque().clone()));
        exp.sim.step(&exp.session.model, &mut exp.state, exp.session.torque().as_slice()).expect("step");
    }
    out
}

fn robots() -> Vec<(&'static str, ExperimentConfig)> {
    let mut out = vec![("ur5 2.2", ExperimentConfig::preset("2.2").expect("2.2"))];
    let dir = std::env::var("EXAMPLE_ROBOT_DATA").ok().or_else(|| {
        let script = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/install_robot_data.sh");
        let o = std::process::Command::new(script).arg("--print").output().ok()?;
        o.status.success().then(|| String::from_utf8_lossy(&o.stdout).trim().to_string())
    });
    match dir {
        Some(d) => {
            std::env::set_var("EXAMPLE_ROBOT_DATA", d);
            let preset = concat!(env!("CARGO_MANIFEST_DIR"), "/config/exercises/panda/2.1.yaml");
            out.push(("panda 2.1", ExperimentConfig::preset(preset).expect("panda 2.1")));
        }
        None => eprintln!("engines: example-robot-data is not installed (scripts/install_robot_data.sh): the UR5 only"),
    }
    out
}

fn bench(c: &mut Criterion) {
    let engines: Vec<Engine> = Engine::ALL.into_iter().filter(|e| e.check_built().is_ok()).collect();
    let mut g = c.benchmark_group("engine_step");
    g.throughput(Throughput::Elements(STEPS as u64));
    for (robot, cfg) in robots() {
        let model = task_space_control::model::load_model_locked(cfg.urdf.as_deref(), &cfg.lock_joints).expect("model");
        let recorded = record(&model, &cfg);
        for &engine in &engines {
            let mut on = cfg.clone();
            on.sim.engine = engine;
            let mut sim: Simulator = Experiment::new(model.clone(), on).expect("exercise").sim;
            let mut state = recorded[0].0.clone();
            g.bench_function(format!("{robot} {engine}"), |b| {
                b.iter(|| {
                    for (s, tau) in &recorded {
                        state.t = s.t;
                        state.q.copy_from(&s.q);
                        state.v.copy_from(&s.v);
                        sim.step(&model, &mut state, tau.as_slice()).expect("step");
                    }
                    black_box(&state);
                })
            });
        }
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(std::time::Duration::from_secs(1))
        .measurement_time(std::time::Duration::from_secs(3))
        .sample_size(20);
    targets = bench
}
criterion_main!(benches);
