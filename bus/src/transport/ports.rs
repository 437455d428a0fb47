//! iceoryx2 ports shared by every process: nodes, and the one service configuration every
//! data and control topic is opened with.

use crate::base::fault::FaultKind;
use crate::base::topic::generate::TopicInfo;
use crate::base::topic::{split_type_name, Topic};
use crate::transport::mailbox::Mailbox;
use crate::transport::protocol::{RECORDER_BUFFER, SUBSCRIBER_BUFFER};
use iceoryx2::config::Config;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use iceoryx2::service::builder::event::{EventCreateError, EventOpenError, EventOpenOrCreateError};
use iceoryx2::service::builder::publish_subscribe::{
    PublishSubscribeCreateError, PublishSubscribeOpenError, PublishSubscribeOpenOrCreateError,
};
use iceoryx2::service::marker::{CustomHeaderMarker, CustomPayloadMarker};
use iceoryx2::service::static_config::message_type_details::{TypeDetail, TypeVariant};
use std::os::unix::ffi::OsStrExt;
use std::time::{Duration, Instant};

/// A node could not be created.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum NodeError {
    /// The role is not a valid iceoryx2 node name.
    #[error("role `{role}` is not a valid node name: {detail}")]
    InvalidName {
        /// Role.
        role: String,
        /// iceoryx2's reason.
        detail: String,
    },
    /// iceoryx2 refused to create it.
    #[error("cannot create the iceoryx2 node of `{role}`: {detail}")]
    Create {
        /// Role.
        role: String,
        /// iceoryx2's reason.
        detail: String,
    },
}

/// A topic, or a port on it, could not be opened.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PortError {
    /// The topic is not a valid service name.
    #[error("`{name}` is not a valid service name: {detail}")]
    InvalidName {
        /// Topic.
        name: String,
        /// iceoryx2's reason.
        detail: String,
    },
    /// The topic exists with another layout of the same type.
    #[error("refused topic `{topic}`: type {base} has layout hash {ours} in this participant but {theirs} on the bus; the two were built from different layouts of the same type")]
    LayoutMismatch {
        /// Topic.
        topic: String,
        /// Type name without the hash.
        base: String,
        /// Hash of this process's type.
        ours: String,
        /// Hash of the type the topic was created with.
        theirs: String,
    },
    /// The topic exists with another type.
    #[error("refused topic `{topic}`: this participant has type {ours}, the bus has {theirs}")]
    TypeMismatch {
        /// Topic.
        topic: String,
        /// This process's type name.
        ours: String,
        /// The bus's type name.
        theirs: String,
    },
    /// iceoryx2 could not open or create the service.
    #[error("cannot open topic `{name}` for {type_name}: {detail}")]
    Open {
        /// Topic.
        name: String,
        /// Type name.
        type_name: String,
        /// iceoryx2's reason.
        detail: String,
    },
    /// A role binds another number of topics than its participant reads.
    #[error("the participant reads {expected} topics, the role binds {got}")]
    Arity {
        /// Topics the participant reads.
        expected: usize,
        /// Topics the role binds.
        got: usize,
    },
    /// iceoryx2 could not create the port.
    #[error("cannot create a {port} on `{name}`: {detail}")]
    Create {
        /// `publisher`, `subscriber`, `listener`, `notifier`.
        port: &'static str,
        /// Topic or event.
        name: String,
        /// iceoryx2's reason.
        detail: String,
    },
}

fn service_name(name: &str) -> Result<ServiceName, PortError> {
    ServiceName::new(name).map_err(|e| PortError::InvalidName {
        name: name.to_string(),
        detail: format!("{e:?}"),
    })
}

/// Creates a node named after the role, with the run's config and no signal handlers
/// (the launcher owns SIGINT; the scheduler owns SIGTERM).
pub fn create_node<S: Service>(role: &str, config: &Config) -> Result<Node<S>, NodeError> {
    let name = NodeName::new(role).map_err(|e| NodeError::InvalidName {
        role: role.to_string(),
        detail: format!("{e:?}"),
    })?;
    NodeBuilder::new()
        .name(&name)
        .config(config)
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<S>()
        .map_err(|e| NodeError::Create {
            role: role.to_string(),
            detail: format!("{e:?}"),
        })
}

