#!/usr/bin/env bash
# End-to-end benchmark (issues 6 and 15): wall time and steps/s of the paper's default
# scenario (tanker case 1, allocation case 1, 450 s = 45 000 steps, 8 processes) with the
# default wait (`auto`), for each wait strategy unpinned and with two pinnings, and
# in-process; and the wall time of a 5-step run (start and teardown) for each; writes
# bench/results/e2e.md.
#
# Pinnings for 2 CPUs and 8 processes (scenario `[run] pinning`, role -> CPU):
#   core0  every process on CPU 0 (a hand-off is a same-core wake-up, the cheapest one here)
#   split  tanker side on CPU 0 (scheduler, reference, tanker-control, tanker-plant),
#          receiver side on CPU 1 (receiver-control, vortex, receiver-plant, recorder):
#          the members of stages 2 and 3 run in parallel, at a cross-core wake-up each.
#
# Columns: "sim" = `refuel run` start to its "refuel run: N steps" line (spawn, connect,
# 40 000 steps, teardown; the summary is not in it), "stepping" = the scheduler's own
# stepping-phase time (multi-process only), "total" = to exit (+ summary.md, no figures),
# "CPU" = user + sys of the launcher and every process it waited for (GNU time).
# Median of $REPS runs each.
#
# Usage: scripts/bench-e2e.sh       (env: OUT=dir, REPS=3, T_END=seconds to shorten the run;
#                                    with the default OUT it rewrites README.md's e2e block)
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/.." && pwd)
OUT=${OUT:-$ROOT/bench/results}
REPS=${REPS:-3}
T_END=${T_END:-}
BIN=$ROOT/target/release/refuel
WORK=$(mktemp -d /tmp/refuel-bench-e2e.XXXXXX)
trap 'rm -rf "$WORK"' EXIT

build() { (cd "$ROOT" && cargo build --release -p refuel --bin refuel); }

# scenario <pinning>: path of the default paper scenario with that pinning.
scenario() {
    local pin=$1 file=$WORK/paper-t1-a1-$1.toml table
    case $pin in
        unpinned) table="" ;;
        core0) table='pinning = { scheduler = 0, reference = 0, tanker-control = 0, receiver-control = 0, vortex = 0, tanker-plant = 0, receiver-plant = 0, recorder = 0 }' ;;
        split) table='pinning = { scheduler = 0, reference = 0, tanker-control = 0, tanker-plant = 0, receiver-control = 1, vortex = 1, receiver-plant = 1, recorder = 1 }' ;;
        *) echo "unknown pinning $pin" >&2; return 1 ;;
    esac
    awk -v t="$table" '{ print } /^wait = / && t != "" { print t }' \
        "$ROOT/scenarios/paper-t1-a1.toml" >"$file"
    echo "$file"
}

now_ns() { date +%s%N; }

# once <label> <args...>: one run; appends "label sim_s stepping_s total_s cpu_s" to $WORK/runs.
once() {
    local label=$1 dir=$WORK/run
    shift
    rm -rf "$dir"
    local t0 sim="" line
    t0=$(now_ns)
    # stdout is line-buffered: stamp the line that ends the simulation.
    while IFS= read -r line; do
        case $line in "refuel run: "*" steps, record in "*) sim=$(now_ns) ;; esac
    done < <(/usr/bin/time -o "$WORK/cpu" -f "%U %S" "$BIN" run --no-figures --out "$dir" ${T_END:+--t-end "$T_END"} "$@" 2>"$WORK/stderr")
    local t1
    t1=$(now_ns)
    if [[ -z $sim ]]; then
        echo "run $label failed:" >&2
        cat "$WORK/stderr" >&2
        return 1
    fi
    local stepping
    stepping=$(sed -n 's/^refuel scheduler: completed [0-9]* steps in \([0-9.]*\) s.*/\1/p' "$WORK/stderr")
    local cpu
    cpu=$(awk '{ print $1 + $2 }' "$WORK/cpu")
    awk -v l="$label" -v a="$t0" -v s="$sim" -v b="$t1" -v st="${stepping:--}" -v c="$cpu" \
        'BEGIN { printf "%s\t%.4f\t%s\t%.4f\t%.2f\n", l, (s - a) / 1e9, st, (b - a) / 1e9, c }' >>"$WORK/runs"
}

# config <label> <args...>: $REPS runs.
config() {
    local i
    for ((i = 0; i < REPS; i++)); do once "$@"; done
    echo "$(grep -c "^$1	" "$WORK/runs") runs of $1 done" >&2
}

measure() {
    : >"$WORK/runs"
    config in-process --in-process
    config in-process-core0 --in-process --scenario "$(scenario core0)"
    config default
    local wait pin
    for wait in futex block hybrid spin; do
        for pin in unpinned core0 split; do
            config "$wait-$pin" --wait "$wait" --scenario "$(scenario "$pin")"
        done
    done
}

