// The rows of Li et al. 2021's Table 1 at the paper's size (Figure 9: 92,547 facets, 7 control
// polylines, r_def 20; reconstruction 69.89 s, update 65.96 s on an i5-8250U), on a generated
// lens of the nearest size the generator makes (12 n^2 faces: 92,928) at mine coordinates. Zhong et al. 2022's rows (81,516 triangles: snapping
// 17.22 s, clipping 3.34 s) are bench_snap (BM_SnapTable1, BM_ClipTable1).
//
//   BM_UpdateTable1        `lode update` without a resident model: build the model (corner
//                          table, spatial index), then the update with 7 generated control
//                          polylines 5 m outside the surface (1 section loop, 4 open lines, one
//                          crossing pair), rings 20 (the paper's r_def)
//   BM_ReconstructTable1   `lode reconstruct` at l_rec = the input's mean edge length (the
//                          paper's l_rec of 1 m on its model; the output keeps the facet count)
#include <benchmark/benchmark.h>

#include "engine/src/mesh_view.hpp"
#include "kernels/geometry/measures.hpp"
#include "lode/generate.hpp"
#include "lode/reconstruct.hpp"
#include "lode/update.hpp"
#include "support/bench_support.hpp"

using namespace lode;

namespace {
constexpr std::size_t kTable1Facets = 92547;
}

static void BM_UpdateTable1(benchmark::State& state) {
  const Mesh& m = bench::orebody(kTable1Facets);
  GenerateParams g;
  g.triangles = kTable1Facets;
  GenerateLinesParams l;
  l.sections = 1;
  l.open_lines = 4;
  l.crossing_pairs = 1;
  l.offset = 5.0;
  const Polylines lines = generate_control_lines(g, l);
  UpdateParams p;
  p.rings = 20;
  UpdateReport rep;
  for (auto _ : state) rep = update(m, lines, p).report;
  state.counters["facets"] = static_cast<double>(m.num_faces());
  state.counters["control_polylines"] = static_cast<double>(lines.num_polylines());
  state.counters["control_points"] = static_cast<double>(rep.samples);
  state.counters["roi_vertices"] = static_cast<double>(rep.roi_vertices);
  state.counters["valid"] = rep.output_valid ? 1 : 0;
  state.counters["paper_s"] = 65.96;
  for (const auto& [stage, s] : rep.timings_s) state.counters[stage + "_ms"] = 1e3 * s;
}
BENCHMARK(BM_UpdateTable1)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(5);

static void BM_ReconstructTable1(benchmark::State& state) {
  const Mesh& m = bench::orebody(kTable1Facets);
  ReconstructParams p;
  p.edge = kernels::mean_edge_length(view(m));
  ReconstructReport rep;
  for (auto _ : state) rep = reconstruct(m, p).report;
  state.counters["facets"] = static_cast<double>(m.num_faces());
  state.counters["output_facets"] = static_cast<double>(rep.output_faces);
  state.counters["edge_m"] = p.edge;
  state.counters["hausdorff_m"] = rep.hausdorff;
  state.counters["paper_s"] = 69.89;
  for (const auto& [stage, s] : rep.timings_s) state.counters[stage + "_ms"] = 1e3 * s;
}
BENCHMARK(BM_ReconstructTable1)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
