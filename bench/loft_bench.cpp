// Triangulation between strings (kernels/triangulate; Zhong et al. 2022 section 3.4.1, contour
// tiling after Keppel 1975 and Fuchs, Kedem & Uselton 1977): `lode loft` end to end over stacked
// closed section outlines of the lens (align, resample, strips, check), and the kernel alone on
// one pair of strings per rule (minimum area and minimum perimeter: dynamic programming over the
// grid of point pairs; synchronous: greedy advance).
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>

#include "kernels/triangulate/two_polyline.hpp"
#include "lode/generate.hpp"
#include "lode/loft.hpp"
#include "support/bench_support.hpp"

using namespace lode;

namespace {

// `strings` closed outlines of `points` points on north-south sections through the lens
// (ellipses in x-z, shrinking towards the ends), at mine coordinates, with a slight wobble so no
// two strings are alike.
Polylines sections(std::size_t strings, std::size_t points) {
  const GenerateParams g;
  Polylines p;
  for (std::size_t s = 0; s < strings; ++s) {
    const double t = -0.95 + 1.9 * static_cast<double>(s) / static_cast<double>(strings - 1);
    const double k = std::sqrt(1 - t * t);
    p.begin_polyline(true);
    for (std::size_t i = 0; i < points; ++i) {
      const double a = 2 * std::numbers::pi * static_cast<double>(i) / static_cast<double>(points);
      const double wobble = 1 + 0.03 * std::sin(5 * a + static_cast<double>(s));
      p.add_point(g.centre_x + g.semi_x * k * wobble * std::cos(a), g.centre_y + g.semi_y * t,
                  g.centre_z + g.semi_z * k * wobble * std::sin(a));
    }
  }
  return p;
}

}  // namespace

// Arg: triangles aimed at (2 * points * (strings - 1)), 500 points per string.
static void BM_Loft(benchmark::State& state) {
  const auto tris = static_cast<std::size_t>(state.range(0));
  const std::size_t points = 500, strings = tris / (2 * points) + 1;
  const Polylines p = sections(strings, points);
  LoftParams params;
  params.rule = static_cast<LoftRule>(state.range(1));
  LoftReport rep;
  for (auto _ : state) benchmark::DoNotOptimize(loft(p, params, rep).tri.data());
  state.counters["strings"] = static_cast<double>(strings);
  state.counters["output_triangles"] = static_cast<double>(rep.triangles);
  state.counters["self_intersections"] = static_cast<double>(rep.self_intersecting_pairs);
  for (const auto& [stage, t] : rep.timings_s) state.counters[stage + "_ms"] = 1e3 * t;
  state.counters["triangles/s"] = benchmark::Counter(static_cast<double>(rep.triangles), benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(params.rule == LoftRule::min_area ? "min_area" : params.rule == LoftRule::min_perimeter ? "min_perimeter" : "synchronous");
}
static void loft_args(benchmark::internal::Benchmark* b) {
  for (std::size_t n : bench::orebody_sizes())
    for (int rule : {0, 2}) b->Args({static_cast<int64_t>(n), rule});
}
BENCHMARK(BM_Loft)->Apply(loft_args)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);

// One pair of neighbouring closed strings (two middle sections of 101) of Arg points each.
static void BM_TriangulateBetween(benchmark::State& state) {
  const auto points = static_cast<std::size_t>(state.range(0));
  const Polylines p = sections(101, points);
  const std::size_t a0 = p.start[50], b0 = p.start[51];
  auto part = [&](std::size_t from) {
    return kernels::StripInput{std::span(p.x).subspan(from, points), std::span(p.y).subspan(from, points),
                               std::span(p.z).subspan(from, points), true};
  };
  const kernels::StripInput a = part(a0), b = part(b0);
  const auto rule = static_cast<kernels::LoftRule>(state.range(1));
  std::size_t tris = 0;
  for (auto _ : state) tris = kernels::triangulate_between(a, b, rule, false).tri.size() / 3;
  state.counters["output_triangles"] = static_cast<double>(tris);
  state.counters["triangles/s"] = benchmark::Counter(static_cast<double>(tris), benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(rule == kernels::LoftRule::min_area ? "min_area" : rule == kernels::LoftRule::min_perimeter ? "min_perimeter" : "synchronous");
}
BENCHMARK(BM_TriangulateBetween)
    ->Args({500, 0})->Args({500, 1})->Args({500, 2})->Args({2000, 0})->Args({2000, 2})
    ->Unit(benchmark::kMillisecond)->UseRealTime();
