#!/usr/bin/env bash
# Fuzzing (issue 14, item 8): `fuzz_inputs` (bench/src/fuzz, proptest-driven) runs CASES
# inputs (default 100 000, split over five targets: scenarios with refuel's registry and
# with the test fixture's, the tanker, receiver and wake data files), seeded by SEED, each
# a real file mutated (keys deleted, duplicated, renamed or retyped, numbers set to NaN, inf,
# huge, negative, truncation, random bytes, TOML-tree edits), and the input of every class
# found and fixed. Writes bench/results/fuzz.md and splices its summary (up to the per-target
# error classes) into README.md ("Benchmarks", <!-- fuzz:... -->). Exits 1 if an input
# panicked or got an error without its file, line and key.
#
# Usage: scripts/fuzz.sh    (env: CASES=100000, SEED=1, OUT=bench/results, NO_SPLICE=1)
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/.." && pwd)
OUT=${OUT:-$ROOT/bench/results}
CASES=${CASES:-100000}
SEED=${SEED:-1}
WORK=$(mktemp -d /tmp/refuel-fuzz.XXXXXX)
rm -rf "$OUT/fuzz-failures" # the failing inputs of this run only
trap 'rm -rf "$WORK"' EXIT

(cd "$ROOT" && cargo build --release -j1 -p refuel-bench --bin fuzz_inputs)
LOAD_START=$(cut -d' ' -f1-3 /proc/loadavg)
set +e
"$ROOT/target/release/fuzz_inputs" --cases "$CASES" --seed "$SEED" --report "$WORK/fuzz.md" \
    --failures "$OUT/fuzz-failures" 2> >(grep -v ' inputs (' >&2)
rc=$?
set -e
mkdir -p "$OUT"
{
    head -n 2 "$WORK/fuzz.md"
    echo "Measured $(date -u +%Y-%m-%dT%H:%MZ) at git $(git -C "$ROOT" rev-parse --short HEAD)$(git -C "$ROOT" diff --quiet HEAD -- bus models bench && echo "" || echo "+uncommitted")" \
        "on $(nproc) vCPU, load average $LOAD_START at the start, $(cut -d' ' -f1-3 /proc/loadavg) at the end. Reproduce: \`scripts/fuzz.sh\`."
    echo
    tail -n +3 "$WORK/fuzz.md"
} >"$OUT/fuzz.md"
rmdir "$OUT/fuzz-failures" 2>/dev/null || true
# The README's part: up to the per-target error classes, headings one level down.
awk '/^## .*the most frequent error classes/ { exit } { print }' "$OUT/fuzz.md" |
    sed -e 's/^## /#### /' >"$WORK/readme.md"
echo "The most frequent error classes per target and the shrunk failing inputs (if any) are in \`bench/results/fuzz.md\`." >>"$WORK/readme.md"
if [[ -z ${NO_SPLICE:-} ]]; then "$ROOT/scripts/splice.sh" fuzz "$WORK/readme.md" "$ROOT/README.md"; fi
cat "$OUT/fuzz.md"
exit "$rc"
