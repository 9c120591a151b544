// The deformation kernel (kernels/deform; Li et al. 2021 section 2.5, constrained Laplacian
// editing after Sorkine et al. 2004) split into its stages: Laplacian assembly (weights,
// components, triplets), factorization and solve, on the suite's deformation case (a 2 m band of
// control vertices across the lens lifted 4 m, its k-ring as ROI; bench_support deform_case):
//   BM_Deform          the whole kernel per model size (stage times as counters), one ROI
//                      radius (rings) scaled so the ROI is a fixed share of the model;
//   BM_DeformRoiSweep  the whole kernel against ROI size at a fixed 1M model (rings 5 -> 80);
//   BM_Factorize / BM_Solve
//                      the solver interface alone (SpdSolver, Eigen SimplicialLDLT) on the
//                      ROI's uniform Laplacian: factor once, then one three-column solve (what a
//                      resident caller pays per new target set).
#include <benchmark/benchmark.h>

#include <cmath>

#include "engine/src/mesh_view.hpp"
#include "kernels/deform/laplacian_deform.hpp"
#include "kernels/deform/sparse_solver.hpp"
#include "kernels/topology/corner_table.hpp"
#include "kernels/topology/neighbourhood.hpp"
#include "support/bench_support.hpp"

using namespace lode;

namespace {

struct Prepared {
  const Mesh* mesh;
  kernels::CornerTable ct;
  bench::DeformCase dc;
  kernels::IndexScratch target;
};

Prepared prepare(std::size_t triangles, uint32_t rings) {
  Prepared p;
  p.mesh = &bench::orebody(triangles);
  p.ct = kernels::build_corner_table(p.mesh->tri, p.mesh->num_vertices());
  p.dc = bench::deform_case(*p.mesh, rings);
  p.target.ensure(p.mesh->num_vertices());
  for (std::size_t k = 0; k < p.dc.seeds.size(); ++k) p.target.set(p.dc.seeds[k], static_cast<uint32_t>(k));
  return p;
}

void run(benchmark::State& state, const Prepared& p) {
  kernels::DeformParams dp;
  std::vector<double> u(3 * p.dc.roi.size());
  kernels::DeformStats st;
  kernels::DeformScratch scratch;
  for (auto _ : state)
    st = kernels::deform_roi(view(*p.mesh), p.ct, p.dc.roi, p.target, p.dc.ux, p.dc.uy, p.dc.uz, u, dp, &scratch);
  state.counters["roi_vertices"] = static_cast<double>(p.dc.roi.size());
  state.counters["free_vertices"] = static_cast<double>(st.free_vertices);
  state.counters["nonzeros"] = static_cast<double>(st.nonzeros);
  state.counters["assemble_ms"] = 1e3 * st.assemble_s;
  state.counters["factor_ms"] = 1e3 * st.factor_s;
  state.counters["solve_ms"] = 1e3 * st.solve_s;
  state.counters["roi_vertices/s"] =
      benchmark::Counter(static_cast<double>(p.dc.roi.size()), benchmark::Counter::kIsIterationInvariantRate);
}

// The ROI radius that keeps the ROI about 6% of the model (55 rings at 1M): rings grow with the
// square root of the face count.
uint32_t scaled_rings(std::size_t triangles) {
  return static_cast<uint32_t>(std::lround(55.0 * std::sqrt(static_cast<double>(triangles) / 1e6)));
}

}  // namespace

static void BM_Deform(benchmark::State& state) {
  const auto tris = static_cast<std::size_t>(state.range(0));
  const Prepared p = prepare(tris, scaled_rings(tris));
  run(state, p);
}
BENCHMARK(BM_Deform)->Apply(bench::sizes)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

static void BM_DeformRoiSweep(benchmark::State& state) {
  const Prepared p = prepare(1000000, static_cast<uint32_t>(state.range(0)));
  run(state, p);
}
BENCHMARK(BM_DeformRoiSweep)->Arg(5)->Arg(10)->Arg(20)->Arg(40)->Arg(80)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

namespace {

// The uniform Laplacian of the case's free ROI vertices and its right-hand side.
struct System {
  Eigen::SparseMatrix<double> A;
  Eigen::MatrixXd B;
};
System uniform_system(const Prepared& p) {
  const Mesh& m = *p.mesh;
  std::vector<uint32_t> free_id(m.num_vertices(), 0xFFFFFFFFu), free;
  for (uint32_t v : p.dc.roi)
    if (p.target.get(v) == kernels::IndexScratch::kNone) free_id[v] = static_cast<uint32_t>(free.size()), free.push_back(v);
  const auto n = static_cast<Eigen::Index>(free.size());
  System s{Eigen::SparseMatrix<double>(n, n), Eigen::MatrixXd::Zero(n, 3)};
  std::vector<Eigen::Triplet<double>> trip;
  std::vector<uint32_t> ring;
  for (Eigen::Index i = 0; i < n; ++i) {
    ring.clear();
    kernels::one_ring(p.ct, m.tri, free[static_cast<std::size_t>(i)], ring);
    for (uint32_t j : ring) {
      if (free_id[j] != 0xFFFFFFFFu) trip.emplace_back(i, free_id[j], -1.0);
      else if (const uint32_t t = p.target.get(j); t != kernels::IndexScratch::kNone) s.B(i, 2) += p.dc.uz[t];
    }
    trip.emplace_back(i, i, static_cast<double>(ring.size()));
  }
  s.A.setFromTriplets(trip.begin(), trip.end());
  return s;
}

}  // namespace

static void BM_Factorize(benchmark::State& state) {
  const System s = uniform_system(prepare(static_cast<std::size_t>(state.range(0)), 55));
  for (auto _ : state) {
    kernels::SpdSolver solver;
    benchmark::DoNotOptimize(solver.factorize(s.A));
  }
  state.counters["unknowns"] = static_cast<double>(s.A.rows());
  state.counters["nonzeros"] = static_cast<double>(s.A.nonZeros());
}
BENCHMARK(BM_Factorize)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(5);

static void BM_Solve(benchmark::State& state) {
  const System s = uniform_system(prepare(static_cast<std::size_t>(state.range(0)), 55));
  kernels::SpdSolver solver;
  if (!solver.factorize(s.A)) state.SkipWithError("factorization failed");
  for (auto _ : state) benchmark::DoNotOptimize(solver.solve(s.B).data());
  state.counters["unknowns"] = static_cast<double>(s.A.rows());
}
BENCHMARK(BM_Solve)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(10);
