//! Every integration test but the allocation-counting ones (tests/no_alloc*.rs,
//! which install a global allocator of their own) in one test binary: one
//! build and one link instead of one per file. Each file is a module, as it
//! was a test crate of its own: `cargo test --test integration fuzz::` runs
//! the properties of fuzz.rs only.
//!
//! The `#[path]`s are not redundant: a module file read through `#[path]`
//! finds its own `mod common;` in this folder (tests/integration/common/),
//! as a test crate's root did. So each file that has `mod common;` holds a
//! copy of those helpers, as each test crate did; clippy's `duplicate_mod`
//! says so, and is allowed for that reason.
#![allow(clippy::duplicate_mod)]

#[path = "any_arm.rs"]
mod any_arm;
#[path = "cli.rs"]
mod cli;
#[path = "docs_tables.rs"]
mod docs_tables;
#[path = "dynamics_identities.rs"]
mod dynamics_identities;
#[path = "examples.rs"]
mod examples;
#[path = "fuzz.rs"]
mod fuzz;
#[path = "lab_claims.rs"]
mod lab_claims;
#[path = "lab_jacobian.rs"]
mod lab_jacobian;
#[path = "layers.rs"]
mod layers;
#[path = "limits.rs"]
mod limits;
#[path = "locosim_replay.rs"]
mod locosim_replay;
#[cfg(feature = "mujoco")]
#[path = "mujoco_engine.rs"]
mod mujoco_engine;
#[path = "null_space.rs"]
mod null_space;
#[path = "pinocchio_fixtures.rs"]
mod pinocchio_fixtures;
#[path = "ur5_meshes.rs"]
mod ur5_meshes;
#[path = "urdf_errors.rs"]
mod urdf_errors;
