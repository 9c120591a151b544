// The pipelines end to end against model size (generated lenses of 100k and 1M triangles, 4M in
// the full run): `lode check`, `lode reconstruct` at l_rec = the mean edge length, `lode snap`
// (constraint lines and points inside d_max), `lode clip` (snap of a boundary that lies on the
// mesh, a plane section, then clipping; and the clip stage alone), and the resident update
// against ROI size at a fixed 1M model. Each reports its stage times (ms), triangles/s and the
// peak memory above what the process held before, in bytes per input triangle. The update at
// each size is bench_update (BM_ModelUpdate, BM_FixedRoiUpdate).
#include <benchmark/benchmark.h>

#include <optional>
#include <random>

#include "engine/src/mesh_view.hpp"
#include "kernels/geometry/measures.hpp"
#include "lode/check.hpp"
#include "lode/generate.hpp"
#include "lode/reconstruct.hpp"
#include "lode/snap.hpp"
#include "lode/update.hpp"
#include "support/bench_support.hpp"

using namespace lode;

namespace {

void stage_counters(benchmark::State& state, const Timings& t) {
  for (const auto& [stage, s] : t) state.counters[stage + "_ms"] = 1e3 * s;
}
void size_counters(benchmark::State& state, const Mesh& m, double peak) {
  state.counters["triangles"] = static_cast<double>(m.num_faces());
  state.counters["triangles/s"] = benchmark::Counter(static_cast<double>(m.num_faces()), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["peak_bytes_per_triangle"] = peak / static_cast<double>(m.num_faces());
}

// A plane x = centre + 100.0123 crosses the lens in one loop (decimals: it misses every vertex).
Polylines section_of(const Mesh& m) { return bench::plane_section(m, 1, 0, 0, GenerateParams{}.centre_x + 100.0123); }

}  // namespace

static void BM_Check(benchmark::State& state) {
  const Mesh& m = bench::orebody(static_cast<std::size_t>(state.range(0)));
  CheckReport rep;
  bench::PeakMemory peak;
  for (auto _ : state) rep = check(m);
  state.counters["valid"] = rep.valid ? 1 : 0;
  stage_counters(state, rep.timings_s);
  size_counters(state, m, peak.bytes());
}
BENCHMARK(BM_Check)->Apply(bench::sizes)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

static void BM_Reconstruct(benchmark::State& state) {
  const Mesh& m = bench::orebody(static_cast<std::size_t>(state.range(0)));
  ReconstructParams p;
  p.edge = kernels::mean_edge_length(view(m));
  ReconstructReport rep;
  bench::PeakMemory peak;
  for (auto _ : state) rep = reconstruct(m, p).report;
  state.counters["output_triangles"] = static_cast<double>(rep.output_faces);
  state.counters["hausdorff_m"] = rep.hausdorff;
  state.counters["hausdorff_l_rec"] = rep.hausdorff / p.edge;
  state.counters["share_min_angle_20"] = rep.share_min_angle_20;
  state.counters["faces_under_5"] = static_cast<double>(rep.faces_under_5);
  state.counters["edge_m"] = p.edge;
  stage_counters(state, rep.timings_s);
  size_counters(state, m, peak.bytes());
}
BENCHMARK(BM_Reconstruct)->Apply(bench::sizes)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

// The same without the sampled distances (ReconstructParams::report_distances = false, `lode
// reconstruct --no-distances`): validity and quality still reported.
static void BM_ReconstructNoDistances(benchmark::State& state) {
  const Mesh& m = bench::orebody(static_cast<std::size_t>(state.range(0)));
  ReconstructParams p;
  p.edge = kernels::mean_edge_length(view(m));
  p.report_distances = false;
  ReconstructReport rep;
  bench::PeakMemory peak;
  for (auto _ : state) rep = reconstruct(m, p).report;
  state.counters["output_triangles"] = static_cast<double>(rep.output_faces);
  state.counters["share_min_angle_20"] = rep.share_min_angle_20;
  state.counters["valid"] = rep.valid ? 1 : 0;
  stage_counters(state, rep.timings_s);
  size_counters(state, m, peak.bytes());
}
BENCHMARK(BM_ReconstructNoDistances)->Apply(bench::sizes)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

// The lens with one face taken out: open, so the sign takes generalized winding numbers (issue
// 24's second speed line, 5 s at 1M).
static void BM_ReconstructWinding(benchmark::State& state) {
  Mesh m = bench::orebody(static_cast<std::size_t>(state.range(0)));
  m.tri.resize(m.tri.size() - 3);
  ReconstructParams p;
  p.edge = kernels::mean_edge_length(view(m));
  ReconstructReport rep;
  bench::PeakMemory peak;
  for (auto _ : state) rep = reconstruct(m, p).report;
  state.counters["output_triangles"] = static_cast<double>(rep.output_faces);
  state.counters["winding_evaluations"] = static_cast<double>(rep.winding_evaluations);
  state.counters["hausdorff_l_rec"] = rep.hausdorff / p.edge;
  state.counters["share_min_angle_20"] = rep.share_min_angle_20;
  state.counters["valid"] = rep.valid ? 1 : 0;
  stage_counters(state, rep.timings_s);
  size_counters(state, m, peak.bytes());
}
BENCHMARK(BM_ReconstructWinding)->Apply(bench::sizes)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

// Constraint lines (4 sections, 4 open lines, one crossing pair) and 2,000 points, all within a
// fifth of an edge of the surface (inside d_max, half an edge).
static void BM_Snap(benchmark::State& state) {
  const auto tris = static_cast<std::size_t>(state.range(0));
  const Mesh& m = bench::orebody(tris);
  const double edge = kernels::mean_edge_length(view(m));
  GenerateParams g;
  g.triangles = tris;
  GenerateLinesParams l;
  l.offset = 0.2 * edge;
  SnapInput in;
  in.lines = generate_control_lines(g, l);
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<std::size_t> pick(0, m.num_vertices() - 1);
  std::uniform_real_distribution<double> off(-0.1 * edge, 0.1 * edge);
  for (int i = 0; i < 2000; ++i) {
    const std::size_t v = pick(rng);
    in.points.x.push_back(m.x[v] + off(rng));
    in.points.y.push_back(m.y[v] + off(rng));
    in.points.z.push_back(m.z[v] + off(rng));
  }
  SnapReport rep;
  bench::PeakMemory peak;
  for (auto _ : state) rep = snap(m, in).report;
  state.counters["lines_snapped"] = static_cast<double>(rep.lines_snapped);
  state.counters["points_snapped"] = static_cast<double>(rep.points_snapped);
  state.counters["constraint_points/s"] =
      benchmark::Counter(static_cast<double>(in.lines.num_points() + in.points.x.size()), benchmark::Counter::kIsIterationInvariantRate);
  stage_counters(state, rep.timings_s);
  size_counters(state, m, peak.bytes());
}
BENCHMARK(BM_Snap)->Apply(bench::sizes)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

// `lode clip`: the boundary (a plane section lying on the mesh) snapped in, then one side kept.
static void BM_Clip(benchmark::State& state) {
  const Mesh& m = bench::orebody(static_cast<std::size_t>(state.range(0)));
  SnapInput in;
  in.boundaries = section_of(m);
  SnapReport rep;
  bench::PeakMemory peak;
  for (auto _ : state) rep = snap(m, in).report;
  state.counters["boundary_points"] = static_cast<double>(in.boundaries.num_points());
  state.counters["faces_clipped"] = static_cast<double>(rep.faces_clipped);
  stage_counters(state, rep.timings_s);
  size_counters(state, m, peak.bytes());
}
BENCHMARK(BM_Clip)->Apply(bench::sizes)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

// The clipping stage alone on the mesh with the boundary already snapped in.
static void BM_ClipOnly(benchmark::State& state) {
  const Mesh& m = bench::orebody(static_cast<std::size_t>(state.range(0)));
  const Polylines boundary = section_of(m);
  SnapInput in;
  in.boundaries = boundary;
  SnapParams sp;
  sp.clip = false;
  const Mesh snapped = snap(m, in, sp).mesh;
  ClipReport rep;
  bench::PeakMemory peak;
  for (auto _ : state) benchmark::DoNotOptimize(clip(snapped, boundary, {}, rep).tri.data());
  state.counters["faces_removed"] = static_cast<double>(rep.faces_removed);
  size_counters(state, snapped, peak.bytes());
}
BENCHMARK(BM_ClipOnly)->Apply(bench::sizes)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(5);

// Resident update of the 1M model against ROI size: one line of Arg control points one edge
// apart, 3 m above the top (ROI about 17 vertices per control point).
static void BM_UpdateRoiSweep(benchmark::State& state) {
  const Mesh& m = bench::orebody(1000000);
  const Polylines line = bench::fixed_roi_line(m, static_cast<std::size_t>(state.range(0)), 3.0);
  const UpdateReport rep = bench::time_resident_updates(state, m, line);
  stage_counters(state, rep.timings_s);
}
BENCHMARK(BM_UpdateRoiSweep)
    ->Arg(15)->Arg(30)->Arg(60)->Arg(120)->Arg(240)->Arg(480)
    ->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
