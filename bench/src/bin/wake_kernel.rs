//! Wake averaging-kernel latency (issue 5): per-call p50/p99/max with hdrhistogram for the
//! default point set and for 2x, 5x and 10x the points; three implementations (SoA with
//! run-time AVX2 dispatch, SoA baseline SSE2, glam AoS); flops per call and the fraction
//! of one core's peak.
//!
//! `cargo run --release -p refuel-bench --bin wake_kernel -- --calls 200000`

use clap::Parser;
use refuel_bench::latency::LatencyHistogram;
use refuel_wake::core_profile::BurnhamHallock;
use refuel_wake::kernel::{self, Horseshoes, Points, VelocitiesMut};
use refuel_wake::kernel_horseshoe::{self, HorseshoeSoa};
use refuel_wake::nalgebra::Vector3;
use refuel_wake::{Wake, WakeParams};

/// The glam AoS kernel, the wake crate's test oracle (a dev-dependency there: the step path
/// never uses glam), compared here.
#[path = "../../../models/wake/tests/common/kernel_glam.rs"]
mod kernel_glam;
use std::hint::black_box;
use std::time::Instant;

/// Wake kernel benchmark.
#[derive(Debug, Parser)]
struct Args {
    /// Timed calls per configuration.
    #[arg(long, default_value_t = 200_000)]
    calls: u64,
    /// Untimed warm-up calls per configuration.
    #[arg(long, default_value_t = 20_000)]
    warmup: u64,
    /// Point-count multipliers of the default set.
    #[arg(long, value_delimiter = ',', default_value = "1,2,5,10")]
    scales: Vec<usize>,
    /// Pin the benchmark thread to this CPU (none: leave it to the scheduler).
    #[arg(long)]
    core: Option<usize>,
    /// Core clock in GHz for the peak (default: the first "cpu MHz" of /proc/cpuinfo).
    #[arg(long)]
    ghz: Option<f64>,
}

/// Averaging flops per point (6 multiply-adds, see `SamplePoints::average`).
const AVERAGE_FLOPS_PER_POINT: u64 = 12;

fn cpu_ghz() -> f64 {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("cpu MHz"))
                .and_then(|l| l.split(':').nth(1))
                .and_then(|v| v.trim().parse::<f64>().ok())
        })
        .map_or(2.0, |mhz| mhz / 1000.0)
}

/// Per-call latencies (ns) of `f`, after `warmup` untimed calls.
fn time_calls(calls: u64, warmup: u64, mut f: impl FnMut()) -> LatencyHistogram {
    for _ in 0..warmup {
        f();
    }
    let mut h = LatencyHistogram::new();
    for _ in 0..calls {
        let t = Instant::now();
        f();
        h.record_ns(t.elapsed().as_nanos() as u64);
    }
    h
}

/// Mean ns per call over one long batch (no per-call timer).
fn mean_ns(calls: u64, mut f: impl FnMut()) -> f64 {
    let t = Instant::now();
    for _ in 0..calls {
        f();
    }
    t.elapsed().as_nanos() as f64 / calls as f64
}

struct Row {
    name: &'static str,
    points: usize,
    hist: LatencyHistogram,
    mean_ns: f64,
    flops: u64,
}

