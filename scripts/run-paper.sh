#!/usr/bin/env bash
# The main job: the paper's default scenario (tanker case 1, allocation case 1, 450 s), every
# service its own process, with summary.md and the figures. Extra arguments go to `refuel run`
# (e.g. `scripts/run-paper.sh --tanker-case 2 --allocation 3`, or `--all --out runs/all`).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cargo build --release --locked -p refuel
exec target/release/refuel run "$@"
