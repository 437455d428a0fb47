#!/usr/bin/env bash
# The README's "Beyond the paper" block (issue 13), from real runs: the nine paper cases with
# the receiver's LQR + integral controller, with the tanker-motion feedforward, with fuel
# transfer in contact and with both (`refuel run --beyond`): turn envelopes (position and
# attitude), their ratio to LQR+I, effector peaks and limit dwell, the fuel taken and the
# record's mass-conservation error, and the phase portraits (Figs. 9 and 10) of the four
# variants overlaid per tanker case. Writes DIR (default bench/results/beyond):
# beyond.md and figures-tanker-case-<T>-allocation-<A>/fig09, fig10; splices beyond.md between
# `<!-- beyond:begin -->` and `<!-- beyond:end -->` in README.md. Nothing in that block is
# typed by hand.
# Usage: scripts/beyond.sh [DIR]   (PROFILE=debug: the dev build)
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-bench/results/beyond}"
# PROFILE=debug uses the dev build (this workspace's dev profile is optimised) instead of
# building a release binary.
profile="${PROFILE:-release}"
if [[ "$profile" == release ]]; then
    cargo build --release --locked -p refuel
else
    cargo build --locked -p refuel
fi
exe="target/$profile/refuel"
runs="runs/beyond"
"$exe" run --beyond --in-process --force --out "$runs"
rm -rf "$out"
mkdir -p "$out"
cp "$runs/beyond.md" "$out/beyond.md"
for t in 1 2 3; do
    for a in 1 2 3; do
        fig="figures-tanker-case-$t-allocation-$a"
        mkdir -p "$out/$fig"
        cp "$runs/$fig/fig09_position_deviation.png" \
            "$runs/$fig/fig10_orientation_deviation.png" "$out/$fig/"
    done
done
block="$out/block.md"
{
    echo "Turn windows from the step-on to the roll-out; ratios are max |x|, |y|, |z| against LQR+I of the same case; peaks over the whole run; fuel taken is the receiver's mass gain by the run's end, the conservation error the largest |tanker loss - receiver gain| / gain over the steps (\`$exe run --beyond --in-process --out $runs\`, by \`scripts/beyond.sh\`):"
    echo
    cat "$out/beyond.md"
    echo
    for t in 1 2 3; do
        line="Tanker case $t, phase portraits of the four variants overlaid:"
        for a in 1 2 3; do
            fig="$out/figures-tanker-case-$t-allocation-$a"
            line="$line allocation $a [position]($fig/fig09_position_deviation.png), [orientation]($fig/fig10_orientation_deviation.png);"
        done
        echo "${line%;}."
    done
} >"$block"
awk -v file="$block" '
    /<!-- beyond:begin -->/ { print; while ((getline line < file) > 0) print line; skip = 1; next }
    /<!-- beyond:end -->/ { skip = 0 }
    !skip { print }
' README.md >"$out/README.md.new"
grep -q '<!-- beyond:end -->' "$out/README.md.new"
mv "$out/README.md.new" README.md
rm "$block"
# The 36 runs' records take about 4 GB: kept only with KEEP=1.
[[ "${KEEP:-0}" == 1 ]] || rm -rf "$runs"
echo "beyond: $out/beyond.md, spliced into README.md"
