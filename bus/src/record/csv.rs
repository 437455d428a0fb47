//! CSV rows of a typed sample (`step,t,<fields...>`), and the CSV tap a shadow records its
//! topic with (`<run>/shadow/<topic>.csv`). Floats are written in the
//! shortest text that parses back to the same bits (`ryu`), so records compare byte for byte.
//!
//! `ryu` (and `itoa` for integers) replaced `core::fmt` here for speed: formatting took
//! about 45 % of an in-process paper run; see `bench/src/bin/record_rows.rs`. Its text
//! differs from `Display` (`1.0` not `1`, `1e-7` not `0.0000001`) but parses to the same f64.

use crate::base::fault::FaultKind;
use crate::base::topic::{visit_values, FieldKind, Topic, Value};
use crate::transport::ports::{receive_one, subscriber_buffered, PortError};
use crate::transport::protocol::RECORDER_BUFFER;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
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

/// Writes one CSV row of `sample` (no allocation: formats on the stack into `out`).
pub fn write_row<T: Topic>(out: &mut impl Write, sample: &T, dt_s: f64) -> std::io::Result<()> {
    write_row_of(out, sample.stamp(), dt_s, |emit| {
        visit_values(sample, |field, _, value| emit(field.offset == 0, value));
    })
}

/// Writes one CSV row: step `k`, `t = k dt`, then every value `values` hands to its callback
/// (with true for the stamp field, which the row already starts with). Shared by the live
/// rows above and the export of a record's raw payloads.
pub(crate) fn write_row_of(
    out: &mut impl Write,
    k: u64,
    dt_s: f64,
    values: impl FnOnce(&mut dyn FnMut(bool, Value)),
) -> std::io::Result<()> {
    let mut ints = itoa::Buffer::new();
    let mut floats = ryu::Buffer::new();
    out.write_all(ints.format(k).as_bytes())?;
    // t = k * dt, never accumulated (contract 1).
    out.write_all(b",")?;
    out.write_all(floats.format(k as f64 * dt_s).as_bytes())?;
    let mut result = Ok(());
    values(&mut |is_stamp, value| {
        if result.is_err() || is_stamp {
            return;
        }
        let text = match value {
            Value::F64(v) => floats.format(v),
            Value::U64(v) => ints.format(v),
            Value::U32(v) => ints.format(v),
            Value::I64(v) => ints.format(v),
            Value::Bool(v) => ints.format(u8::from(v)),
            Value::U8(_) => return,
        };
        result = out
            .write_all(b",")
            .and_then(|()| out.write_all(text.as_bytes()));
    });
    result?;
    out.write_all(b"\n")
}

