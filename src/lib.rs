//! # task_space_control
//!
//! Task-space motion control of a UR5 arm, as in the lab "Task Space Motion
//! Control": a rigid-body dynamics core built from URDF, every controller of
//! the lab, reference generators, orientation maths, a simulator, an offline
//! runner, and (behind the `ros` feature) ROS 1 nodes.
//!
//! ## Notation
//!
//! Names follow Pinocchio and the lab, with Drake-style monograms where a
//! frame matters:
//!
//! * `oMi` — placement (SE(3)) of joint frame *i* expressed in the world
//!   frame *o*; `liMi` — placement of joint *i* in its parent joint frame;
//!   `oMf` — placement of operational frame *f* in the world.
//! * Spatial vectors are ordered **[linear; angular]**. A [`spatial::Motion`]
//!   is a twist (v, ω), a [`spatial::Force`] a wrench (f, n).
//! * `v`, `a`, `f` in [`model::Data`] are the spatial velocity, acceleration
//!   and net force of each body, expressed in the body's own joint frame.
//! * Jacobians are 6×n, rows [linear xyz; angular xyz]. The reference frame
//!   is explicit ([`algorithms::ReferenceFrame`]): `LocalWorldAligned` is the
//!   velocity of the frame origin with world axes (the lab's convention),
//!   `Local` is the same expressed in the frame's own axes.
//! * `M` — joint-space mass matrix, `nle` — h = C(q, q̇)q̇ + g(q), `g` —
//!   generalized gravity, `tau` — joint torques, `ddq` — joint accelerations.
//!
//! ## Units
//!
//! SI throughout: metres, radians, seconds, kilograms, newtons, N·m.
//!
//! ## Layout
//!
//! * [`spatial`] — SE(3), motion, force and inertia algebra.
//! * [`model`] — the immutable [`model::Model`] (built from URDF) and the
//!   preallocated [`model::Data`] workspace.
//! * [`algorithms`] — free functions, one file each: kinematics, Jacobians,
//!   J̇q̇, RNEA, CRBA, ABA, gravity.
//! * [`orientation`] — angle-axis, quaternion, Euler ZYX, T_ω, unwrapping.
//! * [`trajectory`] — references returning value and derivatives together.
//! * [`control`] — the lab's controllers behind one trait.
//! * [`sim`] — the simulated arm.
//! * [`experiment`] — exercise presets, the offline runner, logs and plots.
//! * [`target_handle`] — the RViz target handle (interactive marker) as
//!   plain data: its look, its pose, the server's protocol state.
#![allow(non_snake_case)]

pub mod algorithms;
pub mod cli;
pub mod error;
pub mod model;
pub mod spatial;

pub mod control;
pub mod experiment;
pub mod interface;
pub mod orientation;
pub mod sim;
pub mod target_handle;
pub mod tcpros_wire;
pub mod trajectory;

pub use error::{Error, Result};
pub use model::{Data, FrameId, JointId, Model};
