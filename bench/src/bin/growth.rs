//! Growth of the step cost (issue 15, Build 5): the paper's default scenario (8 processes:
//! scheduler, six roles, recorder) with 0, 8 or 24 bench-only relay roles added (16 and 32
//! processes), and with the wake's averaging kernel sampled at 10..200 points.
//!
//! Relays come in two layouts: `width` puts them all in the controllers' stage (each reads
//! the receiver's state of the step and publishes a copy: the stage gets wider), `depth`
//! chains them after the plants (relay i reads relay i-1: one stage each). Every relay's
//! topic is recorded, as an application's would be.
//!
//! A configuration's step cost is the wall time of a long run less that of a 5-step run
//! (start and teardown), over the steps between them: the same measure in-process and
//! multi-process. The scheduler's own stepping time is reported beside it (multi-process).
//! Each figure is the median of `--reps` runs; the in-process run of the same scenario is
//! the baseline of every row.
//!
//! `growth bench [--t-end S] [--reps N] [--out DIR]` measures and writes `DIR/growth.md`
//! and `DIR/growth.png`; any other first argument is the bus's command line with the
//! product's services and the relays registered (the launcher spawns this binary as each
//! service).

use anyhow::{bail, Context, Result};
use clap::Parser;
use lockstep::{BuildContext, BuildError, Participant, Registry, StepError};
use refuel_plots::chart::{stacked, Panel, Series};
use refuel_schema::physics::ReceiverState;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use std::time::Instant;

lockstep::topic! {
    /// Bench: a relay's copy of the receiver's relative position.
    pub struct RelayCopy = "refuel::bench::RelayCopy/v1/e0a0f042fada8c9a" {
        /// The receiver's xi (B_T), as the first relay read it.
        xi_bt_m: [f64; 3] = "m",
    }
}

/// A relay of the receiver's state (every `width` relay, the first of a `depth` chain).
struct RelayState;

/// A relay of the previous relay's copy (the rest of a `depth` chain).
struct RelayOfRelay;

impl Participant for RelayState {
    type Input = (ReceiverState,);
    type Output = RelayCopy;

    fn build(_: &BuildContext) -> Result<Self, BuildError> {
        Ok(Self)
    }
    fn init(&mut self, _: &mut RelayCopy) -> Result<(), StepError> {
        Ok(())
    }
    fn step(
        &mut self,
        _: u64,
        (s,): &(ReceiverState,),
        out: &mut RelayCopy,
    ) -> Result<(), StepError> {
        out.xi_bt_m = s.xi_bt_m;
        Ok(())
    }
    fn restore(&mut self, _: &RelayCopy) -> Result<(), StepError> {
        Ok(())
    }
}

impl Participant for RelayOfRelay {
    type Input = (RelayCopy,);
    type Output = RelayCopy;

    fn build(_: &BuildContext) -> Result<Self, BuildError> {
        Ok(Self)
    }
    fn init(&mut self, _: &mut RelayCopy) -> Result<(), StepError> {
        Ok(())
    }
    fn step(&mut self, _: u64, (c,): &(RelayCopy,), out: &mut RelayCopy) -> Result<(), StepError> {
        out.xi_bt_m = c.xi_bt_m;
        Ok(())
    }
    fn restore(&mut self, _: &RelayCopy) -> Result<(), StepError> {
        Ok(())
    }
}

/// A plotted series: its label, x and y values.
type LabelledXy = (String, Vec<f64>, Vec<f64>);
fn registry() -> Registry {
    let mut r = refuel::product_registry();
    r.register::<RelayState>("bench-relay-state")
        .register::<RelayOfRelay>("bench-relay-copy");
    r
}

/// The bus's command line with the product's services and the relays.
fn app() -> lockstep::cli::App {
    lockstep::cli::App::new(refuel_schema::products::NAMESPACE, registry())
        .expect("a valid namespace")
}

