#!/usr/bin/env bash
# Soak (issue 14, item 9): one hour of virtual time at 1 kHz (dt = 0.001 s, 3 600 000 steps)
# of the paper's scenario (tanker case 1, allocation 1), multi-process, release build,
# `--wait spin` (the fastest wait here: README "Benchmarks"), `--no-csv --no-figures`.
#
# While it runs, every SAMPLE_S wall seconds: VmRSS and VmHWM (/proc/<pid>/status) of every
# process of the run (the launcher and each pid of its manifest: scheduler, recorder, one
# per role) and the step reached (<run>/progress). Checks, each printed and written to
# bench/results/soak.md, which is spliced into README.md ("Benchmarks", <!-- soak:... -->):
#   - RSS flat: each process's RSS at the end of the stepping within FLAT_KIB (1 MiB) of its
#     RSS at the start. "Start" is the first sample at or after WARMUP_STEPS (the first
#     virtual minute: connect, controller design and the first pages of every buffer are
#     behind it), "end" the last sample while the run steps (before step N - 1; samples of
#     a pid the machine gave to another process since are dropped).
#   - no sample lost: every channel of record/run.mcap holds the stamps 0 .. N-1, each once
#     (target/release/record_steps), N = 3 600 000.
#   - /dev/shm clean: no file of the run's iceoryx2 prefix left in /dev/shm, its iceoryx2
#     root gone.
# Exits 1 if a check fails.
#
# Usage: scripts/soak.sh    (env: T_END=virtual seconds (3600), WAIT=spin, SAMPLE_S=2,
#                            OUT=bench/results, SOAK_DIR=/tmp, KEEP=1 keeps the run dir,
#                            NO_SPLICE=1)
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/.." && pwd)
OUT=${OUT:-$ROOT/bench/results}
T_END=${T_END:-3600}
WAIT=${WAIT:-spin}
SAMPLE_S=${SAMPLE_S:-2}
DT=0.001
FLAT_KIB=1024
N_STEPS=$(awk -v t="$T_END" -v d="$DT" 'BEGIN { printf "%d", t / d + 1e-6 }')
WARMUP_STEPS=$(( N_STEPS / 60 < 60000 ? N_STEPS / 60 : 60000 ))
BIN=$ROOT/target/release/refuel
CHECK=$ROOT/target/release/record_steps
# The run's directory: the record alone is about 1.8 GB (SOAK_DIR=/dev/shm keeps it in memory
# when the disk is short of space).
WORK=$(mktemp -d "${SOAK_DIR:-/tmp}/refuel-soak.XXXXXX")
if [[ -z ${KEEP:-} ]]; then trap 'rm -rf "$WORK"' EXIT; fi

(cd "$ROOT" && cargo build --release -j1 -p refuel --bin refuel -p refuel-bench --bin record_steps)

# The paper's default scenario at 1 kHz for T_END s.
SCENARIO=$WORK/soak-1khz.toml
sed -e 's/^name = .*/name = "soak-1khz"/' \
    -e "s/^dt_s = [^#]*/dt_s = $DT            /" \
    -e "s/^t_end_s = [^#]*/t_end_s = $T_END        /" \
    "$ROOT/scenarios/paper-t1-a1.toml" >"$SCENARIO"
grep -q "^dt_s = $DT " "$SCENARIO" && grep -q "^t_end_s = $T_END " "$SCENARIO"

RUN=$WORK/run
LOAD_START=$(cut -d' ' -f1-3 /proc/loadavg)
t0=$(date +%s.%N)
"$BIN" run --scenario "$SCENARIO" --out "$RUN" --wait "$WAIT" --no-csv --no-figures \
    >"$WORK/stdout" 2>"$WORK/stderr" &
LAUNCHER=$!

# rss <pid>: "VmRSS VmHWM starttime" (KiB, KiB, clock ticks after boot: a pid the machine
# gave to another process since has another), or nothing if the process is gone.
rss() {
    local start
    start=$(sed 's/.*) //' "/proc/$1/stat" 2>/dev/null | awk '{ print $20 }') || true
    awk -v s="$start" '/^VmRSS:/ { r = $2 } /^VmHWM:/ { h = $2 } END { if (r != "" && s != "") print r, h, s }' "/proc/$1/status" 2>/dev/null || true
}

# pids of the manifest, "role pid" per line (scheduler and recorder included).
pids() {
    python3 -c 'import json, sys
m = json.load(open(sys.argv[1]))
for role, pid in m["pids"].items(): print(role, pid)' "$RUN/manifest.json" 2>/dev/null || true
}

# samples: wall_s step role pid rss_kib hwm_kib starttime, until the launcher exits (after
# the last step it writes summary.md).
: >"$WORK/samples"
sampled=""
while kill -0 "$LAUNCHER" 2>/dev/null; do
    now=$(date +%s.%N)
    step=$(awk '{ print $2 }' "$RUN/progress" 2>/dev/null || true)
    list=$(pids)
    if [[ -n $list && -n $step ]]; then
        sampled=1
        {
            { echo "launcher $LAUNCHER"; echo "$list"; } | while read -r role pid; do
                r=$(rss "$pid")
                if [[ -n $r ]]; then
                    echo "$(awk -v a="$now" -v b="$t0" 'BEGIN { printf "%.1f", a - b }') $step $role $pid $r"
                fi
            done
        } >>"$WORK/samples"
    fi
    sleep "$SAMPLE_S"
done
set +e
wait "$LAUNCHER"
rc=$?
set -e
t1=$(date +%s.%N)
if [[ $rc -ne 0 || -z $sampled ]]; then
    echo "soak: the run failed (exit $rc):" >&2
    tail -20 "$WORK/stderr" >&2
    exit 1
fi