/// Live viewers (`topic echo`, `top`, a Python iterator) a topic takes besides the run's own.
const MAX_VIEWERS: usize = 8;
/// Ports of one service: every role (a step lane each, the recorder another) and a shadow
/// or replacement of each, the scheduler and its replacement, and the viewers. (It was 16:
/// a control topic every role reads refused its 16th reader; found by the growth
/// benchmark's 32 processes.)
const MAX_PORTS: usize = 2 * (crate::transport::segment::LANES + 1) + MAX_VIEWERS;
/// Nodes of one service: at most one per port.
const MAX_NODES: usize = MAX_PORTS;

/// The settings every data and control topic is opened with, on any payload type.
fn configured<P, U, S>(
    b: iceoryx2::service::builder::publish_subscribe::Builder<P, U, S>,
    control: bool,
) -> iceoryx2::service::builder::publish_subscribe::Builder<P, U, S>
where
    P: core::fmt::Debug + iceoryx2::prelude::IceoryxSend + ?Sized,
    U: core::fmt::Debug + iceoryx2::prelude::ZeroCopySend,
    S: Service,
{
    b.max_publishers(MAX_PORTS)
        .max_subscribers(MAX_PORTS)
        .max_nodes(MAX_NODES)
        .history_size(0)
        .subscriber_max_buffer_size(RECORDER_BUFFER)
        .enable_safe_overflow(control)
}

// iceoryx2's open-or-create gives up after the node's `creation_timeout` with the oldest of
// its last few errors, so a service whose creator is stopped in the middle of creating it (a
// SIGSTOP at the start) can come back as "does not exist" or "is being created by another
// instance" as well as "hangs in creation": all three are waited out.
fn pubsub_hangs(e: &PublishSubscribeOpenOrCreateError) -> bool {
    matches!(
        e,
        PublishSubscribeOpenOrCreateError::PublishSubscribeOpenError(
            PublishSubscribeOpenError::HangsInCreation | PublishSubscribeOpenError::DoesNotExist
        ) | PublishSubscribeOpenOrCreateError::PublishSubscribeCreateError(
            PublishSubscribeCreateError::HangsInCreation
                | PublishSubscribeCreateError::IsBeingCreatedByAnotherInstance
        )
    )
}

fn pubsub_error<S: Service>(
    node: &Node<S>,
    service_name: &ServiceName,
    name: &str,
    type_name: &str,
    e: PublishSubscribeOpenOrCreateError,
) -> PortError {
    match e {
        PublishSubscribeOpenOrCreateError::PublishSubscribeOpenError(
            PublishSubscribeOpenError::IncompatibleTypes,
        ) => layout_mismatch_message::<S>(node, service_name, type_name),
        other => PortError::Open {
            name: name.to_string(),
            type_name: type_name.to_string(),
            detail: format!("{other:?}"),
        },
    }
}

/// Opens (or creates) the publish-subscribe service `name` for `T`. Data topics drop a sample
/// rather than overwrite an unread one (the reader then sees a stamp gap); control topics
/// overwrite (hello ticks are repeated until answered).
pub fn open_topic<S: Service, T: Topic>(
    node: &Node<S>,
    name: &str,
    control: bool,
) -> Result<iceoryx2::service::port_factory::publish_subscribe::PortFactory<S, T, ()>, PortError> {
    let service_name = service_name(name)?;
    let open = || {
        configured(
            node.service_builder(&service_name).publish_subscribe::<T>(),
            control,
        )
        .open_or_create()
    };
    let pattern = MessagingPattern::PublishSubscribe;
    retry_abandoned(node, &service_name, pattern, open, pubsub_hangs)
        .map_err(|e| pubsub_error(node, &service_name, name, T::TYPE_NAME, e))
}

/// A publisher of samples known by their table only (a declared topic's): bytes.
pub type RawPublisher<S> = Publisher<S, [CustomPayloadMarker], CustomHeaderMarker>;
/// A subscriber of samples known by their table only.
pub type RawSubscriber<S> = Subscriber<S, [CustomPayloadMarker], CustomHeaderMarker>;
type RawFactory<S> = iceoryx2::service::port_factory::publish_subscribe::PortFactory<
    S,
    [CustomPayloadMarker],
    CustomHeaderMarker,
>;

