//! dynamic_reconfigure's ROS 1 protocol, so that `dynparam` and
//! `dynamic_reconfigure.client` work against the nodes:
//!
//! * `~parameter_descriptions` (dynamic_reconfigure/ConfigDescription,
//!   latched): one root group `Default` (id 0, parent 0) with every
//!   parameter, its type, description and enum `edit_method`, and min, max
//!   and defaults as Configs;
//! * `~parameter_updates` (dynamic_reconfigure/Config, latched): the values
//!   in force, after every change (also one made by `rosparam set`);
//! * `~set_parameters` (dynamic_reconfigure/Reconfigure): the changed
//!   values in, the configuration in force out. The service thread hands
//!   the request to the node's loop, which applies it between two ticks
//!   and answers.
//!
//! The parameter tables and the checks are the library's
//! (`task_space_control::reconfigure`); this is only the ROS plumbing.

use std::collections::BTreeMap;
use std::sync::{mpsc, Mutex};
use std::time::Duration;

use crate::experiment::ExperimentConfig;
use crate::node::param_sync::{param_text, ParamRead, ParamSync};
use crate::node::reconfigure::{ArmImperfections, ControllerParams, ExternalForce, ParamSpec, ParamValue, FORCE_PARAMS, ROOT_GROUP};
use crate::sim::SimConfig;
use crate::Model;
use rosrust_msg::dynamic_reconfigure::{
    BoolParameter, Config, ConfigDescription, DoubleParameter, Group, GroupState, IntParameter, ParamDescription, Reconfigure,
    ReconfigureRes, StrParameter,
};

/// How long the service waits for the node's loop to answer.
const ANSWER_TIMEOUT: Duration = Duration::from_secs(5);

/// A Config of `values`, with the root group's state.
pub fn config_msg(values: &[(String, ParamValue)]) -> Config {
    let mut c = Config { groups: vec![GroupState { name: ROOT_GROUP.into(), state: true, id: 0, parent: 0 }], ..Default::default() };
    for (name, v) in values {
        let name = name.clone();
        match v {
            ParamValue::Bool(value) => c.bools.push(BoolParameter { name, value: *value }),
            ParamValue::Int(value) => c.ints.push(IntParameter { name, value: *value }),
            ParamValue::Double(value) => c.doubles.push(DoubleParameter { name, value: *value }),
            ParamValue::Str(value) => c.strs.push(StrParameter { name, value: value.clone() }),
        }
    }
    c
}

/// The values a Config carries (its groups are ignored: there is one).
pub fn values_of(c: &Config) -> Vec<(String, ParamValue)> {
    let mut out: Vec<(String, ParamValue)> = Vec::new();
    out.extend(c.bools.iter().map(|p| (p.name.clone(), ParamValue::Bool(p.value))));
    out.extend(c.ints.iter().map(|p| (p.name.clone(), ParamValue::Int(p.value))));
    out.extend(c.strs.iter().map(|p| (p.name.clone(), ParamValue::Str(p.value.clone()))));
    out.extend(c.doubles.iter().map(|p| (p.name.clone(), ParamValue::Double(p.value))));
    out
}

/// The ConfigDescription of `specs`.
pub fn description_msg(specs: &[ParamSpec]) -> ConfigDescription {
    let pick =
        |f: fn(&ParamSpec) -> &ParamValue| -> Vec<(String, ParamValue)> { specs.iter().map(|s| (s.name.clone(), f(s).clone())).collect() };
    let parameters = specs
        .iter()
        .map(|s| ParamDescription {
            name: s.name.clone(),
            type_: s.kind.as_str().into(),
            level: 0,
            description: s.description.clone(),
            edit_method: s.edit_method(),
        })
        .collect();
    ConfigDescription {
        groups: vec![Group { name: ROOT_GROUP.into(), type_: String::new(), parameters, parent: 0, id: 0 }],
        max: config_msg(&pick(|s| &s.max)),
        min: config_msg(&pick(|s| &s.min)),
        dflt: config_msg(&pick(|s| &s.default)),
    }
}

