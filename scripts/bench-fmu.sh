#!/usr/bin/env bash
# Step cost of an FMU role (issue 25, Show 5): the Van der Pol plant as an FMI 2.0 and an FMI
# 3.0 co-simulation FMU (lockstep-fmi's test model, bus/fmi/tests/c/models.c, -O2) against a
# Rust participant with the same arithmetic (bench/src/bin/fmu_cost.rs), each the plant of
# the same 2-process run under the same Rust controller; the scheduler's stepping phase per
# step, median of $REPS runs, in one session beside the Rust row (the baseline). The records
# of the three plants must be the same bytes (checked). Writes bench/results/fmu.md.
#
# Usage: scripts/bench-fmu.sh   (env: OUT=dir, REPS=5, T_END=s of virtual time, default 100)
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/.." && pwd)
OUT=${OUT:-$ROOT/bench/results}
REPS=${REPS:-5}
T_END=${T_END:-100}
BIN=$ROOT/target/release/fmu_cost
WORK=$(mktemp -d /tmp/refuel-bench-fmu.XXXXXX)
trap 'rm -rf "$WORK"' EXIT

(cd "$ROOT" && cargo build --release -p refuel-bench --bin fmu_cost)
bash "$ROOT/bus/fmi/tests/c/build.sh" "$WORK/fmus"

# scenario <plant lines>: the run with that plant role, written into $WORK.
scenario() {
    local name=$1 plant=$2
    cat >"$WORK/$name.toml" <<TOML
[run]
dt_s = 0.01
t_end_s = 20.0
[schedule]
stages = [["controller"], ["plant"]]
# The compiled topics' fields: an FMU role writes \`vdp\` declared as bench::Vdp.
[topics.vdp]
type = "bench::Vdp/v1"
doc = "The oscillator's state after the step (stamped k + 1)."
fields = [ { name = "x0", doc = "Position." }, { name = "x1", doc = "Velocity." } ]
[roles.plant]
$plant
reads = ["control"]
writes = "vdp"
params = { mu = 1.5 }
[roles.controller]
service = "damping"
reads = ["vdp"]
writes = "control"
params = { gain = 0.5 }
TOML
}
scenario rust 'service = "vdp-plant"'
sed -i '/^\[topics.vdp\]/,/^fields/d' "$WORK/rust.toml"
scenario fmi2 "fmu = \"fmus/2.0/VanDerPol.fmu\""
scenario fmi3 "fmu = \"fmus/3.0/VanDerPol.fmu\""

# The same bytes: one run of each, the CSVs compared.
for p in rust fmi2 fmi3; do
    "$BIN" run --scenario "$WORK/$p.toml" --out "$WORK/check-$p" --wait futex >/dev/null 2>&1
done
for p in fmi2 fmi3; do
    for f in vdp.csv control.csv; do
        cmp "$WORK/check-rust/record/$f" "$WORK/check-$p/record/$f" ||
            { echo "bench-fmu: the $p plant's $f differs from the Rust plant's" >&2; exit 1; }
    done
done

# shellcheck source=lib/foreign-bench.sh
. "$ROOT/scripts/lib/foreign-bench.sh"
: >"$WORK/runs"
LOAD_START=$(cut -d" " -f1-3 /proc/loadavg)
for wait in futex spin; do
    for ((i = 0; i < REPS; i++)); do
        for p in rust fmi2 fmi3; do
            foreign_once "$p" "$WORK/$p.toml" "$wait" --no-csv
        done
    done
done

mkdir -p "$OUT"
{
    echo "# FMU roles: step cost"
    echo
    foreign_measured "$LOAD_START"
    echo "The Van der Pol plant (10 internal Euler steps a bus step) under a Rust damping controller, 2 processes and the scheduler and the recorder, $T_END s = $(awk -v t="$T_END" 'BEGIN { printf "%d", t / 0.01 + 0.5 }') steps, release build, the scheduler's stepping phase per step, median of $REPS runs, the three plants alternated; the three records are the same bytes. Reproduce: \`scripts/bench-fmu.sh\`."
    echo
    foreign_table plant rust fmi2 fmi3
} >"$OUT/fmu.md"
cat "$OUT/fmu.md"
