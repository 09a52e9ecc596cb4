//! A node and its ROS master: noticing that the master stopped answering
//! and that one answers again, the same process or a new one
//! ([`MasterWatch`]); what to register again or remove then ([`plan`]);
//! what the node reports about it ([`MasterStatus`]). The ROS side
//! (`ros::master_link`) polls the master and makes the calls; this file
//! decides, and is tested without a master.
//!
//! A rosmaster that is killed and started again knows nothing: no
//! registration, no parameter. Nodes already connected keep talking over
//! their TCP connections, but a tool started later finds nobody. The
//! master is polled every [`POLL_PERIOD`] (`getPid`). When a new process
//! answers, or the same one after an outage, the node compares what it
//! owns (publications, subscriptions, services) with what the master has
//! under its name, registers what is missing, removes what the master
//! holds under its name that the node does not have (stale), and writes
//! back its private parameters.

use std::collections::{BTreeMap, BTreeSet};
use std::time::Duration;

/// How often the master is polled.
pub const POLL_PERIOD: Duration = Duration::from_millis(200);

/// A poll with no answer after this long counts as failed (a master that
/// is stopped but still holds its socket).
pub const POLL_TIMEOUT: Duration = Duration::from_secs(1);

/// Failed polls in a row after which the master counts as gone.
pub const LOST_AFTER: u32 = 2;

/// While the master stays the same, how often (s) its registrations of the
/// node are compared with what the node owns (a few calls). A difference is acted on
/// when two comparisons in a row find it, so that a publisher being
/// created or dropped during one is not taken for a stale registration.
pub const CHECK_PERIOD: f64 = 2.0;

/// While no master answers, how often (s) the log says so again.
pub const REMIND_EVERY: f64 = 30.0;

/// A reconciliation that did not finish is tried again after this long
/// (s), doubled after each failure up to [`RETRY_MAX`].
pub const RETRY_FIRST: f64 = 0.2;

/// The longest wait (s) before a failed reconciliation is tried again.
pub const RETRY_MAX: f64 = 10.0;

/// What a poll of the master found worth saying.
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    /// [`LOST_AFTER`] polls in a row failed.
    Lost {
        /// Why the last poll failed.
        error: String,
    },
    /// Still no answer.
    StillLost {
        /// Seconds since the first failed poll.
        for_s: f64,
        /// Why the last poll failed.
        error: String,
    },
    /// A master answers again after an outage.
    Back {
        /// Its process id.
        pid: i32,
        /// Whether it is the process the node had before.
        same: bool,
        /// Seconds without a master.
        away_s: f64,
    },
    /// Another master process answers, with no outage seen in between (it
    /// was restarted between two polls).
    Replaced {
        /// Its process id.
        pid: i32,
        /// The process id of the one before.
        previous: i32,
    },
}

impl Event {
    /// The log line of `node` about its master at `uri`.
    pub fn message(&self, node: &str, uri: &str) -> String {
        match self {
            Event::Lost { error } => format!(
                "{node}: the ROS master at {uri} does not answer ({error}); running on with the connections the node has, \
                 and registering again when a master answers"
            ),
            Event::StillLost { for_s, error } => {
                format!("{node}: still no ROS master at {uri} after {for_s:.0} s ({error}); running on with the connections the node has")
            }
            Event::Back { pid, same: true, away_s } => {
                format!("{node}: the ROS master at {uri} answers again after {away_s:.1} s (the same process, pid {pid}); checking its registrations")
            }
            Event::Back { pid, same: false, away_s } => {
                format!("{node}: a new ROS master at {uri} (pid {pid}) after {away_s:.1} s without one; registering again")
            }
            Event::Replaced { pid, previous } => {
                format!("{node}: a new ROS master at {uri} (pid {pid}, was {previous}); registering again")
            }
        }
    }
}

/// What the node does with the master after a poll.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reconcile {
    /// A master that does not know the node: write the private parameters
    /// back, register everything, subscribe to parameter updates again and
    /// read the parameters afresh.
    NewMaster,
    /// The master the node had, after an outage: register what it lost,
    /// remove what is stale, write back the parameters it lacks, read the
    /// parameters afresh (updates may have been missed).
    SameMaster,
    /// The periodic comparison ([`CHECK_PERIOD`]): differences found by two
    /// comparisons in a row are fixed.
    Check,
}

#[derive(Debug, Clone, PartialEq)]
enum Link {
    /// No answer yet.
    Unknown,
    Connected {
        pid: i32,
    },
    /// Polls failing, fewer than [`LOST_AFTER`] so far.
    Failing {
        pid: Option<i32>,
        since: f64,
        count: u32,
    },
    Lost {
        pid: Option<i32>,
        since: f64,
        reminded: f64,
    },
}

