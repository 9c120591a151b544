// The same input gives the same output bits with 1, 2 and 8 threads, for every pipeline.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <functional>
#include <random>

#include "lode/check.hpp"
#include "lode/generate.hpp"
#include "lode/loft.hpp"
#include "lode/reconstruct.hpp"
#include "lode/repair.hpp"
#include "lode/snap.hpp"
#include "lode/update.hpp"
#include "engine/src/mesh_view.hpp"
#include "kernels/core/huge_page_allocator.hpp"
#include "kernels/core/radix_sort.hpp"
#include "kernels/geometry/measures.hpp"

using namespace lode;

namespace {

template <class F>
void same_with_1_2_8_threads(F&& run) {
  std::vector<Mesh> out;
  for (std::size_t t : {1u, 2u, 8u}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, t);
    out.push_back(run());
  }
  EXPECT_TRUE(out[0] == out[1]) << "1 vs 2 threads";
  EXPECT_TRUE(out[0] == out[2]) << "1 vs 8 threads";
}

GenerateParams body() {
  GenerateParams g;
  g.seed = 33;
  g.triangles = 30000;
  return g;
}

Polylines lines(double offset) {
  GenerateLinesParams l;
  l.offset = offset;
  l.points_per_line = 80;
  return generate_control_lines(body(), l);
}

}  // namespace

TEST(Determinism, Update) {
  const Mesh m = generate_orebody(body());
  const Polylines l = lines(4.0);
  same_with_1_2_8_threads([&] { return update(m, l).mesh; });
  UpdateParams bi;
  bi.energy = Energy::bilaplacian;
  bi.adaptive_rings = true;
  same_with_1_2_8_threads([&] { return update(m, l, bi).mesh; });
}

// The remesh decides its flips and its moves in parallel; the band, its radix sort.
TEST(Determinism, Reconstruct) {
  const Mesh in = generate_orebody(body());
  ReconstructParams p;
  p.edge = kernels::mean_edge_length(view(in));
  same_with_1_2_8_threads([&] { return reconstruct(in, p).mesh; });
}

// The band's radix sort against std::stable_sort, with 1, 2 and 8 threads: keys with many
// repeats, records carrying their input position (stability shows).
TEST(Determinism, RadixSortIsStable) {
  struct Rec {
    uint64_t key;
    uint32_t at;
    bool operator==(const Rec&) const = default;
  };
  using Recs = std::vector<Rec, kernels::HugePageAllocator<Rec>>;
  std::mt19937_64 rng(7);
  for (int bits : {1, 11, 15, 23, 40}) {
    Recs in(300000);
    for (uint32_t i = 0; i < in.size(); ++i) in[i] = {rng() & ((uint64_t{1} << bits) - 1) & (rng() | 0xFFull), i};
    Recs expected = in;
    std::stable_sort(expected.begin(), expected.end(), [](const Rec& a, const Rec& b) { return a.key < b.key; });
    for (std::size_t t : {1u, 2u, 8u}) {
      tbb::global_control limit(tbb::global_control::max_allowed_parallelism, t);
      Recs got = in, tmp;
      kernels::stable_radix_sort(got, tmp, [](const Rec& r) { return r.key; }, bits);
      EXPECT_TRUE(got == expected) << bits << " bits, " << t << " threads";
    }
  }
}

TEST(Determinism, SnapAndClip) {
  const Mesh m = generate_orebody(body());
  SnapInput in;
  in.lines = lines(1.0);
  GenerateLinesParams b;
  b.sections = 1;
  b.open_lines = 0;
  b.crossing_pairs = 0;
  b.offset = 0.3;
  in.boundaries = generate_control_lines(body(), b);
  for (std::size_t v = 0; v < m.num_vertices(); v += 97) {
    in.points.x.push_back(m.x[v] + 0.4), in.points.y.push_back(m.y[v] - 0.3), in.points.z.push_back(m.z[v] + 0.2);
  }
  // Lines and boundary share the section plane of the first loop: keep only the open lines.
  Polylines open;
  for (std::size_t l = 0; l < in.lines.num_polylines(); ++l) {
    if (in.lines.closed[l]) continue;
    open.begin_polyline(false);
    for (uint32_t i = in.lines.start[l]; i < in.lines.start[l + 1]; ++i) open.add_point(in.lines.x[i], in.lines.y[i], in.lines.z[i]);
  }
  in.lines = open;
  same_with_1_2_8_threads([&] { return snap(m, in).mesh; });
}

TEST(Determinism, RepairCheckAndLoft) {
  Mesh broken = generate_orebody(body());
  broken.tri.resize(broken.tri.size() - 30);  // holes
  broken.add_face(broken.tri[0], broken.tri[1], broken.tri[2]);
  same_with_1_2_8_threads([&] { return repair(broken).mesh; });
  std::vector<CheckReport> reports;
  for (std::size_t t : {1u, 2u, 8u}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, t);
    reports.push_back(check(broken));
  }
  for (const CheckReport& r : reports) {
    EXPECT_EQ(r.signed_volume, reports[0].signed_volume);  // bit-identical sums
    EXPECT_EQ(r.area, reports[0].area);
    EXPECT_EQ(r.self_intersecting_pair_list, reports[0].self_intersecting_pair_list);
    EXPECT_EQ(r.border_edge_list, reports[0].border_edge_list);
  }
  const Polylines sections = lines(0.0);
  Polylines closed;
  for (std::size_t l = 0; l < sections.num_polylines(); ++l) {
    if (!sections.closed[l]) continue;
    closed.begin_polyline(true);
    for (uint32_t i = sections.start[l]; i < sections.start[l + 1]; ++i) closed.add_point(sections.x[i], sections.y[i], sections.z[i]);
  }
  same_with_1_2_8_threads([&] {
    LoftReport r;
    return loft(closed, {}, r);
  });
}
