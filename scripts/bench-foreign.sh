#!/usr/bin/env bash
# Step cost of a foreign participant (issue 11, Show 5): the spring-mass example's PD
# controller in Rust, in Python (ctypes on the C ABI) and in C, each serving the same role of
# the same 2-process lockstep run; the scheduler's stepping-phase time per step, median of
# $REPS runs, in one session beside the Rust row (the baseline). Writes
# bench/results/foreign.md and, with the default OUT, README.md's `foreign` block.
#
# Usage: scripts/bench-foreign.sh   (env: OUT=dir, REPS=5, T_END=s of virtual time, default 100)
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/.." && pwd)
OUT=${OUT:-$ROOT/bench/results}
REPS=${REPS:-5}
T_END=${T_END:-100}
BIN=$ROOT/target/release/spring-mass
EX=$ROOT/examples/spring-mass
WORK=$(mktemp -d /tmp/refuel-bench-foreign.XXXXXX)
trap 'rm -rf "$WORK"' EXIT

(cd "$ROOT" && cargo build --release -p spring-mass)
cc -std=c11 -O2 -Wall -I "$ROOT/bus/include" -I "$EX/generated" -o "$EX/c/controller" "$EX/c/controller.c" -ldl

# once <label> <scenario> <wait>: appends "label wait us_per_step" to $WORK/runs.
once() {
    local label=$1 scenario=$2 wait=$3 dir=$WORK/run line secs steps
    rm -rf "$dir"
    "$BIN" run --scenario "$scenario" --out "$dir" --t-end "$T_END" --wait "$wait" --no-csv >/dev/null 2>"$WORK/stderr" ||
        { cat "$WORK/stderr" >&2; return 1; }
    line=$(grep -m1 'scheduler: completed' "$WORK/stderr")
    steps=$(sed -n 's/.*completed \([0-9]*\) steps in.*/\1/p' <<<"$line")
    secs=$(sed -n 's/.*steps in \([0-9.]*\) s.*/\1/p' <<<"$line")
    awk -v l="$label" -v w="$wait" -v s="$secs" -v n="$steps" 'BEGIN { printf "%s\t%s\t%.3f\n", l, w, s / n * 1e6 }' >>"$WORK/runs"
}

: >"$WORK/runs"
LOAD_START=$(cut -d" " -f1-3 /proc/loadavg)
for wait in futex spin; do
    for ((i = 0; i < REPS; i++)); do
        once rust "$EX/scenario.toml" "$wait"
        once python "$EX/scenario-python.toml" "$wait"
        once c "$EX/scenario-c.toml" "$wait"
    done
done

mkdir -p "$OUT"
{
    echo "# Foreign participants: step cost"
    echo
    echo "Measured $(date -u +%Y-%m-%dT%H:%MZ) at git $(git -C "$ROOT" rev-parse --short HEAD) on $(nproc) vCPU, load average $LOAD_START at the start, $(cut -d' ' -f1-3 /proc/loadavg) at the end."
    echo "The spring-mass example (2 processes: controller, plant; and the scheduler and the recorder), $T_END s = $(awk -v t="$T_END" 'BEGIN { printf "%d", t / 0.01 + 0.5 }') steps, release build, the scheduler's stepping phase per step, median of $REPS runs, the three controllers alternated. Reproduce: \`scripts/bench-foreign.sh\`."
    echo
    echo "| controller | wait | us per step | / Rust |"
    echo "|---|---|---:|---:|"
    awk -F'\t' '
        function median(a, n,   i, j, t) {
            for (i = 2; i <= n; i++) for (j = i; j > 1 && a[j-1] > a[j]; j--) { t = a[j]; a[j] = a[j-1]; a[j-1] = t }
            return n % 2 ? a[(n + 1) / 2] : (a[n / 2] + a[n / 2 + 1]) / 2
        }
        { k = $1 SUBSEP $2; n[k]++; v[k, n[k]] = $3 }
        END {
            split("futex spin", waits, " "); split("rust python c", who, " ")
            for (w = 1; w <= 2; w++) {
                for (c = 1; c <= 3; c++) {
                    k = who[c] SUBSEP waits[w]
                    for (j = 1; j <= n[k]; j++) a[j] = v[k, j]
                    m[k] = median(a, n[k])
                }
                for (c = 1; c <= 3; c++) {
                    k = who[c] SUBSEP waits[w]
                    printf "| %s | %s | %.2f | %.2fx |\n", who[c], waits[w], m[k], m[k] / m["rust" SUBSEP waits[w]]
                }
            }
        }' "$WORK/runs"
} >"$OUT/foreign.md"
cat "$OUT/foreign.md"
if [[ $OUT == "$ROOT/bench/results" ]]; then
    "$ROOT/scripts/splice.sh" foreign "$OUT/foreign.md" "$ROOT/README.md"
fi