#[derive(Debug, Parser)]
struct BenchArgs {
    /// Length of the long run of each configuration, s (dt = 0.01 s).
    #[arg(long, default_value_t = 100.0)]
    t_end: f64,
    /// Runs of each configuration (the median is reported).
    #[arg(long, default_value_t = 3)]
    reps: usize,
    /// Process counts (8 = the paper's; more adds relays).
    #[arg(long, value_delimiter = ',', default_value = "8,16,32")]
    processes: Vec<usize>,
    /// Averaging-kernel point counts (span line + fuselage line; the data file's is 20).
    #[arg(long, value_delimiter = ',', default_value = "10,20,50,100,200")]
    points: Vec<usize>,
    /// Wait strategies of the multi-process runs.
    #[arg(long, value_delimiter = ',', default_value = "auto,futex")]
    waits: Vec<String>,
    /// Where `growth.md` and `growth.png` go.
    #[arg(long, default_value = "bench/results")]
    out: PathBuf,
}

/// Processes of the paper's default scenario: scheduler, six roles, recorder.
const PAPER_PROCESSES: usize = 8;
/// Kernel points of the project's wake data file (11 span + 9 fuselage).
const DATA_POINTS: usize = 20;
/// Steps of the short run whose wall time is the start and teardown.
const SHORT_T_END_S: f64 = 0.05;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Layout {
    Width,
    Depth,
}

impl Layout {
    fn name(self) -> &'static str {
        match self {
            Layout::Width => "width",
            Layout::Depth => "depth",
        }
    }
}

/// One scenario of the benchmark.
#[derive(Debug, Clone, Copy)]
struct Shape {
    processes: usize,
    layout: Layout,
    points: usize,
}

impl Shape {
    fn slug(self) -> String {
        format!(
            "p{}-{}-k{}",
            self.processes,
            self.layout.name(),
            self.points
        )
    }
}

/// How a shape is run.
#[derive(Debug, Clone)]
enum Mode {
    InProcess,
    Wait(String),
}

impl Mode {
    fn name(&self) -> String {
        match self {
            Mode::InProcess => "in-process".into(),
            Mode::Wait(w) => w.clone(),
        }
    }
}

/// Medians of one shape in one mode.
#[derive(Debug, Clone)]
struct Figure {
    shape: Shape,
    mode: Mode,
    /// (long wall - short wall) / steps between, us.
    per_step_us: f64,
    /// The scheduler's stepping time / steps, us (multi-process).
    scheduler_us: Option<f64>,
    /// Wall time of the 5-step run, s.
    short_s: f64,
    /// The wait the run used (auto resolves to one).
    wait_used: String,
}

fn main() -> ExitCode {
    let argv: Vec<String> = std::env::args().collect();
    if argv.get(1).map(String::as_str) == Some("bench") {
        let args = BenchArgs::parse_from(argv.iter().skip(1));
        return match bench(&args) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("growth: {e:#}");
                ExitCode::FAILURE
            }
        };
    }
    app().main::<lockstep::cli::NoVerbs>()
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("bench/ has a parent")
        .to_path_buf()
}

fn bench(args: &BenchArgs) -> Result<()> {
    if args.reps == 0 || args.t_end.is_nan() || args.t_end <= 1.0 {
        bail!("--reps must be >= 1 and --t-end > 1 s");
    }
    if let Some(p) = args.processes.iter().find(|p| **p < PAPER_PROCESSES) {
        bail!("--processes {p}: the paper's scenario has {PAPER_PROCESSES} processes, at least");
    }
    if let Some(k) = args.points.iter().find(|k| **k < 4) {
        bail!("--points {k}: the kernel needs at least 2 points on each of its two lines");
    }
    let work = std::env::temp_dir().join(format!("refuel-growth-{}", std::process::id()));
    std::fs::create_dir_all(&work)?;
    let result = measure_all(args, &work);
    let _ = std::fs::remove_dir_all(&work);
    let figures = result?;
    std::fs::create_dir_all(&args.out)?;
    let md = markdown(args, &figures);
    std::fs::write(args.out.join("growth.md"), &md)?;
    plot(&figures, &args.out.join("growth.png"))?;
    print!("{md}");
    Ok(())
}

fn shapes(args: &BenchArgs) -> Vec<Shape> {
    let mut v = Vec::new();
    for &processes in &args.processes {
        for layout in [Layout::Width, Layout::Depth] {
            if processes == PAPER_PROCESSES && layout == Layout::Depth {
                continue; // no relays: both layouts are the paper's scenario
            }
            v.push(Shape {
                processes,
                layout,
                points: DATA_POINTS,
            });
        }
    }
    for &points in &args.points {
        if points != DATA_POINTS {
            v.push(Shape {
                processes: PAPER_PROCESSES,
                layout: Layout::Width,
                points,
            });
        }
    }
    v
}

