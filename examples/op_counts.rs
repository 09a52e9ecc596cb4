#![allow(non_snake_case)]
//! A developer's tool, not a user example: runs one dynamics operation N
//! times on the seeded states of `benches/dynamics.rs` (the same 1000
//! states, cycled), for instruction counts that do not depend on the load
//! of the machine:
//!
//! ```text
//! cargo build --release --example op_counts
//! EXAMPLE_ROBOT_DATA=$(scripts/install_robot_data.sh) valgrind --tool=callgrind \
//!     --toggle-collect='op_counts::run_nle' build/release/examples/op_counts nle panda 2000
//! ```
//!
//! then instructions per call = the `summary:` of the callgrind output / N
//! (`callgrind_annotate` shows where they go). OP: fkj (FK + frame Jacobian,
//! local world aligned), jdot, crba, rnea, aba, nle, gravity, all (as the
//! bench's all_terms), or every; ARM: ur5 (frame ee_link) or panda (frame
//! panda_hand_tcp, from $EXAMPLE_ROBOT_DATA). Each operation's loop is the
//! function `run_OP`. Timing it (`time ... OP ARM 2000000`) is only a rough
//! check; the benchmarks are `scripts/bench_compare.sh`. With `OP_HASH=1`
//! it prints instead a hash of every operation's results bit for bit over
//! the 1000 states (`OP_HASH=1 op_counts x ARM`): build it on two commits to
//! see which operations round differently.

use std::hint::black_box;

use nalgebra::Matrix6xX;
use task_space_control::algorithms::*;
use task_space_control::{model, Data, Model};

#[path = "../benches/common/states.rs"]
mod bench_states;

/// The bench's states, one `[q, v, a, tau]` per state.
fn states(n: usize, nv: usize) -> Vec<St> {
    let s = bench_states::states(n, nv);
    (0..n).map(|i| [s.q[i].clone(), s.v[i].clone(), s.a[i].clone(), s.tau[i].clone()]).collect()
}

type St = [Vec<f64>; 4];

/// One function per operation (no dispatch inside the timed loop), each
/// named `run_OP` for `--toggle-collect='op_counts::run_*'`.
macro_rules! op_fn {
    ($name:ident, |$model:ident, $data:ident, $ee:ident, $J:ident, $q:ident, $v:ident, $a:ident, $tau:ident| $body:block) => {
        #[inline(never)]
        fn $name($model: &Model, $data: &mut Data, $ee: usize, $J: &mut Matrix6xX<f64>, s: &[St], n: usize) {
            for k in 0..n {
                let [$q, $v, $a, $tau] = &s[k % s.len()];
                let _ = ($q, $v, $a, $tau, &$ee);
                $body
                black_box(&*$data);
                black_box(&*$J);
            }
        }
    };
}

op_fn!(run_fkj, |model, data, ee, J, q, v, a, tau| {
    compute_frame_jacobian(model, data, q, ee, ReferenceFrame::LocalWorldAligned, J).unwrap();
});
op_fn!(run_jdot, |model, data, ee, J, q, v, a, tau| {
    black_box(frame_jdot_qdot(model, data, q, v, ee, ReferenceFrame::LocalWorldAligned).unwrap());
});
op_fn!(run_crba, |model, data, ee, J, q, v, a, tau| {
    crba(model, data, q).unwrap();
});
op_fn!(run_rnea, |model, data, ee, J, q, v, a, tau| {
    rnea(model, data, q, v, a).unwrap();
});
op_fn!(run_aba, |model, data, ee, J, q, v, a, tau| {
    aba(model, data, q, v, tau).unwrap();
});
op_fn!(run_nle, |model, data, ee, J, q, v, a, tau| {
    nonlinear_effects(model, data, q, v).unwrap();
});
op_fn!(run_gravity, |model, data, ee, J, q, v, a, tau| {
    generalized_gravity(model, data, q).unwrap();
});
op_fn!(run_all, |model, data, ee, J, q, v, a, tau| {
    compute_all_terms(model, data, q, v).unwrap();
    frame_placement(model, data, ee);
    frame_jacobian(model, data, ee, ReferenceFrame::LocalWorldAligned, J).unwrap();
    black_box(frame_classical_acceleration(model, data, ee, ReferenceFrame::LocalWorldAligned));
});

