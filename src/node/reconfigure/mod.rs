//! The nodes' live parameters as dynamic_reconfigure shows them, as plain
//! Rust: the ROS side (`src/ros/reconfigure.rs`) turns these into
//! dynamic_reconfigure's messages.
//!
//! * [`ParamSpec`] / [`ParamValue`] — one dynamic_reconfigure parameter
//!   (type, min, max, default, description, the enum choices) and a value;
//!   [`ParamSpec::edit_method`] is the enum text the Python client `eval`s.
//! * [`ControllerParams`] — `controller_node`'s table, from the model (the
//!   postural gains per joint, by joint name) and the preset in force:
//!   [`ControllerParams::values`] (configuration → values) and
//!   [`ControllerParams::settings`] (changed values → the runner's
//!   `--set NAME=VALUE` settings, refused by name when out of range or of
//!   the wrong type).
//! * [`ExternalForce`] — `sim_node`'s push (on/off, magnitude, direction).
//! * [`ArmImperfections`] — `sim_node`'s real arm's imperfections (the
//!   runner's `payload` … `delay_steps`), changed on the running simulator.
//!
//! The settings these give are kept in step with the private ROS
//! parameters by [`crate::node::param_sync::ParamSync`].
//!
//! The names, and the runner's setting each one changes:
//!
//! | dynamic_reconfigure | `--set` / `~param` |
//! |---|---|
//! | `exercise` | `exercise` (the preset) |
//! | `controller` | `controller` |
//! | `kx_x`, `kx_y`, `kx_z` | `kx=[x,y,z]` (translation stiffness; fzi: `trans_x`…) |
//! | `dx_x`, `dx_y`, `dx_z` | `dx=[x,y,z]` (translation damping) |
//! | `ko_x`, `ko_y`, `ko_z` | `ko=[x,y,z]` (rotation stiffness; fzi: `rot_x`…) |
//! | `do_x`, `do_y`, `do_z` | `do=[x,y,z]` (rotation damping) |
//! | `kq_<joint>`, `dq_<joint>` | `kq`, `dq`, one entry per joint in model order |
//! | `kp_<joint>`, `kd_<joint>` | `kp`, `kd` (1.3's joint PD), likewise |
//! | `rho`, `pseudo_inverse`, `null_space`, `torque_limits` | the same names |
//! | `torque_rate_limit` | `torque_rate_limit` (0 = `none`) |
//!
//! On `sim_node`, beside the force: `payload`, `payload_com`,
//! `joint_damping`, `joint_friction`, `armature`, `noise_q`, `noise_qd`,
//! `seed`, `delay_steps`, the runner's settings of the same names (a
//! per-joint list and `payload_com` as the `--set` text).

mod controller;
mod description;
mod external_force;
mod imperfections;

pub use controller::ControllerParams;
pub(crate) use controller::{joint_gain, null_space_name, pseudo_inverse_name};
pub use description::{EnumChoice, ParamSpec, ParamType, ParamValue, ROOT_GROUP};
pub use external_force::{ExternalForce, FORCE_PARAMS};
pub use imperfections::{ArmImperfections, MAX_NOISE, MAX_PAYLOAD, MAX_SEED};