/// Opens (or creates) data topic `name` for samples of `info`'s layout: the iceoryx2 type
/// details a compiled topic of that table has (type name, size, alignment 8, no user
/// header), so compiled and declared participants of one type share the service.
pub fn open_raw_topic<S: Service>(
    node: &Node<S>,
    name: &str,
    info: &TopicInfo,
) -> Result<RawFactory<S>, PortError> {
    let service_name = service_name(name)?;
    let payload = TypeDetail::__internal_new_from_parts(
        TypeVariant::FixedSize,
        info.type_name,
        info.size,
        SAMPLE_ALIGN,
    )
    .map_err(|e| PortError::InvalidName {
        name: info.type_name.to_string(),
        detail: format!("not an iceoryx2 type name: {e:?}"),
    })?;
    let header = TypeDetail::new::<()>(TypeVariant::FixedSize);
    let open = || {
        let b = node
            .service_builder(&service_name)
            .publish_subscribe::<[CustomPayloadMarker]>()
            .user_header::<CustomHeaderMarker>();
        // SAFETY: the details are those of a compiled sample of this table (`topic!`:
        // `#[repr(C)]`, 8-aligned, `()` user header); every port on it copies whole samples.
        let b = unsafe {
            b.__internal_set_payload_type_details(&payload)
                .__internal_set_user_header_type_details(&header)
        };
        configured(b, false).open_or_create()
    };
    let pattern = MessagingPattern::PublishSubscribe;
    retry_abandoned(node, &service_name, pattern, open, pubsub_hangs)
        .map_err(|e| pubsub_error(node, &service_name, name, info.type_name, e))
}

/// The alignment of every bus sample (its stamp is a `u64`).
const SAMPLE_ALIGN: usize = 8;

/// Creates a publisher of `info`'s samples as bytes.
pub fn raw_publisher<S: Service>(
    node: &Node<S>,
    name: &str,
    info: &TopicInfo,
) -> Result<RawPublisher<S>, PortError> {
    open_raw_topic(node, name, info)?
        .publisher_builder()
        .max_loaned_samples(2)
        .backpressure_strategy(BackpressureStrategy::DiscardData)
        .create()
        .map_err(|e| PortError::Create {
            port: "publisher",
            name: name.to_string(),
            detail: format!("{e:?}"),
        })
}

/// Creates a subscriber of `info`'s samples as bytes, holding up to `buffer` samples.
pub fn raw_subscriber<S: Service>(
    node: &Node<S>,
    name: &str,
    info: &TopicInfo,
    buffer: usize,
) -> Result<RawSubscriber<S>, PortError> {
    open_raw_topic(node, name, info)?
        .subscriber_builder()
        .buffer_size(buffer)
        .create()
        .map_err(|e| PortError::Create {
            port: "subscriber",
            name: name.to_string(),
            detail: format!("{e:?}"),
        })
}

/// Sends `sample` (exactly the topic's size) on a raw publisher.
pub fn send_raw<S: Service>(
    publisher: &RawPublisher<S>,
    topic: &str,
    sample: &[u8],
) -> Result<(), FaultKind> {
    // SAFETY: one element of a fixed-size type (the topic's details say FixedSize).
    let mut loaned = unsafe { publisher.loan_custom_payload(1) }
        .map_err(|e| FaultKind::Transport(format!("loan on `{topic}`: {e:?}")))?;
    let out = loaned.payload_mut();
    if out.len() != sample.len() {
        return Err(FaultKind::Transport(format!(
            "`{topic}`: a sample is {} bytes on the bus, {} here",
            out.len(),
            sample.len()
        )));
    }
    // SAFETY: `out` is `sample.len()` bytes of loaned shared memory (MaybeUninit bytes).
    unsafe {
        core::ptr::copy_nonoverlapping(
            sample.as_ptr(),
            out.as_mut_ptr().cast::<u8>(),
            sample.len(),
        );
    }
    // SAFETY: every byte was written just above.
    let ready = unsafe { loaned.assume_init() };
    ready
        .send()
        .map(|_| ())
        .map_err(|e| FaultKind::Transport(format!("send on `{topic}`: {e:?}")))
}

