//! The nodes and their ROS master: a helper thread that polls the master
//! (`getPid`, every 0.2 s) and, when a new master answers or the same one
//! after an outage, registers again everything the node owns and writes its
//! private parameters back. `node::master_watch` decides what to do; this
//! file makes the calls, through rosrust's public API (its `api::Master`
//! client with the node's caller id and slave URI, its parameter cache) and
//! the ROS slave API of the node itself over XML-RPC.
//!
//! What the node owns:
//!
//! * publications and rosrust's subscriptions: the node's own slave API
//!   (`getPublications`, `getSubscriptions`), what rosrust serves;
//! * the subscriptions of the TCPROS lanes (`tcpros::DirectSubscriber`
//!   registers itself with the master) and the services
//!   (dynamic_reconfigure's `~set_parameters`): recorded here by
//!   [`own_subscription`] and [`own_service`] while they exist; a service's
//!   `rosrpc://` URI, which rosrust keeps to itself, is read from the
//!   master it registered with;
//! * the private parameters: the node's view of them (rosrust's cache,
//!   which the master keeps current), kept while the master answers.
//!
//! With a new master the node writes back the private parameters it lacks,
//! registers the publications, services and subscriptions, subscribes to
//! parameter updates again and drops its parameter cache (a `paramUpdate`
//! to its own slave) so it reads the new master from then on. With the same
//! master back, and every 2 s while it stays, it compares the master's
//! registrations under its name with what it owns: what is missing is
//! registered, what the node does not own is removed as stale. What
//! happens is logged, and [`status`] reports it.

use std::collections::{BTreeMap, BTreeSet};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc, Mutex, MutexGuard};
use std::time::Instant;

use crate::node::master_watch::{
    missing_params, plan, MasterStatus, MasterWatch, Owned, Plan, Reconcile, ReconcileReport, Registered, POLL_PERIOD, POLL_TIMEOUT,
};
use rosrust::api::Master;
use xml_rpc::{Url, Value};

/// What [`status`] returns, written by the helper thread after each poll.
static STATUS: Mutex<Option<MasterStatus>> = Mutex::new(None);

/// [`settled`]: the master the node registered with at start is trusted.
static SETTLED: AtomicBool = AtomicBool::new(true);

/// Whether the master answers and knows the node (`MasterWatch::settled`):
/// false from a failed poll until the node has registered again. While
/// false, parameters missing on the master are not the user's doing.
pub fn settled() -> bool {
    SETTLED.load(Ordering::SeqCst)
}

/// The subscriptions of the lanes and the services, while they exist.
static REGISTRY: Mutex<Registry> = Mutex::new(Registry { next: 0, subscriptions: BTreeMap::new(), services: BTreeMap::new() });

struct Registry {
    next: u64,
    /// id → (topic, type)
    subscriptions: BTreeMap<u64, (String, String)>,
    /// id → (service, its URI once learnt)
    services: BTreeMap<u64, (String, Option<String>)>,
}

fn registry() -> MutexGuard<'static, Registry> {
    REGISTRY.lock().unwrap_or_else(|e| e.into_inner())
}

/// The node's state with its master, as of the last poll (None before the
/// helper thread started): for `/diagnostics` and `~status`.
pub fn status() -> Option<MasterStatus> {
    STATUS.lock().unwrap_or_else(|e| e.into_inner()).clone()
}

/// A registration the node owns, recorded for as long as this lives.
#[must_use = "the registration is forgotten when this is dropped"]
pub struct Ownership {
    id: u64,
}

impl Drop for Ownership {
    fn drop(&mut self) {
        let mut r = registry();
        r.subscriptions.remove(&self.id);
        r.services.remove(&self.id);
    }
}

/// Records a subscription the node registers with the master itself
/// (`topic` absolute, `msg_type` its type), to be registered again with a
/// new master. Take it before registering, so that the helper never sees
/// the registration without the ownership (it would take it for stale).
pub fn own_subscription(topic: &str, msg_type: &str) -> Ownership {
    let mut r = registry();
    r.next += 1;
    let id = r.next;
    r.subscriptions.insert(id, (topic.to_string(), msg_type.to_string()));
    Ownership { id }
}

