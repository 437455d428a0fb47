#!/usr/bin/env bash
# Counts the bus's public surface (issue 23): `pub` items declared in bus/src (not
# pub(crate)), the modules declared `pub`, and, if `cargo doc -p lockstep --no-deps` has
# run, the items its documentation lists (target/doc/lockstep/all.html), which leaves out
# what is #[doc(hidden)] or unreachable.
set -euo pipefail
cd "${1:-$(dirname "$0")/..}"
items=$(grep -rhE '^\s*pub (unsafe )?(fn|struct|enum|trait|const|static|type|mod|use|macro) ' bus/src | wc -l)
mods=$(grep -rhE '^\s*pub mod ' bus/src | wc -l)
crate=$(grep -rhE '^\s*pub\(crate\) ' bus/src | wc -l)
hidden=$(grep -rhE '^\s*#\[doc\(hidden\)\]' bus/src | wc -l)
echo "pub items declared: $items (of them pub mod: $mods); pub(crate): $crate; #[doc(hidden)]: $hidden"
if [ -f target/doc/lockstep/all.html ]; then
    echo "items in cargo doc -p lockstep: $(grep -o '<li><a href=' target/doc/lockstep/all.html | wc -l)"
fi
