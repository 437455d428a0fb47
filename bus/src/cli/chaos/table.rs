//! The chaos tables: one row per faulted role and phase (a trial with two targets counts in
//! both rows), then one row per trial.

use super::plan::{Fault, Phase};
use super::trial::{Outcome, TrialResult};
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// The nearest-rank percentile `q` (0..=1) of `sorted` (ascending, not empty).
fn percentile(sorted: &[f64], q: f64) -> f64 {
    let rank = (q * sorted.len() as f64).ceil() as usize;
    sorted[rank.clamp(1, sorted.len()) - 1]
}

/// `p50 / max` of `values` in ms, `-` if there are none.
fn p50_max(values: &mut [f64]) -> (String, String) {
    if values.is_empty() {
        return ("-".into(), "-".into());
    }
    values.sort_by(f64::total_cmp);
    (
        format!("{:.0}", percentile(values, 0.5)),
        format!("{:.0}", values[values.len() - 1]),
    )
}

#[derive(Default)]
struct Cell {
    trials: usize,
    kills: usize,
    stops: usize,
    identical: usize,
    detection: Vec<f64>,
    recovery: Vec<f64>,
}

/// The role x phase table (markdown).
#[must_use]
pub fn summary_table(results: &[TrialResult]) -> String {
    let mut cells: BTreeMap<(String, Phase), Cell> = BTreeMap::new();
    for r in results {
        for d in &r.deliveries {
            let c = cells
                .entry((d.target.role.clone(), r.plan.phase))
                .or_default();
            c.trials += 1;
            match d.target.fault {
                Fault::Kill => c.kills += 1,
                Fault::Stop => c.stops += 1,
            }
            c.identical += usize::from(r.outcome == Outcome::Identical);
            c.detection.extend(d.detection_ms);
            c.recovery.extend(d.recovery_ms);
        }
    }
    let mut md = String::from(
        "| role | phase | trials | kill / stop | identical | detection p50 / max ms | recovery p50 / max ms |\n|---|---|---:|---:|---:|---:|---:|\n",
    );
    for ((role, phase), c) in &mut cells {
        let (dp, dm) = p50_max(&mut c.detection);
        let (rp, rm) = p50_max(&mut c.recovery);
        let _ = writeln!(
            md,
            "| {role} | {phase} | {} | {} / {} | {:.0} % | {dp} / {dm} | {rp} / {rm} |",
            c.trials,
            c.kills,
            c.stops,
            100.0 * c.identical as f64 / c.trials as f64,
        );
    }
    let identical = results
        .iter()
        .filter(|r| r.outcome == Outcome::Identical)
        .count();
    let mut detection: Vec<f64> = results
        .iter()
        .flat_map(|r| r.deliveries.iter().filter_map(|d| d.detection_ms))
        .collect();
    let mut recovery: Vec<f64> = results
        .iter()
        .flat_map(|r| r.deliveries.iter().filter_map(|d| d.recovery_ms))
        .collect();
    let (dp, dm) = p50_max(&mut detection);
    let (rp, rm) = p50_max(&mut recovery);
    let _ = writeln!(
        md,
        "| **all** | | {} | | {:.0} % ({identical} of {}) | {dp} / {dm} | {rp} / {rm} |",
        results.len(),
        if results.is_empty() {
            0.0
        } else {
            100.0 * identical as f64 / results.len() as f64
        },
        results.len(),
    );
    md
}

/// `ms` as a whole number, `-` if absent.
fn ms(v: Option<f64>) -> String {
    v.map_or_else(|| "-".into(), |v| format!("{v:.0}"))
}