/// A `~set_parameters` call waiting for the node's loop.
pub struct Request {
    /// The values the caller changes.
    pub changes: Vec<(String, ParamValue)>,
    reply: mpsc::SyncSender<Config>,
}

impl Request {
    /// Answers with the values in force.
    pub fn reply(self, values: &[(String, ParamValue)]) {
        // The caller may have given up (timeout): nothing to do then.
        let _ = self.reply.send(config_msg(values));
    }
}

/// The server's topics and service.
pub struct Server {
    descriptions: rosrust::Publisher<ConfigDescription>,
    updates: rosrust::Publisher<Config>,
    // Before the service: forgotten before it is unregistered.
    _owned: super::master_link::Ownership,
    _service: rosrust::Service,
    requests: mpsc::Receiver<Request>,
    node: &'static str,
}

impl Server {
    /// Advertises the topics (publishing `specs` and `values`), then the
    /// service.
    pub fn new(node: &'static str, specs: &[ParamSpec], values: &[(String, ParamValue)]) -> Result<Self, String> {
        let adv = |e: rosrust::error::Error, t: &str| format!("cannot advertise {t}: {e}");
        let mut descriptions =
            rosrust::publish::<ConfigDescription>("~parameter_descriptions", 1).map_err(|e| adv(e, "~parameter_descriptions"))?;
        descriptions.set_latching(true);
        let mut updates = rosrust::publish::<Config>("~parameter_updates", 10).map_err(|e| adv(e, "~parameter_updates"))?;
        updates.set_latching(true);
        let (tx, requests) = mpsc::channel::<Request>();
        let tx = Mutex::new(tx);
        // Registered again with a restarted master (`ros::master_link`).
        let owned = super::master_link::own_service("~set_parameters");
        let service = rosrust::service::<Reconfigure, _>("~set_parameters", move |req| {
            let (reply, answer) = mpsc::sync_channel(1);
            let request = Request { changes: values_of(&req.config), reply };
            tx.lock().map_err(|_| format!("{node}: the server is gone"))?.send(request).map_err(|_| format!("{node} is stopping"))?;
            match answer.recv_timeout(ANSWER_TIMEOUT) {
                Ok(config) => Ok(ReconfigureRes { config }),
                Err(_) => Err(format!("{node} did not answer within {} s", ANSWER_TIMEOUT.as_secs())),
            }
        })
        .map_err(|e| format!("cannot advertise ~set_parameters: {e}"))?;
        let mut s = Self { descriptions, updates, _owned: owned, _service: service, requests, node };
        s.describe(specs);
        s.update(values);
        Ok(s)
    }

    /// Publishes the parameters' description.
    pub fn describe(&mut self, specs: &[ParamSpec]) {
        if let Err(e) = self.descriptions.send(description_msg(specs)) {
            rosrust::ros_warn!("{}: cannot publish ~parameter_descriptions: {}", self.node, e);
        }
    }

    /// Publishes the values in force.
    pub fn update(&mut self, values: &[(String, ParamValue)]) {
        if let Err(e) = self.updates.send(config_msg(values)) {
            rosrust::ros_warn!("{}: cannot publish ~parameter_updates: {}", self.node, e);
        }
    }

    /// A waiting `~set_parameters` call, if any (never blocks).
    pub fn next_request(&self) -> Option<Request> {
        self.requests.try_recv().ok()
    }
}

/// The settings part of the private parameters: every one but `options`
/// (the node's own) and the diagnostics' thresholds
/// ([`crate::node::diagnostics::THRESHOLDS`]).
pub fn settings_part(params: &BTreeMap<String, ParamRead>, options: &[&str]) -> BTreeMap<String, ParamRead> {
    params
        .iter()
        .filter(|(k, _)| !options.contains(&k.as_str()) && !crate::node::diagnostics::is_threshold(k))
        .map(|(k, v)| (k.clone(), v.clone()))
        .collect()
}

