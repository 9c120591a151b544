// `lode model` end to end (Zhong et al. 2022 section 3.1, partition-of-unity RBF, narrow band,
// iso-surface, snap, check) from 10,000 constraint points with normals on an ellipsoid of
// 300 x 150 x 80 m at mine coordinates (about 6 m between points), cell 5 m. The target:
// at most 3 s on the 2-core machine. Also the stages alone: the fit and the field evaluation.
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>

#include "kernels/field/rbf_pou.hpp"
#include "lode/model.hpp"
#include "support/bench_support.hpp"

using namespace lode;

namespace {

PointSet ellipsoid_points(std::size_t n) {
  const double e[3] = {300, 150, 80};
  PointSet p;
  const double golden = std::numbers::pi * (3 - std::sqrt(5.0));
  for (std::size_t i = 0; i < n; ++i) {
    const double zz = 1 - 2 * (static_cast<double>(i) + 0.5) / static_cast<double>(n);
    const double r = std::sqrt(1 - zz * zz), th = golden * static_cast<double>(i);
    const double x = e[0] * r * std::cos(th), y = e[1] * r * std::sin(th), z = e[2] * zz;
    p.x.push_back(500000 + x), p.y.push_back(7000000 + y), p.z.push_back(300 + z);
    const double nx = x / (e[0] * e[0]), ny = y / (e[1] * e[1]), nz = z / (e[2] * e[2]);
    const double l = std::sqrt(nx * nx + ny * ny + nz * nz);
    p.nx.push_back(nx / l), p.ny.push_back(ny / l), p.nz.push_back(nz / l);
  }
  return p;
}

}  // namespace

static void BM_Model(benchmark::State& state) {
  ImplicitModelInput in;
  in.points = ellipsoid_points(static_cast<std::size_t>(state.range(0)));
  ImplicitModelParams p;
  p.cell = 5;
  p.snap = state.range(1) != 0;
  ImplicitModelReport rep;
  for (auto _ : state) {
    auto r = implicit_model(in, p);
    rep = r.report;
    benchmark::DoNotOptimize(r.mesh.tri.data());
  }
  state.counters["faces"] = static_cast<double>(rep.output_faces);
  state.counters["patches"] = static_cast<double>(rep.patches);
  state.counters["band_voxels"] = static_cast<double>(rep.band_voxels);
  state.counters["valid"] = rep.closed && rep.manifold && rep.self_intersecting_pairs == 0 ? 1 : 0;
  for (const auto& [stage, s] : rep.timings_s) state.counters[stage + "_s"] = s;
  state.counters["threads"] = lode::bench::threads();
}
BENCHMARK(BM_Model)->Args({10000, 1})->Args({10000, 0})->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

static void BM_RbfPouFit(benchmark::State& state) {
  const PointSet pts = ellipsoid_points(static_cast<std::size_t>(state.range(0)));
  std::vector<double> x, y, z, v;
  for (std::size_t i = 0; i < pts.size(); ++i)
    for (const double s : {0.0, 5.0, -5.0}) {
      x.push_back(pts.x[i] - 500000 + s * pts.nx[i]), y.push_back(pts.y[i] - 7000000 + s * pts.ny[i]);
      z.push_back(pts.z[i] - 300 + s * pts.nz[i]), v.push_back(s);
    }
  for (auto _ : state) {
    const kernels::RbfPou f(x, y, z, v);
    benchmark::DoNotOptimize(f.stats().patches);
  }
}
BENCHMARK(BM_RbfPouFit)->Arg(10000)->Unit(benchmark::kMillisecond)->UseRealTime();
