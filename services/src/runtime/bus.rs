//! iceoryx2 plumbing shared by every process: the per-run config, nodes, and the one
//! service configuration every data and control topic is opened with.

use iceoryx2::config::Config;
use iceoryx2::node::NodeView;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use iceoryx2::service::builder::publish_subscribe::{
    PublishSubscribeOpenError, PublishSubscribeOpenOrCreateError,
};
use refuel_schema::{split_type_name, Topic};
use std::path::{Path as StdPath, PathBuf};

/// The isolation of one run: iceoryx2 file prefix and root path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BusIsolation {
    /// Prefix of every iceoryx2 file of the run (in `/dev/shm` and under the root path).
    pub prefix: String,
    /// iceoryx2 root path of the run (node and service directories).
    pub root: PathBuf,
}

impl BusIsolation {
    /// A fresh isolation for a run started now by this process: `rf<pid>t<nanos>_` under
    /// `/tmp/refuel-iox2/<prefix>/`.
    #[must_use]
    pub fn fresh() -> Self {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos());
        let prefix = format!("rf{}t{:x}_", std::process::id(), nanos & 0xffff_ffff_ffff);
        let root = PathBuf::from("/tmp/refuel-iox2").join(&prefix);
        Self { prefix, root }
    }

    /// The iceoryx2 config of the run: the global config with this prefix and root path.
    pub fn config(&self) -> Result<Config, String> {
        let mut config = Config::global_config().clone();
        config.global.prefix = FileName::new(self.prefix.as_bytes()).map_err(|e| {
            format!(
                "iceoryx2 prefix `{}` is not a valid file name: {e:?}",
                self.prefix
            )
        })?;
        let root = format!("{}/", self.root.display());
        let root = Path::new(root.as_bytes()).map_err(|e| {
            format!(
                "iceoryx2 root path `{}` is not valid: {e:?}",
                self.root.display()
            )
        })?;
        config.global.set_root_path(&root);
        Ok(config)
    }

    /// Removes every file of the run: `/dev/shm/<prefix>*` and the root path. Returns what it removed.
    pub fn remove_files(&self) -> Vec<PathBuf> {
        let mut removed = Vec::new();
        for dir in [StdPath::new("/dev/shm"), StdPath::new("/tmp")] {
            if let Ok(entries) = std::fs::read_dir(dir) {
                for e in entries.flatten() {
                    if e.file_name().to_string_lossy().starts_with(&self.prefix) {
                        let p = e.path();
                        let ok = if p.is_dir() {
                            std::fs::remove_dir_all(&p)
                        } else {
                            std::fs::remove_file(&p)
                        };
                        if ok.is_ok() {
                            removed.push(p);
                        }
                    }
                }
            }
        }
        if self.root.exists() && std::fs::remove_dir_all(&self.root).is_ok() {
            removed.push(self.root.clone());
        }
        removed
    }

    /// Files of the run still in `/dev/shm`.
    #[must_use]
    pub fn shm_leftovers(&self) -> Vec<PathBuf> {
        shm_files_with_prefix(&self.prefix)
    }
}

/// Files in `/dev/shm` whose name starts with `prefix`.
#[must_use]
pub fn shm_files_with_prefix(prefix: &str) -> Vec<PathBuf> {
    std::fs::read_dir("/dev/shm")
        .map(|rd| {
            rd.flatten()
                .filter(|e| e.file_name().to_string_lossy().starts_with(prefix))
                .map(|e| e.path())
                .collect()
        })
        .unwrap_or_default()
}

/// Creates a node named after the role, with the run's config and no signal handlers
/// (the launcher owns SIGINT; the scheduler owns SIGTERM).
pub fn create_node<S: Service>(role: &str, config: &Config) -> Result<Node<S>, String> {
    let name = NodeName::new(role)
        .map_err(|e| format!("role `{role}` is not a valid node name: {e:?}"))?;
    NodeBuilder::new()
        .name(&name)
        .config(config)
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<S>()
        .map_err(|e| format!("cannot create the iceoryx2 node of `{role}`: {e:?}"))
}

/// Buffer of every subscriber: lockstep holds at most two samples per topic (the next-step
/// state beside the current one); four leaves margin and a full buffer is a stamp fault.
pub const SUBSCRIBER_BUFFER: usize = 4;
/// Buffer of the recorder's subscribers: it lags at most
/// [`crate::runtime::dataflow::RECORDER_LAG`] steps, plus the next state and margin.
pub const RECORDER_BUFFER: usize = crate::runtime::dataflow::RECORDER_LAG as usize + 8;
const MAX_PORTS: usize = 16;
const MAX_NODES: usize = 32;

