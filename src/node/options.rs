//! The nodes' own private parameters (`~name`): what each node accepts
//! besides the settings of its run (the runner's `--set` names, for
//! `sim_node` [`SIM_SETTINGS`](super::sim_setup::SIM_SETTINGS)) and the
//! diagnostics' thresholds ([`THRESHOLDS`](super::diagnostics::THRESHOLDS)).
//!
//! [`OPTIONS`] is the one table: the nodes accept exactly its names
//! ([`names`], [`is_option`]), read their defaults from its constants, and
//! docs/ros.md's table of them is generated from it
//! (`tests/integration/docs_tables.rs`).

use std::sync::LazyLock;

use super::input::StateBounds;

/// Which node takes an option.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Nodes {
    /// `sim_node` only.
    Sim,
    /// `controller_node` only.
    Controller,
    /// Both, with the same meaning.
    Both,
}

impl Nodes {
    /// Whether `node` takes an option of these nodes.
    pub fn has(self, node: Node) -> bool {
        matches!((self, node), (Nodes::Both, _) | (Nodes::Sim, Node::Sim) | (Nodes::Controller, Node::Controller))
    }

    /// The column of the docs' table.
    pub fn label(self) -> &'static str {
        match self {
            Nodes::Sim => "sim_node",
            Nodes::Controller => "controller_node",
            Nodes::Both => "both",
        }
    }
}

/// One of the two nodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Node {
    /// `sim_node`.
    Sim,
    /// `controller_node`.
    Controller,
}

