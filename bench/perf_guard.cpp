// The performance guard of the test suite (ctest perf_guard, Release builds only; issue 9). It
// measures RATIOS in one run, each Lode path against a plain baseline doing the same work in the
// same process, never absolute times (those vary by 2x and more with the load of a shared
// machine). A ratio is (baseline time) / (Lode time), or for the size test (100k time) / (1M
// time): 1 means as fast as the baseline, and each must stay above the floor written next to it.
//
//   closest_point   Scene::closest_points batch  vs  a plain rtcPointQuery loop over the same
//                   mesh (same local frame, same double closest-point test per candidate, the
//                   queries in their given order; Lode works through them in Morton order)
//   deform_solve    kernels::deform_roi (uniform Laplacian of an ~8k-vertex ROI: weights,
//                   components, assembly, factorization, solve)  vs  a plain Eigen
//                   SimplicialLDLT on the same matrix (triplets, factor, solve), checked equal
//   resident_size   Model::update with one 60-point line (the same ~1,000-vertex ROI) on a
//                   100k-triangle model  vs  on a 1M-triangle model: the cost must follow the
//                   ROI, not the model (near 1)
//
// Everything runs on one thread (tbb::global_control), so a second core busy with other work
// does not move the ratios. Each side is timed `repeat` times, interleaved with the other, and the
// best time of each side makes the ratio (load only ever adds time). A ratio below its floor is
// measured again, up to three attempts in all, and only a ratio that stays below fails: a real
// regression does, a burst of load on the machine does not. Exit 0 when all hold, 1 otherwise.
// Floors: the ratios measured on the project's 2-core machine, idle and loaded (see the
// README's performance section), with about 40% margin below the lowest seen.
//
// Options: --repeat N (runs per side, default 5), --only NAME (one guard). The environment
// variable LODE_PERF_GUARD_SLOW=NAME=K makes the Lode side of guard NAME do its work K times per
// timed run, a regression on purpose: the test perf_guard_detects_regression runs
// LODE_PERF_GUARD_SLOW=closest_point=4 and expects that guard to FAIL (the guard can fail).
#include <embree3/rtcore.h>
#include <tbb/global_control.h>

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "engine/src/mesh_view.hpp"
#include "kernels/deform/laplacian_deform.hpp"
#include "kernels/geometry/closest_point.hpp"
#include "kernels/spatial/scene.hpp"
#include "kernels/topology/corner_table.hpp"
#include "kernels/topology/neighbourhood.hpp"
#include "lode/update.hpp"
#include "support/bench_support.hpp"

using namespace lode;