/// Opens (or creates) the publish-subscribe service `name` for `T`. Data topics drop a sample
/// rather than overwrite an unread one (the reader then sees a stamp gap); control topics
/// overwrite (hello ticks are repeated until answered).
pub fn open_topic<S: Service, T: Topic>(
    node: &Node<S>,
    name: &str,
    control: bool,
) -> Result<iceoryx2::service::port_factory::publish_subscribe::PortFactory<S, T, ()>, String> {
    let service_name = ServiceName::new(name)
        .map_err(|e| format!("`{name}` is not a valid service name: {e:?}"))?;
    let result = node
        .service_builder(&service_name)
        .publish_subscribe::<T>()
        .max_publishers(MAX_PORTS)
        .max_subscribers(MAX_PORTS)
        .max_nodes(MAX_NODES)
        .history_size(0)
        .subscriber_max_buffer_size(RECORDER_BUFFER)
        .enable_safe_overflow(control)
        .open_or_create();
    result.map_err(|e| match e {
        PublishSubscribeOpenOrCreateError::PublishSubscribeOpenError(
            PublishSubscribeOpenError::IncompatibleTypes,
        ) => layout_mismatch_message::<S>(node, &service_name, T::TYPE_NAME),
        other => format!("cannot open topic `{name}` for {}: {other:?}", T::TYPE_NAME),
    })
}

/// The refusal of a type whose layout differs from the one the service was created with.
fn layout_mismatch_message<S: Service>(
    node: &Node<S>,
    service: &ServiceName,
    ours: &str,
) -> String {
    let theirs = S::details(service, node.config(), MessagingPattern::PublishSubscribe)
        .ok()
        .flatten()
        .map(|d| {
            d.static_details
                .publish_subscribe()
                .message_type_details()
                .payload
                .type_name()
                .to_string()
        })
        .unwrap_or_else(|| "<unknown>".to_string());
    match (split_type_name(ours), split_type_name(&theirs)) {
        (Some(a), Some(b)) if a.base == b.base => format!(
            "refused topic `{service}`: type {} has layout hash {} in this participant but {} on the bus; \
             the two were built from different layouts of the same type",
            a.base, a.hash_hex, b.hash_hex
        ),
        _ => format!("refused topic `{service}`: this participant has type {ours}, the bus has {theirs}"),
    }
}

/// Creates a publisher.
pub fn publisher<S: Service, T: Topic>(
    node: &Node<S>,
    name: &str,
    control: bool,
) -> Result<Publisher<S, T, ()>, String> {
    open_topic::<S, T>(node, name, control)?
        .publisher_builder()
        .max_loaned_samples(2)
        .backpressure_strategy(BackpressureStrategy::DiscardData)
        .create()
        .map_err(|e| format!("cannot create a publisher on `{name}`: {e:?}"))
}

/// Creates a subscriber.
pub fn subscriber<S: Service, T: Topic>(
    node: &Node<S>,
    name: &str,
    control: bool,
) -> Result<Subscriber<S, T, ()>, String> {
    subscriber_buffered(node, name, control, SUBSCRIBER_BUFFER)
}

/// Creates a subscriber holding up to `buffer` samples (at most [`RECORDER_BUFFER`]).
pub fn subscriber_buffered<S: Service, T: Topic>(
    node: &Node<S>,
    name: &str,
    control: bool,
    buffer: usize,
) -> Result<Subscriber<S, T, ()>, String> {
    open_topic::<S, T>(node, name, control)?
        .subscriber_builder()
        .buffer_size(buffer)
        .create()
        .map_err(|e| format!("cannot create a subscriber on `{name}`: {e:?}"))
}

/// Opens (or creates) an event service.
pub fn open_event<S: Service>(
    node: &Node<S>,
    name: &str,
) -> Result<iceoryx2::service::port_factory::event::PortFactory<S>, String> {
    let service_name = ServiceName::new(name)
        .map_err(|e| format!("`{name}` is not a valid service name: {e:?}"))?;
    node.service_builder(&service_name)
        .event()
        .max_notifiers(MAX_PORTS)
        .max_listeners(MAX_PORTS)
        .max_nodes(MAX_NODES)
        .disable_notifier_created_event()
        .disable_notifier_dropped_event()
        .disable_notifier_dead_event()
        .open_or_create()
        .map_err(|e| format!("cannot open event `{name}`: {e:?}"))
}

/// Roles whose iceoryx2 node is dead (its process died without cleaning up). Cleans their
/// stale resources on the way.
pub fn dead_roles(config: &Config) -> Vec<String> {
    let mut dead = Vec::new();
    let _ = Node::<ipc::Service>::list(config, |state| {
        if let NodeState::Dead(view) = state {
            if let Some(details) = view.details() {
                dead.push(details.name().as_str().to_string());
            }
            let _ = view.try_remove_stale_resources();
        }
        CallbackProgression::Continue
    });
    dead
}