/// An option's default.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DefaultValue {
    /// A number, with its unit ("" for none).
    Num(f64, &'static str),
    /// A text (a mode, a path, a boolean).
    Text(&'static str),
    /// What the node works out when the parameter is not given.
    Computed(&'static str),
}

impl DefaultValue {
    /// The default as the docs show it.
    pub fn show(&self) -> String {
        match *self {
            DefaultValue::Num(x, "") => format!("`{x}`"),
            DefaultValue::Num(x, unit) => format!("`{x}` {unit}"),
            DefaultValue::Text("") => "none".to_string(),
            DefaultValue::Text(t) => format!("`{t}`"),
            DefaultValue::Computed(t) => t.to_string(),
        }
    }
}

/// A node option: `~name`, the nodes that take it, its default, what it does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NodeOption {
    /// The private parameter's name (without `~`).
    pub name: &'static str,
    /// The nodes that take it.
    pub nodes: Nodes,
    /// Its default.
    pub default: DefaultValue,
    /// What it does.
    pub what: &'static str,
}

/// `~display_rate` (Hz).
pub const DISPLAY_RATE: f64 = 30.0;
/// sim_node's `~min_subscribers`.
pub const SIM_MIN_SUBSCRIBERS: f64 = 1.0;
/// controller_node's `~min_subscribers`.
pub const CONTROLLER_MIN_SUBSCRIBERS: f64 = 0.0;
/// `~resend_timeout` (s).
pub const RESEND_TIMEOUT: f64 = 0.25;
/// `~watchdog_timeout` (s).
pub const WATCHDOG_TIMEOUT: f64 = 0.1;
/// `~watchdog_damping` (N·m·s/rad).
pub const WATCHDOG_DAMPING: f64 = 10.0;
/// `~real_time_factor` (0: as fast as the loop goes).
pub const REAL_TIME_FACTOR: f64 = 0.0;
/// `~max_wrench` (N): the lab pushes with 200 N.
pub const MAX_WRENCH: f64 = 500.0;
/// `~max_joint_position` (rad).
pub const MAX_JOINT_POSITION: f64 = StateBounds::DEFAULT.max_joint_position;
/// `~max_joint_velocity` (rad/s).
pub const MAX_JOINT_VELOCITY: f64 = StateBounds::DEFAULT.max_joint_velocity;
/// `~status_period` (s).
pub const STATUS_PERIOD: f64 = 1.0;
/// `~target_duration` (s).
pub const TARGET_DURATION: f64 = 2.0;
/// `~error_every` (states).
pub const ERROR_EVERY: f64 = 10.0;
/// `~poll_period` (s).
pub const POLL_PERIOD: f64 = 0.1;
/// `~state_timeout` (s).
pub const STATE_TIMEOUT: f64 = 0.05;
/// `~spin_us` on a machine with more than one CPU (µs).
pub const SPIN_US: f64 = 50.0;

use DefaultValue::{Computed, Num, Text};
use Nodes::{Both, Controller, Sim};

/// Every node option, in the order the docs show them.
pub const OPTIONS: &[NodeOption] = &[
    NodeOption {
        name: "mode",
        nodes: Both,
        default: Text("lockstep"),
        what: "`lockstep`: state k out, the command answering it in, one step (deterministic); `realtime`: steps on a 1 kHz wall clock, the last command held",
    },
    NodeOption {
        name: "sim",
        nodes: Controller,
        default: Text("standalone"),
        what: "`standalone`: sim_node simulates the arm; `in_process`: the controller simulates it itself",
    },
    NodeOption { name: "simulate", nodes: Controller, default: Text("false"), what: "`true`: as `~sim in_process`" },
    NodeOption { name: "steps", nodes: Both, default: Text(""), what: "the run ends after this many steps" },
    NodeOption { name: "duration", nodes: Sim, default: Text(""), what: "the run ends after this many simulated seconds (without `~steps`)" },
    NodeOption {
        name: "real_time_factor",
        nodes: Both,
        default: Num(REAL_TIME_FACTOR, ""),
        what: "lockstep: at most this many simulated seconds per wall-clock second (0: as fast as the loop goes)",
    },
    NodeOption {
        name: "min_subscribers",
        nodes: Sim,
        default: Num(SIM_MIN_SUBSCRIBERS, ""),
        what: "lockstep: the run starts once `/joint_states` has this many subscribers (and `/command` a publisher)",
    },
    NodeOption {
        name: "min_subscribers",
        nodes: Controller,
        default: Num(CONTROLLER_MIN_SUBSCRIBERS, ""),
        what: "in-process lockstep: the run starts once `/joint_states` has this many subscribers",
    },
    NodeOption {
        name: "resend_timeout",
        nodes: Sim,
        default: Num(RESEND_TIMEOUT, "s"),
        what: "lockstep: a state not answered within this is sent again (the controller answers a repeat without ticking again)",
    },
    NodeOption {
        name: "watchdog_timeout",
        nodes: Sim,
        default: Num(WATCHDOG_TIMEOUT, "s"),
        what: "realtime: no `/command` for this long and the watchdog holds the arm with g(q) − d q̇",
    },
    NodeOption { name: "watchdog_damping", nodes: Sim, default: Num(WATCHDOG_DAMPING, "N·m·s/rad"), what: "the watchdog's d" },
    NodeOption {
        name: "state_timeout",
        nodes: Controller,
        default: Num(STATE_TIMEOUT, "s"),
        what: "no joint state for this long: `stale`, no command goes out, the controller restarts from the next state",
    },
    NodeOption {
        name: "target_duration",
        nodes: Controller,
        default: Num(TARGET_DURATION, "s"),
        what: "a `~target` pose is reached along a minimum-jerk path of this duration",
    },
    NodeOption {
        name: "error_every",
        nodes: Controller,
        default: Num(ERROR_EVERY, ""),
        what: "`/tracking_error` and `/orientation_error` every this many states",
    },
    NodeOption {
        name: "poll_period",
        nodes: Controller,
        default: Num(POLL_PERIOD, "s"),
        what: "how often the private parameters are read for changes (`rosparam set`)",
    },
    NodeOption { name: "display_rate", nodes: Both, default: Num(DISPLAY_RATE, "Hz"), what: "the RViz markers' rate" },
    NodeOption { name: "status_period", nodes: Both, default: Num(STATUS_PERIOD, "s"), what: "a `~status` at most this often, when a count changed" },
    NodeOption {
        name: "max_wrench",
        nodes: Both,
        default: Num(MAX_WRENCH, "N"),
        what: "a `/wrench` (or dynamic_reconfigure force) above it, or not finite, is refused (controller_node: in-process)",
    },
    NodeOption {
        name: "max_joint_position",
        nodes: Both,
        default: Num(MAX_JOINT_POSITION, "rad"),
        what: "a joint state beyond it is refused by the controller; a step that would reach it is refused by the simulator",
    },
    NodeOption { name: "max_joint_velocity", nodes: Both, default: Num(MAX_JOINT_VELOCITY, "rad/s"), what: "likewise for the joint velocities" },
    NodeOption {
        name: "urdf_file",
        nodes: Both,
        default: Text(""),
        what: "the robot's URDF; else `/robot_description`, else the preset's `urdf:`, else the built-in UR5",
    },
    NodeOption {
        name: "stats_file",
        nodes: Both,
        default: Text(""),
        what: "the run's timing written there as JSON at its end (the speed bench's figures)",
    },
    NodeOption {
        name: "spin_us",
        nodes: Both,
        default: Computed("`50` µs, `0` on one CPU"),
        what: "how long a loop polls its sockets before it blocks",
    },
    NodeOption {
        name: "lanes",
        nodes: Both,
        default: Text("true"),
        what: "the hot topics on the nodes' own TCPROS lanes; `false`: through rosrust's publishers and subscribers ([transport.md](transport.md))",
    },
    NodeOption {
        name: "realtime_priority",
        nodes: Both,
        default: Num(0.0, ""),
        what: "the loop thread alone under SCHED_FIFO at this priority (1–99), the process's memory locked; `0`: off; read at the start, the outcome in `/diagnostics` ([real-time scheduling](#real-time-scheduling))",
    },
    NodeOption {
        name: "tcpros_lane",
        nodes: Both,
        default: Computed("set by the node"),
        what: "where the node's lanes listen (host, port per topic), announced for its peers; not an input",
    },
];

static SIM_NAMES: LazyLock<Vec<&'static str>> = LazyLock::new(|| collect(Node::Sim));
static CONTROLLER_NAMES: LazyLock<Vec<&'static str>> = LazyLock::new(|| collect(Node::Controller));

fn collect(node: Node) -> Vec<&'static str> {
    let mut names: Vec<&'static str> = OPTIONS.iter().filter(|o| o.nodes.has(node)).map(|o| o.name).collect();
    names.dedup();
    names
}

