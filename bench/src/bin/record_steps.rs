//! Checks that a run's record (`<run>/record/run.mcap`) holds every step of every topic: per
//! channel the message count and the first and last stamps, and whether the stamps run
//! 0, 1, 2, ... with no gap and no repeat. Prints one tab-separated line per channel
//! (`topic messages first last gaps repeats`) and exits 1 if a channel lost or repeated a
//! step, or if `--steps N` is given and a channel does not end at stamp N - 1 (a topic
//! written each step k) or N (a state, written at k + 1 and at 0).
//!
//! ```sh
//! target/release/record_steps --run runs/soak --steps 3600000
//! ```

use clap::Parser;
use lockstep::record::{Layout, RecordFile};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments.
#[derive(Debug, Parser)]
struct Args {
    /// Run directory.
    #[arg(long)]
    run: PathBuf,
    /// Messages every channel must hold.
    #[arg(long)]
    steps: Option<u64>,
}

/// What one channel holds.
#[derive(Debug, Default)]
struct Count {
    messages: u64,
    first: Option<u64>,
    last: u64,
    /// Stamps that skip ahead of the previous one + 1.
    gaps: u64,
    /// Stamps at or before the previous one.
    repeats: u64,
}

fn main() -> anyhow::Result<ExitCode> {
    let args = Args::parse();
    let record = RecordFile::open_run(&args.run)?;
    let mut counts: BTreeMap<String, Count> = record
        .channels()
        .iter()
        .map(|c| (c.topic.clone(), Count::default()))
        .collect();
    record.messages(|channel, _, payload| {
        let stamp = Layout::stamp(payload);
        let c = counts.entry(channel.topic.clone()).or_default();
        match c.first {
            None => {
                c.first = Some(stamp);
                if stamp != 0 {
                    c.gaps += 1;
                }
            }
            Some(_) if stamp == c.last + 1 => {}
            Some(_) if stamp > c.last => c.gaps += 1,
            Some(_) => c.repeats += 1,
        }
        c.last = stamp;
        c.messages += 1;
    })?;
    let mut whole = !counts.is_empty();
    println!("topic\tmessages\tfirst\tlast\tgaps\trepeats");
    for (topic, c) in &counts {
        println!(
            "{topic}\t{}\t{}\t{}\t{}\t{}",
            c.messages,
            c.first.map_or_else(|| "-".to_string(), |f| f.to_string()),
            c.last,
            c.gaps,
            c.repeats
        );
        whole &= c.gaps == 0 && c.repeats == 0 && c.messages > 0;
        whole &= args
            .steps
            .is_none_or(|n| c.messages == c.last + 1 && (c.last + 1 == n || c.last == n));
    }
    Ok(if whole {
        ExitCode::SUCCESS
    } else {
        eprintln!(
            "record_steps: {}: a channel lost or repeated a step{}",
            args.run.display(),
            args.steps
                .map(|n| format!(" or does not end at step {n} (or {})", n - 1))
                .unwrap_or_default()
        );
        ExitCode::FAILURE
    })
}
