// Spatial kernel throughput on generated orebodies: closest-point and ray batches (queries/s),
// scene build, and the exact self-intersection check (triangles/s). Sizes: 100k and 1M faces.
#include <benchmark/benchmark.h>

#include <algorithm>

#include "support/bench_support.hpp"
#include "engine/src/mesh_view.hpp"
#include "kernels/geometry/measures.hpp"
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

// Queries on the surface's samples (vertices and face centroids, 1.5 per face, moved a hundredth
// of an edge off it) searched within a tenth of an edge: the reconstruct report's Hausdorff
// passes and the remesh's projections.
static void BM_ClosestPointsNearSurface(benchmark::State& state) {
  const Mesh& m = bench::orebody(static_cast<std::size_t>(state.range(0)));
  const Scene scene(view(m));
  const double edge = kernels::mean_edge_length(view(m));
  std::vector<double> x(m.x.begin(), m.x.end()), y(m.y.begin(), m.y.end()), z(m.z.begin(), m.z.end());
  for (std::size_t f = 0; f < m.num_faces(); ++f) {
    const uint32_t a = m.tri[3 * f], b = m.tri[3 * f + 1], c = m.tri[3 * f + 2];
    x.push_back((m.x[a] + m.x[b] + m.x[c]) / 3), y.push_back((m.y[a] + m.y[b] + m.y[c]) / 3);
    z.push_back((m.z[a] + m.z[b] + m.z[c]) / 3 + 0.01 * edge);
  }
  std::vector<SurfacePoint> out(x.size());
  for (auto _ : state) {
    closest_points_reach_first(scene, view(m), x, y, z, out, 0.1 * edge);
    benchmark::ClobberMemory();
  }
  state.counters["queries/s"] = benchmark::Counter(static_cast<double>(x.size()), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ClosestPointsNearSurface)->Apply(bench::sizes)->Unit(benchmark::kMillisecond)->UseRealTime();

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
