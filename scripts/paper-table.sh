#!/usr/bin/env bash
# Regenerates every number of the README's results from runs: builds the release binary,
# runs the study (`refuel run --study --in-process`: the paper's nine cases, the tanker
# case 2 attribution variants, both racetracks, the reference-shape and averaging-geometry
# comparisons, the tanker flown alone and the wake at contact) into DIR (default
# runs/paper-table), and rewrites each `<!-- paper-table:begin NAME -->` ...
# `<!-- paper-table:end NAME -->` block of README.md and models/wake/README.md from it.
# DIR keeps every run (scenario.toml, record/, summary.md) and DIR/study.md.
# Extra arguments go to `refuel run`.
set -euo pipefail
cd "$(dirname "$0")/.."
out="runs/paper-table"
if [[ $# -gt 0 && "$1" != --* ]]; then
    out="$1"
    shift
fi
cargo build --release --locked -p refuel
rm -rf "$out"
target/release/refuel run --study --in-process --no-figures --out "$out" \
    --splice README.md --splice models/wake/README.md "$@"