render() {
    local steps
    steps=$(awk -v t="${T_END:-450}" 'BEGIN { printf "%d", t / 0.01 + 0.5 }')
    echo "# End-to-end: the paper's default scenario"
    echo
    echo "Measured $(date -u +%Y-%m-%dT%H:%MZ) at git $(git -C "$ROOT" rev-parse --short HEAD)$(git -C "$ROOT" diff --quiet HEAD -- services schema models && echo "" || echo "+uncommitted")" \
        "on $(nproc) vCPU ($(uname -r)), load average $LOAD_START at the start, $(cut -d' ' -f1-3 /proc/loadavg) at the end."
    echo "Tanker case 1, allocation 1, ${T_END:-450} s = $steps steps, release build, median of $REPS runs," \
        "\`refuel run --no-figures\`. Reproduce: \`scripts/bench-e2e.sh\`."
    echo "sim = start to the \"refuel run: N steps\" line (spawn, connect, steps, teardown);"
    echo "stepping = the scheduler's stepping phase; total = to exit (with summary.md);"
    echo "CPU = user + sys of all processes of the run (launcher included, summary included)."
    echo
    echo "| configuration | sim s | steps/s (sim) | x real time | sim / in-process | stepping s | total s | CPU s |"
    echo "|---|---:|---:|---:|---:|---:|---:|---:|"
    sort -t$'\t' -k1,1 -s "$WORK/runs" | awk -F'\t' -v steps="$steps" -v tend="${T_END:-450}" '
        function median(a, n,   i, j, t) {
            for (i = 2; i <= n; i++) for (j = i; j > 1 && a[j-1] > a[j]; j--) { t = a[j]; a[j] = a[j-1]; a[j-1] = t }
            return n % 2 ? a[(n + 1) / 2] : (a[n / 2] + a[n / 2 + 1]) / 2
        }
        { n[$1]++; sim[$1, n[$1]] = $2; st[$1, n[$1]] = $3; tot[$1, n[$1]] = $4; cpu[$1, n[$1]] = $5
          if (!($1 in seen)) { seen[$1] = 1; order[++m] = $1 } }
        END {
            for (i = 1; i <= m; i++) {
                l = order[i]
                for (j = 1; j <= n[l]; j++) { a[j] = sim[l, j]; b[j] = tot[l, j]; c[j] = st[l, j]; d[j] = cpu[l, j] }
                ms[l] = median(a, n[l]); mt[l] = median(b, n[l]); mc[l] = median(d, n[l])
                mst[l] = (c[1] == "-") ? "-" : sprintf("%.2f", median(c, n[l]))
            }
            split("in-process in-process-core0 default futex-unpinned futex-core0 futex-split block-unpinned block-core0 block-split hybrid-unpinned hybrid-core0 hybrid-split spin-unpinned spin-core0 spin-split", want, " ")
            for (i = 1; i in want; i++) {
                l = want[i]
                if (!(l in ms)) continue
                printf "| %s | %.2f | %.0f | %.0f | %.2fx | %s | %.2f | %.2f |\n", l, ms[l], steps / ms[l],
                    tend / ms[l], ms[l] / ms["in-process"], mst[l], mt[l], mc[l]
            }
        }'
}

# short: the wall time of a 5-step run (spawn, connect, 5 steps, teardown, summary) with the
# default wait and each strategy, median of $REPS; appends "label total_s" to $WORK/short.
short() {
    : >"$WORK/short"
    local label i t0 t1 dir=$WORK/short-run
    for label in default futex block hybrid spin in-process; do
        local args=()
        case $label in default) ;; in-process) args=(--in-process) ;; *) args=(--wait "$label") ;; esac
        for ((i = 0; i < REPS; i++)); do
            rm -rf "$dir"
            t0=$(now_ns)
            "$BIN" run --no-figures --out "$dir" --t-end 0.05 "${args[@]}" >/dev/null 2>"$WORK/stderr" ||
                { cat "$WORK/stderr" >&2; return 1; }
            t1=$(now_ns)
            [[ $label == default ]] && sed -n 's/^ *"wait_origin": "\(.*\)",*$/\1/p' "$dir/manifest.json" >"$WORK/origin"
            awk -v l="$label" -v a="$t0" -v b="$t1" 'BEGIN { printf "%s\t%.4f\n", l, (b - a) / 1e9 }' >>"$WORK/short"
        done
    done
}

render_short() {
    echo
    echo "## Start and teardown: a 5-step run"
    echo
    echo "\`refuel run --no-figures --t-end 0.05\` start to exit, median of $REPS (the default wait here: $(cat "$WORK/origin"))."
    echo
    echo "| wait | wall s |"
    echo "|---|---:|"
    awk -F'\t' '
        { n[$1]++; v[$1, n[$1]] = $2; if (!($1 in seen)) { seen[$1] = 1; order[++m] = $1 } }
        END {
            for (i = 1; i <= m; i++) {
                l = order[i]
                for (j = 1; j <= n[l]; j++) a[j] = v[l, j]
                for (x = 2; x <= n[l]; x++) for (y = x; y > 1 && a[y-1] > a[y]; y--) { t = a[y]; a[y] = a[y-1]; a[y-1] = t }
                k = n[l]; med = k % 2 ? a[(k + 1) / 2] : (a[k / 2] + a[k / 2 + 1]) / 2
                printf "| %s | %.3f |\n", l, med
            }
        }' "$WORK/short"
}

main() {
    build
    LOAD_START=$(cut -d" " -f1-3 /proc/loadavg)
    mkdir -p "$OUT"
    measure
    short
    cp "$WORK/runs" "$OUT/e2e-runs.tsv"
    { render; render_short; } >"$OUT/e2e.md"
    cat "$OUT/e2e.md"
    # README: the tables without the title.
    if [[ $OUT == "$ROOT/bench/results" ]]; then
        "$ROOT/scripts/splice.sh" e2e "$OUT/e2e.md" "$ROOT/README.md"
    fi
}

main "$@"
