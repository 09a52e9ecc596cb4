//! Whole-exercise benchmark: one 5 s run (5000 steps at dt = 1 ms) of the
//! presets 2.1 (Cartesian inverse dynamics + postural task) and 3.6 (full 6D
//! inverse dynamics), in-process: the preset is parsed and built, the loop
//! closed on the simulator, every step logged in memory (no file output).
//! `scripts/bench_exercise.sh` runs this next to the Python + Pinocchio
//! replay of the same loops (`tests/fixtures/locosim_replay.py --time`) and
//! prints the speed-up.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use task_space_control::experiment::run_preset;
use task_space_control::model::load_model;

/// The exercises timed, by preset name.
const EXERCISES: [&str; 2] = ["2.1", "3.6"];

fn bench(c: &mut Criterion) {
    let model = load_model(None).expect("UR5");
    let mut g = c.benchmark_group("exercise");
    for name in EXERCISES {
        // One run outside the timing: it must complete all 5000 steps.
        let (_, log, outcome) = run_preset(name, &[], model.clone()).expect("preset");
        assert_eq!(outcome.diverged, None, "{name} diverged");
        assert_eq!((outcome.steps, log.len()), (5000, 5000), "{name}: steps");
        g.bench_function(name, |b| {
            b.iter(|| {
                // Returned whole: the Experiment and its log are dropped inside the timing.
                run_preset(black_box(name), &[], model.clone()).expect("preset")
            })
        });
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