/// The node's view of its master, from the polls: connected or not, which
/// process, when to compare registrations. Times are seconds on one
/// monotonic clock.
#[derive(Debug, Clone)]
pub struct MasterWatch {
    link: Link,
    last_check: f64,
    /// A reconciliation to try again, and when.
    retry: Option<(Reconcile, f64)>,
    /// Failed reconciliations in a row.
    failures: u32,
    status: MasterStatus,
}

impl MasterWatch {
    /// A watch of the master at `uri`, before the first poll.
    pub fn new(uri: &str) -> Self {
        Self { link: Link::Unknown, last_check: 0.0, retry: None, failures: 0, status: MasterStatus::new(uri) }
    }

    /// Whether the last poll was answered.
    pub fn connected(&self) -> bool {
        matches!(self.link, Link::Connected { .. })
    }

    /// Whether the master answers and knows the node: connected, and no
    /// reconciliation after an outage or of a new master left to finish.
    /// While not, the parameters the master gives are not the node's (an
    /// empty new master is not a user who deleted them all).
    pub fn settled(&self) -> bool {
        self.connected() && !matches!(self.retry, Some((Reconcile::NewMaster | Reconcile::SameMaster, _)))
    }

    /// What the node reports.
    pub fn status(&self) -> &MasterStatus {
        &self.status
    }

    /// A poll at `now`: the master's pid, or why there was no answer. Says
    /// what happened (if worth a log line) and what to do with the master.
    pub fn on_poll(&mut self, now: f64, poll: Result<i32, String>) -> (Option<Event>, Option<Reconcile>) {
        let (link, event, todo) = match (&self.link, poll) {
            (Link::Unknown, Ok(pid)) => {
                self.last_check = now;
                (Link::Connected { pid }, None, None)
            }
            (Link::Connected { pid }, Ok(p)) if *pid == p => (Link::Connected { pid: p }, None, self.due(now)),
            (Link::Connected { pid }, Ok(p)) => {
                let previous = *pid;
                self.status.new_masters += 1;
                self.retry = None;
                (Link::Connected { pid: p }, Some(Event::Replaced { pid: p, previous }), Some(Reconcile::NewMaster))
            }
            (Link::Failing { pid, .. }, Ok(p)) => match pid {
                // One failed poll, then the same master: a blip.
                Some(q) if *q == p => (Link::Connected { pid: p }, None, self.due(now)),
                Some(q) => {
                    let previous = *q;
                    self.status.new_masters += 1;
                    self.retry = None;
                    (Link::Connected { pid: p }, Some(Event::Replaced { pid: p, previous }), Some(Reconcile::NewMaster))
                }
                None => (Link::Connected { pid: p }, None, None),
            },
            (Link::Lost { pid, since, .. }, Ok(p)) => {
                let same = *pid == Some(p);
                if !same {
                    self.status.new_masters += 1;
                }
                // A new master whose reconciliation never finished is still
                // one, even if it is the process that answers again.
                let unfinished = matches!(self.retry.take(), Some((Reconcile::NewMaster, _)));
                let kind = if same && !unfinished { Reconcile::SameMaster } else { Reconcile::NewMaster };
                (Link::Connected { pid: p }, Some(Event::Back { pid: p, same, away_s: now - since }), Some(kind))
            }
            (Link::Unknown, Err(e)) => {
                self.status.last_error = Some(e);
                (Link::Failing { pid: None, since: now, count: 1 }, None, None)
            }
            (Link::Connected { pid }, Err(e)) => {
                self.status.last_error = Some(e);
                (Link::Failing { pid: Some(*pid), since: now, count: 1 }, None, None)
            }
            (Link::Failing { pid, since, count }, Err(e)) => {
                let (pid, since, count) = (*pid, *since, count + 1);
                self.status.last_error = Some(e.clone());
                if count >= LOST_AFTER {
                    self.status.outages += 1;
                    (Link::Lost { pid, since, reminded: now }, Some(Event::Lost { error: e }), None)
                } else {
                    (Link::Failing { pid, since, count }, None, None)
                }
            }
            (Link::Lost { pid, since, reminded }, Err(e)) => {
                let (pid, since) = (*pid, *since);
                self.status.last_error = Some(e.clone());
                if now - reminded >= REMIND_EVERY {
                    (Link::Lost { pid, since, reminded: now }, Some(Event::StillLost { for_s: now - since, error: e }), None)
                } else {
                    (Link::Lost { pid, since, reminded: *reminded }, None, None)
                }
            }
        };
        self.link = link;
        self.status.connected = self.connected();
        self.status.pid = match self.link {
            Link::Connected { pid } => Some(pid),
            Link::Failing { pid, .. } | Link::Lost { pid, .. } => pid,
            Link::Unknown => None,
        };
        self.status.unanswered_for_s = match self.link {
            Link::Failing { since, .. } | Link::Lost { since, .. } => Some(now - since),
            _ => None,
        };
        if self.status.connected {
            self.status.last_error = None;
        }
        (event, todo)
    }

