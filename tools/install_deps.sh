#!/usr/bin/env bash
# Installs the Debian packages gridlight builds and runs with, only those that
# are missing. Idempotent; prints nothing when everything is present.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
packages=(
  build-essential cmake pkg-config
  pocl-opencl-icd ocl-icd-opencl-dev opencl-clhpp-headers opencl-c-headers clinfo
  libopenexr-dev libpng-dev zlib1g-dev nlohmann-json3-dev
  libpugixml-dev libcgns-dev libassimp-dev libboost-dev
  libgtest-dev libbenchmark-dev
)
# The tests (tools/setup.sh test) also need Debian's chromium and Node.js
# with npm for the browser test, and clang with its libFuzzer runtime for the
# fuzz targets; the demo needs neither (GRIDLIGHT_BROWSER=0).
if [ "${GRIDLIGHT_BROWSER:-1}" = 1 ]; then
  packages+=(chromium clang libclang-rt-14-dev)
  command -v npm >/dev/null || packages+=(nodejs npm)
fi
missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
install_playwright() {
  # playwright-core from npm for the browser test (no browser download: it
  # drives Debian's chromium). Pinned by tests/browser/package-lock.json.
  [ "${GRIDLIGHT_BROWSER:-1}" = 1 ] || return 0
  [ -f tests/browser/node_modules/playwright-core/package.json ] && return 0
  echo "gridlight: installing playwright-core (npm ci in tests/browser)" >&2
  (cd tests/browser && npm ci --no-audit --no-fund --loglevel=error >&2)
}
if [ ${#missing[@]} -eq 0 ]; then
  install_playwright
  exit 0
fi
echo "gridlight: installing ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "gridlight: need root (or sudo) to install: ${missing[*]}" >&2; exit 1; }
  SUDO=sudo
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq >&2
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
install_playwright
