//! Latency histograms in nanoseconds and their percentile summary.

use hdrhistogram::Histogram;
use std::time::Duration;

/// An hdrhistogram of latencies in ns, 1 ns to 60 s, 3 significant digits.
///
/// Recording is allocation-free (the counts array is sized at construction), so it can sit
/// inside a measured loop.
#[derive(Debug, Clone)]
pub struct LatencyHistogram {
    hist: Histogram<u64>,
}

/// The percentiles a benchmark row prints, in ns, and the loop rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    /// Number of recorded values.
    pub count: u64,
    /// Median, ns.
    pub p50_ns: u64,
    /// 90th percentile, ns.
    pub p90_ns: u64,
    /// 99th percentile, ns.
    pub p99_ns: u64,
    /// 99.9th percentile, ns.
    pub p999_ns: u64,
    /// Largest recorded value, ns.
    pub max_ns: u64,
    /// Recorded values per second of wall time of the measured loop, 1/s.
    pub rate_per_s: f64,
}

impl LatencyHistogram {
    /// Largest value recorded exactly; larger ones are clamped to it, ns.
    pub const MAX_NS: u64 = 60_000_000_000;
    /// Significant decimal digits kept per value.
    pub const SIGFIG: u8 = 3;

    /// An empty histogram.
    #[must_use]
    pub fn new() -> Self {
        let hist = Histogram::new_with_bounds(1, Self::MAX_NS, Self::SIGFIG)
            .expect("constant histogram bounds are valid");
        Self { hist }
    }

    /// Records one latency in ns (clamped to [`Self::MAX_NS`]).
    pub fn record_ns(&mut self, ns: u64) {
        self.hist.saturating_record(ns);
    }

    /// The underlying histogram.
    #[must_use]
    pub fn histogram(&self) -> &Histogram<u64> {
        &self.hist
    }

    /// Percentiles of what was recorded; `elapsed` is the wall time of the measured loop.
    #[must_use]
    pub fn summary(&self, elapsed: Duration) -> Summary {
        let h = &self.hist;
        let secs = elapsed.as_secs_f64();
        Summary {
            count: h.len(),
            p50_ns: h.value_at_quantile(0.50),
            p90_ns: h.value_at_quantile(0.90),
            p99_ns: h.value_at_quantile(0.99),
            p999_ns: h.value_at_quantile(0.999),
            max_ns: h.max(),
            rate_per_s: if secs > 0.0 {
                h.len() as f64 / secs
            } else {
                0.0
            },
        }
    }
}

impl Default for LatencyHistogram {
    fn default() -> Self {
        Self::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 1..=1000 ns once each: below 2048 every value has its own bucket, so the percentiles
    /// are exact order statistics.
    #[test]
    fn percentiles_of_a_uniform_sample_are_its_order_statistics() {
        let mut lat = LatencyHistogram::new();
        for ns in 1..=1000 {
            lat.record_ns(ns);
        }
        let s = lat.summary(Duration::from_millis(500));
        assert_eq!(s.count, 1000);
        assert_eq!(s.p50_ns, 500);
        assert_eq!(s.p90_ns, 900);
        assert_eq!(s.p99_ns, 990);
        assert_eq!(s.p999_ns, 999);
        assert_eq!(s.max_ns, 1000);
        assert_eq!(s.rate_per_s, 2000.0);
    }

    /// One outlier among many equal values moves only the top of the distribution, and a
    /// large value keeps 3 significant digits.
    #[test]
    fn an_outlier_shows_only_in_the_tail() {
        let mut lat = LatencyHistogram::new();
        for _ in 0..9999 {
            lat.record_ns(1500);
        }
        lat.record_ns(65_432_100);
        let s = lat.summary(Duration::from_secs(1));
        assert_eq!((s.p50_ns, s.p99_ns, s.p999_ns), (1500, 1500, 1500));
        let rel_err = (s.max_ns as f64 - 65_432_100.0).abs() / 65_432_100.0;
        assert!(rel_err < 1e-3, "max {} ns", s.max_ns);
    }

    #[test]
    fn values_beyond_the_range_are_clamped_not_lost() {
        let mut lat = LatencyHistogram::new();
        lat.record_ns(u64::MAX);
        let s = lat.summary(Duration::ZERO);
        assert_eq!(s.count, 1);
        assert!(s.max_ns >= LatencyHistogram::MAX_NS);
        assert_eq!(s.rate_per_s, 0.0);
    }
}