fn measure_all(args: &BenchArgs, work: &Path) -> Result<Vec<Figure>> {
    let base: toml::Table = toml::from_str(
        &std::fs::read_to_string(root().join("scenarios/paper-t1-a1.toml"))
            .context("reading scenarios/paper-t1-a1.toml")?,
    )?;
    let wake = std::fs::read_to_string(root().join("data/wake.toml"))?;
    let mut modes = vec![Mode::InProcess];
    modes.extend(args.waits.iter().cloned().map(Mode::Wait));
    let mut out = Vec::new();
    for shape in shapes(args) {
        let scenario = write_scenario(&base, &wake, shape, work)?;
        for mode in &modes {
            let f = measure(args, shape, mode, &scenario, work)?;
            eprintln!(
                "growth: {} {}: {:.2} us/step (short run {:.3} s, wait {})",
                shape.slug(),
                mode.name(),
                f.per_step_us,
                f.short_s,
                f.wait_used
            );
            out.push(f);
        }
    }
    Ok(out)
}

/// The paper's default scenario with the shape's relays and kernel points, beside its wake
/// data file in `work`.
fn write_scenario(base: &toml::Table, wake: &str, shape: Shape, work: &Path) -> Result<PathBuf> {
    let mut s = base.clone();
    let relays = shape.processes - PAPER_PROCESSES;
    let roles = s["roles"].as_table_mut().context("scenario [roles]")?;
    for i in 1..=relays {
        let (service, reads) = match (shape.layout, i) {
            (Layout::Width, _) | (Layout::Depth, 1) => {
                ("bench-relay-state", "receiver-state".to_string())
            }
            (Layout::Depth, _) => ("bench-relay-copy", format!("bench/relay-{}", i - 1)),
        };
        let mut role = toml::Table::new();
        role.insert("service".into(), service.into());
        role.insert("reads".into(), toml::Value::Array(vec![reads.into()]));
        role.insert("writes".into(), format!("bench/relay-{i}").into());
        roles.insert(format!("relay-{i}"), role.into());
    }
    let wake_file = format!("wake-{}.toml", shape.points);
    let vortex = roles["vortex"]["params"]
        .as_table_mut()
        .context("scenario [roles.vortex] params")?;
    vortex.insert("wake".into(), wake_file.clone().into());
    let stages = s["schedule"]["stages"]
        .as_array_mut()
        .context("scenario [schedule] stages")?;
    let names = (1..=relays).map(|i| toml::Value::from(format!("relay-{i}")));
    match shape.layout {
        Layout::Width => stages[1]
            .as_array_mut()
            .context("the controllers' stage")?
            .extend(names),
        Layout::Depth => stages.extend(names.map(|n| toml::Value::Array(vec![n]))),
    }
    s["run"]
        .as_table_mut()
        .context("scenario [run]")?
        .insert("name".into(), format!("growth-{}", shape.slug()).into());
    std::fs::write(work.join(&wake_file), wake_with_points(wake, shape.points)?)?;
    let path = work.join(format!("{}.toml", shape.slug()));
    std::fs::write(&path, toml::to_string(&s)?)?;
    Ok(path)
}

/// The wake data file with `points` kernel points: half (rounded up) on the span line, the
/// rest on the fuselage line.
fn wake_with_points(wake: &str, points: usize) -> Result<String> {
    let span = points.div_ceil(2);
    let mut out = String::new();
    let mut set = 0;
    for line in wake.lines() {
        let value = if line.starts_with("span_points =") {
            Some(span)
        } else if line.starts_with("fuselage_points =") {
            Some(points - span)
        } else {
            None
        };
        match value {
            Some(v) => {
                let key = line.split('=').next().unwrap_or_default().trim();
                writeln!(out, "{key} = {v}          # bench: {points} kernel points")?;
                set += 1;
            }
            None => writeln!(out, "{line}")?,
        }
    }
    if set != 2 {
        bail!("data/wake.toml: expected one span_points and one fuselage_points line");
    }
    Ok(out)
}

