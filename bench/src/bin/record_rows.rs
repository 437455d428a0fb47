//! Recorder row formatting: ns per CSV row of the widest topic (`ReceiverState`, 37 floats)
//! through `lockstep::record::write_row` into a 64 KiB `BufWriter` (the recorder's
//! writer) over a sink, so only formatting and buffering are timed, not the disk.
//!
//! For comparison the same rows go through `write_row_fmt`, the recorder's writer before it
//! used `ryu`/`itoa` (`core::fmt` `write!`, kept here only as the reference).
//!
//! The field values are pseudo-random with the magnitudes a run produces (1e-6 .. 1e5, both
//! signs, full 17-digit mantissas), so every float needs its full shortest representation.

use clap::Parser;
use lockstep::base::topic::{visit_values, Topic, Value};
use lockstep::record::write_row;
use refuel_schema::physics::ReceiverState;
use std::io::{BufWriter, Write};
use std::time::Instant;

/// Arguments.
#[derive(Debug, Parser)]
struct Args {
    /// Rows per batch (one batch is timed as a whole).
    #[arg(long, default_value_t = 40_000)]
    rows: u64,
    /// Timed batches; the fastest and the median are printed.
    #[arg(long, default_value_t = 15)]
    batches: usize,
}

/// The recorder's row writer up to git 0318d29: `write!` through `core::fmt` (grisu).
fn write_row_fmt<T: Topic>(out: &mut impl Write, sample: &T, dt_s: f64) -> std::io::Result<()> {
    let k = sample.stamp();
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
            Value::I64(v) => write!(out, ",{v}"),
            Value::Bool(v) => write!(out, ",{}", u8::from(v)),
            Value::U8(_) => Ok(()),
        };
    });
    result?;
    out.write_all(b"\n")
}

/// A row writer under test, into the recorder's buffered writer.
type RowWriter = fn(&mut BufWriter<std::io::Sink>, &ReceiverState, f64) -> std::io::Result<()>;
/// The same writer into a `Vec`, to count bytes.
type RowBytes = fn(&mut Vec<u8>, &ReceiverState, f64) -> std::io::Result<()>;

/// splitmix64: a fixed, dependency-free pseudo-random sequence.
fn splitmix(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A sample with every f64 field set to a value of a run's magnitudes.
fn sample(seed: u64) -> ReceiverState {
    let mut state = seed;
    let mut next = || {
        let r = splitmix(&mut state);
        let mantissa = (r >> 11) as f64 / (1u64 << 53) as f64; // [0, 1)
        let decade = (r % 12) as i32 - 6; // 1e-6 .. 1e5
        let sign = if r & (1 << 10) == 0 { 1.0 } else { -1.0 };
        sign * (1.0 + 9.0 * mantissa) * 10f64.powi(decade)
    };
    let mut s = ReceiverState {
        xi_bt_m: [next(), next(), next()],
        airspeed_mps: next(),
        beta_rad: next(),
        alpha_rad: next(),
        euler_br_bt_rad: [next(), next(), next()],
        omega_br_bt_radps: [next(), next(), next()],
        thrust_n: next(),
        deflection_rad: [next(), next(), next(), next(), next()],
        prev_tanker_pos_i_m: [next(), next(), next()],
        prev_tanker_vel_bt_mps: [next(), next(), next()],
        prev_tanker_euler_rad: [next(), next(), next()],
        prev_tanker_omega_radps: [next(), next(), next()],
        prev_tanker_omega_dot_radps2: [next(), next(), next()],
        mass_kg: next(),
        fuel_received_kg: next(),
        fuel_flow_kgps: next(),
        boom_connected: next(),
        ..ReceiverState::default()
    };
    s.set_stamp(seed);
    s
}

/// Median and minimum ns per row of `write` over `args.batches` timed batches.
fn time_rows(
    args: &Args,
    samples: &[ReceiverState],
    write: RowWriter,
) -> anyhow::Result<(f64, f64)> {
    let mut out = BufWriter::with_capacity(1 << 16, std::io::sink());
    let mut per_row_ns = Vec::with_capacity(args.batches);
    for batch in 0..=args.batches {
        let start = Instant::now();
        for k in 0..args.rows {
            let mut s = samples[(k % samples.len() as u64) as usize];
            s.set_stamp(k);
            write(&mut out, &s, 0.01)?;
        }
        out.flush()?;
        if batch > 0 {
            // batch 0 is the warm-up
            per_row_ns.push(start.elapsed().as_nanos() as f64 / args.rows as f64);
        }
    }
    per_row_ns.sort_by(f64::total_cmp);
    Ok((per_row_ns[per_row_ns.len() / 2], per_row_ns[0]))
}

/// Mean bytes per row of `write` over `samples`.
fn bytes_per_row(samples: &[ReceiverState], write: RowBytes) -> anyhow::Result<f64> {
    let mut out = Vec::new();
    for s in samples {
        write(&mut out, s, 0.01)?;
    }
    Ok(out.len() as f64 / samples.len() as f64)
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let samples: Vec<ReceiverState> = (0..64).map(sample).collect();
    let floats = ReceiverState::FIELDS[1..]
        .iter()
        .map(|f| f.kind.len())
        .sum::<usize>()
        + 1;
    let writers: [(&str, RowWriter, RowBytes); 2] = [
        (
            "core::fmt write! (before)",
            |o, s, dt| write_row_fmt(o, s, dt),
            |o, s, dt| write_row_fmt(o, s, dt),
        ),
        (
            "ryu + itoa (record::write_row)",
            |o, s, dt| write_row(o, s, dt),
            |o, s, dt| write_row(o, s, dt),
        ),
    ];
    println!(
        "| row writer | floats/row | bytes/row | median ns/row | min ns/row | ns/float | MB/s |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|");
    for (name, write, count) in writers {
        let (median, min) = time_rows(&args, &samples, write)?;
        let bytes = bytes_per_row(&samples, count)?;
        println!(
            "| {name} | {floats} | {bytes:.0} | {median:.0} | {min:.0} | {:.1} | {:.0} |",
            median / floats as f64,
            bytes / median * 1e3,
        );
    }
    Ok(())
}
