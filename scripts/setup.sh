#!/usr/bin/env bash
# Installs what refuel needs beyond the Rust toolchain, if it is missing. Safe to run again;
# does nothing that is already done (and so needs no network then).
#  - plotters renders text through fontconfig/freetype, and the figures use the DejaVu fonts;
#    the C receiver controller (c/receiver_lqi.c) reads its law's JSON with Jansson (Debian
#    packages);
#  - the Python side (tests and clients): a virtual environment `.venv/` in the repository
#    with iceoryx2==0.10.0, numpy, mcap and mcap-ros2-support (the reference MCAP reader),
#    mcap-protobuf-support, foxglove-sdk and rerun-sdk (the scene channels' reference
#    decoders: Foxglove's schemas and Rerun's MCAP import), websockets (the WebSocket client
#    of the live Foxglove server's tests), python-control (`control`, the LQR design of
#    python/examples/design_receiver.py), dask and distributed (the sweep's cluster engine),
#    fmpy (the FMU driver lockstep-fmi's tests compare with) and pytest from PyPI, and the
#    repository's own packages `bus/python/` and `python/` installed into it.
set -euo pipefail
cd "$(dirname "$0")/.."

if ! { pkg-config --exists fontconfig freetype2 jansson 2>/dev/null && fc-list 2>/dev/null | grep -qi dejavu; }; then
    SUDO=""
    [ "$(id -u)" -ne 0 ] && SUDO="sudo"
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq pkg-config libfontconfig1-dev libfreetype-dev fonts-dejavu-core libjansson-dev
fi

VENV=.venv
PY=$VENV/bin/python
[ -x "$PY" ] || python3 -m venv "$VENV"
# (found, not imported: importing python-control takes seconds)
if ! "$PY" -c "import importlib.util as u, sys; sys.exit(not all(u.find_spec(m) for m in ('iceoryx2', 'numpy', 'mcap', 'mcap_ros2', 'control', 'pytest', 'wheel', 'setuptools')))" 2>/dev/null; then
    "$PY" -m pip install -q "iceoryx2==0.10.0" numpy mcap mcap-ros2-support control pytest wheel "setuptools>=61"
fi
if ! "$PY" -c "import mcap_protobuf, foxglove, rerun" 2>/dev/null; then
    "$PY" -m pip install -q mcap-protobuf-support "foxglove-sdk==0.30.3" "rerun-sdk==0.41.0"
fi
# Dask distributed: the sweep's cluster engine (`python -m refuel.sweep`, python/tests/test_sweep.py).
if ! "$PY" -c "import importlib.util as u, sys; sys.exit(not all(u.find_spec(m) for m in ('dask', 'distributed')))" 2>/dev/null; then
    "$PY" -m pip install -q "dask==2026.8.0" "distributed==2026.8.0"
fi
# websockets: the client of the live Foxglove server's tests (tests/refuel/foxglove_live.rs).
if ! "$PY" -c "import websockets" 2>/dev/null; then
    "$PY" -m pip install -q "websockets==17.4"
fi
# FMPy: the FMU driver lockstep-fmi's tests compare with (bus/fmi/tests/fmpy_drive.py).
if ! "$PY" -c "import importlib.util as u, sys; sys.exit(not u.find_spec('fmpy'))" 2>/dev/null; then
    "$PY" -m pip install -q "fmpy==0.3.32"
fi
# The packages from this checkout, as a user installs them (`pip install ./bus/python
# ./python`): the bus's (`lockstep-bus`, import `lockstep`) and refuel's on it (`refuel-sim`);
# their dependencies are in already, so no network is needed here.
"$PY" -m pip install -q --no-build-isolation --no-deps --force-reinstall ./bus/python ./python
rm -rf python/build python/*.egg-info bus/python/build bus/python/*.egg-info