/// One run's wall time, the scheduler's stepping time and the wait it used.
fn run_once(
    scenario: &Path,
    mode: &Mode,
    t_end: f64,
    work: &Path,
) -> Result<(f64, Option<f64>, String)> {
    let out = work.join("run");
    let _ = std::fs::remove_dir_all(&out);
    let mut cmd = Command::new(std::env::current_exe()?);
    cmd.arg("run")
        .arg("--scenario")
        .arg(scenario)
        .arg("--out")
        .arg(&out)
        .arg("--no-csv")
        .arg("--t-end")
        .arg(t_end.to_string());
    match mode {
        Mode::InProcess => cmd.arg("--in-process"),
        // The scenario's `wait = "auto"`: the choice a user gets.
        Mode::Wait(w) if w == "auto" => &mut cmd,
        Mode::Wait(w) => cmd.arg("--wait").arg(w),
    };
    let t0 = Instant::now();
    let o = cmd.output().context("spawning the run")?;
    let wall = t0.elapsed().as_secs_f64();
    let stderr = String::from_utf8_lossy(&o.stderr);
    if !o.status.success() {
        bail!("{} {} failed:\n{stderr}", scenario.display(), mode.name());
    }
    // `<app> scheduler: completed N steps in X s (R steps/s, wait W)`
    let line = stderr.lines().find(|l| l.contains("scheduler: completed "));
    let scheduler = line
        .and_then(|l| l.split(" steps in ").nth(1))
        .and_then(|r| r.split(' ').next())
        .and_then(|s| s.parse::<f64>().ok());
    let wait = line
        .and_then(|l| l.split("wait ").nth(1))
        .map_or_else(|| mode.name(), |w| w.trim_end_matches(')').to_string());
    let _ = std::fs::remove_dir_all(&out);
    Ok((wall, scheduler, wait))
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn measure(
    args: &BenchArgs,
    shape: Shape,
    mode: &Mode,
    scenario: &Path,
    work: &Path,
) -> Result<Figure> {
    let dt = 0.01;
    let steps = |t: f64| (t / dt + 1e-9).floor();
    let (mut long, mut short, mut sched) = (Vec::new(), Vec::new(), Vec::new());
    let mut wait_used = String::new();
    for _ in 0..args.reps {
        let (w, s, used) = run_once(scenario, mode, args.t_end, work)?;
        long.push(w);
        if let Some(s) = s {
            sched.push(s / steps(args.t_end) * 1e6);
        }
        wait_used = used;
        short.push(run_once(scenario, mode, SHORT_T_END_S, work)?.0);
    }
    let (long, short) = (median(long), median(short));
    Ok(Figure {
        shape,
        mode: mode.clone(),
        per_step_us: (long - short) / (steps(args.t_end) - steps(SHORT_T_END_S)) * 1e6,
        scheduler_us: (!sched.is_empty()).then(|| median(sched)),
        short_s: short,
        wait_used,
    })
}

/// Least squares `y = a + b x` and its R^2.
fn fit(points: &[(f64, f64)]) -> (f64, f64, f64) {
    let n = points.len() as f64;
    let mx = points.iter().map(|p| p.0).sum::<f64>() / n;
    let my = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let b = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    let a = my - b * mx;
    let ss_tot: f64 = points.iter().map(|p| (p.1 - my).powi(2)).sum();
    let ss_res: f64 = points.iter().map(|p| (p.1 - a - b * p.0).powi(2)).sum();
    let r2 = if ss_tot > 0.0 {
        1.0 - ss_res / ss_tot
    } else {
        1.0
    };
    (a, b, r2)
}

/// The series of the figure and the laws: (label, x, y) per mode, by processes (one per
/// layout) and by kernel points.
fn series(figures: &[Figure], by_points: bool, layout: Layout) -> Vec<(String, Vec<(f64, f64)>)> {
    let mut modes: Vec<String> = Vec::new();
    for f in figures {
        if !modes.contains(&f.mode.name()) {
            modes.push(f.mode.name());
        }
    }
    modes
        .into_iter()
        .map(|m| {
            let mut pts: Vec<(f64, f64)> = figures
                .iter()
                .filter(|f| f.mode.name() == m)
                .filter(|f| {
                    if by_points {
                        f.shape.processes == PAPER_PROCESSES
                    } else {
                        f.shape.points == DATA_POINTS
                            && (f.shape.layout == layout || f.shape.processes == PAPER_PROCESSES)
                    }
                })
                .map(|f| {
                    let x = if by_points {
                        f.shape.points
                    } else {
                        f.shape.processes
                    };
                    (x as f64, f.per_step_us)
                })
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            (m, pts)
        })
        .collect()
}

fn markdown(args: &BenchArgs, figures: &[Figure]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Growth of the step cost\n");
    let _ = writeln!(
        s,
        "`growth bench --t-end {} --reps {}` (bench/src/bin/growth.rs): the paper's default scenario \
         (tanker case 1, allocation 1, dt = 0.01 s) with relay roles added and the wake kernel \
         resampled. Step cost = (wall of a {} s run - wall of a 5-step run) / the steps between, \
         median of {} runs each; `x in-process` is the row's cost over the in-process run of the \
         same scenario, measured in the same session. `width`: the relays in the controllers' \
         stage; `depth`: a chain of one-relay stages after the plants.\n",
        args.t_end, args.reps, args.t_end, args.reps
    );
    let _ = writeln!(
        s,
        "| processes | layout | kernel points | mode | wait used | step cost (us) | scheduler's (us) | x in-process | 5-step run (s) |"
    );
    let _ = writeln!(s, "|---:|---|---:|---|---|---:|---:|---:|---:|");
    for f in figures {
        let base = figures
            .iter()
            .find(|b| matches!(b.mode, Mode::InProcess) && b.shape.slug() == f.shape.slug())
            .map_or(f64::NAN, |b| b.per_step_us);
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {:.2} | {} | {:.2}x | {:.3} |",
            f.shape.processes,
            if f.shape.processes == PAPER_PROCESSES {
                "-"
            } else {
                f.shape.layout.name()
            },
            f.shape.points,
            f.mode.name(),
            f.wait_used,
            f.per_step_us,
            f.scheduler_us.map_or("-".into(), |v| format!("{v:.2}")),
            f.per_step_us / base,
            f.short_s
        );
    }
    let _ = writeln!(s, "\n## The laws (least squares over the rows above)\n");
    let _ = writeln!(s, "| against | layout | mode | law (us) | R^2 |");
    let _ = writeln!(s, "|---|---|---|---|---:|");
    for layout in [Layout::Width, Layout::Depth] {
        for (mode, pts) in series(figures, false, layout) {
            if pts.len() >= 2 {
                let (a, b, r2) = fit(&pts);
                let _ = writeln!(
                    s,
                    "| processes n | {} | {mode} | {a:.2} + {b:.3} n | {r2:.3} |",
                    layout.name()
                );
            }
        }
    }
    for (mode, pts) in series(figures, true, Layout::Width) {
        if pts.len() >= 2 {
            let (a, b, r2) = fit(&pts);
            let _ = writeln!(
                s,
                "| kernel points k | - | {mode} | {a:.2} + {b:.4} k | {r2:.3} |"
            );
        }
    }
    let _ = writeln!(s, "\nFigure: `bench/results/growth.png` (step cost against processes and against kernel points).");
    s
}