/// Records a service of the node (`~name`, or absolute), before it is
/// advertised: its URI is read from the master once it is registered.
pub fn own_service(name: &str) -> Ownership {
    let node = rosrust::name();
    let name = match name.strip_prefix('~') {
        Some(private) => format!("{}/{}", node.trim_end_matches('/'), private.trim_start_matches('/')),
        None if name.starts_with('/') => name.to_string(),
        None => format!("{}/{}", rosrust::api::resolve::namespace().trim_end_matches('/'), name),
    };
    let mut r = registry();
    r.next += 1;
    let id = r.next;
    r.services.insert(id, (name, None));
    Ownership { id }
}

/// The helper thread; it stops when this is dropped (or at shutdown).
pub struct MasterLink {
    stop: Arc<AtomicBool>,
}

impl Drop for MasterLink {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
    }
}

/// What the helper thread works with.
struct Ctx {
    node: String,
    /// The node's name (caller id).
    name: String,
    /// The node's slave URI.
    uri: String,
    master_uri: String,
}

impl Ctx {
    fn master(&self) -> Result<Master, String> {
        Master::new(&self.master_uri, &self.name, &self.uri).map_err(|e| format!("master `{}`: {e}", self.master_uri))
    }
}

/// Starts the helper thread of the node `node` (rosrust initialised).
pub fn start(node: &str) -> Result<MasterLink, String> {
    let ctx = Ctx { node: node.to_string(), name: rosrust::name(), uri: rosrust::uri(), master_uri: rosrust::api::resolve::master() };
    let master: Url = ctx.master_uri.parse().map_err(|e| format!("ROS_MASTER_URI `{}`: {e}", ctx.master_uri))?;
    let stop = Arc::new(AtomicBool::new(false));
    let (tx, polls) = mpsc::channel();
    {
        let (stop, caller) = (Arc::clone(&stop), ctx.name.clone());
        std::thread::Builder::new()
            .name("master poll".into())
            .spawn(move || {
                while !stop.load(Ordering::SeqCst) {
                    if tx.send(get_pid(&master, &caller)).is_err() {
                        return;
                    }
                    std::thread::sleep(POLL_PERIOD);
                }
            })
            .map_err(|e| format!("cannot start the master poll thread: {e}"))?;
    }
    {
        let stop = Arc::clone(&stop);
        std::thread::Builder::new()
            .name("master link".into())
            .spawn(move || run(ctx, polls, stop))
            .map_err(|e| format!("cannot start the master link thread: {e}"))?;
    }
    Ok(MasterLink { stop })
}

/// The innermost cause of an XML-RPC client error (`Connection refused`),
/// which says more than the outer ones.
fn causes(e: &xml_rpc::error::Error) -> String {
    e.iter().last().map_or_else(|| e.to_string(), |c| c.to_string())
}

/// The master's pid, or why it did not say.
fn get_pid(master: &Url, caller_id: &str) -> Result<i32, String> {
    let reply: Result<(i32, String, i32), _> =
        xml_rpc::Client::new().map_err(|e| causes(&e))?.call(master, "getPid", (caller_id,)).map_err(|e| causes(&e))?;
    let (code, status, pid) = reply.map_err(|f| format!("getPid fault {}: {}", f.code, f.message))?;
    if code != 1 {
        return Err(format!("getPid refused: {status}"));
    }
    Ok(pid)
}

