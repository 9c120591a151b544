#!/usr/bin/env bash
# Builds the `tsan` preset (ThreadSanitizer, RelWithDebInfo, no benchmarks) and runs the tests
# that exercise concurrency under it: two lode::Model instances updated from two std::threads
# (concurrency_test), `lode batch` with jobs running at once on one TBB arena (batch_test, whose
# `lode` child processes are instrumented too), and two C API handles updated from two pthreads
# (c_api_test). Exits non-zero on any failure or race report.
#
# TBB and Embree come from Debian and are not instrumented: TSan cannot see the synchronisation
# of their joins. So the tsan build holds TBB to one thread (tests/tsan/serial_tbb.cpp, linked into
# lode and the tests only there) and checks what the tests are about: separate models and handles
# used from separate threads at once. tests/tsan.supp names what remains inside Embree;
# nothing in Lode's own code is suppressed. Not part of scripts/test.sh (CI time).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
jobs="${LODE_BUILD_JOBS:-$(nproc)}"
cmake --preset tsan >/dev/null
cmake --build --preset tsan -j "$jobs" --target lode concurrency_test batch_test c_api_test

export TSAN_OPTIONS="suppressions=$PWD/tests/tsan.supp halt_on_error=1 second_deadlock_stack=1 report_signal_unsafe=0 ${TSAN_OPTIONS:-}"
# Exercise the test binaries directly (ctest would run them the same way, one process per file).
status=0
for t in concurrency_test batch_test c_api_test; do
  echo "== tsan: $t =="
  if ! build/tsan/tests/$t; then
    echo "tsan: $t FAILED" >&2
    status=1
  fi
done
[ $status -eq 0 ] && echo "tsan: all passed, no unsuppressed race reports"
exit $status
