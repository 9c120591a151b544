// Constrained simplification (Li et al. 2021 section 2.5; quadric-error edge collapse after
// Garland & Heckbert 1997) on generated orebodies at mine coordinates: the acceptance case
// (1M -> 100k triangles with the vertices within 3 m of the generated control lines locked), the
// same at 100k -> 10k, and the kernel alone without self-intersection tests (the work
// meshoptimizer's simplifier does: 0.70 s for 1M -> 100k on this machine).
#include <benchmark/benchmark.h>

#include "engine/src/mesh_view.hpp"
#include "kernels/simplify/qem.hpp"
#include "lode/generate.hpp"
#include "lode/simplify.hpp"
#include "support/bench_support.hpp"

using namespace lode;

namespace {

void report(benchmark::State& state, const SimplifyReport& r) {
  state.counters["faces_in"] = static_cast<double>(r.input_faces);
  state.counters["faces_out"] = static_cast<double>(r.output_faces);
  state.counters["locked"] = static_cast<double>(r.locked_vertices);
  state.counters["rounds"] = static_cast<double>(r.rounds);
  state.counters["refused"] = static_cast<double>(r.refused_link + r.refused_flip + r.refused_quality +
                                                  r.refused_self_intersection);
  state.counters["max_error_m"] = r.max_error;
  state.counters["proved"] = static_cast<double>(r.self_intersection_proofs);
  for (const auto& [name, secs] : r.timings_s) state.counters["s_" + name] = secs;
  state.counters["faces_per_s"] =
      benchmark::Counter(static_cast<double>(r.input_faces), benchmark::Counter::kIsIterationInvariantRate);
}

}  // namespace

// The whole pipeline: validation, topology, lock mask (lines, features, borders), collapses.
static void BM_Simplify(benchmark::State& state) {
  const auto tris = static_cast<std::size_t>(state.range(0));
  const Mesh& m = bench::orebody(tris);
  SimplifyParams p;
  p.target_faces = tris / 10;
  p.lock_lines = bench::acceptance_lines(tris, 0.0);
  p.lock_distance = 3.0;
  SimplifyReport rep;
  for (auto _ : state) {
    SimplifyResult r = simplify(m, p);
    benchmark::DoNotOptimize(r.mesh.tri.data());
    rep = r.report;
  }
  report(state, rep);
}
BENCHMARK(BM_Simplify)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

// The kernel alone, no locks, with and without the exact self-intersection tests.
static void BM_SimplifyKernel(benchmark::State& state) {
  const auto tris = static_cast<std::size_t>(state.range(0));
  const Mesh& m = bench::orebody(tris);
  kernels::QemParams p;
  p.target_faces = tris / 10;
  p.check_self_intersections = state.range(1) != 0;
  kernels::QemStats st;
  for (auto _ : state) {
    kernels::QemResult r = kernels::simplify_qem(view(m), {}, p);
    benchmark::DoNotOptimize(r.tri.data());
    st = r.stats;
  }
  state.counters["faces_out"] = static_cast<double>(st.output_faces);
  state.counters["rounds"] = static_cast<double>(st.rounds);
  state.counters["s_setup"] = st.seconds_setup;
  state.counters["s_grid"] = st.seconds_grid;
  state.counters["s_select"] = st.seconds_select;
  state.counters["s_check"] = st.seconds_check;
  state.counters["s_apply"] = st.seconds_apply;
  state.counters["s_si"] = st.seconds_self_intersection;
  state.counters["s_output"] = st.seconds_output;
  state.counters["faces_per_s"] =
      benchmark::Counter(static_cast<double>(st.input_faces), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_SimplifyKernel)
    ->Args({100000, 1})
    ->Args({100000, 0})
    ->Args({1000000, 1})
    ->Args({1000000, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(2.0);