prefix=$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["iceoryx2"]["prefix"])' "$RUN/manifest.json")
root=$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["iceoryx2"]["root_path"])' "$RUN/manifest.json")
shm_left=$(find /dev/shm -maxdepth 1 -name "*$prefix*" | wc -l)
root_left=$([[ -e $root ]] && echo yes || echo no)

set +e
"$CHECK" --run "$RUN" --steps "$N_STEPS" >"$WORK/steps" 2>"$WORK/steps.err"
steps_rc=$?
set -e
record_bytes=$(stat -c %s "$RUN/record/run.mcap")
stepping=$(sed -n 's/^.*scheduler: completed [0-9]* steps in \([0-9.]*\) s.*/\1/p' "$WORK/stderr" | tail -1)

# Per process (samples of the pid's first process only): the start sample (first at or after
# WARMUP_STEPS) and the end sample (last while the run still stepped: progress below N - 1).
awk -v w="$WARMUP_STEPS" -v flat="$FLAT_KIB" -v n_steps="$N_STEPS" '
    !(($3, $4) in born) { born[$3, $4] = $7 }
    $7 != born[$3, $4] || $2 >= n_steps - 1 { next }
    $2 >= w && !(($3, $4) in start) { start[$3, $4] = $5; s_step[$3, $4] = $2; order[++n] = $3 SUBSEP $4 }
    { last[$3, $4] = $5; l_step[$3, $4] = $2; hwm[$3, $4] = $6; first[$3, $4] = first[$3, $4] == "" ? $5 : first[$3, $4] }
    END {
        for (i = 1; i <= n; i++) {
            k = order[i]; split(k, p, SUBSEP)
            d = last[k] - start[k]
            printf "%s\t%s\t%d\t%d\t%d\t%d\t%d\t%d\t%d\t%s\n", p[1], p[2], first[k], s_step[k], start[k], l_step[k], last[k], d, hwm[k], (d <= flat && d >= -flat) ? "flat" : "GROWS"
        }
    }' "$WORK/samples" >"$WORK/rss"

samples=$(awk '{ print $1 }' "$WORK/samples" | sort -u | wc -l)
flat_ok=$([[ -s $WORK/rss ]] && ! grep -q GROWS "$WORK/rss" && echo yes || echo no)
steps_ok=$([[ $steps_rc -eq 0 ]] && echo yes || echo no)
shm_ok=$([[ $shm_left -eq 0 && $root_left == no ]] && echo yes || echo no)

mkdir -p "$OUT"
{
    echo "# Soak: one hour of virtual time at 1 kHz"
    echo
    echo "Measured $(date -u +%Y-%m-%dT%H:%MZ) at git $(git -C "$ROOT" rev-parse --short HEAD)$(git -C "$ROOT" diff --quiet HEAD -- bus services models && echo "" || echo "+uncommitted")" \
        "on $(nproc) vCPU ($(uname -r)), load average $LOAD_START at the start, $(cut -d' ' -f1-3 /proc/loadavg) at the end (other builds ran)."
    echo "The paper's scenario (tanker case 1, allocation 1) with dt = $DT s and t_end = $T_END s: $N_STEPS steps," \
        "multi-process, release, \`refuel run --wait $WAIT --no-csv --no-figures\`; wall $(awk -v a="$t1" -v b="$t0" 'BEGIN { printf "%.0f", a - b }') s" \
        "(stepping ${stepping:-?} s), record/run.mcap $(awk -v b="$record_bytes" 'BEGIN { printf "%.0f", b / 1048576 }') MiB (run dir under ${SOAK_DIR:-/tmp}). Reproduce: \`scripts/soak.sh\`."
    echo
    echo "| check | result |"
    echo "|---|---|"
    echo "| RSS of every process flat (end - start within $FLAT_KIB KiB; start at step $WARMUP_STEPS, $samples samples every $SAMPLE_S s) | $flat_ok |"
    echo "| no sample lost: every channel holds stamps 0 .. $((N_STEPS - 1)) once (\`record_steps --steps $N_STEPS\`) | $steps_ok |"
    echo "| /dev/shm clean after: files of the run's prefix left, iceoryx2 root left | $shm_ok ($shm_left, $root_left) |"
    echo
    echo "RSS per process, KiB (first sample; start; end; end - start; peak VmHWM):"
    echo
    echo "| process | pid | first sample | start (step) | start | end (step) | end | end - start | peak |"
    echo "|---|---:|---:|---:|---:|---:|---:|---:|---:|"
    awk -F'\t' '{ printf "| %s | %s | %d | %d | %d | %d | %d | %+d | %d |\n", $1, $2, $3, $4, $5, $6, $7, $8, $9 }' "$WORK/rss"
    echo
    echo "After the last step the launcher writes summary.md from the whole record: its peak (VmHWM at its last sample) was $(awk -v l="$LAUNCHER" '$3 == "launcher" && $4 == l { h = $6 } END { printf "%.0f", h / 1024 }' "$WORK/samples") MiB."
    echo
    echo "Messages per channel of the record:"
    echo
    echo "| topic | messages | first stamp | last stamp | gaps | repeats |"
    echo "|---|---:|---:|---:|---:|---:|"
    tail -n +2 "$WORK/steps" | awk -F'\t' '{ printf "| %s | %s | %s | %s | %s | %s |\n", $1, $2, $3, $4, $5, $6 }'
} >"$OUT/soak.md"
cat "$OUT/soak.md"
cp "$WORK/samples" "$OUT/soak-samples.txt"
if [[ -z ${NO_SPLICE:-} ]]; then "$ROOT/scripts/splice.sh" soak "$OUT/soak.md" "$ROOT/README.md"; fi
[[ $flat_ok == yes && $steps_ok == yes && $shm_ok == yes ]]
