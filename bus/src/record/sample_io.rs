//! Untyped access to a topic's samples, for the recorder, the live tools and replay: a
//! [`SampleReader`] copies the next sample's bytes out of a typed subscriber, a
//! [`SampleWriter`] publishes bytes as a typed sample. The registry makes them per type
//! ([`crate::app::registry::TopicEntry`]), so the ports carry the type's own iceoryx2 type name.

use crate::base::topic::generate::TopicInfo;
use crate::base::topic::Topic;
use crate::platform::shm::ShmError;
use crate::record::cdr::{copy_fields, copy_fields_raw};
use crate::transport::mailbox::{Mailbox, RawMailbox};
use crate::transport::ports::{
    publisher, raw_publisher, raw_subscriber, send_raw, subscriber_buffered, take_raw, PortError,
    RawPublisher, RawSubscriber,
};
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;

/// The next sample of a topic, as bytes.
pub trait SampleReader {
    /// Takes the next sample if one is there: copies its fields into `out` (`size` bytes,
    /// padding left as it is) and returns its stamp. Allocation-free.
    fn take_into(&mut self, out: &mut [u8]) -> Result<Option<u64>, String>;
    /// Bytes of one sample.
    fn size(&self) -> usize;
}

/// The sample of a given step of a topic, as bytes (the recorder's reader).
pub trait StepReader {
    /// Copies the fields of the sample for step `k` into `out` (`size` bytes, padding left
    /// as it is) and returns its stamp (another than `k`: out of order), None if there is
    /// none. Allocation-free.
    fn read_step(&mut self, k: u64, out: &mut [u8]) -> Result<Option<u64>, String>;
}

/// A [`StepReader`] taking the next sample of a subscriber's queue (its stamp says which).
pub struct Queued(pub Box<dyn SampleReader>);

impl StepReader for Queued {
    fn read_step(&mut self, _k: u64, out: &mut [u8]) -> Result<Option<u64>, String> {
        self.0.take_into(out)
    }
}

/// A [`StepReader`] over the mailbox ring of a topic of `T` (see [`crate::transport::mailbox`]).
pub struct BoxReader<T: Topic> {
    mailbox: Mailbox<T>,
}

impl<T: Topic> BoxReader<T> {
    /// Opens the mailbox of `topic` in the run with iceoryx2 `prefix`.
    pub fn open(prefix: &str, topic: &str) -> Result<Self, ShmError> {
        Ok(Self {
            mailbox: Mailbox::open(prefix, topic)?,
        })
    }
}

impl<T: Topic> StepReader for BoxReader<T> {
    fn read_step(&mut self, k: u64, out: &mut [u8]) -> Result<Option<u64>, String> {
        Ok(self.mailbox.read(k).map(|(sample, _)| {
            copy_fields(&sample, out);
            k
        }))
    }
}

/// Publishes samples given as bytes.
pub trait SampleWriter {
    /// Publishes `bytes` (exactly `size` bytes, a sample of the type) as one sample.
    fn publish(&mut self, bytes: &[u8]) -> Result<(), String>;
    /// Bytes of one sample.
    fn size(&self) -> usize;
}

/// A [`SampleReader`] over a subscriber of `T`.
pub struct TypedReader<S: Service, T: Topic> {
    sub: Subscriber<S, T, ()>,
    topic: String,
}

impl<S: Service, T: Topic> TypedReader<S, T> {
    /// Subscribes to `topic` with a buffer of `buffer` samples.
    pub fn create(node: &Node<S>, topic: &str, buffer: usize) -> Result<Self, PortError> {
        Ok(Self {
            sub: subscriber_buffered::<S, T>(node, topic, false, buffer)?,
            topic: topic.to_string(),
        })
    }
}

impl<S: Service, T: Topic> SampleReader for TypedReader<S, T> {
    fn take_into(&mut self, out: &mut [u8]) -> Result<Option<u64>, String> {
        match self.sub.receive() {
            Ok(Some(sample)) => {
                copy_fields(sample.payload(), out);
                Ok(Some(sample.payload().stamp()))
            }
            Ok(None) => Ok(None),
            Err(e) => Err(format!("receive on `{}`: {e:?}", self.topic)),
        }
    }

    fn size(&self) -> usize {
        core::mem::size_of::<T>()
    }
}

/// A [`SampleWriter`] over a publisher of `T`.
pub struct TypedWriter<S: Service, T: Topic> {
    publisher: Publisher<S, T, ()>,
    topic: String,
}