namespace {

// Guard name -> how many times its Lode side repeats its work per timed run (LODE_PERF_GUARD_SLOW).
std::string g_slow_name;
int g_slow_factor = 1;
int slow(const char* name) { return g_slow_name == name ? g_slow_factor : 1; }
void times(int k, const std::function<void()>& f) {
  for (int i = 0; i < k; ++i) f();
}

// ---- floors (baseline time / Lode time; see the header comment for how they were chosen) ----
constexpr double kClosestPointFloor = 0.85;  // measured 1.3-1.6 (Morton-ordered batch vs a plain loop)
constexpr double kDeformSolveFloor = 0.50;   // measured 0.8-0.9
constexpr double kResidentSizeFloor = 0.55;  // measured 0.85-1.0 (100k time / 1M time); single attempts
                                             // fell to 0.33 at load 11 on 2 cores (the retry passed)

using Clock = std::chrono::steady_clock;
double seconds(const std::function<void()>& f) {
  const auto t0 = Clock::now();
  f();
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Best times of two sides timed alternately `repeat` times; `prepare_*` (untimed) before each.
struct Pair {
  double a = std::numeric_limits<double>::infinity(), b = a;
};
Pair interleaved(int repeat, const std::function<void()>& a, const std::function<void()>& b,
                 const std::function<void()>& prepare_a = {}, const std::function<void()>& prepare_b = {}) {
  Pair p;
  for (int r = 0; r < repeat; ++r) {
    if (prepare_a) prepare_a();
    p.a = std::min(p.a, seconds(a));
    if (prepare_b) prepare_b();
    p.b = std::min(p.b, seconds(b));
  }
  return p;
}

// ---- a plain Embree closest-point loop (the Embree tutorial's shape, double refinement) ----
struct PlainState {
  const kernels::MeshView* m;
  std::array<double, 3> q;
  double best_d2;
  uint32_t best_face;
};

bool plain_callback(RTCPointQueryFunctionArguments* args) {
  auto* st = static_cast<PlainState*>(args->userPtr);
  const kernels::MeshView& m = *st->m;
  const uint32_t f = args->primID;
  auto vtx = [&](uint32_t v) { return std::array<double, 3>{m.x[v], m.y[v], m.z[v]}; };
  const kernels::TrianglePoint tp =
      kernels::closest_point_on_triangle(st->q, vtx(m.tri[3 * f]), vtx(m.tri[3 * f + 1]), vtx(m.tri[3 * f + 2]));
  if (tp.dist2 < st->best_d2) {
    st->best_d2 = tp.dist2;
    st->best_face = f;
    const float r = static_cast<float>(std::sqrt(tp.dist2)) * (1 + 1e-6f);
    if (r < args->query->radius) {
      args->query->radius = r;
      return true;
    }
  }
  return false;
}

struct PlainScene {
  RTCDevice device = rtcNewDevice(nullptr);
  RTCScene scene = nullptr;
  std::array<double, 3> origin{};
  explicit PlainScene(const kernels::MeshView& m) {
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    for (std::size_t v = 0; v < m.num_vertices(); ++v) {
      lo[0] = std::min(lo[0], m.x[v]), hi[0] = std::max(hi[0], m.x[v]);
      lo[1] = std::min(lo[1], m.y[v]), hi[1] = std::max(hi[1], m.y[v]);
      lo[2] = std::min(lo[2], m.z[v]), hi[2] = std::max(hi[2], m.z[v]);
    }
    for (int k = 0; k < 3; ++k) origin[k] = 0.5 * (lo[k] + hi[k]);
    scene = rtcNewScene(device);
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), m.num_vertices()));
    auto* ib = static_cast<uint32_t*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), m.num_faces()));
    for (std::size_t v = 0; v < m.num_vertices(); ++v) {
      vb[3 * v] = static_cast<float>(m.x[v] - origin[0]);
      vb[3 * v + 1] = static_cast<float>(m.y[v] - origin[1]);
      vb[3 * v + 2] = static_cast<float>(m.z[v] - origin[2]);
    }
    std::copy(m.tri.begin(), m.tri.end(), ib);
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(scene);
  }
  ~PlainScene() {
    rtcReleaseScene(scene);
    rtcReleaseDevice(device);
  }
  PlainScene(const PlainScene&) = delete;
  PlainScene& operator=(const PlainScene&) = delete;

  void closest(const kernels::MeshView& m, const bench::Points& q, std::vector<double>& d) const {
    RTCPointQueryContext ctx;
    for (std::size_t i = 0; i < q.x.size(); ++i) {
      PlainState st{&m, {q.x[i], q.y[i], q.z[i]}, std::numeric_limits<double>::infinity(), 0xFFFFFFFFu};
      RTCPointQuery pq;
      pq.x = static_cast<float>(q.x[i] - origin[0]);
      pq.y = static_cast<float>(q.y[i] - origin[1]);
      pq.z = static_cast<float>(q.z[i] - origin[2]);
      pq.time = 0;
      pq.radius = std::numeric_limits<float>::infinity();
      rtcInitPointQueryContext(&ctx);
      rtcPointQuery(scene, &pq, &ctx, plain_callback, &st);
      d[i] = std::sqrt(st.best_d2);
    }
  }
};

struct Result {
  std::string name;
  double ratio, floor;
  std::string detail;
};

Result closest_point_ratio(int repeat) {
  const Mesh& m = bench::orebody(100000);
  const kernels::MeshView mv = view(m);
  const bench::Points q = bench::points_near(m, 100000, 5.0);
  const kernels::Scene scene(mv);
  const PlainScene plain(mv);
  std::vector<kernels::SurfacePoint> out(q.x.size());
  std::vector<double> d(q.x.size());
  const Pair p = interleaved(repeat, [&] { times(slow("closest_point"), [&] { scene.closest_points(mv, q.x, q.y, q.z, out); }); }, [&] { plain.closest(mv, q, d); });
  double diff = 0;
  for (std::size_t i = 0; i < q.x.size(); ++i) diff = std::max(diff, std::fabs(d[i] - out[i].distance));
  if (diff > 1e-6) std::printf("perf_guard: closest-point answers differ by %.3g m\n", diff), std::exit(1);
  char detail[160];
  std::snprintf(detail, sizeof detail, "100k triangles, %zu queries: Lode %.1f ms, plain Embree %.1f ms", q.x.size(),
                1e3 * p.a, 1e3 * p.b);
  return {"closest_point", p.b / p.a, kClosestPointFloor, detail};
}

