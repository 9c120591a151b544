// The update pipeline end to end and its deformation stage, on generated orebodies at mine
// coordinates: the acceptance case of the update issue (1M triangles, 10 control polylines,
// about 2,000 control points, ROI of about 50,000 vertices), the whole command from binary PLY to
// binary PLY, the solve stage alone per energy and backend, and cost against model size at a
// fixed ROI.
#include <benchmark/benchmark.h>

#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "engine/src/mesh_view.hpp"
#include "kernels/deform/laplacian_deform.hpp"
#include "kernels/spatial/scene.hpp"
#include "kernels/topology/corner_table.hpp"
#include "kernels/topology/neighbourhood.hpp"
#include "lode/generate.hpp"
#include "lode/io.hpp"
#include "lode/update.hpp"
#include "support/bench_support.hpp"

using namespace lode;

namespace {

constexpr uint32_t kAcceptanceRings = 7;

// The 1M acceptance model and its lines as files (binary PLY, CSV) in a temporary folder.
std::filesystem::path write_acceptance_inputs(const char* folder) {
  const auto dir = std::filesystem::temp_directory_path() / folder;
  std::filesystem::create_directories(dir);
  io::write_mesh(bench::orebody(1000000), dir / "in.ply");
  io::write_polylines(bench::acceptance_lines(1000000, 5.0), dir / "lines.csv");
  return dir;
}

// The input's own buffers, the unit of issue 7's memory line: positions and faces.
double input_buffer_bytes(const Mesh& m) {
  return static_cast<double>(m.x.size() * 3 * sizeof(double) + m.tri.size() * sizeof(uint32_t));
}

}  // namespace

// Resident model: mesh, corner table and spatial index built once (outside the timing).
static void BM_ModelUpdate(benchmark::State& state) {
  const auto tris = static_cast<std::size_t>(state.range(0));
  const Mesh& m = bench::orebody(tris);
  const Polylines lines = bench::acceptance_lines(tris, 5.0);
  UpdateParams p;
  p.rings = kAcceptanceRings;
  UpdateReport rep;
  std::optional<Model> model;
  for (auto _ : state) {
    state.PauseTiming();
    model.reset();  // freeing the previous model is not part of an update
    model.emplace(m);
    state.ResumeTiming();
    rep = model->update(lines, p);
  }
  state.counters["control_points"] = static_cast<double>(rep.samples);
  state.counters["roi_vertices"] = static_cast<double>(rep.roi_vertices);
  state.counters["valid"] = rep.output_valid ? 1 : 0;
  for (const auto& [stage, s] : rep.timings_s) state.counters[stage + "_ms"] = 1e3 * s;
}
BENCHMARK(BM_ModelUpdate)->Apply(bench::sizes)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

// The whole `lode update` work: read binary PLY, build the model, update, write binary PLY. Its
// peak is the process's above its start, so it depends on what the benchmarks before it left in
// the heap (alone: 80 MB; after BM_ModelUpdate: 119-123 MB); BM_UpdateProcess below measures the
// command in a process of its own.
static void BM_UpdateCommand(benchmark::State& state) {
  const Mesh& m = bench::orebody(1000000);
  const auto dir = write_acceptance_inputs("lode-bench-update");
  UpdateParams p;
  p.rings = kAcceptanceRings;
  double peak = 0, input_bytes = 0, solver_bytes = 0;
  for (auto _ : state) {
    state.PauseTiming();
    bench::reset_peak_rss();
    const std::size_t base = bench::rss_bytes();
    state.ResumeTiming();
    Mesh in = io::read_mesh(dir / "in.ply");
    input_bytes = input_buffer_bytes(in);
    const Polylines l = io::read_polylines(dir / "lines.csv");
    const UpdateResult r = update(std::move(in), l, p);
    io::write_mesh(r.mesh, dir / "out.ply");
    solver_bytes = static_cast<double>(r.report.deform_solver_bytes);
    state.PauseTiming();
    peak = std::max(peak, static_cast<double>(bench::peak_rss_bytes() - base));
    state.ResumeTiming();
  }
  // Peak memory above what the process held before, per triangle and against the input's own
  // buffers (positions and faces).
  state.counters["peak_MB"] = peak / (1024.0 * 1024.0);
  state.counters["peak_bytes_per_triangle"] = peak / static_cast<double>(m.num_faces());
  state.counters["peak_over_input_buffers"] = peak / input_bytes;
  // Issue 7's line: the peak stays under 3x the input's buffers plus the ROI solver (its systems
  // and factors as the deformation reports them). Below 1 holds.
  state.counters["solver_MB"] = solver_bytes / (1024.0 * 1024.0);
  state.counters["peak_over_budget"] = peak / (3.0 * input_bytes + solver_bytes);
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_UpdateCommand)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

namespace {

// Runs the lode binary with `args` and returns its peak resident set (ru_maxrss) in bytes, or 0
// when it could not be run or did not exit 0.
std::size_t run_lode_peak(const std::vector<std::string>& args) {
  std::vector<std::string> argv_s{LODE_BINARY};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, LODE_BINARY, nullptr, nullptr, argv.data(), environ) != 0) return 0;
  int status = 0;
  rusage use{};
  if (wait4(pid, &status, 0, &use) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) return 0;
  return static_cast<std::size_t>(use.ru_maxrss) * 1024;
}

}  // namespace

