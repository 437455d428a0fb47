#!/usr/bin/env bash
# Installs what refuel needs beyond the Rust toolchain, if it is missing: plotters renders
# text through fontconfig/freetype, and the figures use the DejaVu fonts (Debian packages).
# Safe to run again; does nothing when everything is there.
set -euo pipefail
if pkg-config --exists fontconfig freetype2 2>/dev/null && fc-list 2>/dev/null | grep -qi dejavu; then
    exit 0
fi
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq pkg-config libfontconfig1-dev libfreetype-dev fonts-dejavu-core
