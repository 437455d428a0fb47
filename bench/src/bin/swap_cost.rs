//! Wall-time cost of a live swap and of a crash recovery (issue 7), on the paper scenario
//! (tanker case 1, allocation 1) with real processes, repeated `--repeat` times.
//!
//! Swap: `refuel swap receiver-control` once the run passed step 3000: request -> candidate
//! bound at a step boundary (spawn, build incl. the LQI design, hello, boundary), and the
//! run's wall time against the same run without a swap (the live controller keeps stepping
//! until the boundary, so this is the stall the swap adds).
//! Crash: SIGKILL of receiver-control after step 3000 under `on_crash = "restart"`: kill ->
//! the scheduler sees the death (detection), -> replacement bound (restart), and the run's
//! wall time against the uninterrupted run (detection + restart + catch-up).
//!
//! `swap_cost bench [--repeat N] [--t-end S]`; any other first argument is the `refuel` CLI
//! (the launcher spawns this binary as every service). Build with `--release`.

use anyhow::{bail, Context, Result};
use clap::Parser;
use hdrhistogram::Histogram;
use lockstep::base::progress::Progress;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitCode, Stdio};
use std::time::{Duration, Instant};

#[derive(Debug, Parser)]
struct BenchArgs {
    /// Repetitions of each measurement.
    #[arg(long, default_value_t = 5)]
    repeat: usize,
    /// Run length, s of virtual time.
    #[arg(long, default_value_t = 200.0)]
    t_end: f64,
    /// Scratch directory (default: the system temp dir).
    #[arg(long)]
    dir: Option<PathBuf>,
}

fn unix_ns() -> u128 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos())
}

fn scenario(dir: &Path) -> Result<PathBuf> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper-t1-a1.toml");
    let text = std::fs::read_to_string(&src).with_context(|| src.display().to_string())?;
    let path = dir.join("paper-restart.toml");
    std::fs::write(
        &path,
        text.replacen("[run]\n", "[run]\non_crash = \"restart\"\n", 1),
    )?;
    Ok(path)
}

fn start(exe: &Path, scenario: &Path, out: &Path, t_end: f64) -> Result<Child> {
    let _ = std::fs::remove_dir_all(out);
    Command::new(exe)
        .args([
            "run",
            "--no-figures",
            "--t-end",
            &t_end.to_string(),
            "--scenario",
        ])
        .arg(scenario)
        .arg("--out")
        .arg(out)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .context("spawning the run")
}

fn finish(child: Child, started: Instant) -> Result<Duration> {
    let o = child.wait_with_output()?;
    if !o.status.success() {
        bail!("the run failed");
    }
    Ok(started.elapsed())
}