/// The bytes of one received raw sample (as [`RawSubscriber::receive`] holds it).
fn raw_bytes<S: Service>(
    sample: &iceoryx2::sample::Sample<S, [CustomPayloadMarker], CustomHeaderMarker>,
) -> &[u8] {
    let p = sample.payload();
    // SAFETY: CustomPayloadMarker is one byte of the sample's payload.
    unsafe { core::slice::from_raw_parts(p.as_ptr().cast::<u8>(), p.len()) }
}

/// Takes the next raw sample if there is one: copies it into `out` and returns its stamp.
pub fn take_raw<S: Service>(
    sub: &RawSubscriber<S>,
    topic: &str,
    out: &mut [u8],
) -> Result<Option<u64>, FaultKind> {
    match sub.receive() {
        Ok(Some(sample)) => {
            let b = raw_bytes(&sample);
            let n = b.len().min(out.len());
            out[..n].copy_from_slice(&b[..n]);
            Ok(Some(u64::from_ne_bytes(
                b[..8].try_into().expect("a stamp"),
            )))
        }
        Ok(None) => Ok(None),
        Err(e) => Err(FaultKind::Transport(format!("receive on `{topic}`: {e:?}"))),
    }
}

/// As [`receive_one`] on a raw subscriber: copies the sample stamped `k` into `out`.
pub fn receive_raw<S: Service>(
    sub: &RawSubscriber<S>,
    topic: &str,
    k: u64,
    out: &mut [u8],
) -> Result<(), FaultKind> {
    loop {
        return match take_raw(sub, topic, out)? {
            Some(got) if got < k => continue,
            Some(got) if got == k => Ok(()),
            Some(got) => Err(FaultKind::WrongStamp {
                topic: topic.to_string(),
                expected: k,
                got,
            }),
            None => Err(FaultKind::MissingSample {
                topic: topic.to_string(),
                expected: k,
            }),
        };
    }
}

/// How long a service found half-created is opened again: its creator stopped before the
/// first step is ended by the launcher's start watch after the connect deadline, and its file
/// is then removed here (see [`crate::transport::abandoned`]).
const ABANDONED_RETRY: Duration = Duration::from_secs(10);

/// Calls `open` (an iceoryx2 open-or-create, which waits `creation_timeout` on a service
/// being created) until it does not fail as `hangs` says or [`ABANDONED_RETRY`] is over,
/// removing between attempts the service files of creators that died (named on stderr).
fn retry_abandoned<S: Service, R, E>(
    node: &Node<S>,
    service: &ServiceName,
    pattern: MessagingPattern,
    mut open: impl FnMut() -> Result<R, E>,
    hangs: impl Fn(&E) -> bool,
) -> Result<R, E> {
    let end = Instant::now() + ABANDONED_RETRY;
    let mut said = false;
    loop {
        match open() {
            Err(e) if hangs(&e) && Instant::now() < end => {
                if !std::mem::replace(&mut said, true) {
                    eprintln!(
                        "service `{service}` hangs in creation: waiting for its creator (up to {} s), removing its files if it died",
                        ABANDONED_RETRY.as_secs()
                    );
                }
                remove_abandoned_files::<S>(node.config(), service, pattern);
            }
            other => return other,
        }
    }
}

/// The service files left by dead creators (see [`crate::transport::abandoned`]), `service`'s own if
/// it exists without a dynamic config; each removal or failure is said on stderr.
fn remove_abandoned_files<S: Service>(
    config: &Config,
    service: &ServiceName,
    pattern: MessagingPattern,
) {
    let global = &config.global;
    let dir =
        std::path::PathBuf::from(std::ffi::OsStr::from_bytes(global.service_dir().as_bytes()));
    let stuck = match S::details(service, config, pattern) {
        Ok(Some(d)) if d.dynamic_details.is_none() => Some(dir.join(format!(
            "{}{}{}",
            String::from_utf8_lossy(global.prefix.as_bytes()),
            d.static_details.service_hash().as_str(),
            String::from_utf8_lossy(global.service.static_config_storage_suffix.as_bytes())
        ))),
        _ => None,
    };
    match crate::transport::abandoned::remove_abandoned(&dir, stuck.as_deref()) {
        Ok(removed) => {
            for f in removed {
                eprintln!(
                    "service `{service}`: removed {}, left half-created by a process that died",
                    f.display()
                );
            }
        }
        Err(err) => eprintln!(
            "service `{service}` hangs in creation; cannot clear {}: {err}",
            dir.display()
        ),
    }
}

