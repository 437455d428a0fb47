//! Wall-clock pacing and progress of a run: the only place wall time touches the step
//! loop, and it never changes what is computed (records stay bit-identical).
//!
//! The stepping process (scheduler, or the in-process runner) calls [`StepProbe::at_step`]
//! at the start of every step k. With a pace F it sleeps until `(k - k0) dt / F` wall seconds
//! have passed since its first step k0 (0, but for a replacement scheduler). Every
//! [`PROGRESS_PERIOD`] it overwrites `<run>/progress` with one fixed-width line
//! `step <k> of <n> t <t_s>`, read by the launcher's progress bar and by `status` (no
//! allocation: a fixed buffer and `pwrite`).

use std::fs::File;
use std::io::Write as _;
use std::os::unix::fs::FileExt;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// How often the progress file is rewritten.
pub const PROGRESS_PERIOD: Duration = Duration::from_millis(100);
/// Width of the progress line (padded with spaces, ends in a newline).
const LINE: usize = 64;

/// Name of the progress file in a run directory.
#[must_use]
pub fn progress_path(run_dir: &Path) -> PathBuf {
    run_dir.join("progress")
}

/// Step k of n, read back from a run's progress file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Steps begun.
    pub step: u64,
    /// Steps in the run.
    pub n_steps: u64,
    /// Virtual time at `step`, s.
    pub t_s: f64,
}

impl Progress {
    /// Reads `<run>/progress`; `None` if absent or not yet written.
    #[must_use]
    pub fn read(run_dir: &Path) -> Option<Self> {
        let text = std::fs::read_to_string(progress_path(run_dir)).ok()?;
        let mut w = text.split_whitespace();
        let mut next = |tag: &str| -> Option<&str> { (w.next()? == tag).then(|| w.next())? };
        let step = next("step")?.parse().ok()?;
        let n_steps = next("of")?.parse().ok()?;
        let t_s = next("t")?.parse().ok()?;
        Some(Self { step, n_steps, t_s })
    }
}

/// Pacing and progress of the stepping loop.
pub struct StepProbe {
    dt_s: f64,
    n_steps: u64,
    pace: Option<f64>,
    /// Wall time and step of the first call (a replacement scheduler's first step is not 0).
    start: Option<(Instant, u64)>,
    last_write: Option<Instant>,
    file: Option<File>,
    buf: [u8; LINE],
}

impl StepProbe {
    /// A probe for `n_steps` of `dt_s`, paced at `pace` virtual seconds per wall second
    /// (None: as fast as possible), writing progress into `run_dir` (None: nowhere).
    pub fn new(
        dt_s: f64,
        n_steps: u64,
        pace: Option<f64>,
        run_dir: Option<&Path>,
    ) -> std::io::Result<Self> {
        let file = match run_dir {
            Some(d) => Some(File::create(progress_path(d))?),
            None => None,
        };
        Ok(Self {
            dt_s,
            n_steps,
            pace,
            start: None,
            last_write: None,
            file,
            buf: [b' '; LINE],
        })
    }

    /// Called at the start of step k.
    pub fn at_step(&mut self, k: u64) {
        let now = Instant::now();
        let (start, first) = *self.start.get_or_insert((now, k));
        if let Some(pace) = self.pace {
            let due =
                start + Duration::from_secs_f64(k.saturating_sub(first) as f64 * self.dt_s / pace);
            if due > now {
                std::thread::sleep(due - now);
            }
        }
        let due_write = self
            .last_write
            .is_none_or(|t| t.elapsed() >= PROGRESS_PERIOD)
            || k + 1 == self.n_steps;
        if due_write {
            self.last_write = Some(Instant::now());
            self.write(k);
        }
    }

    fn write(&mut self, k: u64) {
        let Some(file) = &self.file else { return };
        self.buf.fill(b' ');
        self.buf[LINE - 1] = b'\n';
        let mut cur = std::io::Cursor::new(&mut self.buf[..LINE - 1]);
        let _ = write!(
            cur,
            "step {k} of {} t {}",
            self.n_steps,
            k as f64 * self.dt_s
        );
        // A failed progress write must not stop the run: progress is advisory.
        let _ = file.write_at(&self.buf, 0);
    }
}

/// The progress bar on the launcher's terminal (hidden when stderr is not a terminal).
pub struct ProgressView {
    bar: indicatif::ProgressBar,
    last_read: Option<Instant>,
}

impl ProgressView {
    /// A bar for `n_steps`.
    #[must_use]
    pub fn new(n_steps: u64) -> Self {
        let bar = indicatif::ProgressBar::new(n_steps);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} step {pos}/{len} ({percent}%) {msg} elapsed {elapsed} eta {eta}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Self {
            bar,
            last_read: None,
        }
    }

    /// Moves the bar to step k.
    pub fn set(&self, k: u64) {
        self.bar.set_position(k);
    }

    /// Moves the bar to what `<run>/progress` says (at most every [`PROGRESS_PERIOD`]).
    pub fn update_from(&mut self, run_dir: &Path) {
        if self
            .last_read
            .is_some_and(|t| t.elapsed() < PROGRESS_PERIOD)
        {
            return;
        }
        self.last_read = Some(Instant::now());
        if let Some(p) = Progress::read(run_dir) {
            self.bar.set_position(p.step);
            self.bar.set_message(format!("t = {:.1} s", p.t_s));
        }
    }

    /// Removes the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn progress_round_trips_through_the_file() {
        let dir = std::env::temp_dir().join(format!("lockstep-progress-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut p = StepProbe::new(0.01, 500, None, Some(&dir)).unwrap();
        assert_eq!(Progress::read(&dir), None);
        p.at_step(0);
        assert_eq!(
            Progress::read(&dir),
            Some(Progress {
                step: 0,
                n_steps: 500,
                t_s: 0.0
            })
        );
        p.at_step(499);
        assert_eq!(
            Progress::read(&dir),
            Some(Progress {
                step: 499,
                n_steps: 500,
                t_s: 4.99
            })
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn pace_holds_wall_time_to_virtual_time() {
        // 20 steps of 10 ms at pace 2: step 19 starts no earlier than 95 ms after step 0.
        let mut p = StepProbe::new(0.01, 20, Some(2.0), None).unwrap();
        let t0 = Instant::now();
        for k in 0..20 {
            p.at_step(k);
        }
        assert!(
            t0.elapsed() >= Duration::from_millis(95),
            "{:?}",
            t0.elapsed()
        );
    }
}