    /// With the same master answering at `now`: a reconciliation to try
    /// again if one is due, else the periodic check if it is due (none while
    /// a retry waits).
    fn due(&mut self, now: f64) -> Option<Reconcile> {
        match self.retry {
            Some((kind, at)) if now >= at => {
                self.retry = None;
                Some(kind)
            }
            Some(_) => None,
            None => (now - self.last_check >= CHECK_PERIOD).then_some(Reconcile::Check),
        }
    }

    /// What a reconciliation of kind `kind` did, at `now`. One that did not
    /// finish (`report.complete` false) is tried again while the same master
    /// answers, [`RETRY_FIRST`] later, then twice as long after each
    /// failure, up to [`RETRY_MAX`]; a new master's stays one until it
    /// finishes.
    pub fn on_reconciled(&mut self, now: f64, kind: Reconcile, report: ReconcileReport) {
        self.last_check = now;
        if report.complete {
            self.failures = 0;
        } else {
            self.failures = self.failures.saturating_add(1);
            let wait = (RETRY_FIRST * 2f64.powi(self.failures.min(16) as i32 - 1)).min(RETRY_MAX);
            self.retry = Some((kind, now + wait));
        }
        self.status.registered_again += report.registered() as u64;
        self.status.stale_removed += report.stale_removed as u64;
        self.status.params_restored += report.params_restored as u64;
        self.status.last_reconcile = Some(report);
    }
}

/// What the node owns, by its own account: rosrust's publications and
/// subscriptions (its slave API), the subscriptions of its own TCPROS
/// lanes and its services.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Owned {
    /// Topic → message type.
    pub publications: BTreeMap<String, String>,
    /// Topic → message type.
    pub subscriptions: BTreeMap<String, String>,
    /// Service → its `rosrpc://` URI; None until the node learnt it from
    /// the master it registered with (rosrust does not say it).
    pub services: BTreeMap<String, Option<String>>,
}

/// What the master has under the node's name.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Registered {
    /// The slave URI the master gives for the node's name (`lookupNode`);
    /// None when it does not know the name.
    pub node_uri: Option<String>,
    /// Topics it lists the node as a publisher of.
    pub publications: BTreeSet<String>,
    /// Topics it lists the node as a subscriber of.
    pub subscriptions: BTreeSet<String>,
    /// Service → the URI the master gives for it (`lookupService`), None
    /// if it did not say.
    pub services: BTreeMap<String, Option<String>>,
}

/// The calls that make the master's registrations of the node equal to
/// what the node owns.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Plan {
    /// (topic, type) to register as a publisher.
    pub publish: Vec<(String, String)>,
    /// (topic, type) to register as a subscriber.
    pub subscribe: Vec<(String, String)>,
    /// (service, URI) to register.
    pub serve: Vec<(String, String)>,
    /// Stale: topics the master says the node publishes, which it does not.
    pub stale_publications: Vec<String>,
    /// Stale: topics the master says the node subscribes to.
    pub stale_subscriptions: Vec<String>,
    /// Stale: services the master says the node provides, with the URI it
    /// gives for them (needed to remove them; None: it did not say).
    pub stale_services: Vec<(String, Option<String>)>,
    /// Owned services whose URI the node never learnt: they cannot be
    /// registered again.
    pub unknown_services: Vec<String>,
    /// The master gives another slave URI for the node's name: registering
    /// at the node's own URI replaces it (the master then drops every
    /// registration of the other, and tells it to shut down, as it does when
    /// a node starts under a name in use).
    pub replaces_uri: Option<String>,
}

impl Plan {
    /// Nothing to do.
    pub fn is_empty(&self) -> bool {
        self.registrations() == 0 && self.stale() == 0 && self.unknown_services.is_empty()
    }

    /// How many registrations it makes.
    pub fn registrations(&self) -> usize {
        self.publish.len() + self.subscribe.len() + self.serve.len()
    }

    /// How many stale registrations it removes.
    pub fn stale(&self) -> usize {
        self.stale_publications.len() + self.stale_subscriptions.len() + self.stale_services.len()
    }