fn run(ctx: Ctx, polls: mpsc::Receiver<Result<i32, String>>, stop: Arc<AtomicBool>) {
    let origin = Instant::now();
    let mut watch = MasterWatch::new(&ctx.master_uri);
    // The node's private parameters as the master last had them.
    let mut params: Option<Value> = None;
    // The periodic comparison's last plan (a difference counts when two in
    // a row find it).
    let mut last_check: Option<Plan> = None;
    // When the services' URIs were last looked for.
    let mut learnt = f64::NEG_INFINITY;
    while !stop.load(Ordering::SeqCst) && rosrust::is_ok() {
        let poll = match polls.recv_timeout(POLL_TIMEOUT) {
            Ok(p) => p,
            Err(mpsc::RecvTimeoutError::Timeout) => Err(format!("no answer within {} s", POLL_TIMEOUT.as_secs_f64())),
            Err(mpsc::RecvTimeoutError::Disconnected) => return,
        };
        let now = origin.elapsed().as_secs_f64();
        let (event, todo) = watch.on_poll(now, poll);
        if let Some(e) = &event {
            rosrust::ros_warn!("{}", e.message(&ctx.node, &ctx.master_uri));
        }
        match todo {
            None if watch.connected() => {
                if now - learnt >= 1.0 {
                    learnt = now;
                    learn_service_uris(&ctx);
                }
                // Until a reconciliation finishes, the master's parameters
                // are not the node's: the kept copy stays as it is.
                let read = if watch.settled() { rosrust::param("~").map(|p| p.get_raw()) } else { None };
                match read {
                    Some(Ok(p)) => params = Some(p),
                    // rosrust keeps a failed read in its cache: a read that
                    // failed while the master was away would stay failed.
                    Some(Err(_)) => drop_stale_param_error(&ctx),
                    None => {}
                }
            }
            None => {}
            Some(kind) => {
                let started = Instant::now();
                let mut report = ReconcileReport::new(kind);
                reconcile(&ctx, kind, &mut params, &mut last_check, &mut report);
                report.took_ms = started.elapsed().as_secs_f64() * 1e3;
                if kind != Reconcile::Check || report.registered() + report.stale_removed > 0 || !report.errors.is_empty() {
                    rosrust::ros_warn!("{}", report.message(&ctx.node));
                }
                watch.on_reconciled(origin.elapsed().as_secs_f64(), kind, report);
            }
        }
        SETTLED.store(watch.settled(), Ordering::SeqCst);
        *STATUS.lock().unwrap_or_else(|e| e.into_inner()) = Some(watch.status().clone());
    }
}

/// Reads the URIs of the services recorded without one from the master,
/// when it lists the node as their provider.
fn learn_service_uris(ctx: &Ctx) {
    let unknown: Vec<String> = registry().services.values().filter(|(_, uri)| uri.is_none()).map(|(s, _)| s.clone()).collect();
    if unknown.is_empty() {
        return;
    }
    let Ok(master) = ctx.master() else { return };
    let Ok(state) = master.get_system_state() else { return };
    let state: rosrust::api::SystemState = state.into();
    for service in unknown {
        let ours = state.services.iter().any(|s| s.name == service && s.connections.contains(&ctx.name));
        if !ours {
            continue;
        }
        if let Ok(uri) = master.lookup_service(&service) {
            for (s, u) in registry().services.values_mut() {
                if *s == service && u.is_none() {
                    *u = Some(uri.clone());
                }
            }
        }
    }
}