/// The options `node` takes, in the table's order.
pub fn names(node: Node) -> &'static [&'static str] {
    match node {
        Node::Sim => &SIM_NAMES,
        Node::Controller => &CONTROLLER_NAMES,
    }
}

/// Whether `name` is an option of `node`.
pub fn is_option(node: Node, name: &str) -> bool {
    names(node).contains(&name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_node_takes_its_options_once_and_no_other() {
        let sim = names(Node::Sim);
        let ctl = names(Node::Controller);
        for list in [sim, ctl] {
            let mut sorted = list.to_vec();
            sorted.sort_unstable();
            sorted.dedup();
            assert_eq!(sorted.len(), list.len(), "a name twice: {list:?}");
        }
        assert!(is_option(Node::Sim, "watchdog_timeout") && !is_option(Node::Controller, "watchdog_timeout"));
        assert!(is_option(Node::Controller, "state_timeout") && !is_option(Node::Sim, "state_timeout"));
        assert!(is_option(Node::Sim, "min_subscribers") && is_option(Node::Controller, "min_subscribers"));
        assert!(!is_option(Node::Sim, "kx") && !is_option(Node::Controller, "exercise"));
        assert!(is_option(Node::Sim, crate::node::realtime::PARAM) && is_option(Node::Controller, crate::node::realtime::PARAM));
        // A name with a row per node has one row for each, not both.
        for o in OPTIONS {
            let rows: Vec<_> = OPTIONS.iter().filter(|p| p.name == o.name).collect();
            if rows.len() > 1 {
                assert!(rows.iter().all(|r| r.nodes != Nodes::Both), "{}", o.name);
                assert_ne!(rows[0].nodes, rows[1].nodes, "{}", o.name);
            }
        }
    }

    #[test]
    fn defaults_show_with_their_units() {
        assert_eq!(DefaultValue::Num(0.25, "s").show(), "`0.25` s");
        assert_eq!(DefaultValue::Num(1.0, "").show(), "`1`");
        assert_eq!(DefaultValue::Text("").show(), "none");
        assert_eq!(DefaultValue::Text("lockstep").show(), "`lockstep`");
        assert_eq!(MAX_JOINT_POSITION, 100.0);
        assert_eq!(MAX_JOINT_VELOCITY, 1000.0);
    }
}