/// One row per trial (markdown).
#[must_use]
pub fn trial_table(results: &[TrialResult]) -> String {
    let mut md = String::from(
        "| trial | phase | faults (role: fault at step, pid) | swap / shadow | outcome | detection ms | recovery ms | re-drawn (fault not delivered) |\n|---:|---|---|---|---|---:|---:|---|\n",
    );
    for r in results {
        let faults: Vec<String> = r
            .deliveries
            .iter()
            .map(|d| {
                let at = d
                    .step
                    .map_or("before step 0".into(), |s| format!("at step {s}"));
                match (&d.missed, d.pid) {
                    (Some(why), _) => {
                        format!(
                            "{}: {} not delivered ({why})",
                            d.target.role, d.target.fault
                        )
                    }
                    (None, Some(pid)) => {
                        format!("{}: {} {at}, pid {pid}", d.target.role, d.target.fault)
                    }
                    (None, None) => format!("{}: {}", d.target.role, d.target.fault),
                }
            })
            .collect();
        let swap = match (&r.plan.swap_role, &r.swap) {
            (Some(role), Some(said)) => format!("{role}: {said}"),
            (Some(role), None) => format!("{role}: not requested"),
            _ => String::new(),
        };
        let times = |f: fn(&super::trial::Delivery) -> Option<f64>| {
            r.deliveries
                .iter()
                .map(|d| ms(f(d)))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let redrawn = if r.redrawn.is_empty() {
            "-".to_string()
        } else {
            r.redrawn.join("; then ")
        };
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} |",
            r.plan.index,
            r.plan.phase,
            cell(&faults.join("; ")),
            cell(&swap),
            cell(&r.outcome.to_string()),
            times(|d| d.detection_ms),
            times(|d| d.recovery_ms),
            cell(&redrawn),
        );
    }
    md
}

/// Text fit for a markdown table cell (no `|`, one line).
fn cell(text: &str) -> String {
    text.replace('|', "/").replace('\n', " ")
}

#[cfg(test)]
mod tests {
    use super::super::plan::{Target, TrialPlan};
    use super::super::trial::Delivery;
    use super::*;

    fn result(index: u32, role: &str, outcome: Outcome, detection: Option<f64>) -> TrialResult {
        TrialResult {
            plan: TrialPlan {
                index,
                phase: Phase::Stepping,
                targets: vec![Target {
                    role: role.into(),
                    fault: Fault::Kill,
                }],
                at_step: 10,
                delay_ms: 0,
                swap_role: None,
            },
            deliveries: vec![Delivery {
                target: Target {
                    role: role.into(),
                    fault: Fault::Kill,
                },
                pid: Some(100 + index),
                step: Some(12),
                detection_ms: detection,
                recovery_ms: detection.map(|d| d + 10.0),
                missed: None,
                fault_unix_ns: Some(1),
            }],
            swap: None,
            outcome,
            redrawn: Vec::new(),
        }
    }

    #[test]
    fn the_tables_count_each_trial_and_show_a_differing_record() {
        let results = [
            result(0, "plant", Outcome::Identical, Some(20.0)),
            result(1, "plant", Outcome::Identical, Some(40.0)),
            result(
                2,
                "plant",
                Outcome::Differs("record/run.mcap differs from byte 7".into()),
                Some(30.0),
            ),
            result(
                3,
                "scheduler",
                Outcome::Failed("the scheduler died".into()),
                None,
            ),
        ];
        let summary = summary_table(&results);
        assert!(
            summary.contains("| plant | stepping | 3 | 3 / 0 | 67 % | 30 / 40 | 40 / 50 |"),
            "{summary}"
        );
        assert!(
            summary.contains("| scheduler | stepping | 1 | 1 / 0 | 0 % | - / - | - / - |"),
            "{summary}"
        );
        assert!(
            summary.contains("| **all** | | 4 | | 50 % (2 of 4) |"),
            "{summary}"
        );
        let trials = trial_table(&results);
        assert_eq!(trials.lines().count(), 2 + 4, "{trials}");
        assert!(
            trials.contains("| 2 | stepping | plant: kill at step 12, pid 102 |  | differs: record/run.mcap differs from byte 7 | 30 | 40 | - |"),
            "{trials}"
        );
        assert!(
            trials.contains("run failed: the scheduler died | - | - | - |"),
            "{trials}"
        );
    }

    #[test]
    fn the_median_is_the_nearest_rank() {
        assert_eq!(percentile(&[1.0], 0.5), 1.0);
        assert_eq!(percentile(&[1.0, 2.0], 0.5), 1.0);
        assert_eq!(percentile(&[1.0, 2.0, 3.0], 0.5), 2.0);
        assert_eq!(percentile(&[1.0, 2.0, 3.0], 1.0), 3.0);
    }
}
