#!/usr/bin/env bash
# Runs every example as its README says: the commands of each ```sh block of bus/README.md
# and examples/*/README.md, in order, from the repository's root; stops at the first that fails.
set -euo pipefail
cd "$(dirname "$0")/.."
for readme in bus/README.md examples/*/README.md; do
    echo "== $readme"
    script=$(awk '/^```sh$/{on=1; next} /^```$/{on=0} on' "$readme")
    bash -euo pipefail -x -c "$script"
done
echo "== every example ran as its README says"