/// A record tap could not be created.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// Its subscriber could not be created.
    #[error(transparent)]
    Port(#[from] PortError),
    /// Its file could not be created or written.
    #[error("cannot write {path}: {source}")]
    File {
        /// The record file.
        path: std::path::PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The topic cannot be tapped so (in its words).
    #[error("{0}")]
    Unsupported(String),
}

/// One recorded topic: reads its subscriber once per step and appends a row.
pub trait CsvTap {
    /// Records the sample of step `k` (it must be there, stamped k).
    fn record(&mut self, k: u64) -> Result<(), FaultKind>;
    /// At the end: records a waiting sample stamped `k` (a next-step state) if there is one.
    fn record_last(&mut self, k: u64) -> Result<(), FaultKind>;
    /// Flushes the file.
    fn flush(&mut self) -> Result<(), FaultKind>;
}

/// A [`CsvTap`] of topic type `T` over transport `S`.
pub struct TypedTap<S: Service, T: Topic> {
    topic: String,
    sub: Subscriber<S, T, ()>,
    out: BufWriter<File>,
    dt_s: f64,
}

impl<S: Service, T: Topic> TypedTap<S, T> {
    /// Subscribes to `topic` and creates `<dir>/<topic>.csv` with its header.
    pub fn create(node: &Node<S>, topic: &str, dir: &Path, dt_s: f64) -> Result<Self, RecordError> {
        let sub = subscriber_buffered::<S, T>(node, topic, false, RECORDER_BUFFER)?;
        let path = dir.join(format!("{}.csv", topic.replace('/', "_")));
        let file_error = |source| RecordError::File {
            path: path.clone(),
            source,
        };
        let file = File::create(&path).map_err(file_error)?;
        let mut out = BufWriter::with_capacity(1 << 16, file);
        writeln!(out, "{}", csv_header::<T>()).map_err(file_error)?;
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

impl<S: Service, T: Topic> CsvTap for TypedTap<S, T> {
    fn record(&mut self, k: u64) -> Result<(), FaultKind> {
        let sample = receive_one(&self.sub, &self.topic, k)?;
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

impl<S: Service, T: Topic> Drop for TypedTap<S, T> {
    fn drop(&mut self) {
        let _ = self.out.flush();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// splitmix64: a fixed pseudo-random sequence of 64-bit patterns.
    fn splitmix(state: &mut u64) -> u64 {
        *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = *state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    crate::topic! {
        /// A test topic of one float, one array and one integer.
        pub struct Probe = "test::Probe/v1/0000000000000000" {
            /// A float.
            x: f64 = "1",
            /// Two floats.
            a: [f64; 2] = "1",
            /// An integer.
            n: u64 = "1",
        }
    }

    /// Writes a row of `Probe` with every float `v` and returns its cells.
    fn cells(v: [f64; 3], n: u64, k: u64) -> Vec<String> {
        let mut p = Probe {
            x: v[0],
            a: [v[1], v[2]],
            n,
            ..Probe::default()
        };
        p.set_stamp(k);
        let mut row = Vec::new();
        write_row(&mut row, &p, 0.01).unwrap();
        let text = String::from_utf8(row).unwrap();
        assert!(
            text.ends_with('\n') && text.matches('\n').count() == 1,
            "{text:?}"
        );
        text.trim_end().split(',').map(str::to_string).collect()
    }

    fn assert_round_trips(v: [f64; 3]) {
        let c = cells(v, u64::MAX, 123_456_789);
        assert_eq!(c.len(), 6, "{c:?}");
        assert_eq!(c[0], "123456789");
        assert_eq!(
            c[1].parse::<f64>().unwrap().to_bits(),
            (123_456_789.0f64 * 0.01).to_bits()
        );
        for (cell, x) in c[2..5].iter().zip(v) {
            let back: f64 = cell.parse().unwrap();
            assert_eq!(back.to_bits(), x.to_bits(), "{x:e} written as `{cell}`");
            // Shortest: never longer than what `Display` prints (which is also exact).
            assert!(cell.len() <= format!("{x}").len().max(format!("{x:e}").len()));
        }
        assert_eq!(c[5], u64::MAX.to_string());
    }

    #[test]
    fn floats_round_trip_to_the_same_bits() {
        let mut state = 0x5eed;
        let mut finite = 0;
        while finite < 600_000 {
            let v = [(); 3].map(|()| f64::from_bits(splitmix(&mut state)));
            if v.iter().all(|x| x.is_finite()) {
                assert_round_trips(v);
                finite += 3;
            }
        }
        // Subnormals: random mantissas under a zero exponent, both signs.
        for _ in 0..100_000 {
            let r = splitmix(&mut state);
            let sub = f64::from_bits(r & 0x800f_ffff_ffff_ffff);
            assert!(sub == 0.0 || sub.is_subnormal());
            assert_round_trips([sub, -sub, sub * 0.5]);
        }
        let edges = [
            0.0,
            -0.0,
            f64::from_bits(1),
            -f64::from_bits(1),
            f64::from_bits(0x000f_ffff_ffff_ffff),
            f64::MIN_POSITIVE,
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            1.0,
            1.0 + f64::EPSILON,
            1e-7,
            1e16,
            1e300,
            -1e-300,
            0.1,
            0.01 * 3.0,
            123_456_789.012_345_67,
        ];
        for w in edges.windows(3) {
            assert_round_trips([w[0], w[1], w[2]]);
        }
        // -0 keeps its sign in the text.
        assert!(cells([-0.0, 0.0, 1.0], 0, 0)[2].starts_with('-'));
    }

    #[test]
    fn header_names_every_column_of_a_row() {
        assert_eq!(csv_header::<Probe>(), "step,t,x,a_0,a_1,n");
        assert_eq!(
            cells([1.5, -2.0, 3.25], 7, 2),
            ["2", "0.02", "1.5", "-2.0", "3.25", "7"]
        );
    }
}
