#!/usr/bin/env bash
# The README's swap section, from real runs: three live-swap workflows on the paper's default
# scenario (tanker case 1, allocation 1), each a paced multi-process run changed while the
# tanker turns:
#   1. swap:                  refuel swap receiver-control --allocation 3
#   2. shadow, then promote:  refuel swap receiver-control --shadow --allocation 3, then --promote
#   3. swap with --set:       an out-of-range value (refused, the run unchanged), then a valid one
# Every command and everything it printed is written, as it ran, into DIR/swap-demo.md
# (default DIR runs/swap-demo), with each run's one-line result and the live-changes table
# of its summary.md; the block is spliced between `<!-- swap-demo:begin -->` and
# `<!-- swap-demo:end -->` in README.md. Nothing in that block is typed by hand.
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-runs/swap-demo}"
pace="${PACE:-40}"
cargo build --release --locked -p refuel
exe=target/release/refuel
rm -rf "$out"
mkdir -p "$out"
md="$out/swap-demo.md"
: >"$md"

# Waits until the run in $1 has reached step $2 (its `progress` file: `step K of N ...`).
wait_step() {
    local k=0
    for _ in $(seq 1 6000); do
        if [[ -f "$1/progress" ]]; then
            k=$(awk '{print $2; exit}' "$1/progress")
            [[ "$k" =~ ^[0-9]+$ ]] && ((k >= $2)) && return 0
        fi
        sleep 0.02
    done
    echo "swap-demo: the run in $1 did not reach step $2 (at $k)" >&2
    return 1
}

# Runs a command, appending `$ command` and its output (stdout and stderr) to the block.
show() {
    local status=0
    {
        echo "\$ $*"
        "$@" 2>&1 || status=$?
    } | sed -e "s|$exe|refuel|g" >>"$md"
    return 0
}

# Starts the paper run into $1 (paced, multi-process), its output kept for `finish`.
start() {
    "$exe" run --pace "$pace" --out "$1" >"$1.stdout" 2>"$1.stderr" &
    run_pid=$!
}

# Waits for the run started last and appends its result lines and its summary's
# configuration line and live-changes table.
finish() {
    local dir="$1" status=0
    wait "$run_pid" || status=$?
    {
        echo "\$ refuel run --pace $pace --out $dir   # started before the swaps; it printed at its end:"
        grep -h "live change" "$dir.stderr" || true
        cat "$dir.stdout"
        [[ $status -eq 0 ]] || echo "(exit status $status)"
        echo "\$ sed -n '3p;/^## Live changes/,/^## Approach/p' $dir/summary.md"
        sed -n '3p;/^## Live changes/,/^## Approach/p' "$dir/summary.md" | sed '$d'
    } >>"$md"
}

block() {
    printf '\n%s\n\n```console\n' "$1" >>"$md"
}

end_block() {
    printf '```\n' >>"$md"
}

# 1. Swap.
r1="$out/swap"
block "**1. Swap** the receiver's controller for allocation case 3 in the turn (the new process restores from the live one's last sample, its integrals set so its first command matches the last applied one):"
start "$r1"
wait_step "$r1" 22000
show "$exe" swap receiver-control --run "$r1" --allocation 3
finish "$r1"
end_block

# 2. Shadow, then promote.
r2="$out/shadow-promote"
block "**2. Shadow, then promote**: allocation case 3 runs beside the live controller on the same inputs, its commands recorded in \`shadow/\` and not applied; \`--promote\` makes the shadow's configuration live, aligned to the live command:"
start "$r2"
wait_step "$r2" 21000
show "$exe" swap receiver-control --run "$r2" --shadow --allocation 3
wait_step "$r2" 23000
show "$exe" swap receiver-control --run "$r2" --promote
finish "$r2"
end_block

# 3. Swap with --set.
r3="$out/set"
block "**3. Swap with \`--set\`**: any typed parameter of the role's service; the candidate is built before anything starts, so a bad value is refused naming the key and its limits and the old process keeps the role:"
start "$r3"
wait_step "$r3" 21000
show "$exe" swap receiver-control --run "$r3" --set allocation=7
show "$exe" swap receiver-control --run "$r3" --set 'schedule_signal="tanker-command"'
finish "$r3"
end_block

# Splice the block into the README.
scripts/splice.sh swap-demo "$md" README.md
echo "swap-demo: $md, spliced into README.md"
