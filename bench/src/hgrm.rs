//! The HdrHistogram percentile-distribution text format (`.hgrm`).
//!
//! The layout of HdrHistogram's `outputPercentileDistribution`, readable by its plotter:
//! a header, one line per percentile step (value, percentile, total count, 1/(1-percentile)),
//! the 100 % line without the last column, then mean/stddev, max/count and bucket lines.

use hdrhistogram::Histogram;
use std::io::{self, Write};

/// Writes `hist` as a percentile distribution, values divided by `unit_ratio`
/// (1000 turns ns into us); `ticks_per_half_distance` percentile steps per halving of the
/// distance to 100 % (HdrHistogram's default is 5).
pub fn write_percentiles<W: Write>(
    hist: &Histogram<u64>,
    ticks_per_half_distance: u32,
    unit_ratio: f64,
    out: &mut W,
) -> io::Result<()> {
    let digits = usize::from(hist.sigfig());
    writeln!(
        out,
        "{:>12} {:>14} {:>10} {:>14}\n",
        "Value", "Percentile", "TotalCount", "1/(1-Percentile)"
    )?;
    let mut total: u64 = 0;
    if !hist.is_empty() {
        for v in hist.iter_quantiles(ticks_per_half_distance) {
            total += v.count_since_last_iteration();
            let value = v.value_iterated_to() as f64 / unit_ratio;
            let q = v.quantile_iterated_to();
            if q < 1.0 {
                writeln!(
                    out,
                    "{value:12.digits$} {q:2.12} {total:10} {:14.2}",
                    1.0 / (1.0 - q)
                )?;
            } else {
                writeln!(out, "{value:12.digits$} {q:2.12} {total:10}")?;
            }
        }
    }
    let sub_buckets = (2 * 10u64.pow(u32::from(hist.sigfig()))).next_power_of_two();
    writeln!(
        out,
        "#[Mean    = {:12.digits$}, StdDeviation   = {:12.digits$}]",
        hist.mean() / unit_ratio,
        hist.stdev() / unit_ratio
    )?;
    writeln!(
        out,
        "#[Max     = {:12.digits$}, Total count    = {:12}]",
        hist.max() as f64 / unit_ratio,
        hist.len()
    )?;
    writeln!(
        out,
        "#[Buckets = {:12}, SubBuckets     = {:12}]",
        hist.buckets(),
        sub_buckets
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::latency::LatencyHistogram;

    fn render(lat: &LatencyHistogram) -> String {
        let mut buf = Vec::new();
        write_percentiles(lat.histogram(), 5, 1000.0, &mut buf).unwrap();
        String::from_utf8(buf).unwrap()
    }

    /// Rows: (value, percentile, total count) of the body lines.
    fn rows(text: &str) -> Vec<(f64, f64, u64)> {
        text.lines()
            .skip(2)
            .take_while(|l| !l.starts_with('#'))
            .map(|l| {
                let f: Vec<&str> = l.split_whitespace().collect();
                (
                    f[0].parse().unwrap(),
                    f[1].parse().unwrap(),
                    f[2].parse().unwrap(),
                )
            })
            .collect()
    }

    #[test]
    fn distribution_is_monotone_and_ends_at_the_max_with_all_counts() {
        let mut lat = LatencyHistogram::new();
        for ns in 1..=1000 {
            lat.record_ns(ns * 10); // 10 ns .. 10 us
        }
        let text = render(&lat);
        assert!(text.starts_with("       Value     Percentile TotalCount 1/(1-Percentile)\n\n"));
        let r = rows(&text);
        assert!(r.len() > 20, "{} rows", r.len());
        for w in r.windows(2) {
            assert!(
                w[1].0 >= w[0].0 && w[1].1 >= w[0].1 && w[1].2 >= w[0].2,
                "{w:?}"
            );
        }
        let last = r.last().unwrap();
        assert_eq!(last.1, 1.0);
        assert_eq!(last.2, 1000);
        assert!((last.0 - 10.0).abs() < 0.01, "last value {} us", last.0);
        // The median row is the 5 us sample (value in us, 3 decimals).
        let median = r.iter().find(|row| row.1 >= 0.5).unwrap();
        assert!((median.0 - 5.0).abs() < 0.01, "median {} us", median.0);
        // 10 us is stored as the top of its bucket (width 8 ns above 8192 ns).
        let max = lat.histogram().max();
        assert!((10_000..10_008).contains(&max), "max {max} ns");
        let max_line = format!(
            "#[Max     = {:12.3}, Total count    =         1000]",
            max as f64 / 1000.0
        );
        assert!(text.contains(&max_line), "{text}");
        assert!(text.contains("SubBuckets     =         2048]"));
    }

    #[test]
    fn an_empty_histogram_gives_header_and_footer_only() {
        let text = render(&LatencyHistogram::new());
        assert!(rows(&text).is_empty());
        assert!(text.contains("Total count    =            0]"));
    }
}
