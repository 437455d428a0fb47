#!/usr/bin/env bash
# Bus latency benchmark: builds release, runs the raw baselines (futex/park ping-pong,
# iceoryx2 pub-sub spin and event round trips) on one core and split over cores 0/1, then
# the bus runtime itself (bench/src/bin/bus_runtime.rs: launcher, scheduler, participant
# loops, recorder) for each wait strategy, and writes bench/results/bus-baselines.md plus
# one .hgrm file per histogram.
#
# Each benchmark binary appends its rows to $OUT/summary.tsv; render_table turns that file
# into markdown. To add a runtime measurement later: write a function that runs it (its
# binary appends to summary.tsv through refuel_bench::report), call it from main, and name
# its floor with `set_floor <label> <floor-label>` so the table prints p50 as a ratio.
#
# Usage: scripts/bench-bus.sh            (env: OUT=dir, SCALE=fraction of the iterations;
#                                        with the default OUT it rewrites README.md's bus block)
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/.." && pwd)
OUT=${OUT:-$ROOT/bench/results}
BIN=$ROOT/target/release
SCALE=${SCALE:-1}

# iterations scaled by $SCALE (at least 10)
n() { awk -v n="$1" -v s="$SCALE" 'BEGIN { v = int(n * s); print (v < 10 ? 10 : v) }'; }

build() {
    (cd "$ROOT" && cargo build --release -p refuel-bench --bin baseline_futex --bin baseline_iceoryx2 --bin bus_runtime)
}

# run <binary> <iterations> <warmup> <cores> [args...]
run() {
    local bin=$1 iters=$2 warmup=$3 cores=$4
    shift 4
    "$BIN/$bin" --iterations "$(n "$iters")" --warmup "$(n "$warmup")" --cores "$cores" --out "$OUT" "$@"
}

# Blocking hand-offs across cores wake a halted vCPU (tens of us): fewer iterations there.
baseline_futex() {
    local kind
    for kind in process thread; do
        run baseline_futex 100000 10000 0,0 --kind "$kind"
        run baseline_futex 20000 2000 0,1 --kind "$kind"
    done
}

# Spinning on one core hands over only at the end of a scheduler time slice (ms): a few
# hundred round trips show it.
baseline_iceoryx2_pubsub() {
    run baseline_iceoryx2 200 20 0,0 --kind pubsub
    run baseline_iceoryx2 200000 20000 0,1 --kind pubsub
}

baseline_iceoryx2_event() {
    run baseline_iceoryx2 50000 5000 0,0 --kind event
    run baseline_iceoryx2 20000 2000 0,1 --kind event
}

# Bus runtime: one hop (scheduler's release of step k to the first participant's step) has the
# raw one-way hand-off as its floor; a stage hand-off is one hop too (dataflow: the first
# participant's sample wakes the second, no scheduler between); a step cycle is three hops
# (first -> next -> scheduler, whose release wakes first): three one-way floors. Blocking
# strategies are compared with the futex ping-pong; spinning ones across cores with the
# iceoryx2 spin round trip (on one core spinning has no floor of its own: the futex one).
runtime_bus() {
    local wait placement floor
    for wait in futex block hybrid spin; do
        for placement in core0 split; do
            "$BIN/bus_runtime" bench --wait "$wait" --placement "$placement" \
                --steps "$(n 20000)" --warmup "$(n 2000)" --out "$OUT"
            case $wait-$placement in
                *-core0) floor=futex-process ;;
                spin-split | hybrid-split) floor=iox2-pubsub-spin ;;
                *-split) floor=futex-process ;;
            esac
            local slug=core0
            [[ $placement == split ]] && slug=cores0-1
            set_floor "runtime-$wait-oneway-$slug" "$floor-oneway-$slug" 1
            set_floor "runtime-$wait-handoff-$slug" "$floor-oneway-$slug" 1
            set_floor "runtime-$wait-cycle-$slug" "$floor-oneway-$slug" 3
        done
    done
}