    /// What both `self` and `earlier` would do: for the periodic check, a
    /// difference acted on only when two comparisons in a row found it.
    pub fn confirmed_by(&self, earlier: &Plan) -> Plan {
        fn both<T: PartialEq + Clone>(a: &[T], b: &[T]) -> Vec<T> {
            a.iter().filter(|x| b.contains(x)).cloned().collect()
        }
        Plan {
            publish: both(&self.publish, &earlier.publish),
            subscribe: both(&self.subscribe, &earlier.subscribe),
            serve: both(&self.serve, &earlier.serve),
            stale_publications: both(&self.stale_publications, &earlier.stale_publications),
            stale_subscriptions: both(&self.stale_subscriptions, &earlier.stale_subscriptions),
            stale_services: both(&self.stale_services, &earlier.stale_services),
            unknown_services: both(&self.unknown_services, &earlier.unknown_services),
            replaces_uri: self.replaces_uri.clone().filter(|u| earlier.replaces_uri.as_ref() == Some(u)),
        }
    }

    /// The stale registrations, named, for the log.
    pub fn describe_stale(&self) -> String {
        let mut parts = Vec::new();
        parts.extend(self.stale_publications.iter().map(|t| format!("publication {t}")));
        parts.extend(self.stale_subscriptions.iter().map(|t| format!("subscription {t}")));
        parts.extend(self.stale_services.iter().map(|(s, _)| format!("service {s}")));
        parts.join(", ")
    }
}

/// The plan that makes `registered` (the master's view of the node) equal
/// to `owned`, for a node whose slave is at `our_uri`.
pub fn plan(owned: &Owned, registered: &Registered, our_uri: &str) -> Plan {
    let unknown_services: Vec<String> = owned.services.iter().filter(|(_, uri)| uri.is_none()).map(|(s, _)| s.clone()).collect();
    let replaces_uri = registered.node_uri.clone().filter(|u| u != our_uri);
    let all = |m: &BTreeMap<String, String>| m.iter().map(|(t, ty)| (t.clone(), ty.clone())).collect::<Vec<_>>();
    if replaces_uri.is_some() {
        // Everything the master has under the name is the other URI's.
        return Plan {
            publish: all(&owned.publications),
            subscribe: all(&owned.subscriptions),
            serve: owned.services.iter().filter_map(|(s, uri)| uri.clone().map(|u| (s.clone(), u))).collect(),
            unknown_services,
            replaces_uri,
            ..Plan::default()
        };
    }
    let missing = |m: &BTreeMap<String, String>, have: &BTreeSet<String>| {
        m.iter().filter(|(t, _)| !have.contains(*t)).map(|(t, ty)| (t.clone(), ty.clone())).collect::<Vec<_>>()
    };
    let extra = |have: &BTreeSet<String>, m: &BTreeMap<String, String>| have.iter().filter(|t| !m.contains_key(*t)).cloned().collect();
    Plan {
        publish: missing(&owned.publications, &registered.publications),
        subscribe: missing(&owned.subscriptions, &registered.subscriptions),
        serve: owned
            .services
            .iter()
            .filter_map(|(s, uri)| {
                let uri = uri.as_ref()?;
                (registered.services.get(s) != Some(&Some(uri.clone()))).then(|| (s.clone(), uri.clone()))
            })
            .collect(),
        stale_publications: extra(&registered.publications, &owned.publications),
        stale_subscriptions: extra(&registered.subscriptions, &owned.subscriptions),
        stale_services: registered
            .services
            .iter()
            .filter(|(s, _)| !owned.services.contains_key(*s))
            .map(|(s, u)| (s.clone(), u.clone()))
            .collect(),
        unknown_services,
        replaces_uri: None,
    }
}

/// The parameter paths of a tree that are missing from another: the
/// private parameters to write back to a master (`ours` and `theirs` are
/// the leaf paths of the node's parameters and of the master's).
pub fn missing_params<'a>(ours: &'a BTreeSet<String>, theirs: &BTreeSet<String>) -> Vec<&'a str> {
    ours.iter().filter(|p| !theirs.contains(*p)).map(String::as_str).collect()
}

/// What one reconciliation with the master did.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct ReconcileReport {
    /// `new_master`, `same_master` or `check`.
    pub kind: &'static str,
    /// Publications registered.
    pub publications: usize,
    /// Subscriptions registered.
    pub subscriptions: usize,
    /// Services registered.
    pub services: usize,
    /// Stale registrations removed.
    pub stale_removed: usize,
    /// Private parameters written back.
    pub params_restored: usize,
    /// Whether every call was made (false: tried again).
    pub complete: bool,
    /// What failed, each naming the call and the registration.
    pub errors: Vec<String>,
    /// Wall time of the whole reconciliation (ms).
    pub took_ms: f64,
}

impl ReconcileReport {
    /// A report of `kind`, nothing done yet.
    pub fn new(kind: Reconcile) -> Self {
        let kind = match kind {
            Reconcile::NewMaster => "new_master",
            Reconcile::SameMaster => "same_master",
            Reconcile::Check => "check",
        };
        Self { kind, complete: true, ..Self::default() }
    }

