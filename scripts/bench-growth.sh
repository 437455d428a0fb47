#!/usr/bin/env bash
# Growth benchmark (issue 15, Build 5): the step cost of the paper's default scenario against
# the number of processes (8, then 16 and 32 with bench-only relay roles, in the controllers'
# stage or chained after the plants) and against the wake kernel's points (10..200), each
# in-process and multi-process (`auto` and `futex` waits), with the least-squares law of
# each; writes bench/results/growth.md and growth.png and splices the table into README.md
# (<!-- growth:begin/end -->).
#
# Usage: scripts/bench-growth.sh   (env: OUT=dir, REPS=3, T_END=100 seconds per long run,
#                                   NO_SPLICE=1; with the default OUT it rewrites the README block)
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/.." && pwd)
OUT=${OUT:-$ROOT/bench/results}
REPS=${REPS:-3}
T_END=${T_END:-100}
WORK=$(mktemp -d /tmp/refuel-bench-growth.XXXXXX)
trap 'rm -rf "$WORK"' EXIT

(cd "$ROOT" && cargo build --release -p refuel-bench --bin growth)
LOAD_START=$(cut -d' ' -f1-3 /proc/loadavg)
mkdir -p "$OUT"
"$ROOT/target/release/growth" bench --t-end "$T_END" --reps "$REPS" --out "$WORK" >/dev/null
{
    head -n 2 "$WORK/growth.md"
    echo "Measured $(date -u +%Y-%m-%dT%H:%MZ) at git $(git -C "$ROOT" rev-parse --short HEAD)$(git -C "$ROOT" diff --quiet HEAD -- bus models services bench && echo "" || echo "+uncommitted")" \
        "on $(nproc) vCPU, load average $LOAD_START at the start, $(cut -d' ' -f1-3 /proc/loadavg) at the end. Reproduce: \`scripts/bench-growth.sh\`."
    echo
    tail -n +3 "$WORK/growth.md"
} >"$OUT/growth.md"
cp "$WORK/growth.png" "$OUT/growth.png"
if [[ -z ${NO_SPLICE:-} && $OUT == "$ROOT/bench/results" ]]; then
    "$ROOT/scripts/splice.sh" growth "$OUT/growth.md" "$ROOT/README.md"
fi
cat "$OUT/growth.md"
