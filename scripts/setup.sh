#!/usr/bin/env bash
# Installs the Debian 12 packages Lode builds with, only those missing (apt-get update runs only
# when something is missing). Sourced or run by run-example.sh and test.sh.
set -euo pipefail

LODE_PACKAGES=(
  cmake ninja-build g++ ccache pkg-config
  libembree-dev libtbb-dev libeigen3-dev
  libopenvdb-dev libboost-iostreams-dev
  libbenchmark-dev libgtest-dev
  nlohmann-json3-dev libfast-float-dev libcli11-dev
  libsuitesparse-dev
  # The Python module (python/, pybind11) and its pytest suite (tests/python).
  pybind11-dev python3-dev python3-numpy python3-pytest
  # VTK's own reader opens the .vtp files Lode writes in a test (tests/vtk_check.py).
  python3-vtk9
  # The Slurm job-array test (tests/slurm_test.cpp) starts a one-node cluster on this machine:
  # slurm-wlm pulls in slurmctld, slurmd and the client commands; munge authenticates them.
  slurm-wlm munge
)

# Only scripts/fuzz.sh needs these (clang 16 and its libFuzzer/sanitizer runtime; clang 14
# cannot compile the engine: lambdas capturing structured bindings): they are installed
# when it passes --fuzz, so the normal build never depends on them.
LODE_FUZZ_PACKAGES=(clang-16 libclang-rt-16-dev)

extra=()
for a in "$@"; do
  if [ "$a" = "--fuzz" ]; then extra+=("${LODE_FUZZ_PACKAGES[@]}"); else extra+=("$a"); fi
done

# The 3D view (`lode view`): chromium for its browser test and scripts/render-view.sh, and
# viewer/node_modules (three.js, built into lode; playwright-core for the test) from
# viewer/package-lock.json. Best effort: without them lode builds without its viewer and the
# browser test reports SKIPPED. LODE_SKIP_VIEWER=1 skips this step.
setup_viewer() {
  local root sudo="" want=()
  root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
  if [ "$(id -u)" -ne 0 ] && command -v sudo >/dev/null 2>&1; then sudo="sudo"; fi
  if ! command -v chromium >/dev/null 2>&1; then want+=(chromium); fi
  if ! command -v npm >/dev/null 2>&1; then want+=(nodejs npm); fi
  if [ ${#want[@]} -gt 0 ]; then
    echo "setup: installing for the 3D view: ${want[*]}"
    if ! { $sudo apt-get update -q && DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${want[@]}"; }; then
      echo "setup: WARNING: could not install ${want[*]}: the browser test of lode view will be SKIPPED" >&2
    fi
  fi
  if command -v npm >/dev/null 2>&1; then
    if [ ! -f "$root/viewer/node_modules/.package-lock.json" ] ||
       [ "$root/viewer/package-lock.json" -nt "$root/viewer/node_modules/.package-lock.json" ]; then
      echo "setup: npm ci in viewer/"
      if ! (cd "$root/viewer" && npm ci --no-audit --no-fund); then
        echo "setup: WARNING: npm ci failed in viewer/: lode builds without its 3D viewer" >&2
      fi
    fi
  else
    echo "setup: WARNING: npm not found: lode builds without its 3D viewer, its browser test is SKIPPED" >&2
  fi
  return 0
}
if [ "${LODE_SKIP_VIEWER:-0}" != "1" ]; then setup_viewer; fi

missing=()
for p in "${LODE_PACKAGES[@]}" "${extra[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all $(( ${#LODE_PACKAGES[@]} + ${#extra[@]} )) packages present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "setup: need root or sudo to install: ${missing[*]}" >&2; exit 1
  fi
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