/// One reconciliation of kind `kind`, into `report`.
fn reconcile(ctx: &Ctx, kind: Reconcile, params: &mut Option<Value>, last_check: &mut Option<Plan>, report: &mut ReconcileReport) {
    let fail = |report: &mut ReconcileReport, e: String| {
        report.errors.push(e);
        report.complete = false;
    };
    let master = match ctx.master() {
        Ok(m) => m,
        Err(e) => return fail(report, e),
    };
    if kind != Reconcile::Check {
        // The copy kept while the master answered, then, for a new master,
        // the node's own view: rosrust's cache holds what the node last
        // read, which may be newer than the copy. It is read only once the
        // master has the copy: a cache that was just dropped reads the
        // master, which must not then look empty to the node.
        if let Some(p) = params.as_ref() {
            restore_params(&master, &ctx.name, p, report);
        }
        if kind == Reconcile::NewMaster {
            if let Some(view) = rosrust::param("~").and_then(|p| p.get_raw().ok()) {
                if params.as_ref() != Some(&view) {
                    write_newer_params(&master, &ctx.name, &view, params.as_ref(), report);
                    *params = Some(view);
                }
            }
        }
    }
    // The master's view first, then the node's: a registration made in
    // between is then only registered twice, never taken for stale.
    let registered = match registered(&master, ctx) {
        Ok(r) => r,
        Err(e) => return fail(report, e),
    };
    let owned = match owned(ctx) {
        Ok(o) => o,
        Err(e) => return fail(report, e),
    };
    let mut todo = plan(&owned, &registered, &ctx.uri);
    if kind == Reconcile::Check {
        let found = todo.clone();
        todo = last_check.as_ref().map_or_else(Plan::default, |earlier| todo.confirmed_by(earlier));
        *last_check = Some(found);
    } else {
        *last_check = None;
    }
    if let Some(other) = &todo.replaces_uri {
        rosrust::ros_warn!(
            "{}: the master gives {} for {}; registering at {} (the master drops the registrations at the other URI)",
            ctx.node,
            other,
            ctx.name,
            ctx.uri
        );
    }
    if todo.stale() > 0 {
        rosrust::ros_warn!(
            "{}: the master holds registrations under {} that the node does not have: {}; removing them",
            ctx.node,
            ctx.name,
            todo.describe_stale()
        );
    }
    // Not failures to try again: nothing a retry could change.
    if kind != Reconcile::Check && !todo.unknown_services.is_empty() {
        rosrust::ros_warn!(
            "{}: not registered again, their URIs were never read from a master: {}",
            ctx.node,
            todo.unknown_services.join(", ")
        );
    }
    apply(&master, &todo, report);
    if kind != Reconcile::Check {
        // Parameter updates from this master, and the cache dropped: the
        // node reads its parameters from the master from now on.
        if let Err(e) = master.subscribe_param_any("/") {
            fail(report, format!("subscribeParam /: {e}"));
        }
        if let Err(e) = drop_param_cache(ctx) {
            fail(report, format!("paramUpdate to the node itself: {e}"));
        }
    }
}

/// The registrations of `todo`, counted into `report`.
fn apply(master: &Master, todo: &Plan, report: &mut ReconcileReport) {
    let mut failed = |what: String| {
        report.errors.push(what);
        report.complete = false;
    };
    let mut counts = [0usize; 4];
    for (topic, ty) in &todo.publish {
        match master.register_publisher(topic, ty) {
            Ok(_) => counts[0] += 1,
            Err(e) => failed(format!("registerPublisher {topic}: {e}")),
        }
    }
    for (service, uri) in &todo.serve {
        match master.register_service(service, uri) {
            Ok(_) => counts[1] += 1,
            Err(e) => failed(format!("registerService {service}: {e}")),
        }
    }
    // Its publishers: rosrust's subscriptions are told of the later ones by
    // the master (publisherUpdate), the lanes look them up themselves.
    for (topic, ty) in &todo.subscribe {
        match master.register_subscriber(topic, ty) {
            Ok(_) => counts[2] += 1,
            Err(e) => failed(format!("registerSubscriber {topic}: {e}")),
        }
    }
    for topic in &todo.stale_publications {
        match master.unregister_publisher(topic) {
            Ok(_) => counts[3] += 1,
            Err(e) => failed(format!("unregisterPublisher {topic}: {e}")),
        }
    }
    for topic in &todo.stale_subscriptions {
        match master.unregister_subscriber(topic) {
            Ok(_) => counts[3] += 1,
            Err(e) => failed(format!("unregisterSubscriber {topic}: {e}")),
        }
    }
    for (service, uri) in &todo.stale_services {
        let Some(uri) = uri else {
            // Nothing a retry could change.
            rosrust::ros_warn!("service {}: stale, but the master does not give its URI; left", service);
            continue;
        };
        match master.unregister_service(service, uri) {
            Ok(_) => counts[3] += 1,
            Err(e) => failed(format!("unregisterService {service}: {e}")),
        }
    }
    report.publications += counts[0];
    report.services += counts[1];
    report.subscriptions += counts[2];
    report.stale_removed += counts[3];
}

