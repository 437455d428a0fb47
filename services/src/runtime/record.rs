//! Record files: `record/<topic>.csv`, columns `step,t,<fields...>`, floats in Rust's
//! shortest round-trip formatting so records compare byte for byte.

use crate::fault::FaultKind;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use refuel_schema::{visit_values, FieldKind, Topic, Value};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

/// CSV header of a topic: `step,t` then every field but the stamp; array element i of
/// field `a` is column `a_i`.
#[must_use]
pub fn csv_header<T: Topic>() -> String {
    let mut header = String::from("step,t");
    for f in &T::FIELDS[1..] {
        match f.kind {
            FieldKind::F64Array(n) => {
                (0..n).for_each(|i| header.push_str(&format!(",{}_{i}", f.name)))
            }
            FieldKind::Bytes(_) => {}
            _ => header.push_str(&format!(",{}", f.name)),
        }
    }
    header
}

/// Writes one CSV row of `sample` (no allocation: formats straight into the buffer).
pub fn write_row<T: Topic>(out: &mut impl Write, sample: &T, dt_s: f64) -> std::io::Result<()> {
    let k = sample.stamp();
    // t = k * dt, never accumulated (contract 1).
    write!(out, "{k},{}", k as f64 * dt_s)?;
    let mut result = Ok(());
    visit_values(sample, |field, _, value| {
        if result.is_err() || field.offset == 0 {
            return;
        }
        result = match value {
            Value::F64(v) => write!(out, ",{v}"),
            Value::U64(v) => write!(out, ",{v}"),
            Value::U32(v) => write!(out, ",{v}"),
            Value::U8(_) => Ok(()),
        };
    });
    result?;
    out.write_all(b"\n")
}

/// One recorded topic: reads its subscriber once per step and appends a row.
pub trait RecordTap {
    /// Records the sample of step `k` (it must be there, stamped k).
    fn record(&mut self, k: u64) -> Result<(), FaultKind>;
    /// At the end: records a waiting sample stamped `k` (a next-step state) if there is one.
    fn record_last(&mut self, k: u64) -> Result<(), FaultKind>;
    /// Flushes the file.
    fn flush(&mut self) -> Result<(), FaultKind>;
}

/// A [`RecordTap`] of topic type `T` over transport `S`.
pub struct Tap<S: Service, T: Topic> {
    topic: String,
    sub: Subscriber<S, T, ()>,
    out: BufWriter<File>,
    dt_s: f64,
}

impl<S: Service, T: Topic> Tap<S, T> {
    /// Subscribes to `topic` and creates `<dir>/<topic>.csv` with its header.
    pub fn create(node: &Node<S>, topic: &str, dir: &Path, dt_s: f64) -> Result<Self, String> {
        let sub = crate::runtime::bus::subscriber::<S, T>(node, topic, false)?;
        let path = dir.join(format!("{}.csv", topic.replace('/', "_")));
        let file =
            File::create(&path).map_err(|e| format!("cannot create {}: {e}", path.display()))?;
        let mut out = BufWriter::with_capacity(1 << 16, file);
        writeln!(out, "{}", csv_header::<T>())
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        Ok(Self {
            topic: topic.to_string(),
            sub,
            out,
            dt_s,
        })
    }

    fn write(&mut self, sample: &T) -> Result<(), FaultKind> {
        write_row(&mut self.out, sample, self.dt_s).map_err(|e| {
            FaultKind::Transport(format!("writing the record of `{}`: {e}", self.topic))
        })
    }
}

impl<S: Service, T: Topic> RecordTap for Tap<S, T> {
    fn record(&mut self, k: u64) -> Result<(), FaultKind> {
        let sample = crate::runtime::participant::receive_one(&self.sub, &self.topic, k)?;
        self.write(&sample)
    }

    fn record_last(&mut self, k: u64) -> Result<(), FaultKind> {
        match self.sub.receive() {
            Ok(Some(s)) if s.payload().stamp() == k => {
                let sample = *s.payload();
                self.write(&sample)
            }
            Ok(Some(s)) => Err(FaultKind::WrongStamp {
                topic: self.topic.clone(),
                expected: k,
                got: s.payload().stamp(),
            }),
            Ok(None) => Ok(()),
            Err(e) => Err(FaultKind::Transport(format!(
                "receive on `{}`: {e:?}",
                self.topic
            ))),
        }
    }

    fn flush(&mut self) -> Result<(), FaultKind> {
        self.out.flush().map_err(|e| {
            FaultKind::Transport(format!("flushing the record of `{}`: {e}", self.topic))
        })
    }
}

impl<S: Service, T: Topic> Drop for Tap<S, T> {
    fn drop(&mut self) {
        let _ = self.out.flush();
    }
}