// Issue 7's memory line measured on the command itself: `lode update` on the 1M model as a
// process of its own, its peak resident set (ru_maxrss) less that of `lode --version` (the
// binary and its libraries loaded), against 3x the input's buffers plus the ROI solver the
// report gives. A fresh process, as in production: in BM_UpdateCommand the heap carries what
// the benchmarks before it left (glibc's mmap threshold, raised by every large block freed,
// puts later blocks on the heap, where freed ones stay), and its figure depends on the order.
static void BM_UpdateProcess(benchmark::State& state) {
  const auto dir = write_acceptance_inputs("lode-bench-update-process");
  const double input_bytes = input_buffer_bytes(bench::orebody(1000000));
  const std::size_t loaded = run_lode_peak({"--version"});
  double peak = 0, solver_bytes = 0;
  bool ok = loaded > 0;
  for (auto _ : state) {
    const std::size_t rss =
        run_lode_peak({"update", "--mesh", (dir / "in.ply").string(), "--lines", (dir / "lines.csv").string(), "--out",
                       (dir / "out.ply").string(), "--report", (dir / "report.json").string(), "--rings",
                       std::to_string(kAcceptanceRings), "--quiet"});
    if (rss == 0) ok = false;
    peak = std::max(peak, static_cast<double>(rss) - static_cast<double>(loaded));
  }
  std::ifstream in(dir / "report.json");
  std::stringstream text;
  text << in.rdbuf();
  const std::string report = text.str();
  const std::size_t at = report.find("\"deform_solver_bytes\":");
  if (at == std::string::npos) ok = false;
  else solver_bytes = std::strtod(report.c_str() + at + 22, nullptr);
  if (!ok) state.SkipWithError(("lode update did not run (see " + dir.string() + ")").c_str());
  state.counters["peak_MB"] = peak / (1024.0 * 1024.0);
  state.counters["loaded_MB"] = static_cast<double>(loaded) / (1024.0 * 1024.0);
  state.counters["solver_MB"] = solver_bytes / (1024.0 * 1024.0);
  state.counters["peak_over_input_buffers"] = peak / input_bytes;
  state.counters["peak_over_budget"] = peak / (3.0 * input_bytes + solver_bytes);
  if (ok) std::filesystem::remove_all(dir);
}
BENCHMARK(BM_UpdateProcess)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

// The deformation stage alone on a ~55,000-vertex ROI of the 1M model: assembly, one
// factorization per component and the three-coordinate solve.
static void BM_DeformSolve(benchmark::State& state) {
  const Mesh& m = bench::orebody(1000000);
  const kernels::CornerTable ct = kernels::build_corner_table(m.tri, m.num_vertices());
  // A band of 55k vertices: k-ring around a ring of seeds across the top.
  std::vector<uint32_t> seeds;
  for (uint32_t v = 0; v < m.num_vertices(); ++v)
    if (std::fabs(m.y[v] - 7000000.81) < 1.0 && m.x[v] > 500000.37 - 300 && m.x[v] < 500000.37 + 300) seeds.push_back(v);
  const kernels::KRing kr = kernels::k_ring(ct, m.tri, seeds, 55);
  std::vector<uint32_t> roi = kr.vertices;
  kernels::IndexScratch target;
  target.ensure(m.num_vertices());
  std::vector<double> ux(seeds.size(), 0.0), uy(seeds.size(), 0.0), uz(seeds.size(), 4.0);
  for (std::size_t k = 0; k < seeds.size(); ++k) target.set(seeds[k], static_cast<uint32_t>(k));
  kernels::DeformParams dp;
  dp.energy = state.range(0) == 0 ? kernels::DeformEnergy::laplacian : kernels::DeformEnergy::bilaplacian;
  dp.weights = state.range(1) == 0 ? kernels::LaplacianWeights::cotangent : kernels::LaplacianWeights::uniform;
  dp.backend = state.range(2) == 0 ? kernels::SolverBackend::cholmod : kernels::SolverBackend::eigen_ldlt;
  std::vector<double> u(3 * roi.size());
  kernels::DeformStats st;
  for (auto _ : state) st = kernels::deform_roi(view(m), ct, roi, target, ux, uy, uz, u, dp);
  state.counters["roi_vertices"] = static_cast<double>(roi.size());
  state.counters["assemble_ms"] = 1e3 * st.assemble_s;
  state.counters["factor_ms"] = 1e3 * st.factor_s;
  state.counters["solve_ms"] = 1e3 * st.solve_s;
  state.SetLabel(std::string(dp.energy == kernels::DeformEnergy::laplacian ? "laplacian" : "bilaplacian") + "/" +
                 (dp.weights == kernels::LaplacianWeights::cotangent ? "cotangent" : "uniform") + "/" +
                 std::string(kernels::backend_name(kernels::SpdSolver(dp.backend).backend())));
}
BENCHMARK(BM_DeformSolve)
    ->Args({0, 0, 0})->Args({0, 1, 0})->Args({1, 0, 0})->Args({0, 0, 1})->Args({0, 1, 1})->Args({1, 0, 1})
    ->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

// Cost follows the ROI, not the model: one 60-point line spaced one mean edge apart (the same
// ROI in vertices, about a thousand, on either model).
static void BM_FixedRoiUpdate(benchmark::State& state) {
  const Mesh& m = bench::orebody(static_cast<std::size_t>(state.range(0)));
  const Polylines line = bench::fixed_roi_line(m, 60, 3.0);
  const UpdateReport rep = bench::time_resident_updates(state, m, line);
  for (const auto& [stage, s] : rep.timings_s) state.counters[stage + "_ms"] = 1e3 * s;
}
BENCHMARK(BM_FixedRoiUpdate)->Apply(bench::sizes)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(5);