    /// Registrations made.
    pub fn registered(&self) -> usize {
        self.publications + self.subscriptions + self.services
    }

    /// The log line of `node`.
    pub fn message(&self, node: &str) -> String {
        if self.kind == "check" && self.registered() + self.stale_removed == 0 {
            return format!("{node}: cannot compare the registrations with the master ({}); trying again", self.errors.join("; "));
        }
        let mut s = format!(
            "{node}: registered again with the master: {} publications, {} subscriptions, {} services, {} private parameters in {:.0} ms",
            self.publications, self.subscriptions, self.services, self.params_restored, self.took_ms
        );
        if self.stale_removed > 0 {
            s += &format!("; {} stale registrations removed", self.stale_removed);
        }
        if !self.errors.is_empty() {
            s += &format!("; {} failed ({}), trying again", self.errors.len(), self.errors.join("; "));
        }
        s
    }
}

/// What a node reports about its master (for `/diagnostics`): whether it
/// answers, since when it does not, and what the node did after outages.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MasterStatus {
    /// The master's URI (`ROS_MASTER_URI`).
    pub uri: String,
    /// Whether the last poll was answered.
    pub connected: bool,
    /// The master's process id (the last one that answered).
    pub pid: Option<i32>,
    /// Seconds since the first of the failed polls going on (None while the
    /// master answers).
    pub unanswered_for_s: Option<f64>,
    /// Why the last poll failed, while they fail.
    pub last_error: Option<String>,
    /// Outages seen: [`LOST_AFTER`] failed polls in a row.
    pub outages: u64,
    /// New master processes seen after the first.
    pub new_masters: u64,
    /// Registrations made again, all reconciliations together.
    pub registered_again: u64,
    /// Stale registrations removed.
    pub stale_removed: u64,
    /// Private parameters written back.
    pub params_restored: u64,
    /// The last reconciliation that did something.
    pub last_reconcile: Option<ReconcileReport>,
}

impl MasterStatus {
    /// Before the first poll of the master at `uri`.
    pub fn new(uri: &str) -> Self {
        Self {
            uri: uri.to_string(),
            connected: false,
            pid: None,
            unanswered_for_s: None,
            last_error: None,
            outages: 0,
            new_masters: 0,
            registered_again: 0,
            stale_removed: 0,
            params_restored: 0,
            last_reconcile: None,
        }
    }

    /// Connected, and the last reconciliation (if any) made every call.
    pub fn healthy(&self) -> bool {
        self.connected && self.last_reconcile.as_ref().is_none_or(|r| r.complete)
    }

    /// A sentence for a person.
    pub fn message(&self) -> String {
        match (&self.unanswered_for_s, &self.last_reconcile) {
            (Some(t), _) => format!(
                "no answer from the ROS master at {} for {t:.1} s ({}); running on the connections in place",
                self.uri,
                self.last_error.as_deref().unwrap_or("no answer")
            ),
            (None, _) if !self.connected => format!("waiting for the first answer of the ROS master at {}", self.uri),
            (None, Some(r)) if !r.complete => format!("registering again with the ROS master at {}: {}", self.uri, r.errors.join("; ")),
            (None, _) => format!("the ROS master at {} answers", self.uri),
        }
    }

