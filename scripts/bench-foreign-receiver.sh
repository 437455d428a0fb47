#!/usr/bin/env bash
# Step cost of the paper's run with the receiver controller in Rust and in Python (issue 24,
# Show 5): the default scenario (8 processes) with `receiver-control` served by the Rust
# service or by python/examples/receiver_lqi.py, under the futex (the default when paced)
# and spin waits; the scheduler's stepping phase per step, median of $REPS runs, the two
# alternated, each ratio to the Rust row of the same wait measured in the same session.
# Writes bench/results/foreign-receiver.md and, with the default OUT, README.md's
# `foreign-receiver` block. (No C receiver controller exists yet: no C row.)
#
# Usage: scripts/bench-foreign-receiver.sh   (env: EXE=refuel binary, default the release
# build, built here; OUT=dir; REPS=3; T_END=s of virtual time, default 20)
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/.." && pwd)
# `exec` roles run with the python3 on PATH: the venv's, where lockstep-bus and refuel-sim are.
export PATH="$ROOT/.venv/bin:$PATH"
OUT=${OUT:-$ROOT/bench/results}
REPS=${REPS:-3}
T_END=${T_END:-20}
if [[ -z "${EXE:-}" ]]; then
    (cd "$ROOT" && cargo build --release --locked -p refuel)
    EXE=$ROOT/target/release/refuel
fi
profile=debug
[[ $EXE == *release* ]] && profile=release
WORK=$(mktemp -d /tmp/refuel-bench-foreign-receiver.XXXXXX)
trap 'rm -rf "$WORK"' EXIT

# once <label> <scenario> <wait>: appends "label wait us_per_step" to $WORK/runs.
once() {
    local label=$1 scenario=$2 wait=$3 dir=$WORK/run line secs steps
    rm -rf "$dir"
    "$EXE" run --no-figures --scenario "$scenario" --out "$dir" --t-end "$T_END" --wait "$wait" >/dev/null 2>"$WORK/stderr" ||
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
        once rust "$ROOT/scenarios/paper-t1-a1.toml" "$wait"
        once python "$ROOT/scenarios/paper-python-receiver.toml" "$wait"
    done
done

mkdir -p "$OUT"
{
    echo "# The receiver controller in Rust and in Python: step cost"
    echo
    echo "Measured $(date -u +%Y-%m-%dT%H:%MZ) at git $(git -C "$ROOT" rev-parse --short HEAD) on $(nproc) vCPU, load average $LOAD_START at the start, $(cut -d' ' -f1-3 /proc/loadavg) at the end."
    echo "The paper's default scenario (6 roles, the scheduler and the recorder), $T_END s = $(awk -v t="$T_END" 'BEGIN { printf "%d", t / 0.01 + 0.5 }') steps, $profile build, the scheduler's stepping phase per step, median of $REPS runs, the two controllers alternated. Reproduce: \`scripts/bench-foreign-receiver.sh\`. The first $T_END s of the run: the tanker flies straight, so the Python law's interpolation is computed once and reused (in a turn it is computed every step)."
    echo
    echo "| receiver controller | wait | us per step | / Rust |"
    echo "|---|---|---:|---:|"
    awk -F'\t' '
        function median(a, n,   i, j, t) {
            for (i = 2; i <= n; i++) for (j = i; j > 1 && a[j-1] > a[j]; j--) { t = a[j]; a[j] = a[j-1]; a[j-1] = t }
            return n % 2 ? a[(n + 1) / 2] : (a[n / 2] + a[n / 2 + 1]) / 2
        }
        { k = $1 SUBSEP $2; n[k]++; v[k, n[k]] = $3 }
        END {
            split("futex spin", waits, " "); split("rust python", who, " ")
            for (w = 1; w <= 2; w++) {
                for (c = 1; c <= 2; c++) {
                    k = who[c] SUBSEP waits[w]
                    for (j = 1; j <= n[k]; j++) a[j] = v[k, j]
                    m[k] = median(a, n[k])
                }
                for (c = 1; c <= 2; c++) {
                    k = who[c] SUBSEP waits[w]
                    printf "| %s | %s | %.2f | %.2fx |\n", who[c], waits[w], m[k], m[k] / m["rust" SUBSEP waits[w]]
                }
            }
        }' "$WORK/runs"
} >"$OUT/foreign-receiver.md"
cat "$OUT/foreign-receiver.md"
if [[ $OUT == "$ROOT/bench/results" ]]; then
    "$ROOT/scripts/splice.sh" foreign-receiver "$OUT/foreign-receiver.md" "$ROOT/README.md"
fi