fn main() {
    let args = Args::parse();
    if let Some(core) = args.core {
        lockstep::platform::pin::pin_to_cpu(core).expect("pinning the benchmark thread");
    }
    let ghz = args.ghz.unwrap_or_else(cpu_ghz);
    // One core: 2 FMA pipes x 4 f64 lanes (AVX2) x 2 flops per FMA.
    let peak_gflops = 2.0 * 4.0 * 2.0 * ghz;
    let avx2 = std::arch::is_x86_feature_detected!("avx2");
    let base = WakeParams::project_default();
    let motion = base.nominal_tanker.motion();
    let xi = Vector3::new(-25.33, 3.0, 6.46);
    let euler = Vector3::new(0.02, 0.03, -0.01);
    let t = base.switch.full_on_time_s();

    let timer = time_calls(args.calls, args.warmup, || {});
    let mut rows = Vec::new();
    for &scale in &args.scales {
        let mut p = base;
        p.receiver.span_points *= scale;
        p.receiver.fuselage_points *= scale;
        p.receiver.fin_points *= scale;
        let mut wake = Wake::new(p);
        let n = wake.points().len();
        let hs_flops = n as u64 * (kernel_horseshoe::FLOPS_PER_POINT + AVERAGE_FLOPS_PER_POINT);
        let gen_flops = n as u64 * (kernel::FLOPS_PER_POINT + AVERAGE_FLOPS_PER_POINT);
        let h_br: Horseshoes = wake.horseshoes_br(&motion, &xi, &euler, t);
        let mut push = |name: &'static str, flops: u64, f: &mut dyn FnMut()| {
            let hist = time_calls(args.calls, args.warmup, &mut *f);
            let mean = mean_ns(args.calls, &mut *f);
            rows.push(Row {
                name,
                points: n,
                hist,
                mean_ns: mean,
                flops,
            });
        };
        if scale == 1 {
            push(
                "build only: horseshoes_br (trig, decay, transform)",
                0,
                &mut || {
                    black_box(wake.horseshoes_br(
                        black_box(&motion),
                        black_box(&xi),
                        black_box(&euler),
                        t,
                    ));
                },
            );
            let r_br_bt =
                *refuel_wake::nalgebra::Rotation3::from_euler_angles(euler.x, euler.y, euler.z)
                    .matrix();
            push(
                "effective_wind_with_rotation (R_BR_BT given)",
                hs_flops,
                &mut || {
                    black_box(wake.effective_wind_with_rotation(
                        black_box(&motion),
                        black_box(&xi),
                        black_box(&r_br_bt),
                        t,
                    ));
                },
            );
            push(
                "effective_wind: build + horseshoe kernel + average",
                hs_flops,
                &mut || {
                    black_box(wake.effective_wind(
                        black_box(&motion),
                        black_box(&xi),
                        black_box(&euler),
                        t,
                    ));
                },
            );
        }
        push(
            "horseshoe SoA kernel + average (Wake::evaluate, AVX2 dispatch)",
            hs_flops,
            &mut || {
                black_box(wake.evaluate::<BurnhamHallock>(black_box(&h_br)));
            },
        );
        let sp = wake.points().clone();
        let (mut u, mut v, mut w) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        push(
            "horseshoe SoA kernel + average (SSE2 baseline)",
            hs_flops,
            &mut || {
                kernel_horseshoe::induced_velocities_portable::<BurnhamHallock>(
                    &HorseshoeSoa::from_horseshoes(black_box(&h_br)),
                    Points {
                        x: &sp.x_m,
                        y: &sp.y_m,
                        z: &sp.z_m,
                    },
                    VelocitiesMut {
                        u: &mut u,
                        v: &mut v,
                        w: &mut w,
                    },
                );
                black_box(sp.average(&u, &v, &w));
            },
        );
        push(
            "general SoA kernel, 8 filaments + average (AVX2 dispatch)",
            gen_flops,
            &mut || {
                kernel::induced_velocities::<BurnhamHallock>(
                    black_box(&h_br),
                    Points {
                        x: &sp.x_m,
                        y: &sp.y_m,
                        z: &sp.z_m,
                    },
                    VelocitiesMut {
                        u: &mut u,
                        v: &mut v,
                        w: &mut w,
                    },
                );
                black_box(sp.average(&u, &v, &w));
            },
        );
        let fil = kernel_glam::from_horseshoes(&h_br);
        let pts: Vec<glam::DVec3> = (0..n)
            .map(|i| glam::DVec3::new(sp.x_m[i], sp.y_m[i], sp.z_m[i]))
            .collect();
        let mut out = vec![glam::DVec3::ZERO; n];
        push(
            "general glam DVec3 AoS kernel, 8 filaments + average",
            gen_flops,
            &mut || {
                kernel_glam::induced_velocities::<BurnhamHallock>(black_box(&fil), &pts, &mut out);
                for (i, o) in out.iter().enumerate() {
                    u[i] = o.x;
                    v[i] = o.y;
                    w[i] = o.z;
                }
                black_box(sp.average(&u, &v, &w));
            },
        );
    }

    println!(
        "wake kernel, {} timed calls per row; clock {ghz:.3} GHz; assumed peak {peak_gflops:.1} GFLOP/s \
         (2 FMA x 4 f64 lanes x 2 flops x clock); AVX2 detected: {avx2}",
        args.calls
    );
    println!(
        "timer overhead (empty call): p50 {} ns, p99 {} ns (included in every per-call figure below)",
        timer.histogram().value_at_quantile(0.5),
        timer.histogram().value_at_quantile(0.99)
    );
    println!();
    println!("| implementation | points | p50 ns | p99 ns | max ns | mean ns (batch) | ns/point | flops/call | GFLOP/s | % of peak |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for r in &rows {
        let gflops = r.flops as f64 / r.mean_ns;
        println!(
            "| {} | {} | {} | {} | {} | {:.0} | {:.1} | {} | {:.2} | {:.1} |",
            r.name,
            r.points,
            r.hist.histogram().value_at_quantile(0.5),
            r.hist.histogram().value_at_quantile(0.99),
            r.hist.histogram().max(),
            r.mean_ns,
            r.mean_ns / r.points as f64,
            r.flops,
            gflops,
            100.0 * gflops / peak_gflops
        );
    }
}