fn wait_step(out: &Path, k: u64) -> Result<()> {
    let end = Instant::now() + Duration::from_secs(120);
    while Progress::read(out).is_none_or(|p| p.step < k) {
        if Instant::now() > end {
            bail!("the run did not reach step {k}");
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    Ok(())
}

/// The first role event of the run (one JSON line).
fn event(out: &Path) -> Result<String> {
    let text = std::fs::read_to_string(out.join("events.jsonl"))?;
    Ok(text.lines().next().context("no role event")?.to_string())
}

/// The first unsigned number after `"key":` (optionally one space) in a JSON text.
fn number(text: &str, key: &str) -> u128 {
    let pat = format!("\"{key}\":");
    text.match_indices(&pat)
        .find_map(|(i, _)| {
            let rest = text[i + pat.len()..].trim_start();
            let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
            digits.parse().ok()
        })
        .unwrap_or(0)
}

fn ns(e: &str, key: &str) -> u128 {
    number(e, key)
}

struct Stats(Histogram<u64>);

impl Stats {
    fn new() -> Self {
        Self(Histogram::new_with_bounds(1, 3_600_000_000, 3).expect("histogram"))
    }
    fn add_ms(&mut self, ms: f64) {
        self.0.saturating_record((ms * 1000.0).max(0.0) as u64);
    }
    fn row(&self, what: &str) {
        let q = |p: f64| self.0.value_at_quantile(p) as f64 / 1000.0;
        println!(
            "| {what} | {} | {:.1} | {:.1} | {:.1} |",
            self.0.len(),
            self.0.min() as f64 / 1000.0,
            q(0.5),
            self.0.max() as f64 / 1000.0
        );
    }
}

fn bench(args: &BenchArgs) -> Result<()> {
    let exe = std::env::current_exe()?;
    let dir = args
        .dir
        .clone()
        .unwrap_or_else(|| std::env::temp_dir().join(format!("swap-cost-{}", std::process::id())));
    std::fs::create_dir_all(&dir)?;
    let sc = scenario(&dir)?;
    let out = dir.join("run");
    let (mut plain, mut swap_bind, mut swap_extra) = (Stats::new(), Stats::new(), Stats::new());
    let (mut detect, mut restart, mut crash_extra) = (Stats::new(), Stats::new(), Stats::new());
    for i in 0..args.repeat {
        let t0 = Instant::now();
        let base = finish(start(&exe, &sc, &out, args.t_end)?, t0)?;
        plain.add_ms(base.as_secs_f64() * 1e3);

        let t0 = Instant::now();
        let child = start(&exe, &sc, &out, args.t_end)?;
        wait_step(&out, 3000)?;
        let asked = unix_ns();
        let o = Command::new(&exe)
            .args(["swap", "receiver-control", "--run"])
            .arg(&out)
            .output()?;
        if !o.status.success() {
            bail!("swap failed: {}", String::from_utf8_lossy(&o.stderr));
        }
        let wall = finish(child, t0)?;
        let e = event(&out)?;
        swap_bind.add_ms((ns(&e, "bound_unix_ns") - asked) as f64 / 1e6);
        swap_extra.add_ms((wall.as_secs_f64() - base.as_secs_f64()) * 1e3);

        let t0 = Instant::now();
        let child = start(&exe, &sc, &out, args.t_end)?;
        wait_step(&out, 3000)?;
        let manifest = std::fs::read_to_string(out.join("manifest.json"))?;
        let pid = number(&manifest, "receiver-control");
        if pid == 0 {
            bail!("no pid of receiver-control in the manifest");
        }
        let killed = unix_ns();
        // SAFETY: signalling a process of the run this benchmark started.
        unsafe { libc::kill(pid as libc::pid_t, libc::SIGKILL) };
        let wall = finish(child, t0)?;
        let e = event(&out)?;
        detect.add_ms((ns(&e, "seen_unix_ns").saturating_sub(killed)) as f64 / 1e6);
        restart.add_ms((ns(&e, "bound_unix_ns") - ns(&e, "seen_unix_ns")) as f64 / 1e6);
        crash_extra.add_ms((wall.as_secs_f64() - base.as_secs_f64()) * 1e3);
        eprintln!("swap_cost: repetition {} of {} done", i + 1, args.repeat);
    }
    println!(
        "swap_cost: paper scenario t1/a1, {} s virtual, role receiver-control, {} repetitions (ms)\n",
        args.t_end, args.repeat
    );
    println!("| measurement | n | min | p50 | max |\n|---|---|---|---|---|");
    plain.row("run without swap or crash (wall)");
    swap_bind.row("swap: request -> candidate bound");
    swap_extra.row("swap: run wall time added");
    detect.row("crash: SIGKILL -> death seen by the scheduler");
    restart.row("crash: death seen -> replacement bound");
    crash_extra.row("crash: run wall time added (detection + restart + catch-up)");
    let _ = std::fs::remove_dir_all(&dir);
    Ok(())
}

fn main() -> ExitCode {
    let argv: Vec<String> = std::env::args().collect();
    if argv.get(1).map(String::as_str) == Some("bench") {
        let args = BenchArgs::parse_from(argv.iter().skip(1));
        return match bench(&args) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("swap_cost: {e:#}");
                ExitCode::FAILURE
            }
        };
    }
    refuel::cli::app().main::<refuel::cli::Command>()
}
