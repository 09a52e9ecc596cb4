#![allow(non_snake_case)]
//! Dynamics benchmarks on the UR5 (group `dynamics`) and, when
//! `EXAMPLE_ROBOT_DATA` names the installed example-robot-data folder, on
//! its Franka Panda with all 9 joints (group `dynamics_panda`, frame
//! `panda_hand_tcp`), cycling through 1000 seeded random states. Compare
//! with Pinocchio's C++ in the same run by `scripts/bench_compare.sh`, which
//! sets the variable and prints the ratios on both arms.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::Matrix6xX;
use task_space_control::algorithms::*;
use task_space_control::{model, Data, Model};

#[path = "common/states.rs"]
mod states;
use states::states;

fn bench(c: &mut Criterion) {
    let ur5 = Model::from_urdf_str(model::UR5_URDF).expect("UR5");
    bench_robot(c, "dynamics", &ur5, "ee_link");
    if let Ok(dir) = std::env::var("EXAMPLE_ROBOT_DATA") {
        let panda = Model::from_urdf_file(std::path::Path::new(&dir).join("robots/panda_description/urdf/panda.urdf")).expect("Panda");
        bench_robot(c, "dynamics_panda", &panda, "panda_hand_tcp");
    }
}

fn bench_robot(c: &mut Criterion, group: &str, model: &Model, frame: &str) {
    let mut data = Data::new(model);
    let ee = model.frame_id(frame).expect("frame");
    let mut J = Matrix6xX::zeros(model.nv);
    let s = states(1000, model.nv);
    let n = s.q.len();
    let model = model.clone();
    let mut g = c.benchmark_group(group);
    let mut k = 0usize;
    let mut next = || {
        k = (k + 1) % n;
        k
    };
    g.bench_function("fk_frame_jacobian", |b| {
        b.iter(|| {
            let i = next();
            compute_frame_jacobian(&model, &mut data, &s.q[i], ee, ReferenceFrame::LocalWorldAligned, &mut J).unwrap();
            black_box(&J);
        })
    });
    g.bench_function("jdot_qdot", |b| {
        b.iter(|| {
            let i = next();
            black_box(frame_jdot_qdot(&model, &mut data, &s.q[i], &s.v[i], ee, ReferenceFrame::LocalWorldAligned).unwrap());
        })
    });
    g.bench_function("crba", |b| {
        b.iter(|| {
            let i = next();
            crba(&model, &mut data, &s.q[i]).unwrap();
            black_box(&data.M);
        })
    });
    g.bench_function("rnea", |b| {
        b.iter(|| {
            let i = next();
            rnea(&model, &mut data, &s.q[i], &s.v[i], &s.a[i]).unwrap();
            black_box(&data.tau);
        })
    });
    g.bench_function("aba", |b| {
        b.iter(|| {
            let i = next();
            aba(&model, &mut data, &s.q[i], &s.v[i], &s.tau[i]).unwrap();
            black_box(&data.ddq);
        })
    });
    g.bench_function("nle", |b| {
        b.iter(|| {
            let i = next();
            nonlinear_effects(&model, &mut data, &s.q[i], &s.v[i]).unwrap();
            black_box(&data.nle);
        })
    });
    g.bench_function("gravity", |b| {
        b.iter(|| {
            let i = next();
            generalized_gravity(&model, &mut data, &s.q[i]).unwrap();
            black_box(&data.g);
        })
    });
    g.bench_function("all_terms", |b| {
        b.iter(|| {
            let i = next();
            compute_all_terms(&model, &mut data, &s.q[i], &s.v[i]).unwrap();
            frame_placement(&model, &mut data, ee);
            frame_jacobian(&model, &data, ee, ReferenceFrame::LocalWorldAligned, &mut J).unwrap();
            black_box(frame_classical_acceleration(&model, &data, ee, ReferenceFrame::LocalWorldAligned));
            black_box((&data.M, &data.nle, &J));
        })
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(std::time::Duration::from_millis(500))
        .measurement_time(std::time::Duration::from_secs(2))
        .sample_size(30);
    targets = bench
}
criterion_main!(benches);