Result deform_solve_ratio(int repeat) {
  const Mesh& m = bench::orebody(100000);
  const kernels::MeshView mv = view(m);
  const kernels::CornerTable ct = kernels::build_corner_table(m.tri, m.num_vertices());
  const bench::DeformCase dc = bench::deform_case(m, 25, 150);
  kernels::IndexScratch target;
  target.ensure(m.num_vertices());
  for (std::size_t k = 0; k < dc.seeds.size(); ++k) target.set(dc.seeds[k], static_cast<uint32_t>(k));
  kernels::DeformParams dp;
  dp.weights = kernels::LaplacianWeights::uniform;
  dp.backend = kernels::SolverBackend::automatic;
  std::vector<double> u(3 * dc.roi.size());
  kernels::DeformStats st;

  // The baseline: the same uniform graph Laplacian over the free ROI vertices, assembled from a
  // plain adjacency list, factored and solved by Eigen directly.
  std::vector<uint32_t> free_id(m.num_vertices(), 0xFFFFFFFFu), free;
  for (uint32_t v : dc.roi)
    if (target.get(v) == kernels::IndexScratch::kNone) free_id[v] = static_cast<uint32_t>(free.size()), free.push_back(v);
  std::vector<std::vector<uint32_t>> nbr(free.size());
  for (std::size_t i = 0; i < free.size(); ++i) kernels::one_ring(ct, m.tri, free[i], nbr[i]);
  Eigen::MatrixXd U;
  auto plain = [&] {
    const auto n = static_cast<Eigen::Index>(free.size());
    std::vector<Eigen::Triplet<double>> trip;
    trip.reserve(free.size() * 8);
    Eigen::MatrixXd B = Eigen::MatrixXd::Zero(n, 3);
    for (Eigen::Index i = 0; i < n; ++i) {
      for (uint32_t j : nbr[static_cast<std::size_t>(i)]) {
        if (free_id[j] != 0xFFFFFFFFu) trip.emplace_back(i, free_id[j], -1.0);
        else if (const uint32_t t = target.get(j); t != kernels::IndexScratch::kNone) B(i, 0) += dc.ux[t], B(i, 1) += dc.uy[t], B(i, 2) += dc.uz[t];
      }
      trip.emplace_back(i, i, static_cast<double>(nbr[static_cast<std::size_t>(i)].size()));
    }
    Eigen::SparseMatrix<double> A(n, n);
    A.setFromTriplets(trip.begin(), trip.end());
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower> ldlt(A);
    U = ldlt.solve(B);
  };
  const Pair p = interleaved(repeat, [&] { times(slow("deform_solve"), [&] { st = kernels::deform_roi(mv, ct, dc.roi, target, dc.ux, dc.uy, dc.uz, u, dp); }); }, plain);
  // Same matrix, same answer.
  double diff = 0;
  for (std::size_t s = 0; s < dc.roi.size(); ++s) {
    const uint32_t f = free_id[dc.roi[s]];
    if (f == 0xFFFFFFFFu) continue;
    for (int k = 0; k < 3; ++k) diff = std::max(diff, std::fabs(u[3 * s + k] - U(f, k)));
  }
  if (diff > 1e-8 || st.failed) std::printf("perf_guard: deform_roi and the plain solve differ by %.3g m\n", diff), std::exit(1);
  char detail[200];
  std::snprintf(detail, sizeof detail, "ROI %zu vertices (%zu free): Lode %.1f ms (factor %.1f, solve %.1f), plain Eigen %.1f ms",
                dc.roi.size(), free.size(), 1e3 * p.a, 1e3 * st.factor_s, 1e3 * st.solve_s, 1e3 * p.b);
  return {"deform_solve", p.b / p.a, kDeformSolveFloor, detail};
}

