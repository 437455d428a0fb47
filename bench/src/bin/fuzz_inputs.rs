//! Fuzzes refuel's input files: scenarios (parser, validator, every role built once) with
//! refuel's registry and the test fixture registry, and the tanker, receiver and wake data
//! files. `--cases N` inputs in all (split evenly over the targets), seeded by `--seed S`;
//! prints one line per target and every failure (a panic, or an error that does not name its
//! file, line and key) with its shrunk input, and writes the markdown report `--report`.
//! Exits 1 if anything failed.
//!
//! ```sh
//! cargo run --release -p refuel-bench --bin fuzz_inputs -- --cases 100000 --seed 1 --report bench/results/fuzz.md
//! ```

use clap::Parser;
use refuel_bench::fuzz::found::Found;
use refuel_bench::fuzz::targets::Outcome;
use refuel_bench::fuzz::{self, Report, Verdict};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments.
#[derive(Debug, Parser)]
struct Args {
    /// Inputs in all, split evenly over the targets.
    #[arg(long, default_value_t = 100_000)]
    cases: u64,
    /// Seed of the input streams (one per target).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Only these targets (repeatable): scenario-refuel, scenario-fixture, tanker, receiver, wake.
    #[arg(long = "target")]
    targets: Vec<String>,
    /// Markdown report to write.
    #[arg(long)]
    report: Option<PathBuf>,
    /// Directory the shrunk failing inputs are written to (`<target>-<n>.toml`).
    #[arg(long)]
    failures: Option<PathBuf>,
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let dir = std::env::temp_dir().join(format!("refuel-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let all = fuzz::all_targets(&dir);
    let chosen: Vec<&dyn fuzz::targets::Target> = all
        .iter()
        .map(AsRef::as_ref)
        .filter(|t| args.targets.is_empty() || args.targets.iter().any(|n| n == t.name()))
        .collect();
    anyhow::ensure!(!chosen.is_empty(), "no target named {:?}", args.targets);
    let per_target = args.cases.div_ceil(chosen.len() as u64);
    let started = Instant::now();
    let report = fuzz::run(&chosen, per_target, args.seed, |name, n| {
        if n % 10_000 == 0 {
            eprintln!(
                "{name}: {n} inputs ({:.0} s)",
                started.elapsed().as_secs_f64()
            );
        }
    });
    let found = fuzz::check_found(&chosen);
    let _ = std::fs::remove_dir_all(&dir);
    let text = markdown(&report, &found, &args, &dir);
    print!("{text}");
    if let Some(path) = &args.report {
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent)?;
        }
        std::fs::write(path, &text)?;
    }
    if let Some(d) = &args.failures {
        std::fs::create_dir_all(d)?;
        for (i, f) in report.failures.iter().enumerate() {
            std::fs::write(d.join(format!("{}-{i}.toml", f.target)), &f.input)?;
        }
    }
    let unfixed = found.iter().filter(|(_, v)| !fuzz::as_fixed(v)).count();
    if report.panics() + report.unclear() > 0 || unfixed > 0 {
        std::process::exit(1);
    }
    Ok(())
}

fn markdown(r: &Report, found: &[(Found, Verdict)], args: &Args, dir: &Path) -> String {
    let mut s = String::new();
    let targets: Vec<String> = args
        .targets
        .iter()
        .map(|t| format!(" --target {t}"))
        .collect();
    let _ = writeln!(s, "# Fuzzing the input files\n");
    let _ = writeln!(
        s,
        "`cargo run --release -p refuel-bench --bin fuzz_inputs -- --cases {} --seed {}{}`: {} inputs in {:.1} s, {} panics, {} unclear errors.\n",
        args.cases,
        args.seed,
        targets.concat(),
        r.inputs(),
        r.wall.as_secs_f64(),
        r.panics(),
        r.unclear()
    );
    let _ = writeln!(s, "| target | inputs | accepted | refused (clear error) | panics | unclear errors | error classes | wall (s) |");
    let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|---:|---:|");
    for (name, t) in &r.targets {
        let _ = writeln!(
            s,
            "| {name} | {} | {} | {} | {} | {} | {} | {:.1} |",
            t.inputs,
            t.accepted,
            t.refused,
            t.panics,
            t.unclear,
            t.classes.len(),
            t.wall.as_secs_f64()
        );
    }
    let _ = writeln!(
        s,
        "\n## Classes found and fixed\n\nEach as one input made from the target's first seed (`bench/src/fuzz/found.rs`), run again now.\n"
    );
    let _ = writeln!(s, "| target | input | before the fix | now |");
    let _ = writeln!(s, "|---|---|---|---|");
    for (f, v) in found {
        let now = match v {
            Verdict::Judged(Outcome::Refused { message, .. }) => {
                format!("refused: {}", one_line(message, dir))
            }
            Verdict::Judged(Outcome::Accepted) => "accepted, the model built and run".to_string(),
            Verdict::Judged(Outcome::Unclear { message, why }) => {
                format!("**still failing**: {why}: {}", one_line(message, dir))
            }
            Verdict::Panicked(m) => format!("**still failing**: panicked: {}", one_line(m, dir)),
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} |",
            f.target,
            f.class.replace('|', "\\|"),
            f.before.replace('|', "\\|"),
            now.replace('|', "\\|")
        );
    }
    for (name, t) in &r.targets {
        let mut classes: Vec<(&String, &u64)> = t.classes.iter().collect();
        classes.sort_by(|a, b| b.1.cmp(a.1).then(a.0.cmp(b.0)));
        let _ = writeln!(s, "\n## {name}: the most frequent error classes\n");
        let _ = writeln!(s, "| count | key: message (particulars as `_` and N) |");
        let _ = writeln!(s, "|---:|---|");
        for (c, n) in classes.iter().take(12) {
            let _ = writeln!(s, "| {n} | {} |", c.replace('|', "\\|"));
        }
    }
    if !r.failures.is_empty() {
        let _ = writeln!(s, "\n## Failures (each shrunk)\n");
        for f in &r.failures {
            let said = match &f.verdict {
                Verdict::Panicked(m) => format!("panicked: {m}"),
                Verdict::Judged(o) => format!("{o:?}"),
            };
            let _ = writeln!(
                s,
                "### {}: {} ({} inputs)\n\n{}\n\n```toml\n{}\n```\n{}",
                f.target,
                f.class,
                f.count,
                said,
                String::from_utf8_lossy(&f.input)
                    .chars()
                    .take(1500)
                    .collect::<String>(),
                f.t_end_s
                    .map(|t| format!("with `--t-end {t}`\n"))
                    .unwrap_or_default()
            );
        }
    }
    s
}

/// `message` on one line (the inputs' directory shown as `<tmp>`), at most 200 characters.
fn one_line(message: &str, dir: &Path) -> String {
    let m = message
        .replace(&dir.display().to_string(), "<tmp>")
        .replace('\n', " ");
    let mut out: String = m.chars().take(200).collect();
    if m.chars().count() > 200 {
        out.push_str("...");
    }
    out
}