#[allow(clippy::type_complexity)]
const OPS: [(&str, fn(&Model, &mut Data, usize, &mut Matrix6xX<f64>, &[St], usize)); 8] = [
    ("fkj", run_fkj),
    ("jdot", run_jdot),
    ("crba", run_crba),
    ("rnea", run_rnea),
    ("aba", run_aba),
    ("nle", run_nle),
    ("gravity", run_gravity),
    ("all", run_all),
];

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let op = args.get(1).map(String::as_str).unwrap_or("fkj");
    let arm = args.get(2).map(String::as_str).unwrap_or("panda");
    let n: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(1000);
    let (model, frame) = if arm == "ur5" {
        (Model::from_urdf_str(model::UR5_URDF).expect("UR5"), "ee_link")
    } else {
        let dir = std::env::var("EXAMPLE_ROBOT_DATA").expect("EXAMPLE_ROBOT_DATA");
        (
            Model::from_urdf_file(std::path::Path::new(&dir).join("robots/panda_description/urdf/panda.urdf")).expect("Panda"),
            "panda_hand_tcp",
        )
    };
    if std::env::var("OP_HASH").is_ok() {
        hashes(&model, model.frame_id(frame).expect("frame"));
        return;
    }
    let mut data = Data::new(&model);
    let ee = model.frame_id(frame).expect("frame");
    let mut J = Matrix6xX::zeros(model.nv);
    let s = states(1000, model.nv);
    let mut ran = false;
    for (name, f) in OPS {
        if op == "every" || op == name {
            f(&model, &mut data, ee, &mut J, &s, n);
            ran = true;
        }
    }
    assert!(ran, "unknown operation {op}: one of fkj jdot crba rnea aba nle gravity all every");
    println!("{arm} {op} x{n}: tau0 {:.6} nle0 {:.6} J00 {:.6}", data.tau[0], data.nle[0], J[(0, 0)]);
}

/// The results of every operation over the states, hashed bit for bit.
fn hashes(model: &Model, ee: usize) {
    let mut data = Data::new(model);
    let mut J = Matrix6xX::zeros(model.nv);
    let s = states(1000, model.nv);
    let mut h = [0u64; 8];
    let mix = |h: &mut u64, x: f64| *h = h.rotate_left(5) ^ x.to_bits().wrapping_mul(0x9E37_79B9_7F4A_7C15);
    for [q, v, a, tau] in &s {
        compute_frame_jacobian(model, &mut data, q, ee, ReferenceFrame::LocalWorldAligned, &mut J).unwrap();
        J.iter().for_each(|x| mix(&mut h[0], *x));
        let jd = frame_jdot_qdot(model, &mut data, q, v, ee, ReferenceFrame::LocalWorldAligned).unwrap();
        jd.iter().for_each(|x| mix(&mut h[1], *x));
        crba(model, &mut data, q).unwrap();
        data.M.iter().for_each(|x| mix(&mut h[2], *x));
        rnea(model, &mut data, q, v, a).unwrap();
        data.tau.iter().for_each(|x| mix(&mut h[3], *x));
        aba(model, &mut data, q, v, tau).unwrap();
        data.ddq.iter().for_each(|x| mix(&mut h[4], *x));
        nonlinear_effects(model, &mut data, q, v).unwrap();
        data.nle.iter().for_each(|x| mix(&mut h[5], *x));
        generalized_gravity(model, &mut data, q).unwrap();
        data.g.iter().for_each(|x| mix(&mut h[6], *x));
        compute_all_terms(model, &mut data, q, v).unwrap();
        data.M.iter().chain(data.nle.iter()).chain(data.g.iter()).for_each(|x| mix(&mut h[7], *x));
        let p = frame_placement(model, &mut data, ee);
        p.translation.iter().for_each(|x| mix(&mut h[7], *x));
        frame_jacobian(model, &data, ee, ReferenceFrame::LocalWorldAligned, &mut J).unwrap();
        J.iter().for_each(|x| mix(&mut h[7], *x));
        let ca = frame_classical_acceleration(model, &data, ee, ReferenceFrame::LocalWorldAligned);
        ca.to_vector().iter().for_each(|x| mix(&mut h[7], *x));
    }
    for (name, x) in ["fkj", "jdot", "crba", "rnea", "aba", "nle", "g", "all"].iter().zip(h) {
        println!("{name} {x:016x}");
    }
}