impl<S: Service, T: Topic> TypedWriter<S, T> {
    /// Creates a publisher on `topic` (the data topics' settings).
    pub fn create(node: &Node<S>, topic: &str) -> Result<Self, PortError> {
        Ok(Self {
            publisher: publisher::<S, T>(node, topic, false)?,
            topic: topic.to_string(),
        })
    }
}

impl<S: Service, T: Topic> SampleWriter for TypedWriter<S, T> {
    fn publish(&mut self, bytes: &[u8]) -> Result<(), String> {
        if bytes.len() != core::mem::size_of::<T>() {
            return Err(format!(
                "`{}`: a sample of {} is {} bytes, got {}",
                self.topic,
                T::TYPE_NAME,
                core::mem::size_of::<T>(),
                bytes.len()
            ));
        }
        let mut value = T::default();
        // SAFETY: `T` is plain data (`topic!`: only f64, u64, u32 and arrays of them, for
        // which every bit pattern is valid) and `bytes` holds exactly size_of::<T>() bytes.
        unsafe {
            core::ptr::copy_nonoverlapping(
                bytes.as_ptr(),
                core::ptr::from_mut(&mut value).cast::<u8>(),
                bytes.len(),
            );
        }
        self.publisher
            .loan_uninit()
            .map_err(|e| format!("loan on `{}`: {e:?}", self.topic))?
            .write_payload(value)
            .send()
            .map(|_| ())
            .map_err(|e| format!("send on `{}`: {e:?}", self.topic))
    }

    fn size(&self) -> usize {
        core::mem::size_of::<T>()
    }
}

/// A [`SampleReader`] of a declared topic: a raw subscriber and the topic's table.
pub struct RawReader<S: Service> {
    sub: RawSubscriber<S>,
    topic: String,
    info: TopicInfo,
    scratch: Vec<u8>,
}

impl<S: Service> RawReader<S> {
    /// Subscribes to `topic`, samples of `info`, with a buffer of `buffer` samples.
    pub fn create(
        node: &Node<S>,
        topic: &str,
        info: &TopicInfo,
        buffer: usize,
    ) -> Result<Self, PortError> {
        Ok(Self {
            sub: raw_subscriber(node, topic, info, buffer)?,
            topic: topic.to_string(),
            info: *info,
            scratch: vec![0; info.size],
        })
    }
}

impl<S: Service> SampleReader for RawReader<S> {
    fn take_into(&mut self, out: &mut [u8]) -> Result<Option<u64>, String> {
        let got = take_raw(&self.sub, &self.topic, &mut self.scratch).map_err(|e| e.to_string())?;
        if got.is_some() {
            copy_fields_raw(self.info.fields, &self.scratch, out);
        }
        Ok(got)
    }

    fn size(&self) -> usize {
        self.info.size
    }
}

/// A [`StepReader`] over the mailbox ring of a declared topic.
pub struct RawBoxReader {
    mailbox: RawMailbox,
    info: TopicInfo,
    scratch: Vec<u8>,
}

impl RawBoxReader {
    /// Opens the mailbox of `topic` (samples of `info`) in the run with iceoryx2 `prefix`.
    pub fn open(prefix: &str, topic: &str, info: &TopicInfo) -> Result<Self, ShmError> {
        Ok(Self {
            mailbox: RawMailbox::open(prefix, topic, info.size)?,
            info: *info,
            scratch: vec![0; info.size],
        })
    }
}

impl StepReader for RawBoxReader {
    fn read_step(&mut self, k: u64, out: &mut [u8]) -> Result<Option<u64>, String> {
        Ok(self.mailbox.read(k, &mut self.scratch).map(|_| {
            copy_fields_raw(self.info.fields, &self.scratch, out);
            k
        }))
    }
}

/// A [`SampleWriter`] of a declared topic.
pub struct RawWriter<S: Service> {
    publisher: RawPublisher<S>,
    topic: String,
    size: usize,
}

impl<S: Service> RawWriter<S> {
    /// Creates a publisher on `topic` for samples of `info`.
    pub fn create(node: &Node<S>, topic: &str, info: &TopicInfo) -> Result<Self, PortError> {
        Ok(Self {
            publisher: raw_publisher(node, topic, info)?,
            topic: topic.to_string(),
            size: info.size,
        })
    }
}

impl<S: Service> SampleWriter for RawWriter<S> {
    fn publish(&mut self, bytes: &[u8]) -> Result<(), String> {
        if bytes.len() != self.size {
            return Err(format!(
                "`{}`: a sample is {} bytes, got {}",
                self.topic,
                self.size,
                bytes.len()
            ));
        }
        send_raw(&self.publisher, &self.topic, bytes).map_err(|e| e.to_string())
    }

    fn size(&self) -> usize {
        self.size
    }
}
