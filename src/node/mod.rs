//! What the ROS nodes do that needs no ROS, one concern per file; the ROS
//! side (`ros`, feature `ros`) only converts messages and parameters to
//! and from these and mirrors this layout.
//!
//! * [`input`] — the checks on what a node receives: joint states matched
//!   by name ([`input::JointMap`]), refusals by class ([`input::InputKind`],
//!   [`input::InputError`], counted in `~status` by [`input::Refusals`]),
//!   the sanity bounds on a state ([`input::StateBounds`]) and on a
//!   simulator step ([`input::StepGuard`]), `/wrench` ([`input::check_wrench`]).
//! * [`markers`] — `/ee_ref` and `/arrow` as plain data.
//! * [`clock`] — simulated time in message stamps ([`clock::StepClock`]).
//! * [`command`] — a `/command` joint state and its impedance torque.
//! * [`endpoint`] — the controller node's work for one joint state
//!   ([`endpoint::ControlEndpoint`]).
//! * [`settings`] — the one validation path of a setting changed while
//!   running ([`settings::apply_setting`]).
//! * [`reconfigure`] — the dynamic_reconfigure tables (controller gains,
//!   the simulator's external force) and their parameter descriptions.
//! * [`param_sync`] — the user's settings and the private parameters the
//!   node writes, kept in step ([`param_sync::ParamSync`]).
//! * [`target_handle`] — the RViz target handle (interactive marker): its
//!   look, its pose, the server's protocol state.
//! * [`tcpros`] — the TCPROS wire format (connection headers, framed
//!   messages) and the checks on raw message bytes.
//! * [`sim_setup`] — what the simulator node starts from
//!   ([`sim_setup::SimSetup`]).
//! * [`watchdog`] — the watchdogs on the nodes' input streams.
//! * [`cycle_stats`] — the simulator node's loop timing for the speed bench
//!   (and, per window, for its diagnostics).
//! * [`diagnostics`] — the nodes' `/diagnostics` statuses, one per concern,
//!   and their thresholds.
//! * [`options`] — the nodes' own private parameters, one table
//!   ([`options::OPTIONS`]) for what they accept, their defaults and the
//!   docs.
//! * [`master_watch`] — the ROS master gone and back: when to register
//!   again, what to register and what is stale ([`master_watch::plan`]),
//!   what the node reports ([`master_watch::MasterStatus`]).
//! * [`realtime`] — `~realtime_priority`: SCHED_FIFO for the loop thread
//!   and locked memory, asked for, allowed and reported
//!   ([`realtime::Realtime`]).

pub mod clock;
pub mod command;
pub mod cycle_stats;
pub mod diagnostics;
pub mod endpoint;
pub mod input;
pub mod markers;
pub mod master_watch;
pub mod options;
pub mod param_sync;
pub mod realtime;
pub mod reconfigure;
pub mod settings;
pub mod sim_setup;
pub mod target_handle;
pub mod tcpros;
pub mod watchdog;
