#![allow(non_snake_case)]
//! After `Data` exists, the dynamics algorithms allocate nothing: a counting
//! global allocator sees zero allocations across many calls. It counts the
//! test's own thread only: the test harness's threads may allocate meanwhile
//! (seen once in a full-suite run under load: 4 allocations in 100 rounds).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use nalgebra::Matrix6xX;
use task_space_control::algorithms::*;
use task_space_control::{Data, Model};

struct Counting;
thread_local! {
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
}

fn allocs() -> usize {
    ALLOCS.with(|c| c.get())
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn dynamics_algorithms_do_not_allocate() {
    let model = Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/ur5.urdf")).unwrap();
    let mut data = Data::new(&model);
    let mut J = Matrix6xX::zeros(model.nv);
    let ee = model.frame_id("ee_link").unwrap();
    let q = [0.1, -1.0, 1.2, 0.5, 0.4, 0.5];
    let v = [0.3, -0.2, 0.1, 0.5, -0.4, 0.2];
    let a = [1.0, 2.0, -1.0, 0.5, 0.0, 3.0];
    let before = allocs();
    for _ in 0..100 {
        forward_kinematics(&model, &mut data, &q).unwrap();
        update_frame_placements(&model, &mut data);
        frame_jacobian(&model, &data, ee, ReferenceFrame::LocalWorldAligned, &mut J).unwrap();
        compute_frame_jacobian(&model, &mut data, &q, ee, ReferenceFrame::Local, &mut J).unwrap();
        compute_joint_jacobians(&model, &mut data, &q).unwrap();
        let _ = frame_jdot_qdot(&model, &mut data, &q, &v, ee, ReferenceFrame::LocalWorldAligned).unwrap();
        forward_kinematics_acc(&model, &mut data, &q, &v, &a).unwrap();
        let _ = frame_velocity(&model, &data, ee, ReferenceFrame::LocalWorldAligned);
        let _ = frame_classical_acceleration(&model, &data, ee, ReferenceFrame::LocalWorldAligned);
        crba(&model, &mut data, &q).unwrap();
        rnea(&model, &mut data, &q, &v, &a).unwrap();
        nonlinear_effects(&model, &mut data, &q, &v).unwrap();
        generalized_gravity(&model, &mut data, &q).unwrap();
        let tau = [1.0; 6];
        aba(&model, &mut data, &q, &v, &tau).unwrap();
        compute_all_terms(&model, &mut data, &q, &v).unwrap();
    }
    let after = allocs();
    assert_eq!(after - before, 0, "allocations in the dynamics algorithms");
    // The counter does count: a Vec allocates.
    let v: Vec<u8> = Vec::with_capacity(16);
    assert!(allocs() > after);
    drop(v);
}
