#!/usr/bin/env bash
# Builds lockstep-fmi's own test FMUs (our code only: models.c, failing.c and the
# modelDescription.xml files beside this script) into OUTDIR:
#
#   OUTDIR/2.0/<Model>.fmu   FMI 2.0 co-simulation, binaries/linux64/<Model>.so
#   OUTDIR/3.0/<Model>.fmu   FMI 3.0 co-simulation, binaries/x86_64-linux/<Model>.so
#       for <Model> in BouncingBall Dahlquist Feedthrough Stair VanDerPol (see models.c)
#   OUTDIR/{2.0,3.0}/VanDerPolNoState.fmu  VanDerPol whose modelDescription declares no
#                            FMU state (canGetAndSetFMUstate, canSerializeFMUstate false): the
#                            bus's test of a takeover that re-simulates from t0
#   OUTDIR/2.0/Failing.fmu   FMI 2.0 co-simulation whose fmi2DoStep fails on request
#                            (parameters fail_at, fail_status, crash: see failing.c)
#
# Usage: bus/fmi/tests/c/build.sh OUTDIR
# Needs a C compiler (cc, or $CC) and python3 (its zipfile module packs the archives).
# CFLAGS defaults to "-O2 -Wall -Wextra -Werror". Each .fmu is written to a temporary name
# and renamed into place, so a reader never sees a half-written archive. x86_64 Linux only
# (the FMI 2.0 and 3.0 platform folder names above).
set -euo pipefail

if [ $# -ne 1 ]; then
    echo "usage: $0 OUTDIR" >&2
    exit 2
fi
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
mkdir -p "$1"
OUT=$(cd "$1" && pwd)
CC=${CC:-cc}
read -r -a FLAGS <<<"${CFLAGS:--O2 -Wall -Wextra -Werror}"

if [ "$(uname -s)" != Linux ] || [ "$(uname -m)" != x86_64 ]; then
    echo "$0: builds for x86_64 Linux only (this is $(uname -s) $(uname -m))" >&2
    exit 1
fi

WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT

# pack VERSION MODEL XML PLATFORM SOURCE [CC ARGS...]: compiles SOURCE into
# binaries/PLATFORM/MODEL.so next to XML as modelDescription.xml and zips them.
pack() {
    local version=$1 model=$2 xml=$3 platform=$4 source=$5
    shift 5
    local stage="$WORK/$version-$model"
    mkdir -p "$stage/binaries/$platform" "$OUT/$version"
    "$CC" -std=c99 -shared -fPIC -fvisibility=hidden "${FLAGS[@]}" -I "$HERE" "$@" \
        "$source" -lm -o "$stage/binaries/$platform/$model.so"
    cp "$xml" "$stage/modelDescription.xml"
    local fmu="$OUT/$version/${FMU_NAME:-$model}.fmu"
    rm -f "$fmu.tmp"
    (cd "$stage" && python3 -m zipfile -c "$fmu.tmp" modelDescription.xml binaries)
    mv -f "$fmu.tmp" "$fmu"
}

for model in BouncingBall Dahlquist Feedthrough Stair VanDerPol; do
    define=MODEL_$(tr '[:lower:]' '[:upper:]' <<<"$model")
    pack 2.0 "$model" "$HERE/$model/FMI2.xml" linux64 "$HERE/models.c" \
        -DFMI_VERSION=2 "-D$define"
    pack 3.0 "$model" "$HERE/$model/FMI3.xml" x86_64-linux "$HERE/models.c" \
        -DFMI_VERSION=3 "-D$define"
done
for v in 2 3; do
    sed -e 's/canGetAndSetFMU\(s\|S\)tate="true"/canGetAndSetFMU\1tate="false"/' \
        -e 's/canSerializeFMU\(s\|S\)tate="true"/canSerializeFMU\1tate="false"/' \
        "$HERE/VanDerPol/FMI$v.xml" >"$WORK/VanDerPolNoState$v.xml"
    grep -q 'canSerializeFMU.tate="false"' "$WORK/VanDerPolNoState$v.xml"
    platform=linux64
    [ "$v" = 3 ] && platform=x86_64-linux
    FMU_NAME=VanDerPolNoState pack "$v.0" VanDerPol "$WORK/VanDerPolNoState$v.xml" "$platform" \
        "$HERE/models.c" "-DFMI_VERSION=$v" -DMODEL_VANDERPOL
done
pack 2.0 Failing "$HERE/failing.xml" linux64 "$HERE/failing.c"