/// What the master has under the node's name.
fn registered(master: &Master, ctx: &Ctx) -> Result<Registered, String> {
    let state: rosrust::api::SystemState = master.get_system_state().map_err(|e| format!("getSystemState: {e}"))?.into();
    // (rosrust does not name the type of the lists' entries.)
    macro_rules! ours {
        ($list:expr) => {
            $list.iter().filter(|t| t.connections.contains(&ctx.name)).map(|t| t.name.clone()).collect::<BTreeSet<String>>()
        };
    }
    let services = ours!(state.services).into_iter().map(|s| {
        let uri = master.lookup_service(&s).ok();
        (s, uri)
    });
    Ok(Registered {
        node_uri: master.lookup_node(&ctx.name).ok(),
        publications: ours!(state.publishers),
        subscriptions: ours!(state.subscribers),
        services: services.collect(),
    })
}

/// What the node owns: its slave's topics and the registry.
fn owned(ctx: &Ctx) -> Result<Owned, String> {
    let slave: Url = ctx.uri.parse().map_err(|e| format!("the node's URI `{}`: {e}", ctx.uri))?;
    let mut subscriptions = slave_topics(&slave, "getSubscriptions", &ctx.name)?;
    let r = registry();
    subscriptions.extend(r.subscriptions.values().cloned());
    let services = r.services.values().cloned().collect();
    drop(r);
    Ok(Owned { publications: slave_topics(&slave, "getPublications", &ctx.name)?, subscriptions, services })
}

/// A slave API answer: code, status, and (topic, type) pairs.
type TopicsReply = (i32, String, Vec<(String, String)>);

/// (topic, type) of the node's slave API call `method`.
fn slave_topics(slave: &Url, method: &str, caller_id: &str) -> Result<BTreeMap<String, String>, String> {
    let reply: Result<TopicsReply, _> = xml_rpc::Client::new()
        .map_err(|e| causes(&e))?
        .call(slave, method, (caller_id,))
        .map_err(|e| format!("{method}: {}", causes(&e)))?;
    let (code, status, topics) = reply.map_err(|f| format!("{method} fault {}: {}", f.code, f.message))?;
    if code != 1 {
        return Err(format!("{method} refused: {status}"));
    }
    Ok(topics.into_iter().collect())
}

/// The node's private parameters could not be read while the master has
/// them: the failure is rosrust's cached one, dropped here.
fn drop_stale_param_error(ctx: &Ctx) {
    let Ok(master) = ctx.master() else { return };
    if matches!(master.has_param(&ctx.name), Ok(true)) {
        if let Err(e) = param_update(ctx, &ctx.name) {
            rosrust::ros_warn!("{}: cannot drop a failed parameter read: {}", ctx.node, e);
        }
    }
}

/// Tells the node's own slave that every parameter changed, so that
/// rosrust drops its cache and reads the master again.
fn drop_param_cache(ctx: &Ctx) -> Result<(), String> {
    param_update(ctx, "/")
}

/// A `paramUpdate` of `key` to the node's own slave: rosrust drops what
/// it cached under and above `key`.
fn param_update(ctx: &Ctx, key: &str) -> Result<(), String> {
    let slave: Url = ctx.uri.parse().map_err(|e| format!("the node's URI `{}`: {e}", ctx.uri))?;
    let reply: Result<(i32, String, i32), _> = xml_rpc::Client::new()
        .map_err(|e| causes(&e))?
        .call(&slave, "paramUpdate", (ctx.name.as_str(), key, BTreeMap::<String, i32>::new()))
        .map_err(|e| causes(&e))?;
    match reply {
        Ok((1, _, _)) => Ok(()),
        Ok((_, status, _)) => Err(status),
        Err(f) => Err(format!("fault {}: {}", f.code, f.message)),
    }
}

