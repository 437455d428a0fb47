#!/usr/bin/env bash
# The README's "Your controller in Python" block, from real runs (issue 24):
#   1. the paper's default scenario (in-process) and scenarios/paper-python-receiver.toml (the receiver's
#      controller served by python/examples/receiver_lqi.py, multi-process): every CSV
#      of the two records compared byte for byte;
#   2. a paced default run whose receiver controller is swapped live from Rust to Python and
#      back while the tanker turns: its record compared with the run's without swaps.
# Every command and what it printed is written, as it ran, into DIR/python-receiver.md
# (default DIR runs/python-receiver) and spliced between `<!-- python-receiver:begin -->` and
# `<!-- python-receiver:end -->` in README.md. Nothing in that block is typed by hand.
#
# Usage: scripts/python-receiver.sh [DIR]   (env: EXE=path of a refuel binary, default: the
# release build, built here; T_END=s, default the scenario's 450; PACE=20)
set -euo pipefail
cd "$(dirname "$0")/.."
# `exec` roles run with the python3 on PATH: the venv's, where lockstep-bus and refuel-sim are.
export PATH="$PWD/.venv/bin:$PATH"
scripts/setup.sh >/dev/null
out="${1:-runs/python-receiver}"
pace="${PACE:-20}"
t_end=()
[[ -n "${T_END:-}" ]] && t_end=(--t-end "$T_END")
if [[ -z "${EXE:-}" ]]; then
    cargo build --release --locked -p refuel
    EXE=target/release/refuel
fi
exe=$EXE
profile=debug
[[ $exe == *release* ]] && profile=release
turn_on=$(sed -n 's/.*turn_on_s = \([0-9.]*\).*/\1/p' scenarios/paper-t1-a1.toml)
rm -rf "$out"
mkdir -p "$out"
md="$out/python-receiver.md"
: >"$md"

# Runs a command, appending `$ command` and its output (stdout and stderr) to the block.
show() {
    {
        echo "\$ $(printf '%q ' "$@")"
        "$@" 2>&1 || echo "(exit status $?)"
    } | sed -e "s|$exe|refuel|g" >>"$md"
}

# Compares every CSV of the records $1 and $2, one line each.
compare() {
    for f in "$1"/record/*.csv; do
        b=$(basename "$f")
        if cmp -s "$f" "$2/record/$b"; then
            echo "$b: identical ($(($(wc -l <"$f") - 1)) rows)"
        else
            echo "$b: DIFFERS"
        fi
    done
}

wait_step() {
    for _ in $(seq 1 30000); do
        if [[ -f "$1/progress" ]]; then
            k=$(awk '{print $2; exit}' "$1/progress")
            [[ "$k" =~ ^[0-9]+$ ]] && ((k >= $2)) && return 0
        fi
        sleep 0.02
    done
    echo "python-receiver: the run in $1 did not reach step $2" >&2
    return 1
}

{
    echo '**1. The paper'"'"'s run with the receiver controller in Python** (`scenarios/paper-python-receiver.toml`: the default scenario and one line, `exec = ["python3", "../python/examples/receiver_lqi.py"]`; the controller reads its law from `refuel design receiver --json`):'
    echo
    echo '```console'
} >>"$md"
show "$exe" run --no-figures --in-process "${t_end[@]}" --scenario scenarios/paper-t1-a1.toml --out "$out/rust"
show "$exe" run --no-figures "${t_end[@]}" --scenario scenarios/paper-python-receiver.toml --out "$out/python"
echo "\$ for f in $out/rust/record/*.csv; do cmp \$f $out/python/record/\$(basename \$f); done" >>"$md"
compare "$out/rust" "$out/python" >>"$md"
grep -h "scheduler: completed" "$out/rust/logs/scheduler.log" "$out/python/logs/scheduler.log" 2>/dev/null |
    sed -e 's/^/scheduler log: /' >>"$md" || true
{
    echo '```'
    echo
    echo "**2. Swapped live in the turn**, Rust -> Python -> Rust (the turn command steps on at $turn_on s):"
    echo
    echo '```console'
} >>"$md"
"$exe" run --no-figures "${t_end[@]}" --pace "$pace" --scenario scenarios/paper-t1-a1.toml --out "$out/swapped" >"$out/swapped.stdout" 2>"$out/swapped.stderr" &
run_pid=$!
wait_step "$out/swapped" 22000
show "$exe" swap receiver-control --run "$out/swapped" --exec "python3 ../python/examples/receiver_lqi.py"
wait_step "$out/swapped" 28000
show "$exe" swap receiver-control --run "$out/swapped" --no-exec
wait "$run_pid"
{
    echo "\$ refuel run --no-figures --pace $pace --scenario scenarios/paper-t1-a1.toml --out $out/swapped   # started before the swaps; it printed at its end:"
    grep -h "live change\|^tanker case" "$out/swapped.stderr" "$out/swapped.stdout" || true
    echo "\$ for f in $out/rust/record/*.csv; do cmp \$f $out/swapped/record/\$(basename \$f); done"
    compare "$out/rust" "$out/swapped"
    echo '```'
    echo
    echo '**3. A law of your own**: LQR + integral gains from python-control (`control.lqr`) on the linear models of `refuel design receiver --json` under weights of its own (the line it prints names them), flown by the same Python controller (`scenarios/paper-python-designed.toml`); compare its turn deviation with the paper'"'"'s law in 1.:'
    echo
    echo '```console'
} | sed -e "s|$exe|refuel|g" >>"$md"
show env REFUEL_EXE="$exe" .venv/bin/python python/examples/design_receiver.py --allocation 1 --out runs/designed-receiver-a1.json
show "$exe" run --no-figures "${t_end[@]}" --scenario scenarios/paper-python-designed.toml --out "$out/designed"
{
    echo '```'
    echo
    echo '**4. The same law vectorised with numpy** (`receiver_lqi.py --numpy`: the blends and the products by numpy, which sums in its own order): not bit-exact, the largest difference from the Rust record per topic:'
    echo
    echo '```console'
} >>"$md"
sed -e "s#exec = \[\"python3\", \"../python/examples/receiver_lqi.py\"\]#exec = [\"$PWD/.venv/bin/python\", \"$PWD/python/examples/receiver_lqi.py\", \"--numpy\"]#" \
    scenarios/paper-python-receiver.toml >"$out/numpy.toml"
echo "\$ grep ^exec $out/numpy.toml" >>"$md"
grep ^exec "$out/numpy.toml" | sed -e "s|$PWD/||g" >>"$md"
show "$exe" run --no-figures "${t_end[@]}" --scenario "$out/numpy.toml" --out "$out/numpy"
show python3 python/examples/record_difference.py "$out/rust/record" "$out/numpy/record"
{
    echo '```'
    echo
    echo "Written by \`scripts/python-receiver.sh\` with the $profile build, $(date -u +%Y-%m-%dT%H:%MZ), git $(git rev-parse --short HEAD)."
} | sed -e "s|$exe|refuel|g" >>"$md"
cat "$md"
scripts/splice.sh python-receiver "$md" README.md
