#!/usr/bin/env bash
# Chaos (issue 14, item 7 / Show 1): `refuel chaos` over every role (each participant, the
# recorder, the scheduler) and every phase (start, stepping, a live swap, a shadow, near the
# stop), SIGKILL or SIGSTOP, one or two processes per trial; each record compared byte for
# byte with the undisturbed run's. Release build.
#
# The scenario: the paper's default (tanker case 1, allocation 1) cut to T_END virtual
# seconds, with 1 s stage deadlines and a 3 s connect deadline (a stopped process is ended
# and replaced sooner; deadlines change no number of the record), trials paced at PACE
# virtual s per wall s (a run steps for T_END / PACE s). A trial takes about 3 s (spawn,
# the controllers' design, 1.3 s of steps, teardown, CSV export), one with a stopped process
# 1 s more (its stage deadline), a stopped scheduler up to 9 s more (the launcher's watch):
# 200 trials in about 12 min on 2 cores.
#
# Writes bench/results/chaos.md (the tables, one row per trial at the end) and splices the
# role x phase table into README.md (<!-- chaos:begin --> ... <!-- chaos:end -->).
# Exits 1 if a trial's record differs or its run failed (the tables are written anyway).
#
# Failed trials' run directories (and then the reference) are kept in KEEP (default a new
# /tmp/refuel-chaos-kept.XXXXXX, removed if nothing failed); every other run is removed.
#
# Usage: scripts/chaos.sh   (env: TRIALS=200, SEED=1, T_END=40, PACE=30, ROLES=all,
#                            OUT=bench/results, KEEP=dir, NO_SPLICE=1)
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/.." && pwd)
OUT=${OUT:-$ROOT/bench/results}
TRIALS=${TRIALS:-200}
SEED=${SEED:-1}
T_END=${T_END:-40}
PACE=${PACE:-30}
BIN=$ROOT/target/release/refuel
WORK=$(mktemp -d "${TMPDIR:-/tmp}/refuel-chaos.XXXXXX")
trap 'rm -rf "$WORK"' EXIT

(cd "$ROOT" && cargo build --release -j1 -p refuel --bin refuel)

SCENARIO=$WORK/chaos.toml
sed -e 's/^name = .*/name = "chaos-t1-a1"/' \
    -e '/^wait = /a stage_timeout_s = 1.0' -e '/^wait = /a connect_timeout_s = 3.0' \
    "$ROOT/scenarios/paper-t1-a1.toml" >"$SCENARIO"
grep -q '^stage_timeout_s = 1.0' "$SCENARIO"

ROLE_ARGS=()
[[ -n ${ROLES:-} && ${ROLES:-} != all ]] && ROLE_ARGS=(--roles "$ROLES")
KEEP=${KEEP:-$(mktemp -d "${TMPDIR:-/tmp}/refuel-chaos-kept.XXXXXX")}

LOAD_START=$(cut -d' ' -f1-3 /proc/loadavg)
START=$(date -u +%Y-%m-%dT%H:%MZ)
t0=$(date +%s)
status=0
"$BIN" chaos --trials "$TRIALS" --seed "$SEED" --scenario "$SCENARIO" --t-end "$T_END" \
    --pace "$PACE" --run-arg=--no-figures --out "$WORK/runs" --report "$WORK/report.md" \
    --keep "$KEEP" "${ROLE_ARGS[@]}" || status=$?
rmdir "$KEEP" 2>/dev/null || echo "chaos.sh: failed trials kept in $KEEP" >&2
[[ -f $WORK/report.md ]] || { echo "chaos.sh: refuel chaos wrote no report (exit $status)" >&2; exit 1; }
t1=$(date +%s)
REV=$(git -C "$ROOT" rev-parse --short HEAD)$(git -C "$ROOT" diff --quiet HEAD -- . 2>/dev/null || echo +uncommitted)

mkdir -p "$OUT"
{
    echo "# Chaos: any process faulted at any moment"
    echo
    echo "Measured $START at git $REV on $(nproc) vCPU, load average $LOAD_START at the start, $(cut -d' ' -f1-3 /proc/loadavg) at the end; $((t1 - t0)) s for $TRIALS trials. Reproduce: \`scripts/chaos.sh\` (TRIALS=$TRIALS SEED=$SEED T_END=$T_END PACE=$PACE; the paper's default scenario cut to $T_END s, 1 s stage deadlines)."
    echo
    cat "$WORK/report.md"
} >"$OUT/chaos.md"
# The README takes the role x phase table; every trial's row stays in bench/results/chaos.md.
awk '/^### Trials/ { exit } { print }' "$OUT/chaos.md" >"$WORK/readme-block.md"
echo "Every trial: [bench/results/chaos.md](bench/results/chaos.md)." >>"$WORK/readme-block.md"
[[ -n ${NO_SPLICE:-} ]] || "$ROOT/scripts/splice.sh" chaos "$WORK/readme-block.md" "$ROOT/README.md"
echo "chaos.sh: $OUT/chaos.md (exit $status)"
exit "$status"
