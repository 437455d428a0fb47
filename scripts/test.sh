#!/usr/bin/env bash
# The test command of the README: every crate's unit tests and the end-to-end tests with
# real processes. Sized for 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cargo test --workspace --locked "$@"