/// `controller_node`'s live settings: its private parameters and its
/// dynamic_reconfigure server, in step. Changes from either go through
/// [`ParamSync`] (each validated, refused by name); after the node's switch
/// (or none) [`ControllerSettings::settle`] writes the values in force to
/// the private parameters, publishes them on `~parameter_updates` and
/// answers the `~set_parameters` calls.
pub struct ControllerSettings {
    node: &'static str,
    sync: ParamSync,
    table: ControllerParams,
    joint_names: Vec<String>,
    described: ExperimentConfig,
    server: Server,
    pending: Vec<Request>,
    params: BTreeMap<String, ParamRead>,
}

impl ControllerSettings {
    /// From the node's settings parameters (`params`, see
    /// [`settings_part`]): the first configuration and the refusals.
    pub fn start(
        node: &'static str,
        model: &Model,
        default_exercise: &str,
        node_defaults: BTreeMap<String, String>,
        params: &BTreeMap<String, ParamRead>,
    ) -> Result<(Self, ExperimentConfig, Vec<String>), String> {
        let mut sync = ParamSync::new(default_exercise, model, node_defaults).map_err(|e| e.to_string())?;
        let applied = sync.start(params);
        let defaults = sync.defaults();
        let joint_names = model.joint_names().to_vec();
        let table = ControllerParams::new(&joint_names, &defaults);
        let server = Server::new(node, table.specs(), &table.values(&applied.config))?;
        let s = Self { node, sync, table, joint_names, described: defaults, server, pending: Vec::new(), params: params.clone() };
        Ok((s, applied.config, applied.refused))
    }

    /// The parameters read again: the configuration to switch to if the
    /// user changed one (None: nothing changed), and the refusals.
    pub fn from_params(&mut self, params: &BTreeMap<String, ParamRead>) -> (Option<ExperimentConfig>, Vec<String>) {
        self.params = params.clone();
        let changes = self.sync.changed(params);
        if changes.is_empty() {
            return (None, Vec::new());
        }
        let a = self.sync.apply(&changes);
        (Some(a.config), a.refused)
    }

    /// The waiting `~set_parameters` calls: the configuration to switch to
    /// (None: no call), and the refusals. The calls are answered by
    /// [`ControllerSettings::settle`].
    pub fn from_requests(&mut self) -> (Option<ExperimentConfig>, Vec<String>) {
        let mut refused = Vec::new();
        let mut any = false;
        while let Some(request) = self.server.next_request() {
            any = true;
            let (settings, bad) = self.table.settings(self.sync.config(), &request.changes);
            refused.extend(bad);
            let changes: Vec<(String, ParamRead)> = settings.into_iter().map(|(k, v)| (k, Ok(v))).collect();
            refused.extend(self.sync.apply(&changes).refused);
            self.pending.push(request);
        }
        (any.then(|| self.sync.config().clone()), refused)
    }

    /// After the switch to the last configuration (or none): `in_force` is
    /// what runs. Writes it to the private parameters (those that differ),
    /// publishes it, answers the waiting calls, and describes the new
    /// preset's defaults if the exercise changed.
    pub fn settle(&mut self, in_force: &ExperimentConfig) {
        self.sync.settled(in_force);
        for (name, value) in self.sync.to_write(in_force, &self.params) {
            let written = rosrust::param(&format!("~{name}")).map(|p| p.set(&value));
            match written {
                Some(Ok(())) => {
                    if let Some(text) = param_text(&value) {
                        self.params.insert(name, Ok(text));
                    }
                }
                Some(Err(e)) => {
                    rosrust::ros_warn!("{}: cannot write ~{}: {}", self.node, name, e);
                }
                None => {
                    rosrust::ros_warn!("{}: cannot resolve ~{}", self.node, name);
                }
            }
        }
        let defaults = self.sync.defaults();
        if defaults != self.described {
            self.table = ControllerParams::new(&self.joint_names, &defaults);
            self.server.describe(self.table.specs());
            self.described = defaults;
        }
        let values = self.table.values(in_force);
        self.server.update(&values);
        for request in self.pending.drain(..) {
            request.reply(&values);
        }
    }
}