# set_floor <label> <floor-label> [multiple]: print <label>'s p50 and p99 as ratios to
# <multiple> x <floor-label>'s (multiple 1 if not given).
set_floor() { printf '%s\t%s\t%s\n' "$1" "$2" "${3:-1}" >>"$OUT/floors.tsv"; }

# Markdown table of summary.tsv (ns -> us), with the ratio to the floor where one is set.
render_table() {
    echo "# Bus latency baselines"
    echo
    echo "Measured $(date -u +%Y-%m-%dT%H:%MZ) at git $(git -C "$ROOT" rev-parse --short HEAD)$(git -C "$ROOT" diff --quiet HEAD -- bench services schema && echo "" || echo "+uncommitted")" \
        "on $(nproc) vCPU ($(uname -r)), load average $(cut -d' ' -f1-3 /proc/loadavg) at the end."
    echo "Latencies in us. One way = responder to initiator, from a CLOCK_MONOTONIC stamp."
    echo "Bus runtime rows: one way = scheduler's release of step k to the first participant's step (1 hop);"
    echo "stage hand-off = participant step to the next stage's step, woken by its sample (1 hop);"
    echo "step cycle = step k to k+1 (first -> next -> scheduler -> first, 3 hops; the recorder runs beside);"
    echo "placement core 0 = all processes on CPU 0, cores 0/1 = scheduler and recorder on 0,"
    echo "participants on 1. Rate = round trips/s for the floors, steps/s for the runtime."
    echo "Reproduce: \`scripts/bench-bus.sh\`; percentile files: \`bench/results/<label>.hgrm\`."
    echo
    echo "| mechanism | placement | metric | p50 | p90 | p99 | p99.9 | max | rate /s | p50 / floor | p99 / floor | floor |"
    echo "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---|"
    awk -F'\t' '
        FILENAME == ARGV[1] { floor[$1] = $2; mult[$1] = $3; next }
        FNR == 1 { next }
        { label[FNR] = $1; row[FNR] = $0; p50[$1] = $6; p99[$1] = $8; last = FNR }
        END {
            for (i = 2; i <= last; i++) {
                split(row[i], f, "\t")
                r50 = "-"; r99 = "-"; name = "-"
                if (f[1] in floor && floor[f[1]] in p50 && p50[floor[f[1]]] > 0) {
                    fl = floor[f[1]]
                    r50 = sprintf("%.2fx", f[6] / (mult[f[1]] * p50[fl]))
                    r99 = sprintf("%.2fx", f[8] / (mult[f[1]] * p99[fl]))
                    name = (mult[f[1]] == 1 ? "" : mult[f[1]] " x ") fl
                }
                printf "| %s | %s | %s | %.3f | %.3f | %.3f | %.3f | %.3f | %.0f | %s | %s | %s |\n",
                    f[2], f[3], f[4], f[6] / 1000, f[7] / 1000, f[8] / 1000, f[9] / 1000,
                    f[10] / 1000, f[11], r50, r99, name
            }
        }' "$OUT/floors.tsv" "$OUT/summary.tsv"
}

main() {
    build
    mkdir -p "$OUT"
    # Only this script's outputs (role_cost and wake_kernel keep theirs in the same folder).
    rm -f "$OUT"/summary.tsv "$OUT"/floors.tsv "$OUT"/futex-*.hgrm "$OUT"/park-*.hgrm \
        "$OUT"/iox2-*.hgrm "$OUT"/runtime-*.hgrm
    touch "$OUT/floors.tsv"
    baseline_futex
    baseline_iceoryx2_pubsub
    baseline_iceoryx2_event
    runtime_bus
    render_table >"$OUT/bus-baselines.md"
    echo "wrote $OUT/bus-baselines.md"
    if [[ $OUT == "$ROOT/bench/results" ]]; then
        "$ROOT/scripts/splice.sh" bus "$OUT/bus-baselines.md" "$ROOT/README.md"
    fi
}

main "$@"