    /// Key-values: the fields by name, numbers as text.
    pub fn key_values(&self) -> Vec<(String, String)> {
        let opt = |x: Option<String>| x.unwrap_or_default();
        vec![
            ("master_uri".into(), self.uri.clone()),
            ("connected".into(), self.connected.to_string()),
            ("master_pid".into(), opt(self.pid.map(|p| p.to_string()))),
            ("unanswered_for_s".into(), opt(self.unanswered_for_s.map(|t| format!("{t:.1}")))),
            ("outages".into(), self.outages.to_string()),
            ("new_masters".into(), self.new_masters.to_string()),
            ("registered_again".into(), self.registered_again.to_string()),
            ("stale_removed".into(), self.stale_removed.to_string()),
            ("params_restored".into(), self.params_restored.to_string()),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn refused() -> Result<i32, String> {
        Err("connection refused".into())
    }

    /// Polls every 0.2 s from `t0`: the events and the reconciliations.
    fn run(watch: &mut MasterWatch, t0: f64, polls: &[Result<i32, String>]) -> Vec<(Option<Event>, Option<Reconcile>)> {
        polls.iter().enumerate().map(|(i, p)| watch.on_poll(t0 + 0.2 * i as f64, p.clone())).collect()
    }

    #[test]
    fn a_restarted_master_is_a_new_master_after_an_outage() {
        let mut w = MasterWatch::new("http://localhost:11311");
        assert_eq!(w.on_poll(0.0, Ok(100)), (None, None));
        assert!(w.connected() && w.settled());
        // One failure is a blip, not an outage.
        let out = run(&mut w, 0.2, &[refused()]);
        assert_eq!(out, vec![(None, None)]);
        assert!(!w.connected() && !w.settled());
        assert_eq!(w.status().unanswered_for_s, Some(0.0));
        // The second in a row: lost, said once.
        let out = run(&mut w, 0.4, &[refused(), refused(), refused()]);
        assert_eq!(out[0], (Some(Event::Lost { error: "connection refused".into() }), None));
        assert_eq!(out[1], (None, None));
        assert_eq!(w.status().outages, 1);
        assert!(!w.status().healthy());
        // Another pid answers at 2.2 s: a new master, away since 0.2 s.
        let (event, todo) = w.on_poll(2.2, Ok(200));
        assert_eq!(event, Some(Event::Back { pid: 200, same: false, away_s: 2.0 }));
        assert_eq!(todo, Some(Reconcile::NewMaster));
        assert_eq!(w.status().new_masters, 1);
        assert_eq!(w.status().pid, Some(200));
        assert_eq!(w.status().unanswered_for_s, None);
        assert_eq!(w.status().last_error, None);
    }

    #[test]
    fn the_same_master_after_an_outage_is_checked_not_replaced() {
        let mut w = MasterWatch::new("u");
        run(&mut w, 0.0, &[Ok(7), refused(), refused()]);
        let (event, todo) = w.on_poll(1.0, Ok(7));
        assert_eq!(event, Some(Event::Back { pid: 7, same: true, away_s: 0.8 }));
        assert_eq!(todo, Some(Reconcile::SameMaster));
        assert_eq!(w.status().new_masters, 0);
    }

    #[test]
    fn a_new_master_left_unfinished_is_still_new_when_it_answers_again() {
        let mut w = MasterWatch::new("u");
        run(&mut w, 0.0, &[Ok(7), Ok(8)]);
        assert!(w.settled());
        let mut failed = ReconcileReport::new(Reconcile::NewMaster);
        failed.complete = false;
        w.on_reconciled(0.2, Reconcile::NewMaster, failed);
        // Its parameters are not the node's until a reconciliation finishes.
        assert!(!w.settled());
        run(&mut w, 0.4, &[refused(), refused()]);
        assert!(!w.settled());
        let (event, todo) = w.on_poll(1.0, Ok(8));
        assert!(matches!(event, Some(Event::Back { pid: 8, same: true, .. })), "{event:?}");
        assert_eq!(todo, Some(Reconcile::NewMaster));
    }

    #[test]
    fn a_master_restarted_between_two_polls_is_a_new_master() {
        let mut w = MasterWatch::new("u");
        run(&mut w, 0.0, &[Ok(7)]);
        assert_eq!(w.on_poll(0.2, Ok(8)), (Some(Event::Replaced { pid: 8, previous: 7 }), Some(Reconcile::NewMaster)));
        // With one failed poll in between, too.
        run(&mut w, 0.4, &[refused()]);
        assert_eq!(w.on_poll(0.6, Ok(9)), (Some(Event::Replaced { pid: 9, previous: 8 }), Some(Reconcile::NewMaster)));
        assert_eq!(w.status().new_masters, 2);
    }

    #[test]
    fn a_master_that_never_comes_back_is_reminded_every_30_s() {
        let mut w = MasterWatch::new("u");
        w.on_poll(0.0, Ok(1));
        let mut events = Vec::new();
        for i in 1..=500 {
            let t = 0.2 * i as f64;
            if let (Some(e), todo) = w.on_poll(t, refused()) {
                assert_eq!(todo, None);
                events.push((t, e));
            }
        }
        // Lost at the second failure (0.4 s), then 30.4, 60.4, 90.4 s.
        let times: Vec<f64> = events.iter().map(|(t, _)| (t * 10.0).round() / 10.0).collect();
        assert_eq!(times, vec![0.4, 30.4, 60.4, 90.4]);
        assert!(matches!(&events[1].1, Event::StillLost { for_s, .. } if (for_s - 30.2).abs() < 1e-9));
        assert!(events[1].1.message("sim_node", "http://m:1").contains("still no ROS master at http://m:1 after 30 s"));
        assert!(w.status().message().contains("no answer from the ROS master at u for 99.8 s (connection refused)"));
        assert_eq!(w.status().outages, 1);
    }

    #[test]
    fn checks_come_every_period_and_an_unfinished_reconciliation_is_retried() {
        let mut w = MasterWatch::new("u");
        w.on_poll(0.0, Ok(1));
        let mut checks = Vec::new();
        for i in 1..=61 {
            let t = 0.2 * i as f64;
            if let (_, Some(k)) = w.on_poll(t, Ok(1)) {
                assert_eq!(k, Reconcile::Check);
                checks.push((t * 10.0).round() / 10.0);
                w.on_reconciled(t, k, ReconcileReport::new(k));
            }
        }
        assert_eq!(checks, vec![2.0, 4.0, 6.0, 8.0, 10.0, 12.0]);
        // A new master whose reconciliation failed half way: again at the
        // next poll, as a new master's, until one finishes.
        let (_, todo) = w.on_poll(12.4, Ok(2));
        assert_eq!(todo, Some(Reconcile::NewMaster));
        let mut failed = ReconcileReport::new(Reconcile::NewMaster);
        failed.complete = false;
        failed.errors.push("registerPublisher /a: connection refused".into());
        // Tried again 0.2, 0.4, 0.8, ... s after each failure, at most 10 s
        // apart, and no periodic check in between.
        let mut t = 12.4;
        let mut tries = Vec::new();
        w.on_reconciled(t, Reconcile::NewMaster, failed.clone());
        assert!(!w.status().healthy());
        assert!(w.status().message().contains("registerPublisher /a"));
        while t < 60.0 {
            t += 0.1;
            if let (_, Some(k)) = w.on_poll(t, Ok(2)) {
                assert_eq!(k, Reconcile::NewMaster);
                tries.push(t);
                w.on_reconciled(t, k, failed.clone());
            }
        }
        // (Polls every 0.1 s: each try comes at the first poll once due.)
        let mut last = 12.4;
        let gaps: Vec<f64> = tries.iter().map(|t| std::mem::replace(&mut last, *t)).zip(&tries).map(|(a, b)| b - a).collect();
        let want = [0.2, 0.4, 0.8, 1.6, 3.2, 6.4, 10.0, 10.0, 10.0];
        assert_eq!(gaps.len(), want.len(), "{tries:?}");
        for (g, w) in gaps.iter().zip(want) {
            assert!(*g >= w - 1e-9 && *g <= w + 0.1 + 1e-9, "{tries:?}");
        }
        let (_, todo) = w.on_poll(70.0, Ok(2));
        assert_eq!(todo, Some(Reconcile::NewMaster));
        w.on_reconciled(70.0, Reconcile::NewMaster, ReconcileReport::new(Reconcile::NewMaster));
        assert!(w.status().healthy());
        assert_eq!(w.on_poll(70.2, Ok(2)), (None, None));
        assert_eq!(w.on_poll(72.1, Ok(2)), (None, Some(Reconcile::Check)));
    }

    fn owned() -> Owned {
        let mut o = Owned::default();
        o.publications.insert("/joint_states".into(), "sensor_msgs/JointState".into());
        o.publications.insert("/rosout".into(), "rosgraph_msgs/Log".into());
        o.subscriptions.insert("/command".into(), "sensor_msgs/JointState".into());
        o.services.insert("/sim_node/set_parameters".into(), Some("rosrpc://localhost:4000".into()));
        o
    }

    #[test]
    fn an_empty_master_gets_everything_the_node_owns() {
        let p = plan(&owned(), &Registered::default(), "http://localhost:3000/");
        assert_eq!(p.publish.len(), 2);
        assert_eq!(p.subscribe, vec![("/command".to_string(), "sensor_msgs/JointState".to_string())]);
        assert_eq!(p.serve, vec![("/sim_node/set_parameters".to_string(), "rosrpc://localhost:4000".to_string())]);
        assert_eq!((p.registrations(), p.stale(), p.replaces_uri), (4, 0, None));
    }

    #[test]
    fn stale_registrations_are_removed_and_the_rest_left_alone() {
        let mut r = Registered { node_uri: Some("http://localhost:3000/".into()), ..Registered::default() };
        r.publications.extend(["/joint_states".to_string(), "/rosout".into(), "/old_topic".into()]);
        r.subscriptions.insert("/command".into());
        r.services.insert("/sim_node/set_parameters".into(), Some("rosrpc://localhost:4000".into()));
        r.services.insert("/sim_node/old_service".into(), Some("rosrpc://localhost:9".into()));
        let p = plan(&owned(), &r, "http://localhost:3000/");
        assert_eq!(p.registrations(), 0);
        assert_eq!(p.stale_publications, vec!["/old_topic".to_string()]);
        assert_eq!(p.stale_services, vec![("/sim_node/old_service".to_string(), Some("rosrpc://localhost:9".to_string()))]);
        assert_eq!(p.describe_stale(), "publication /old_topic, service /sim_node/old_service");
        // A service of ours the master gives another URI for is registered
        // again at ours.
        r.services.insert("/sim_node/set_parameters".into(), Some("rosrpc://localhost:5".into()));
        let p = plan(&owned(), &r, "http://localhost:3000/");
        assert_eq!(p.serve, vec![("/sim_node/set_parameters".to_string(), "rosrpc://localhost:4000".to_string())]);
    }

    #[test]
    fn a_master_naming_another_uri_for_the_node_gets_everything_at_ours() {
        let mut r = Registered { node_uri: Some("http://elsewhere:1/".into()), ..Registered::default() };
        r.publications.insert("/joint_states".into());
        r.publications.insert("/old_topic".into());
        let p = plan(&owned(), &r, "http://localhost:3000/");
        assert_eq!(p.replaces_uri.as_deref(), Some("http://elsewhere:1/"));
        // All of it, /joint_states too: the master drops the other URI's
        // registrations (the stale /old_topic with them) when it takes ours.
        assert_eq!((p.publish.len(), p.subscribe.len(), p.serve.len(), p.stale()), (2, 1, 1, 0));
    }

    #[test]
    fn a_service_whose_uri_was_never_learnt_is_neither_registered_nor_stale() {
        let mut o = owned();
        o.services.insert("/sim_node/other".into(), None);
        let mut r = Registered::default();
        r.services.insert("/sim_node/other".into(), Some("rosrpc://x:1".into()));
        let p = plan(&o, &r, "u");
        assert_eq!(p.unknown_services, vec!["/sim_node/other".to_string()]);
        assert!(p.stale_services.is_empty());
        assert!(!p.serve.iter().any(|(s, _)| s == "/sim_node/other"));
    }

    #[test]
    fn a_periodic_difference_counts_when_two_checks_find_it() {
        let mut r = Registered { node_uri: Some("u".into()), ..Registered::default() };
        r.publications.extend(["/joint_states".to_string(), "/rosout".into(), "/gone".into()]);
        r.subscriptions.insert("/command".into());
        r.services.insert("/sim_node/set_parameters".into(), Some("rosrpc://localhost:4000".into()));
        let first = plan(&owned(), &r, "u");
        // In between, /gone's unregistration went through and /new was
        // created (the slave has it, the master not yet).
        r.publications.remove("/gone");
        let mut o = owned();
        o.publications.insert("/new".into(), "std_msgs/String".into());
        let second = plan(&o, &r, "u");
        assert_eq!(second.publish, vec![("/new".to_string(), "std_msgs/String".to_string())]);
        assert!(second.confirmed_by(&first).is_empty());
        assert_eq!(first.confirmed_by(&first), first);
    }

    #[test]
    fn missing_params_are_the_paths_the_master_lacks() {
        let ours: BTreeSet<String> = ["/n/kx", "/n/tcpros_lane/command/port", "/n/exercise"].iter().map(|s| s.to_string()).collect();
        let theirs: BTreeSet<String> = ["/n/exercise", "/n/other"].iter().map(|s| s.to_string()).collect();
        assert_eq!(missing_params(&ours, &theirs), vec!["/n/kx", "/n/tcpros_lane/command/port"]);
    }

    #[test]
    fn the_report_and_the_status_say_what_was_done() {
        let mut r = ReconcileReport::new(Reconcile::NewMaster);
        (r.publications, r.subscriptions, r.services, r.params_restored, r.stale_removed, r.took_ms) = (12, 4, 1, 23, 1, 41.6);
        assert_eq!(
            r.message("controller_node"),
            "controller_node: registered again with the master: 12 publications, 4 subscriptions, 1 services, 23 private parameters \
             in 42 ms; 1 stale registrations removed"
        );
        let mut check = ReconcileReport::new(Reconcile::Check);
        check.errors.push("getSystemState: connection refused".into());
        assert_eq!(
            check.message("sim_node"),
            "sim_node: cannot compare the registrations with the master (getSystemState: connection refused); trying again"
        );
        let mut w = MasterWatch::new("http://localhost:11311");
        w.on_poll(0.0, Ok(5));
        w.on_reconciled(0.0, Reconcile::NewMaster, r);
        let s = w.status();
        assert_eq!((s.registered_again, s.stale_removed, s.params_restored), (17, 1, 23));
        assert!(s.healthy());
        assert_eq!(s.message(), "the ROS master at http://localhost:11311 answers");
        let kv: BTreeMap<String, String> = s.key_values().into_iter().collect();
        assert_eq!(kv["master_pid"], "5");
        assert_eq!(kv["registered_again"], "17");
        assert_eq!(kv["unanswered_for_s"], "");
        let json = serde_json::to_value(s).expect("serializable");
        assert_eq!(json["last_reconcile"]["kind"], "new_master");
    }
}
