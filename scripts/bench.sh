#!/usr/bin/env bash
# Runs the benchmark suite (bench/, issue 9) and leaves its results under build/bench/:
#   <name>-t<T>.json / .txt   Google Benchmark JSON and console output of bench_<name> at T threads
#   cgal_compare.json / .txt  Lode against CGAL 5.5 in one process (when libcgal-dev can be had)
#   perf_guard.txt            the CI guard's ratios (the same binary ctest runs)
#   plots/*.png               time against model size per pipeline and per stage, threads 1 and
#                             2, and time against ROI size at the fixed 1M model (bench_plots.py)
#
# Usage: scripts/bench.sh [--quick] [--full] [--no-cgal] [--filter REGEX] [--only NAME[,NAME..]]
#   default   model sizes 100k and 1M triangles (bounded: a shared 2-core machine runs it in
#             tens of minutes); the scaling benches (pipeline, update, deform, model) at 1 and 2
#             threads (and every core when there are more), the kernel benches at every core
#   --quick   100k only where a benchmark takes the size as argument (LODE_BENCH_MAX_TRIANGLES),
#             the CGAL comparison at 100k: a few minutes, for trying the script
#   --full    adds the 4M-triangle models (LODE_BENCH_FULL=1) and runs CGAL at 1M
#   --no-cgal skips the CGAL comparison (and its package install)
#   --filter  passed to every binary as --benchmark_filter
#   --only    runs only these bench binaries (names without bench_, e.g. --only pipeline,update)
# LODE_BENCH_BUILD=DIR uses an existing build directory instead of building the release preset.
# Run it after scripts/test.sh on a fresh clone: the release build is then already there.
set -euo pipefail
cd "$(dirname "$0")/.."

quick=0 full=0 cgal=1 filter="" only=""
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) quick=1 ;;
    --full) full=1 ;;
    --no-cgal) cgal=0 ;;
    --filter) filter="$2"; shift ;;
    --only) only="$2"; shift ;;
    -h|--help) sed -n '2,22p' "$0"; exit 0 ;;
    *) echo "bench.sh: unknown option $1" >&2; exit 2 ;;
  esac
  shift
done

# Debian's python3 and matplotlib for the plots (a python3 earlier on PATH may lack it);
# libcgal-dev for the comparison (header-only: nothing links against it otherwise).
packages=(python3-matplotlib)
[ "$cgal" = 1 ] && packages+=(libcgal-dev)
scripts/setup.sh "${packages[@]}" || { echo "bench.sh: could not install ${packages[*]}; going on without" >&2; }

if [ -n "${LODE_BENCH_BUILD:-}" ]; then
  build="$LODE_BENCH_BUILD"
else
  build=build/release
  scripts/build.sh release
fi
[ -x "$build/bench/perf_guard" ] || { echo "bench.sh: no benchmarks in $build (configure with LODE_BUILD_BENCH=ON)" >&2; exit 1; }

out=build/bench
mkdir -p "$out/plots"
export LODE_BENCH_FULL="$full"
[ "$quick" = 1 ] && export LODE_BENCH_MAX_TRIANGLES=100000

cores="$(nproc)"
scaling_threads="1 2"
[ "$cores" -gt 2 ] && scaling_threads="1 2 $cores"
scaling=" pipeline update deform model "

{
  echo "machine: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//'), $cores cores, $(awk '/MemTotal/ {printf "%.0f GiB", $2/1048576}' /proc/meminfo)"
  echo "date: $(date -u +%Y-%m-%dT%H:%M:%SZ)  commit: $(git rev-parse --short HEAD 2>/dev/null || echo none)"
  echo "load at start: $(cut -d' ' -f1-3 /proc/loadavg)"
  echo "options: quick=$quick full=$full cgal=$cgal filter=${filter:-none} only=${only:-all}"
} | tee "$out/machine.txt"

run_one() {  # name threads
  local name="$1" t="$2" args=()
  args+=(--benchmark_out="$out/$name-t$t.json" --benchmark_out_format=json)
  [ -n "$filter" ] && args+=(--benchmark_filter="$filter")
  echo "== bench_$name, $t thread(s), load $(cut -d' ' -f1 /proc/loadavg) =="
  LODE_BENCH_THREADS="$t" "$build/bench/bench_$name" "${args[@]}" 2>&1 | tee "$out/$name-t$t.txt"
}

status=0
for exe in "$build"/bench/bench_*; do
  [ -x "$exe" ] || continue
  name="$(basename "$exe")"; name="${name#bench_}"
  [ "$name" = cgal_compare ] && continue
  if [ -n "$only" ] && [[ ",$only," != *",$name,"* ]]; then continue; fi
  if [[ "$scaling" == *" $name "* ]]; then
    for t in $scaling_threads; do run_one "$name" "$t" || status=1; done
  else
    run_one "$name" "$cores" || status=1
  fi
done

if [ -z "$only" ] || [[ ",$only," == *",perf_guard,"* ]]; then
  echo "== perf_guard =="
  "$build/bench/perf_guard" 2>&1 | tee "$out/perf_guard.txt" || status=1
fi

if [ "$cgal" = 1 ] && { [ -z "$only" ] || [[ ",$only," == *",cgal_compare,"* ]]; }; then
  # The target exists only when CMake found CGAL: reconfigure once in case it was just installed.
  if ! cmake --build "$build" --target help | grep -q bench_cgal_compare; then cmake "$build" >/dev/null; fi
  if cmake --build "$build" --target help | grep -q bench_cgal_compare; then
    echo "== bench_cgal_compare (compiles CGAL's headers: a few minutes the first time) =="
    cmake --build "$build" --target bench_cgal_compare
    tris=1000000 queries=200000
    [ "$quick" = 1 ] && tris=100000 queries=100000
    "$build/bench/bench_cgal_compare" --triangles "$tris" --queries "$queries" --json "$out/cgal_compare.json" 2>&1 |
      tee "$out/cgal_compare.txt" || status=1
  else
    echo "bench.sh: CGAL not found: no comparison (install libcgal-dev)" >&2
  fi
fi

py=python3
[ -x /usr/bin/python3 ] && py=/usr/bin/python3
"$py" scripts/bench_plots.py "$out" || status=1
echo "bench.sh: results in $out (JSON), plots in $out/plots"
exit "$status"
