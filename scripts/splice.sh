#!/usr/bin/env bash
# splice.sh NAME FILE TARGET: replaces the lines between `<!-- NAME:begin -->` and
# `<!-- NAME:end -->` of TARGET by FILE, without FILE's first line when it is a `# ` title
# (the README section has its own heading), its `## ` headings two levels down (under the
# README's own). Fails if TARGET lacks either marker.
set -euo pipefail
name=$1 file=$2 target=$3
begin="<!-- $name:begin -->" end="<!-- $name:end -->"
grep -qxF "$begin" "$target" && grep -qxF "$end" "$target" || {
    echo "splice.sh: $target has no '$begin' ... '$end' block" >&2
    exit 1
}
tmp=$(mktemp "$target.XXXXXX")
awk -v b="$begin" -v e="$end" -v f="$file" '
    $0 == b { print; n = 0
              while ((getline l < f) > 0) { n++; if (n == 1 && l ~ /^# /) { skip = 1; continue }
                                            if (n == 2 && skip && l == "") continue
                                            if (l ~ /^## /) l = "##" l; print l }
              inside = 1; next }
    $0 == e { inside = 0 }
    !inside { print }' "$target" >"$tmp"
cat "$tmp" >"$target"
rm "$tmp"