/// The refusal of a type whose layout differs from the one the service was created with.
fn layout_mismatch_message<S: Service>(
    node: &Node<S>,
    service: &ServiceName,
    ours: &str,
) -> PortError {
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
        (Some(a), Some(b)) if a.base == b.base => PortError::LayoutMismatch {
            topic: service.to_string(),
            base: a.base.to_string(),
            ours: a.hash_hex.to_string(),
            theirs: b.hash_hex.to_string(),
        },
        _ => PortError::TypeMismatch {
            topic: service.to_string(),
            ours: ours.to_string(),
            theirs,
        },
    }
}

/// Creates a publisher.
pub fn publisher<S: Service, T: Topic>(
    node: &Node<S>,
    name: &str,
    control: bool,
) -> Result<Publisher<S, T, ()>, PortError> {
    open_topic::<S, T>(node, name, control)?
        .publisher_builder()
        .max_loaned_samples(2)
        .backpressure_strategy(BackpressureStrategy::DiscardData)
        .create()
        .map_err(|e| PortError::Create {
            port: "publisher",
            name: name.to_string(),
            detail: format!("{e:?}"),
        })
}

/// Creates a subscriber.
pub fn subscriber<S: Service, T: Topic>(
    node: &Node<S>,
    name: &str,
    control: bool,
) -> Result<Subscriber<S, T, ()>, PortError> {
    subscriber_buffered(node, name, control, SUBSCRIBER_BUFFER)
}

/// Creates a subscriber holding up to `buffer` samples (at most [`RECORDER_BUFFER`]).
pub fn subscriber_buffered<S: Service, T: Topic>(
    node: &Node<S>,
    name: &str,
    control: bool,
    buffer: usize,
) -> Result<Subscriber<S, T, ()>, PortError> {
    open_topic::<S, T>(node, name, control)?
        .subscriber_builder()
        .buffer_size(buffer)
        .create()
        .map_err(|e| PortError::Create {
            port: "subscriber",
            name: name.to_string(),
            detail: format!("{e:?}"),
        })
}

/// Opens (or creates) an event service.
pub fn open_event<S: Service>(
    node: &Node<S>,
    name: &str,
) -> Result<iceoryx2::service::port_factory::event::PortFactory<S>, PortError> {
    let service_name = service_name(name)?;
    let open = || {
        node.service_builder(&service_name)
            .event()
            .max_notifiers(MAX_PORTS)
            .max_listeners(MAX_PORTS)
            .max_nodes(MAX_NODES)
            .disable_notifier_created_event()
            .disable_notifier_dropped_event()
            .disable_notifier_dead_event()
            .open_or_create()
    };
    // See `open_topic`: a creator stopped mid-creation can come back as any of these.
    let hangs = |e: &EventOpenOrCreateError| {
        matches!(
            e,
            EventOpenOrCreateError::EventOpenError(
                EventOpenError::HangsInCreation | EventOpenError::DoesNotExist
            ) | EventOpenOrCreateError::EventCreateError(
                EventCreateError::IsBeingCreatedByAnotherInstance
            )
        )
    };
    retry_abandoned(node, &service_name, MessagingPattern::Event, open, hangs).map_err(|e| {
        PortError::Open {
            name: name.to_string(),
            type_name: "event".to_string(),
            detail: format!("{e:?}"),
        }
    })
}

/// The sample stamped `k` of a topic's mailbox.
pub fn from_box<T: Topic>(mailbox: &Mailbox<T>, topic: &str, k: u64) -> Result<T, FaultKind> {
    mailbox
        .read(k)
        .map(|(s, _)| s)
        .ok_or_else(|| FaultKind::MissingSample {
            topic: format!("{topic} (mailbox, takeover)"),
            expected: k,
        })
}

