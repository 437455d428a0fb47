//! The clap arguments every benchmark binary shares.

use std::path::PathBuf;

/// Common benchmark arguments (flatten into a binary's own `Parser`).
#[derive(Debug, Clone, clap::Args)]
pub struct CommonArgs {
    /// Measured iterations (round trips) per variant.
    #[arg(long, default_value_t = 100_000)]
    pub iterations: u64,
    /// Unrecorded iterations before the measured ones.
    #[arg(long, default_value_t = 10_000)]
    pub warmup: u64,
    /// CPU cores of the two participants, initiator first: `0,0` (one core) or `0,1`.
    #[arg(long, default_value = "0,1", value_parser = parse_core_pair)]
    pub cores: [usize; 2],
    /// Directory for the `.hgrm` files and `summary.tsv`.
    #[arg(long, default_value = "bench/results")]
    pub out: PathBuf,
}

/// Parses `A,B` into two core numbers.
fn parse_core_pair(text: &str) -> Result<[usize; 2], String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    match parts.as_slice() {
        [a, b] => {
            let core = |s: &str| {
                s.parse::<usize>()
                    .map_err(|e| format!("core `{s}` in `{text}` is not a core number: {e}"))
            };
            Ok([core(a)?, core(b)?])
        }
        _ => Err(format!(
            "`{text}` is not two cores `A,B` (initiator, responder), e.g. `0,0` or `0,1`"
        )),
    }
}

impl CommonArgs {
    /// Where the two participants run.
    #[must_use]
    pub fn placement(&self) -> Placement {
        Placement {
            core_initiator: self.cores[0],
            core_responder: self.cores[1],
        }
    }

    /// Warm-up plus measured iterations.
    #[must_use]
    pub fn total_iterations(&self) -> u64 {
        self.warmup + self.iterations
    }
}

/// The cores of the two participants of a ping-pong.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Placement {
    /// Core of the side that starts each round trip and records it.
    pub core_initiator: usize,
    /// Core of the side that answers.
    pub core_responder: usize,
}

impl Placement {
    /// Short name for file names: `core0` or `cores0-1`.
    #[must_use]
    pub fn slug(&self) -> String {
        if self.core_initiator == self.core_responder {
            format!("core{}", self.core_initiator)
        } else {
            format!("cores{}-{}", self.core_initiator, self.core_responder)
        }
    }

    /// Name for tables: `core 0` or `cores 0/1`.
    #[must_use]
    pub fn describe(&self) -> String {
        if self.core_initiator == self.core_responder {
            format!("core {}", self.core_initiator)
        } else {
            format!("cores {}/{}", self.core_initiator, self.core_responder)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        common: CommonArgs,
    }

    #[test]
    fn cores_parse_as_a_pair_and_name_the_placement() {
        let cli = Cli::try_parse_from(["x", "--cores", "0,0", "--iterations", "5"]).unwrap();
        assert_eq!(cli.common.placement().slug(), "core0");
        assert_eq!(cli.common.placement().describe(), "core 0");
        assert_eq!(cli.common.total_iterations(), 10_005);
        let cli = Cli::try_parse_from(["x"]).unwrap();
        assert_eq!(cli.common.placement().slug(), "cores0-1");
        assert_eq!(cli.common.placement().describe(), "cores 0/1");
    }

    #[test]
    fn a_single_core_or_a_non_number_is_refused_with_the_input() {
        let err = Cli::try_parse_from(["x", "--cores", "0"]).err().unwrap();
        assert!(err.to_string().contains("`0` is not two cores"), "{err}");
        let err = Cli::try_parse_from(["x", "--cores", "0,x"]).err().unwrap();
        assert!(err.to_string().contains("core `x` in `0,x`"), "{err}");
    }
}
