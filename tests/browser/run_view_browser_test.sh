#!/usr/bin/env bash
# ctest entry of the browser test (tests/browser/view_browser_test.js): runs it when node,
# /usr/bin/chromium and viewer/node_modules (npm ci) are there and lode was built with its
# viewer; otherwise says SKIPPED loudly and exits 77, which ctest reports as skipped (never as
# passed). scripts/setup.sh installs chromium and runs npm ci when it can.
# Usage: run_view_browser_test.sh LODE_BINARY WORK_DIR
set -uo pipefail
lode="$1"
work="$2"
here="$(cd "$(dirname "$0")" && pwd)"
viewer="$here/../../viewer"
skip() {
  echo "================================================================"
  echo "SKIPPED: browser test of lode view: $1"
  echo "================================================================"
  exit 77
}
command -v node >/dev/null 2>&1 || skip "node is not installed (apt-get install nodejs npm)"
[ -x /usr/bin/chromium ] || skip "/usr/bin/chromium is not installed (apt-get install chromium)"
[ -f "$viewer/node_modules/playwright-core/package.json" ] || skip "viewer/node_modules is missing (cd viewer && npm ci)"
if ! "$lode" view --help >/dev/null 2>&1; then
  echo "FAILED: $lode view --help"; exit 1
fi
rm -rf "$work"
mkdir -p "$work"
# A build without three.js says so; that is a skip, not a pass.
probe="$work/probe.obj"
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n' > "$probe"
if ! msg="$("$lode" view --mesh "$probe" --out "$work/probe.html" --quiet 2>&1)"; then
  case "$msg" in
    *"no 3D viewer"*) skip "this lode was built without its viewer (viewer/node_modules missing at configure time)" ;;
    *) echo "FAILED: lode view on a one-triangle mesh: $msg"; exit 1 ;;
  esac
fi
exec node "$here/view_browser_test.js" "$lode" "$work"