/// Takes the next sample of one topic, requiring stamp `k`. A sample stamped earlier is a
/// duplicate of one already read and is dropped: a process taking a role over re-sends its
/// predecessor's last output when the predecessor died between sending it and marking it
/// sent (a publisher's own stamps only rise: the bus sets them and refuses an overwrite).
/// A later stamp is refused.
pub fn receive_one<S: Service, T: Topic>(
    sub: &Subscriber<S, T, ()>,
    topic: &str,
    k: u64,
) -> Result<T, FaultKind> {
    loop {
        return match sub.receive() {
            Ok(Some(sample)) => {
                let got = sample.payload().stamp();
                if got < k {
                    continue;
                }
                if got == k {
                    Ok(*sample.payload())
                } else {
                    Err(FaultKind::WrongStamp {
                        topic: topic.to_string(),
                        expected: k,
                        got,
                    })
                }
            }
            Ok(None) => Err(FaultKind::MissingSample {
                topic: topic.to_string(),
                expected: k,
            }),
            Err(e) => Err(FaultKind::Transport(format!("receive on `{topic}`: {e:?}"))),
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::testkit::{self, Count};

    /// Contract 2 on the reading side: a sample stamped other than the step read is refused,
    /// naming the topic and both stamps; an empty topic is a missing sample.
    #[test]
    fn a_reader_refuses_a_sample_of_another_stamp_and_names_a_missing_one() {
        let iso = testkit::isolation();
        let node = create_node::<local::Service>("stamp-test", &iso.config().unwrap()).unwrap();
        let p = publisher::<local::Service, Count>(&node, "test/count", false).unwrap();
        let s = subscriber::<local::Service, Count>(&node, "test/count", false).unwrap();
        assert_eq!(
            receive_one(&s, "test/count", 2),
            Err(FaultKind::MissingSample {
                topic: "test/count".into(),
                expected: 2
            })
        );
        let mut c = Count::default();
        c.set_stamp(3);
        p.send_copy(c).unwrap();
        let err = receive_one(&s, "test/count", 2).unwrap_err();
        assert_eq!(
            err.to_string(),
            "refused a sample on topic `test/count` stamped 3, expected stamp 2"
        );
        // A duplicate of an earlier step (a takeover's re-send) is dropped.
        for stamp in [4, 4, 5] {
            c.set_stamp(stamp);
            p.send_copy(c).unwrap();
        }
        assert_eq!(receive_one(&s, "test/count", 4).map(|c| c.stamp()), Ok(4));
        assert_eq!(receive_one(&s, "test/count", 5).map(|c| c.stamp()), Ok(5));
    }

    /// A topic left half-created (its static config file still 0600, as iceoryx2 leaves it
    /// when the creator dies mid-creation) is opened: the file of the dead creator is
    /// removed and the topic created again, carrying samples (was: `HangsInCreation` for
    /// every process of the run; found by the chaos harness).
    #[test]
    fn a_topic_left_half_created_by_a_dead_creator_is_created_again() {
        use std::os::unix::fs::{OpenOptionsExt, PermissionsExt};
        let iso = testkit::isolation();
        let config = iso.config().unwrap();
        let dir = std::path::PathBuf::from(std::ffi::OsStr::from_bytes(
            config.global.service_dir().as_bytes(),
        ));
        let files = || -> std::collections::BTreeSet<std::path::PathBuf> {
            std::fs::read_dir(&dir)
                .map(|d| d.flatten().map(|e| e.path()).collect())
                .unwrap_or_default()
        };
        let node = create_node::<ipc::Service>("half-created", &config).unwrap();
        let before = files();
        let factory = open_topic::<ipc::Service, Count>(&node, "test/half", false).unwrap();
        let static_file = files()
            .difference(&before)
            .next()
            .cloned()
            .expect("the topic's static config file");
        drop(factory);
        assert!(
            !static_file.exists(),
            "the service is removed with its last port"
        );
        // The dead creator's file: created 0600, never finalized, no descriptor left open.
        std::fs::OpenOptions::new()
            .create_new(true)
            .write(true)
            .mode(0o600)
            .open(&static_file)
            .unwrap();
        let p = publisher::<ipc::Service, Count>(&node, "test/half", false).unwrap();
        let s = subscriber::<ipc::Service, Count>(&node, "test/half", false).unwrap();
        let mode = std::fs::metadata(&static_file)
            .unwrap()
            .permissions()
            .mode()
            & 0o777;
        assert_eq!(mode, 0o400, "created again and finalized");
        let mut c = Count::default();
        c.set_stamp(7);
        p.send_copy(c).unwrap();
        assert_eq!(receive_one(&s, "test/half", 7).map(|c| c.stamp()), Ok(7));
        drop((p, s, node));
        iso.remove_files();
    }
}
