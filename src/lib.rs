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
//! From the lowest layer up (a module uses only those above it in this
//! list; `tests/layers.rs` checks that no import goes round in a cycle):
//!
//! * [`error`] and [`parse`] — the error type; settings as text
//!   (comma-separated vectors, booleans).
//! * [`spatial`] — SE(3), motion, force and inertia algebra.
//! * [`model`] — the immutable [`model::Model`] (built from URDF), the
//!   preallocated [`model::Data`] workspace, and the built-in UR5
//!   ([`model::load_model`]).
//! * [`algorithms`] — free functions, one file each: kinematics, Jacobians,
//!   J̇q̇, RNEA, CRBA, ABA, gravity.
//! * [`orientation`] — angle-axis, quaternion, Euler ZYX, T_ω, unwrapping.
//! * [`trajectory`] — references returning value and derivatives together.
//! * [`control`] — the lab's controllers behind one trait.
//! * [`sim`] — the simulated arm.
//! * [`experiment`] — exercise presets, the offline runner, logs and plots.
//! * [`node`] — what the ROS nodes do that needs no ROS, one concern per
//!   file: input checks and the joint map, markers, the step clock, the
//!   control endpoint, live settings and their dynamic_reconfigure tables,
//!   the RViz target handle, the TCPROS wire format, the simulator node's
//!   setup, the watchdogs, cycle statistics.
//! * `cli` (feature `cli`, on by default) — the `task_space_control`
//!   command line (clap); without the feature the library has no clap.
//! * `ros` (feature `ros`) — the ROS 1 nodes as a library: `ros::sim_node`,
//!   `ros::controller_node` (and `controller_node::run_with` for a law of
//!   your own), their TCPROS lane; its files mirror [`node`]'s. Without the
//!   feature the library has no ROS dependency.
//!
//! ## Dynamics
//!
//! A [`Model`] is built once from URDF; a [`Data`] holds every buffer the
//! algorithms write, so calling them allocates nothing. RNEA and ABA are
//! inverses of each other:
//!
//! ```
//! use task_space_control::{algorithms, Data, Model};
//!
//! let model = Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/ur5.urdf"))?;
//! let mut data = Data::new(&model);
//! let (q, v, a) = ([0.0, -1.0, 1.0, 0.5, 0.0, 0.5], [0.3; 6], [1.0; 6]);
//! algorithms::rnea(&model, &mut data, &q, &v, &a)?;
//! let tau = data.tau.clone();
//! algorithms::aba(&model, &mut data, &q, &v, tau.as_slice())?;
//! assert!(data.ddq.iter().zip(&a).all(|(x, y)| (x - y).abs() < 1e-9));
//! # Ok::<(), task_space_control::Error>(())
//! ```
//!
//! ## An exercise, offline
//!
//! A preset (the lab's exercise), changed with the runner's `--set` names,
//! run to its end; [`experiment::metrics`] gives what `metrics.json` holds:
//!
//! ```
//! use task_space_control::experiment::{metrics, Experiment, ExperimentConfig};
//!
//! let mut config = ExperimentConfig::preset("2.1")?;
//! config.set("duration=1.5")?;
//! let model = task_space_control::model::load_model(None)?; // the built-in UR5
//! let mut exp = Experiment::new(model, config)?;
//! let mut log = exp.new_log()?;
//! let outcome = exp.run(&mut log, |_, _| {});
//! assert!(outcome.diverged.is_none());
//! let m = metrics::compute_default(&log)?;
//! assert!(m.position_error.norm.steady_state < 0.005, "{} m", m.position_error.norm.steady_state);
//! # Ok::<(), task_space_control::Error>(())
//! ```
//!
//! ## A law of your own
//!
//! Implement [`control::Controller`] and hand it to
//! [`experiment::Experiment::with_controller`]: the runner gives it the
//! task state (kinematics, Jacobians, M, h) and the reference every tick.
//! Here a joint PD around the start posture with h compensated, which holds
//! the arm while the preset's reference moves away. (Its damping is small:
//! the UR5's last link is light, and the semi-implicit step holds a joint
//! damping d only while d·dt < 2m; with d = 40 this run diverges in a
//! tenth of a second. [`experiment::step_check`] tells the largest value.)
//!
//! ```
//! use task_space_control::control::{Controller, TaskReference, TaskState};
//! use task_space_control::experiment::{Experiment, ExperimentConfig};
//! use task_space_control::{Model, Result};
//!
//! struct Hold { q0: Vec<f64> }
//!
//! impl Controller for Hold {
//!     fn name(&self) -> &'static str { "hold" }
//!     fn start(&mut self, _model: &Model, s: &TaskState) -> Result<()> {
//!         self.q0.copy_from_slice(s.q.as_slice());
//!         Ok(())
//!     }
//!     fn compute(&mut self, _model: &Model, s: &TaskState, _r: &TaskReference, tau: &mut [f64]) -> Result<()> {
//!         for i in 0..tau.len() {
//!             tau[i] = s.data.nle[i] + 400.0 * (self.q0[i] - s.q[i]) - 0.1 * s.v[i];
//!         }
//!         Ok(())
//!     }
//! }
//!
//! let config = ExperimentConfig::preset("2.1")?;
//! let model = task_space_control::model::load_model(None)?;
//! let q0 = config.q0.clone();
//! let law = Box::new(Hold { q0: vec![0.0; model.nv] });
//! let mut exp = Experiment::with_controller(model, config, law)?;
//! let mut log = exp.new_log()?;
//! let outcome = exp.run(&mut log, |_, _| {});
//! assert!(outcome.diverged.is_none());
//! let q_end = exp.task().q.clone();
//! assert!(q_end.iter().zip(&q0).all(|(a, b)| (a - b).abs() < 1e-9));
//! # Ok::<(), task_space_control::Error>(())
//! ```
//!
//! `examples/cartesian_impedance.rs` is a complete law written this way.
#![allow(non_snake_case)]
// `!(x > 0.0)` is how a NaN goes to the refusing branch, throughout.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
#![warn(missing_docs)]

pub mod algorithms;
#[cfg(feature = "cli")]
pub mod cli;
pub mod control;
pub mod error;
pub mod experiment;
pub mod model;
pub mod node;
pub mod orientation;
pub mod parse;
#[cfg(feature = "ros")]
pub mod ros;
pub mod sim;
pub mod spatial;
pub mod trajectory;

pub use error::{Error, Result};
pub use model::{Data, FrameId, JointId, Model};
