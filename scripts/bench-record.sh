#!/usr/bin/env bash
# In-process wall time of the paper's default scenario (400 s = 40 000 steps) with today's
# recorder (MCAP, CSV exported after the steps) against a binary built before it (CSV rows
# written on the step path), alternating the two, median of $REPS each; writes
# bench/results/record-e2e.md. Columns: "to record" = start to the `refuel run: N steps` line
# (build, steps, record on disk: for the new binary the MCAP *and* its CSV export), "total"
# = to exit (summary.md too, no figures).
#
# Usage: BASE=/path/to/old/refuel scripts/bench-record.sh   (env: REPS=5, OUT=dir)
# A BASE binary: `git worktree add /tmp/base a4ff5c1 && (cd /tmp/base && cargo build --release -p refuel)`
# (a4ff5c1 is the last commit before the MCAP recorder).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
NEW=${NEW:-$ROOT/target/release/refuel}
BASE=${BASE:?set BASE to a refuel binary built before the MCAP recorder}
REPS=${REPS:-5}
OUT=${OUT:-$ROOT/bench/results}
WORK=$(mktemp -d /tmp/refuel-bench-record.XXXXXX)
trap 'rm -rf "$WORK"' EXIT

# one <binary> <dir> [flags]: prints "to_record_s total_s"
one() {
    local bin=$1 dir=$2 t0 t1 t2
    shift 2
    t0=$(date +%s.%N)
    "$bin" run --in-process --no-figures --out "$dir" "$@" 2>/dev/null | while read -r line; do
        case $line in "refuel run: "*) date +%s.%N >"$dir.rec" ;; esac
    done
    t2=$(date +%s.%N)
    t1=$(cat "$dir.rec")
    echo "$(echo "$t1 - $t0" | bc -l) $(echo "$t2 - $t0" | bc -l)"
}
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }

: >"$WORK/base" ; : >"$WORK/new" ; : >"$WORK/bare"
for i in $(seq "$REPS"); do
    one "$BASE" "$WORK/b$i" >>"$WORK/base"
    one "$NEW" "$WORK/n$i" >>"$WORK/new"
    one "$NEW" "$WORK/m$i" --no-csv >>"$WORK/bare"
    rm -rf "$WORK/b$i" "$WORK/n$i" "$WORK/m$i"
done
b_rec=$(cut -d' ' -f1 "$WORK/base" | median); b_tot=$(cut -d' ' -f2 "$WORK/base" | median)
n_rec=$(cut -d' ' -f1 "$WORK/new" | median); n_tot=$(cut -d' ' -f2 "$WORK/new" | median)
m_rec=$(cut -d' ' -f1 "$WORK/bare" | median); m_tot=$(cut -d' ' -f2 "$WORK/bare" | median)
mkdir -p "$OUT"
{
    echo "# In-process wall time, MCAP recorder against the CSV recorder (issue 12, Show 3)"
    echo
    echo "Paper scenario tanker case 1, allocation 1, 40 000 steps, \`refuel run --in-process --no-figures\`, release builds, the two binaries alternated, median of $REPS each."
    echo "Measured $(date -u +%Y-%m-%dT%H:%MZ) at git $(cd "$ROOT" && git rev-parse --short HEAD) on $(nproc) vCPU, load average $(cut -d' ' -f1-3 /proc/loadavg) at the end."
    echo "Reproduce: \`BASE=<refuel built at a4ff5c1> REPS=$REPS scripts/bench-record.sh\`."
    echo
    echo "| binary | to record s | total s | to record / CSV recorder's |"
    echo "|---|---:|---:|---:|"
    printf "| CSV recorder (before) | %.3f | %.3f | 1.00x |\n" "$b_rec" "$b_tot"
    printf "| MCAP recorder + CSV export (after, the default) | %.3f | %.3f | %.2fx |\n" "$n_rec" "$n_tot" "$(echo "$n_rec / $b_rec" | bc -l)"
    printf "| MCAP recorder only (after, \`--no-csv\`) | %.3f | %.3f | %.2fx |\n" "$m_rec" "$m_tot" "$(echo "$m_rec / $b_rec" | bc -l)"
    echo
    echo "Every repetition (to record s, total s):"
    echo
    echo '```'
    paste -d' ' "$WORK/base" "$WORK/new" "$WORK/bare" | awk '{printf "before %s %s   after %s %s   --no-csv %s %s\n", $1, $2, $3, $4, $5, $6}'
    echo '```'
} | tee "$OUT/record-e2e.md"
