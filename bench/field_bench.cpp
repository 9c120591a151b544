// Level sets on OpenVDB grids (kernels/field; Museth 2013): the exact distance band of a mesh
// alone (band_distance, at the voxel `lode reconstruct` takes: l_rec / 1.1 with l_rec the mean
// edge), the level-set sampling of a mesh (that band, signs by generalized winding numbers) and the
// iso-surface extraction (volumeToMesh, quads split), on generated orebodies with the voxel at
// the mesh's mean edge length (what `lode reconstruct` does at l_rec = one edge), and the
// narrow-band sampling of an implicit field (the lens's ellipsoid, evaluated only near its zero
// level) with its extraction, at voxels giving about 100k / 1M / 4M output triangles.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>

#include "engine/src/mesh_view.hpp"
#include "kernels/field/band_distance.hpp"
#include "kernels/field/level_set.hpp"
#include "kernels/geometry/measures.hpp"
#include "lode/generate.hpp"
#include "support/bench_support.hpp"

using namespace lode;

namespace {

void surface_counters(benchmark::State& state, const kernels::FieldSurface& s) {
  state.counters["active_voxels"] = static_cast<double>(s.active_voxels);
  state.counters["output_triangles"] = static_cast<double>(s.tri.size() / 3);
  state.counters["sampling_ms"] = 1e3 * s.distance_s;
  state.counters["sign_ms"] = 1e3 * s.sign_s;
  state.counters["extract_ms"] = 1e3 * s.extract_s;
  state.counters["voxels/s"] = benchmark::Counter(static_cast<double>(s.active_voxels), benchmark::Counter::kIsIterationInvariantRate);
}

}  // namespace

// The distance band alone, unsigned and signed by pseudo-normals (Arg 1).
static void BM_BandDistance(benchmark::State& state) {
  const Mesh& m = bench::orebody(static_cast<std::size_t>(state.range(0)));
  const kernels::MeshView mv = view(m);
  const double voxel = kernels::mean_edge_length(mv) / 1.1;
  const kernels::Box3 box = kernels::face_bounding_box(mv);
  const kernels::VertexCorners vc = kernels::build_vertex_corners(m.tri, m.num_vertices());
  const kernels::CornerTable ct = kernels::build_corner_table(m.tri, vc);  // outlives the normals' view of it
  kernels::PseudoNormals normals;
  if (state.range(1) != 0) normals = kernels::build_pseudo_normals(mv, ct, vc);
  kernels::DistanceBand b;
  for (auto _ : state) b = kernels::band_distance(mv, box.centre(), voxel, 2, state.range(1) != 0 ? &normals : nullptr);
  state.counters["leaves"] = static_cast<double>(b.leaf.size());
  state.counters["active_voxels"] = static_cast<double>(b.active_voxels);
  state.counters["leaf_face_pairs"] = static_cast<double>(b.leaf_face_pairs);
  state.counters["evaluations"] = static_cast<double>(b.distance_evaluations);
  state.counters["triangles/s"] = benchmark::Counter(static_cast<double>(m.num_faces()), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_BandDistance)
    ->Apply([](benchmark::internal::Benchmark* b) {
      for (std::size_t n : bench::orebody_sizes())
        for (int64_t sign : {0, 1}) b->Args({static_cast<int64_t>(n), sign});
    })
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(2);

// Mesh -> signed band -> iso-surface; stage times as counters (sampling = the distance band,
// sign = winding numbers and flood fill, extract = volumeToMesh and the quad split).
static void BM_LevelSetSurface(benchmark::State& state) {
  const Mesh& m = bench::orebody(static_cast<std::size_t>(state.range(0)));
  const kernels::MeshView mv = view(m);
  const double voxel = kernels::mean_edge_length(mv);
  const kernels::Box3 box = kernels::face_bounding_box(mv);
  kernels::FieldSurface s;
  bench::PeakMemory peak;
  for (auto _ : state) s = kernels::level_set_surface(mv, box.centre(), voxel);
  surface_counters(state, s);
  state.counters["voxel_m"] = voxel;
  state.counters["peak_bytes_per_triangle"] = peak.bytes() / static_cast<double>(m.num_faces());
  state.counters["triangles/s"] = benchmark::Counter(static_cast<double>(m.num_faces()), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_LevelSetSurface)->Apply(bench::sizes)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);

// Implicit field sampling in a narrow band grown from a seed, then extraction. Arg: the output
// size aimed at (the voxel follows from the lens's area).
static void BM_ImplicitSurface(benchmark::State& state) {
  const GenerateParams g;
  const double voxel = std::sqrt(3.5e6 / static_cast<double>(state.range(0)));
  const std::array<double, 3> origin{g.centre_x, g.centre_y, g.centre_z};
  // Scaled ellipsoid distance, negative inside (local coordinates).
  const kernels::FieldBatch field = [&](std::span<const double> x, std::span<const double> y, std::span<const double> z,
                                        std::span<double> out) {
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double r = std::sqrt((x[i] / g.semi_x) * (x[i] / g.semi_x) + (y[i] / g.semi_y) * (y[i] / g.semi_y) +
                                 (z[i] / g.semi_z) * (z[i] / g.semi_z));
      out[i] = (r - 1.0) * g.semi_z;
    }
  };
  const std::array<double, 3> seed{g.semi_x, 0, 0};
  kernels::FieldSurface s;
  for (auto _ : state) s = kernels::implicit_surface(field, std::span(&seed, 1), origin, voxel);
  surface_counters(state, s);
  state.counters["voxel_m"] = voxel;
  state.counters["output_triangles/s"] =
      benchmark::Counter(static_cast<double>(s.tri.size() / 3), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ImplicitSurface)->Apply(bench::sizes)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);
