// Topology kernels on generated orebodies: corner table build, components, k-ring.
#include <benchmark/benchmark.h>

#include "support/bench_support.hpp"
#include "kernels/topology/components.hpp"
#include "kernels/topology/corner_table.hpp"
#include "kernels/topology/neighbourhood.hpp"
#include "kernels/topology/orientation.hpp"
#include "engine/src/mesh_view.hpp"

using namespace lode;
using namespace lode::kernels;

static void BM_CornerTable(benchmark::State& state) {
  const Mesh& m = bench::orebody(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) {
    CornerTable ct = build_corner_table(m.tri, m.num_vertices());
    benchmark::DoNotOptimize(ct.opp.data());
  }
  state.counters["triangles/s"] = benchmark::Counter(static_cast<double>(m.num_faces()), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_CornerTable)->Apply(bench::sizes)->Unit(benchmark::kMillisecond)->UseRealTime();

static void BM_Components(benchmark::State& state) {
  const Mesh& m = bench::orebody(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(connected_components(m.tri, m.num_vertices()).count);
}
BENCHMARK(BM_Components)->Apply(bench::sizes)->Unit(benchmark::kMillisecond)->UseRealTime();

// Consistent orientation, outward per closed component, and the enclosed volume (`lode check`,
// and `lode reconstruct` on its input and its output).
static void BM_Orientation(benchmark::State& state) {
  const Mesh& m = bench::orebody(static_cast<std::size_t>(state.range(0)));
  const VertexCorners vc = build_vertex_corners(m.tri, m.num_vertices());
  const CornerTable ct = build_corner_table(m.tri, vc);
  double volume = 0;
  for (auto _ : state) volume = orient_consistently(view(m), ct, vc).volume;
  state.counters["volume"] = volume;
  state.counters["triangles/s"] = benchmark::Counter(static_cast<double>(m.num_faces()), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Orientation)->Apply(bench::sizes)->Unit(benchmark::kMillisecond)->UseRealTime();

static void BM_KRing(benchmark::State& state) {
  const Mesh& m = bench::orebody(1000000);
  const CornerTable ct = build_corner_table(m.tri, m.num_vertices());
  std::vector<uint32_t> seeds;
  for (uint32_t v = 0; v < 2000; ++v) seeds.push_back(v * 7);
  std::size_t reached = 0;
  for (auto _ : state) reached = k_ring(ct, m.tri, seeds, static_cast<uint32_t>(state.range(0))).vertices.size();
  state.counters["roi_vertices"] = static_cast<double>(reached);
}
BENCHMARK(BM_KRing)->Arg(5)->Arg(20)->Unit(benchmark::kMillisecond)->UseRealTime();
