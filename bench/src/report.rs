//! Printing a measurement, its `.hgrm` file and its row in `summary.tsv`.
//!
//! `summary.tsv` is the machine-readable record of a benchmark run: one header line, then one
//! row per measurement (label, mechanism, placement, metric, count, p50/p90/p99/p99.9/max in
//! ns, rate in 1/s). `scripts/bench-bus.sh` renders it as markdown and computes ratios.

use crate::args::Placement;
use crate::hgrm;
use crate::latency::{LatencyHistogram, Summary};
use std::fs::{self, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::Path;
use std::time::Duration;

/// What a histogram measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Metric {
    /// Initiator to responder and back, timed by the initiator.
    RoundTrip,
    /// Responder to initiator, timed from a stamp the responder wrote just before the hand-off.
    OneWay,
    /// Bus runtime: one participant's step to the next stage's participant's step, through
    /// the scheduler (ack, barrier, tick: two hops, as a round trip has).
    StageHandoff,
    /// Bus runtime: one participant's step k to its step k+1 (every stage and the recorder).
    StepCycle,
}

impl Metric {
    /// Short name: `rt` or `oneway`.
    #[must_use]
    pub fn slug(self) -> &'static str {
        match self {
            Metric::RoundTrip => "rt",
            Metric::OneWay => "oneway",
            Metric::StageHandoff => "handoff",
            Metric::StepCycle => "cycle",
        }
    }

    /// Name for tables.
    #[must_use]
    pub fn describe(self) -> &'static str {
        match self {
            Metric::RoundTrip => "round trip",
            Metric::OneWay => "one way",
            Metric::StageHandoff => "stage hand-off (1 hop)",
            Metric::StepCycle => "step cycle",
        }
    }
}

/// The header line of `summary.tsv`.
pub const SUMMARY_HEADER: &str =
    "label\tmechanism\tplacement\tmetric\tcount\tp50_ns\tp90_ns\tp99_ns\tp999_ns\tmax_ns\trate_per_s";

/// One measured histogram and what it measures.
#[derive(Debug)]
pub struct Measurement<'a> {
    /// Short name of the mechanism for file names, e.g. `futex-process`.
    pub mechanism_slug: &'a str,
    /// Name of the mechanism for tables.
    pub mechanism: &'a str,
    /// Where the participants ran.
    pub placement: Placement,
    /// What was timed.
    pub metric: Metric,
    /// The recorded latencies.
    pub latency: &'a LatencyHistogram,
    /// Wall time of the measured loop (for the rate).
    pub elapsed: Duration,
}

impl Measurement<'_> {
    /// `<mechanism>-<metric>-<placement>`, e.g. `futex-process-rt-core0`.
    #[must_use]
    pub fn label(&self) -> String {
        format!(
            "{}-{}-{}",
            self.mechanism_slug,
            self.metric.slug(),
            self.placement.slug()
        )
    }

    /// The `summary.tsv` row (without newline).
    #[must_use]
    pub fn tsv_row(&self) -> String {
        let s = self.latency.summary(self.elapsed);
        format!(
            "{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{:.0}",
            self.label(),
            self.mechanism,
            self.placement.describe(),
            self.metric.describe(),
            s.count,
            s.p50_ns,
            s.p90_ns,
            s.p99_ns,
            s.p999_ns,
            s.max_ns,
            s.rate_per_s
        )
    }

    /// Prints a line to stdout, writes `<out>/<label>.hgrm` (values in us) and appends the row
    /// to `<out>/summary.tsv` (writing the header first if the file is new).
    pub fn report(&self, out_dir: &Path) -> io::Result<Summary> {
        let s = self.latency.summary(self.elapsed);
        println!(
            "{:<44} n={:<8} p50={:>9.3} p90={:>9.3} p99={:>9.3} p99.9={:>9.3} max={:>10.3} us  {:>10.0}/s",
            self.label(),
            s.count,
            us(s.p50_ns),
            us(s.p90_ns),
            us(s.p99_ns),
            us(s.p999_ns),
            us(s.max_ns),
            s.rate_per_s
        );
        fs::create_dir_all(out_dir)?;
        let hgrm_path = out_dir.join(format!("{}.hgrm", self.label()));
        let mut w = BufWriter::new(fs::File::create(&hgrm_path)?);
        hgrm::write_percentiles(self.latency.histogram(), 5, 1000.0, &mut w)?;
        w.flush()?;
        let tsv_path = out_dir.join("summary.tsv");
        let is_new = !tsv_path.exists();
        let mut tsv = OpenOptions::new()
            .create(true)
            .append(true)
            .open(&tsv_path)?;
        if is_new {
            writeln!(tsv, "{SUMMARY_HEADER}")?;
        }
        writeln!(tsv, "{}", self.tsv_row())?;
        Ok(s)
    }
}

fn us(ns: u64) -> f64 {
    ns as f64 / 1000.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn report_writes_hgrm_and_one_tsv_row_per_measurement_under_one_header() {
        let dir = std::env::temp_dir().join(format!("refuel-bench-report-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        let mut lat = LatencyHistogram::new();
        for ns in [500, 1000, 1500, 2000] {
            lat.record_ns(ns);
        }
        let placement = Placement {
            core_initiator: 0,
            core_responder: 1,
        };
        for metric in [Metric::RoundTrip, Metric::OneWay] {
            let m = Measurement {
                mechanism_slug: "futex-process",
                mechanism: "futex, two processes",
                placement,
                metric,
                latency: &lat,
                elapsed: Duration::from_millis(2),
            };
            let s = m.report(&dir).unwrap();
            assert_eq!(s.p50_ns, 1000);
        }
        let tsv = fs::read_to_string(dir.join("summary.tsv")).unwrap();
        let lines: Vec<&str> = tsv.lines().collect();
        assert_eq!(lines[0], SUMMARY_HEADER);
        assert_eq!(
            lines[1],
            "futex-process-rt-cores0-1\tfutex, two processes\tcores 0/1\tround trip\t4\t1000\t2000\t2000\t2000\t2000\t2000"
        );
        assert!(lines[2].starts_with("futex-process-oneway-cores0-1\t"));
        assert_eq!(lines.len(), 3);
        let columns = SUMMARY_HEADER.split('\t').count();
        assert!(lines.iter().all(|l| l.split('\t').count() == columns));
        let hgrm = fs::read_to_string(dir.join("futex-process-rt-cores0-1.hgrm")).unwrap();
        assert!(hgrm.contains("Total count    =            4]"));
        fs::remove_dir_all(&dir).unwrap();
    }
}
