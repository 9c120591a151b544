#!/usr/bin/env bash
# libFuzzer runs of the harnesses in tests/fuzz/ (one <name>_fuzz.cpp each; fuzz_targets.hpp says
# what each exercises). Not part of the normal build: this script installs clang and its runtime
# (scripts/setup.sh --fuzz), configures build/fuzz with clang 16 (Debian 12; clang 14 cannot compile
# the engine) and -DLODE_BUILD_FUZZERS=ON, every
# target compiled with -fsanitize=fuzzer-no-link,address,undefined (asserts on), and links the
# harness with -fsanitize=fuzzer.
#
#   scripts/fuzz.sh list                      the harness names
#   scripts/fuzz.sh build [NAME...]           build harnesses only (all when no name)
#   scripts/fuzz.sh NAME SECONDS [ARGS...]    build NAME and fuzz it for SECONDS (ARGS go to libFuzzer)
#
# A run uses one worker (-workers=1 -jobs=1; the log is build/fuzz/run/NAME/fuzz-0.log), a
# 10 s per-input timeout, the seeds of tests/fuzz/corpus/NAME and the real samples of
# ../shared/data/real (both read only; the project holds no copies of those) and a working corpus in
# build/fuzz/corpus/NAME (kept between runs). Crashes, timeouts and leaks land in
# build/fuzz/artifacts/NAME/. It prints libFuzzer's final stats and exits non-zero when the run
# found something. Reproduce one input: build/fuzz/NAME_fuzz FILE. LODE_FUZZ_NO_BUILD=1: run the
# harness as last built.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="$ROOT/build/fuzz"

names() {
  local f
  for f in "$ROOT"/tests/fuzz/*_fuzz.cpp; do
    f="${f##*/}"
    echo "${f%_fuzz.cpp}"
  done
}

usage() {
  echo "usage: scripts/fuzz.sh list | build [NAME...] | NAME SECONDS [LIBFUZZER_ARGS...]" >&2
  exit 2
}

# Not grep -q: it exits at the first match, names() then dies of SIGPIPE and pipefail fails the check.
is_name() { names | grep -x -- "$1" >/dev/null; }

build() {
  "$ROOT/scripts/setup.sh" --fuzz >/dev/null
  if [ ! -f "$BUILD/build.ninja" ]; then
    CC=clang-16 CXX=clang++-16 cmake -S "$ROOT" -B "$BUILD" -G Ninja \
      -DLODE_BUILD_FUZZERS=ON -DLODE_BUILD_TESTS=OFF -DLODE_BUILD_BENCH=OFF \
      -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-g -O1" \
      -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer" \
      >/dev/null
  fi
  local targets=()
  local n
  for n in "$@"; do targets+=("${n}_fuzz"); done
  cmake --build "$BUILD" --target "${targets[@]}"
}

[ $# -ge 1 ] || usage
case "$1" in
  list) names; exit 0 ;;
  build)
    shift
    if [ $# -eq 0 ]; then mapfile -t all < <(names); set -- "${all[@]}"; fi
    for n in "$@"; do is_name "$n" || { echo "fuzz: unknown harness '$n' (scripts/fuzz.sh list)" >&2; exit 2; }; done
    build "$@"
    exit 0 ;;
esac

[ $# -ge 2 ] || usage
NAME="$1"
SECONDS_TO_RUN="$2"
shift 2
is_name "$NAME" || { echo "fuzz: unknown harness '$NAME' (scripts/fuzz.sh list)" >&2; exit 2; }
[[ "$SECONDS_TO_RUN" =~ ^[0-9]+$ ]] || usage

# LODE_FUZZ_NO_BUILD=1 runs the harness as last built (a tree that others are editing may not
# build at every moment).
if [ "${LODE_FUZZ_NO_BUILD:-0}" != 1 ] || [ ! -x "$BUILD/${NAME}_fuzz" ]; then build "$NAME"; fi

# Input size and allocation limits per kind of harness. The readers get -malloc_limit_mb=1: no
# header count in a 16 KB file (32 KB for a DTM with its string file, so the real sample fits)
# may make a reader allocate a megabyte at once.
case "$NAME" in
  preprocess) LIMITS=(-max_len=2048) ;;
  check) LIMITS=(-max_len=2048) ;;
  update) LIMITS=(-max_len=512) ;;
  dtm) LIMITS=(-max_len=32768 -malloc_limit_mb=1) ;;
  # Compressed formats: a 16 KB OMF may legitimately inflate to megabytes (the readers bound it at
  # 256 values per stored byte), so their limit is what that bound allows, not 1 MB.
  omf|omf1|parquet) LIMITS=(-max_len=16384 -malloc_limit_mb=64) ;;
  *) LIMITS=(-max_len=16384 -malloc_limit_mb=1) ;;
esac

SEEDS="$ROOT/tests/fuzz/corpus/$NAME"
REAL="$(cd "$ROOT/.." && pwd)/shared/data/real"
WORK="$BUILD/corpus/$NAME"
RUN="$BUILD/run/$NAME"
ART="$BUILD/artifacts/$NAME"
mkdir -p "$WORK" "$RUN" "$ART"
[ -d "$SEEDS" ] || { echo "fuzz: no seed corpus $SEEDS" >&2; exit 2; }
[ -d "$REAL" ] || { echo "fuzz: no real samples at $REAL (../shared beside the project)" >&2; exit 2; }
rm -f "$RUN/fuzz-0.log"

# Symbolized stacks in sanitizer reports; UBSan reports stop the run with a stack.
if [ -z "${ASAN_SYMBOLIZER_PATH:-}" ]; then
  ASAN_SYMBOLIZER_PATH="$(command -v llvm-symbolizer-16 || command -v llvm-symbolizer || true)"
  export ASAN_SYMBOLIZER_PATH
fi
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"

echo "fuzz: $NAME for ${SECONDS_TO_RUN}s (log $RUN/fuzz-0.log, artifacts $ART/)"
set +e
(cd "$RUN" && "$BUILD/${NAME}_fuzz" -workers=1 -jobs=1 -max_total_time="$SECONDS_TO_RUN" -timeout=10 \
  -print_final_stats=1 -artifact_prefix="$ART/" "${LIMITS[@]}" "$@" "$WORK" "$SEEDS" "$REAL")
rc=$?
set -e

LOG="$RUN/fuzz-0.log"
if [ -f "$LOG" ]; then
  echo "---- last status line and final stats ($LOG)"
  grep -E '^#[0-9]+' "$LOG" | tail -n 1 || true
  grep -E '^stat::' "$LOG" || true
  if grep -qE 'ERROR: |==[0-9]+==|runtime error|Test unit written|deadly signal|timeout' "$LOG"; then
    echo "---- findings"
    grep -E 'ERROR: |SUMMARY: |runtime error|Test unit written|deadly signal|ALARM|what\(\)' "$LOG" | head -n 20 || true
  fi
fi
echo "fuzz: $NAME exit $rc ($([ $rc -eq 0 ] && echo 'no crash' || echo 'FOUND SOMETHING: see above'))"
exit $rc