/// The leaves of a parameter tree under `path`: a dictionary's entries by
/// their paths, anything else (an empty dictionary too) as itself.
fn leaves(path: &str, value: &Value, out: &mut BTreeMap<String, Value>) {
    match value {
        Value::Struct(entries) if !entries.is_empty() => {
            for (k, v) in entries {
                leaves(&format!("{}/{k}", path.trim_end_matches('/')), v, out);
            }
        }
        other => {
            out.insert(path.to_string(), other.clone());
        }
    }
}

/// Writes the private parameters `ours` (the tree at `ns`) that the master
/// lacks: the whole tree at once to a master that has none, else leaf by
/// leaf. What the master has stays (it may be newer).
fn restore_params(master: &Master, ns: &str, ours: &Value, report: &mut ReconcileReport) {
    let mut mine = BTreeMap::new();
    leaves(ns, ours, &mut mine);
    let mut theirs = BTreeMap::new();
    match master.get_param_any(ns) {
        Ok(v) => leaves(ns, &v, &mut theirs),
        // Not set: a master with none of them.
        Err(_) if matches!(master.has_param(ns), Ok(false)) => {
            match master.set_param_any(ns, ours.clone()) {
                Ok(()) => report.params_restored += mine.len(),
                Err(e) => {
                    report.errors.push(format!("setParam {ns}: {e}"));
                    report.complete = false;
                }
            }
            return;
        }
        Err(e) => {
            report.errors.push(format!("getParam {ns}: {e}"));
            report.complete = false;
            return;
        }
    }
    let names: BTreeSet<String> = mine.keys().cloned().collect();
    let have: BTreeSet<String> = theirs.into_keys().collect();
    for path in missing_params(&names, &have) {
        match master.set_param_any(path, mine[path].clone()) {
            Ok(()) => report.params_restored += 1,
            Err(e) => {
                report.errors.push(format!("setParam {path}: {e}"));
                report.complete = false;
            }
        }
    }
}

/// Writes the private parameters of `view` (the tree at `ns`) whose values
/// differ from the copy `kept` already written, or that it lacks.
fn write_newer_params(master: &Master, ns: &str, view: &Value, kept: Option<&Value>, report: &mut ReconcileReport) {
    let mut newer = BTreeMap::new();
    leaves(ns, view, &mut newer);
    let mut old = BTreeMap::new();
    if let Some(k) = kept {
        leaves(ns, k, &mut old);
    }
    for (path, value) in newer {
        if old.get(&path) == Some(&value) {
            continue;
        }
        match master.set_param_any(&path, value) {
            Ok(()) => report.params_restored += 1,
            Err(e) => {
                report.errors.push(format!("setParam {path}: {e}"));
                report.complete = false;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    #[test]
    fn a_parameter_tree_is_written_back_leaf_by_leaf() {
        let lane: HashMap<String, Value> =
            [("host".to_string(), Value::String("localhost".into())), ("port".to_string(), Value::String("4100".into()))].into();
        let lanes: HashMap<String, Value> = [("command".to_string(), Value::Struct(lane))].into();
        let tree: HashMap<String, Value> = [
            ("kx".to_string(), Value::Array(vec![Value::Double(300.0); 3])),
            ("tcpros_lane".to_string(), Value::Struct(lanes)),
            ("empty".to_string(), Value::Struct(HashMap::new())),
        ]
        .into();
        let mut out = BTreeMap::new();
        leaves("/controller_node", &Value::Struct(tree), &mut out);
        let paths: Vec<&str> = out.keys().map(String::as_str).collect();
        assert_eq!(
            paths,
            vec![
                "/controller_node/empty",
                "/controller_node/kx",
                "/controller_node/tcpros_lane/command/host",
                "/controller_node/tcpros_lane/command/port"
            ]
        );
        assert_eq!(out["/controller_node/tcpros_lane/command/port"], Value::String("4100".into()));
        assert_eq!(out["/controller_node/empty"], Value::Struct(HashMap::new()));
    }
}
