// Spatial kernel throughput on generated orebodies: closest-point and ray batches (queries/s),
// scene build, and the exact self-intersection check (triangles/s). Sizes: 100k and 1M faces.
#include <benchmark/benchmark.h>

#include <algorithm>

#include "support/bench_support.hpp"
#include "engine/src/mesh_view.hpp"
#include "kernels/spatial/scene.hpp"
#include "kernels/spatial/self_intersection.hpp"

using namespace lode;
using namespace lode::kernels;

static void scene_build(benchmark::State& state, SceneBuild build) {
  const Mesh& m = bench::orebody(static_cast<std::size_t>(state.range(0)));
  double peak = 0;
  for (auto _ : state) {
    bench::PeakMemory mem;
    Scene s(view(m), build);
    benchmark::DoNotOptimize(s.num_faces());
    peak = std::max(peak, mem.bytes());
  }
  state.counters["index_bytes_per_triangle"] = peak / static_cast<double>(m.num_faces());
  state.counters["triangles/s"] = benchmark::Counter(static_cast<double>(m.num_faces()), benchmark::Counter::kIsIterationInvariantRate);
}
static void BM_SceneBuild(benchmark::State& state) { scene_build(state, SceneBuild::balanced); }
BENCHMARK(BM_SceneBuild)->Apply(bench::sizes)->Unit(benchmark::kMillisecond)->UseRealTime();
// The resident model's build (SceneBuild::compact: leaves of 16 faces as user geometry).
static void BM_SceneBuildCompact(benchmark::State& state) { scene_build(state, SceneBuild::compact); }
BENCHMARK(BM_SceneBuildCompact)->Apply(bench::sizes)->Unit(benchmark::kMillisecond)->UseRealTime();

static void closest_points(benchmark::State& state, SceneBuild build) {
  const Mesh& m = bench::orebody(static_cast<std::size_t>(state.range(0)));
  const Scene scene(view(m), build);
  const bench::Points q = bench::points_near(m, 200000, 5.0);
  std::vector<SurfacePoint> out(q.x.size());
  for (auto _ : state) {
    scene.closest_points(view(m), q.x, q.y, q.z, out);
    benchmark::ClobberMemory();
  }
  state.counters["queries/s"] = benchmark::Counter(static_cast<double>(q.x.size()), benchmark::Counter::kIsIterationInvariantRate);
}
static void BM_ClosestPoints(benchmark::State& state) { closest_points(state, SceneBuild::balanced); }
BENCHMARK(BM_ClosestPoints)->Apply(bench::sizes)->Unit(benchmark::kMillisecond)->UseRealTime();
static void BM_ClosestPointsCompact(benchmark::State& state) { closest_points(state, SceneBuild::compact); }
BENCHMARK(BM_ClosestPointsCompact)->Apply(bench::sizes)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same queries with a search radius (QueryOptions::max_distance = 10 m, twice the farthest
// query), as the snap pipeline searches within d_max.
static void BM_ClosestPointsBounded(benchmark::State& state) {
  const Mesh& m = bench::orebody(static_cast<std::size_t>(state.range(0)));
  const Scene scene(view(m));
  const bench::Points q = bench::points_near(m, 200000, 5.0);
  std::vector<SurfacePoint> out(q.x.size());
  QueryOptions o;
  o.max_distance = 10.0;
  for (auto _ : state) {
    scene.closest_points(view(m), q.x, q.y, q.z, out, o);
    benchmark::ClobberMemory();
  }
  state.counters["queries/s"] = benchmark::Counter(static_cast<double>(q.x.size()), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ClosestPointsBounded)->Apply(bench::sizes)->Unit(benchmark::kMillisecond)->UseRealTime();

static void ray_hits(benchmark::State& state, SceneBuild build) {
  const Mesh& m = bench::orebody(static_cast<std::size_t>(state.range(0)));
  const Scene scene(view(m), build);
  const bench::Points q = bench::points_near(m, 200000, 5.0);
  std::vector<SurfacePoint> out(q.x.size());
  for (auto _ : state) {
    scene.ray_hits(view(m), q.x, q.y, q.z, {0.1, 0.2, 1.0}, RaySense::both, out);
    benchmark::ClobberMemory();
  }
  state.counters["queries/s"] = benchmark::Counter(static_cast<double>(q.x.size()), benchmark::Counter::kIsIterationInvariantRate);
}
static void BM_RayHits(benchmark::State& state) { ray_hits(state, SceneBuild::balanced); }
BENCHMARK(BM_RayHits)->Apply(bench::sizes)->Unit(benchmark::kMillisecond)->UseRealTime();
static void BM_RayHitsCompact(benchmark::State& state) { ray_hits(state, SceneBuild::compact); }
BENCHMARK(BM_RayHitsCompact)->Apply(bench::sizes)->Unit(benchmark::kMillisecond)->UseRealTime();

static void BM_SelfIntersections(benchmark::State& state) {
  const Mesh& m = bench::orebody(static_cast<std::size_t>(state.range(0)));
  std::size_t found = 0;
  for (auto _ : state) found = self_intersections(view(m)).size();
  state.counters["pairs"] = static_cast<double>(found);
  state.counters["triangles/s"] = benchmark::Counter(static_cast<double>(m.num_faces()), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_SelfIntersections)->Apply(bench::sizes)->Unit(benchmark::kMillisecond)->UseRealTime();