/// `sim_node`'s live settings as a dynamic_reconfigure server: the
/// external force and the arm's imperfections.
pub struct SimSettings {
    server: Server,
    specs: Vec<ParamSpec>,
    force: ExternalForce,
    arm: ArmImperfections,
}

/// What the `~set_parameters` calls asked of `sim_node`.
#[derive(Debug, Default)]
pub struct SimChanges {
    /// The force to apply from now on, if one changed it.
    pub force: Option<[f64; 3]>,
    /// The simulator's settings with new imperfections, if one changed
    /// them (each checked on its own; the simulator's own check follows).
    pub sim: Option<SimConfig>,
    /// The refusals, each naming the parameter.
    pub refused: Vec<String>,
}

impl SimSettings {
    /// Serves `initial` (the preset's force, N, world frame; magnitudes up
    /// to `max_wrench` N) and the imperfections of `sim` (a model of `nv`
    /// joints).
    pub fn new(node: &'static str, initial: [f64; 3], max_wrench: f64, sim: &SimConfig, nv: usize) -> Result<Self, String> {
        let force = ExternalForce::from_force(initial);
        let arm = ArmImperfections::new(sim, nv);
        let mut specs = ExternalForce::specs(&force, max_wrench);
        specs.extend_from_slice(arm.specs());
        let server = Server::new(node, &specs, &Self::all_values(&force, &arm, sim))?;
        Ok(Self { server, specs, force, arm })
    }

    fn all_values(force: &ExternalForce, arm: &ArmImperfections, sim: &SimConfig) -> Vec<(String, ParamValue)> {
        let mut v = force.values();
        v.extend(arm.values(sim));
        v
    }

    /// The waiting `~set_parameters` calls, on a simulator whose settings
    /// are `sim`. `apply` is handed the new settings (when the
    /// imperfections changed) and gives the settings in force after it
    /// (the simulator keeps its own when it refuses, saying why); the calls
    /// are answered with what is in force.
    pub fn poll(&mut self, sim: &SimConfig, mut apply: impl FnMut(SimConfig) -> (SimConfig, Option<String>)) -> SimChanges {
        let mut out = SimChanges::default();
        let mut in_force = sim.clone();
        while let Some(request) = self.server.next_request() {
            for (name, _) in &request.changes {
                if !self.specs.iter().any(|s| &s.name == name) {
                    out.refused.push(format!("unknown parameter `{name}` refused"));
                }
            }
            let forces: Vec<(String, ParamValue)> =
                request.changes.iter().filter(|(n, _)| FORCE_PARAMS.contains(&n.as_str())).cloned().collect();
            let (force, bad) = self.force.with_changes(&self.specs, &forces);
            out.refused.extend(bad);
            if force != self.force {
                out.force = Some(force.force());
            }
            self.force = force;
            let (next, bad) = self.arm.with_changes(&in_force, &request.changes);
            out.refused.extend(bad);
            if next != in_force {
                let (kept, why) = apply(next);
                out.refused.extend(why);
                if kept != in_force {
                    out.sim = Some(kept.clone());
                }
                in_force = kept;
            }
            let values = Self::all_values(&self.force, &self.arm, &in_force);
            self.server.update(&values);
            request.reply(&values);
        }
        out
    }

    /// The force in force is now `f` (from `/wrench`), on a simulator
    /// whose settings are `sim`: shown as such.
    pub fn follow(&mut self, f: [f64; 3], sim: &SimConfig) {
        let mut force = ExternalForce::from_force(f);
        if !force.on {
            // Off, keeping the magnitude and direction for the next on.
            force = ExternalForce { on: false, ..self.force.clone() };
        }
        if force != self.force {
            self.force = force;
            let values = Self::all_values(&self.force, &self.arm, sim);
            self.server.update(&values);
        }
    }
}