Result resident_size_ratio(int repeat) {
  const Mesh& small = bench::orebody(100000);
  const Mesh& large = bench::orebody(1000000);
  const Polylines ls = bench::fixed_roi_line(small, 60, 3.0), ll = bench::fixed_roi_line(large, 60, 3.0);
  std::optional<Model> ms, ml;
  UpdateReport rs, rl;
  // One untimed update per side first: the first update of a process touches fresh pages for
  // its scratch (O(model) page faults, once; glibc then reuses the freed blocks), which made
  // single attempts read 0.33-0.4 on the loaded machine.
  ms.emplace(small), ml.emplace(large);
  rs = ms->update(ls), rl = ml->update(ll);
  const Pair p = interleaved(
      repeat, [&] { rs = ms->update(ls); }, [&] { rl = ml->update(ll); },
      [&] { ms.reset(), ms.emplace(small); }, [&] { ml.reset(), ml.emplace(large); });
  // A slowed 1M side (a regression: the cost follows the model) repeats the whole update on fresh
  // models, outside the interleaving so the 100k side keeps its own best time.
  double large_s = p.b;
  if (const int k = slow("resident_size"); k > 1) {
    large_s = std::numeric_limits<double>::infinity();
    for (int r = 0; r < repeat; ++r) {
      double t = 0;
      for (int i = 0; i < k; ++i) {
        ml.reset(), ml.emplace(large);
        t += seconds([&] { rl = ml->update(ll); });
      }
      large_s = std::min(large_s, t);
    }
  }
  if (!rs.output_valid || !rl.output_valid) std::printf("perf_guard: a resident update gave an invalid mesh\n"), std::exit(1);
  char detail[200];
  std::snprintf(detail, sizeof detail, "ROI %zu / %zu vertices: 100k model %.2f ms, 1M model %.2f ms", rs.roi_vertices,
                rl.roi_vertices, 1e3 * p.a, 1e3 * large_s);
  return {"resident_size", p.a / large_s, kResidentSizeFloor, detail};
}

}  // namespace

int main(int argc, char** argv) {
  int repeat = 5;
  std::string only;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--repeat" && i + 1 < argc) repeat = std::max(1, std::atoi(argv[++i]));
    else if (a == "--only" && i + 1 < argc) only = argv[++i];
    else return std::printf("usage: perf_guard [--repeat N] [--only closest_point|deform_solve|resident_size]\n"), 2;
  }
  if (const char* env = std::getenv("LODE_PERF_GUARD_SLOW")) {
    const std::string e = env;
    const auto eq = e.find('=');
    g_slow_name = e.substr(0, eq);
    g_slow_factor = eq == std::string::npos ? 3 : std::max(1, std::atoi(e.c_str() + eq + 1));
    std::printf("perf_guard: LODE_PERF_GUARD_SLOW: the Lode side of %s does its work %d times (a regression on purpose)\n",
                g_slow_name.c_str(), g_slow_factor);
  }
  const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  const auto t0 = Clock::now();
  const std::vector<std::pair<std::string, std::function<Result(int)>>> guards{
      {"closest_point", closest_point_ratio}, {"deform_solve", deform_solve_ratio}, {"resident_size", resident_size_ratio}};
  bool ok = true, ran = false;
  for (const auto& [name, guard] : guards) {
    if (!only.empty() && only != name) continue;
    ran = true;
    Result r;
    int attempt = 1;
    for (;; ++attempt) {
      r = guard(repeat * attempt);  // a retry measures longer: more chances of an undisturbed run
      if (r.ratio >= r.floor || attempt == 3) break;
      std::printf("  %-14s ratio %.2f below its floor %.2f on attempt %d: measuring again\n", r.name.c_str(), r.ratio, r.floor,
                  attempt);
    }
    const bool pass = r.ratio >= r.floor;
    ok = ok && pass;
    std::printf("%s %-14s ratio %.2f (floor %.2f)  %s\n", pass ? "ok  " : "FAIL", r.name.c_str(), r.ratio, r.floor, r.detail.c_str());
    std::fflush(stdout);
  }
  if (!ran) return std::printf("perf_guard: no guard named %s\n", only.c_str()), 2;
  std::printf("perf_guard: %s in %.1f s (one thread, best of %d interleaved runs per side)\n", ok ? "all ratios hold" : "a ratio regressed",
              std::chrono::duration<double>(Clock::now() - t0).count(), repeat);
  return ok ? 0 : 1;
}