fn plot(figures: &[Figure], path: &Path) -> Result<()> {
    let by_processes: Vec<(String, Vec<(f64, f64)>)> = [Layout::Width, Layout::Depth]
        .into_iter()
        .flat_map(|layout| {
            series(figures, false, layout)
                .into_iter()
                .map(move |(m, pts)| (format!("{m}, {}", layout.name()), pts))
        })
        .collect();
    let by_points = series(figures, true, Layout::Width);
    let xy: Vec<Vec<LabelledXy>> = [by_processes, by_points]
        .into_iter()
        .map(|panel| {
            panel
                .into_iter()
                .map(|(label, pts)| {
                    (
                        label,
                        pts.iter().map(|p| p.0).collect(),
                        pts.iter().map(|p| p.1).collect(),
                    )
                })
                .collect()
        })
        .collect();
    let panel = |i: usize, title: &str, x_label: &str| Panel {
        title: title.into(),
        x_label: x_label.into(),
        y_label: "step cost (us)".into(),
        series: xy[i]
            .iter()
            .map(|(label, x, y)| Series {
                label: label.clone(),
                x,
                y,
                dashed: label.contains("depth"),
            })
            .collect(),
        marks: Vec::new(),
    };
    stacked(
        path,
        "Growth of the step cost (bench/src/bin/growth.rs)",
        &[
            panel(
                0,
                "against the processes (relays added to the paper's 8)",
                "processes",
            ),
            panel(
                1,
                "against the wake kernel's points (8 processes)",
                "kernel points",
            ),
        ],
        900,
        360,
    )
}
