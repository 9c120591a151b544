// Embree scene: closest points and rays in double at mine coordinates, the vertex/edge/face
// classification, determinism, and the exact self-intersection search.
#include <gtest/gtest.h>

#include <atomic>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "engine/src/mesh_view.hpp"
#include "kernels/geometry/closest_point.hpp"
#include "kernels/geometry/measures.hpp"
#include "kernels/geometry/tri_tri_intersect.hpp"
#include "kernels/spatial/fan_certificate.hpp"
#include "kernels/spatial/scene.hpp"
#include "kernels/spatial/self_intersection.hpp"
#include "kernels/topology/corner_table.hpp"
#include "kernels/topology/neighbourhood.hpp"
#include "lode/generate.hpp"
#include "support/test_support.hpp"

using namespace lode;
using namespace lode::kernels;

namespace {

// Brute-force closest point over all faces, the reference for the Embree-backed search.
double brute_force_distance(const Mesh& m, double x, double y, double z) {
  double best = INFINITY;
  for (std::size_t f = 0; f < m.num_faces(); ++f) {
    auto v = [&](int k) {
      const uint32_t i = m.tri[3 * f + k];
      return std::array<double, 3>{m.x[i], m.y[i], m.z[i]};
    };
    best = std::min(best, closest_point_on_triangle({x, y, z}, v(0), v(1), v(2)).dist2);
  }
  return std::sqrt(best);
}

}  // namespace

// Every build of the index answers the same: the trees differ, the answers are exact.
class SceneBuilds : public ::testing::TestWithParam<SceneBuild> {};
INSTANTIATE_TEST_SUITE_P(Builds, SceneBuilds,
                         ::testing::Values(SceneBuild::balanced, SceneBuild::fast_build, SceneBuild::compact),
                         [](const auto& p) {
                           return std::string(p.param == SceneBuild::balanced     ? "balanced"
                                              : p.param == SceneBuild::fast_build ? "fast_build"
                                                                                     : "compact");
                         });

TEST_P(SceneBuilds, ClosestPointsMatchBruteForceAtMineCoordinates) {
  const Mesh m = generate_orebody({.seed = 7, .triangles = 4000});
  const MeshView mv = view(m);
  const Scene scene(mv, GetParam());
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> ux(m.x[0] - 700, m.x[0] + 700), uy(m.y[0] - 400, m.y[0] + 400),
      uz(150, 350);
  std::vector<double> x(300), y(300), z(300);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = ux(rng), y[i] = uy(rng), z[i] = uz(rng);
  std::vector<SurfacePoint> out(x.size());
  scene.closest_points(mv, x, y, z, out);
  for (std::size_t i = 0; i < x.size(); ++i) {
    ASSERT_NE(out[i].face, kNoFace);
    // Exact to double rounding although Embree works in float: 1e-9 m at X = 500000.
    EXPECT_NEAR(out[i].distance, brute_force_distance(m, x[i], y[i], z[i]), 1e-7) << "query " << i;
    const double s = out[i].bary[0] + out[i].bary[1] + out[i].bary[2];
    EXPECT_NEAR(s, 1.0, 1e-12);
  }
}

TEST(Scene, ClassifiesVertexEdgeAndFaceCases) {
  // One big triangle at mine coordinates.
  Mesh m;
  m.add_vertex(500000.1, 7000000.2, 100), m.add_vertex(500010.1, 7000000.2, 100), m.add_vertex(500000.1, 7000010.2, 100);
  m.add_face(0, 1, 2);
  const MeshView mv = view(m);
  const Scene scene(mv);
  const std::vector<double> x{500000.1, 500005.1, 500002.1, 500000.1 + 1e-9};
  const std::vector<double> y{7000000.2, 7000000.2, 7000002.2, 7000000.2};
  const std::vector<double> z{105, 99, 101, 100};
  std::vector<SurfacePoint> out(4);
  scene.closest_points(mv, x, y, z, out);
  EXPECT_EQ(out[0].where, Location::vertex);
  EXPECT_EQ(out[0].index, 0);
  EXPECT_EQ(out[0].point[0], m.x[0]);  // bit-exact vertex position
  EXPECT_EQ(out[0].point[1], m.y[0]);
  EXPECT_DOUBLE_EQ(out[0].distance, 5.0);
  EXPECT_EQ(out[1].where, Location::edge);
  EXPECT_EQ(out[1].index, 0);  // edge 0 -> 1
  EXPECT_EQ(out[2].where, Location::face);
  EXPECT_NEAR(out[2].point[0], 500002.1, 1e-9);
  EXPECT_NEAR(out[2].point[2], 100, 1e-12);
  EXPECT_EQ(out[3].where, Location::vertex);  // within the relative tolerance of vertex 0
}

TEST(Scene, MaxDistanceLeavesFarQueriesUnmatched) {
  const Mesh m = test::make_box(0, 0, 0, 1, 1, 1);
  const MeshView mv = view(m);
  const Scene scene(mv);
  const std::vector<double> x{0.3, 10}, y{0.6, 0.5}, z{1.5, 0.5};
  std::vector<SurfacePoint> out(2);
  QueryOptions o;
  o.max_distance = 1.0;
  scene.closest_points(mv, x, y, z, out, o);
  EXPECT_EQ(out[0].where, Location::face);
  EXPECT_NEAR(out[0].distance, 0.5, 1e-15);
  EXPECT_EQ(out[1].where, Location::none);
}


// A search within a short reach first, then within the caller's bound, answers exactly as one
// search within that bound: the points nearer than the reach, between it and the bound, and
// beyond the bound (unmatched) alike; the same for distances alone.
TEST(Scene, ReachFirstAnswersLikeOneSearch) {
  const Mesh m = generate_orebody({.seed = 9, .triangles = 6000});
  const MeshView mv = view(m);
  const Scene scene(mv);
  const kernels::Box3 box = kernels::face_bounding_box(mv);
  const double edge = kernels::mean_edge_length(mv);
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> t(-0.2, 1.2);
  std::vector<double> x(3000), y(3000), z(3000);
  for (std::size_t i = 0; i < x.size(); ++i) {
    x[i] = box.lo[0] + t(rng) * (box.hi[0] - box.lo[0]);
    y[i] = box.lo[1] + t(rng) * (box.hi[1] - box.lo[1]);
    z[i] = box.lo[2] + t(rng) * (box.hi[2] - box.lo[2]);
  }
  for (std::size_t v = 0; v < m.num_vertices(); v += 7)  // and points just off the surface
    x.push_back(m.x[v] + 0.01 * edge), y.push_back(m.y[v]), z.push_back(m.z[v] - 0.02 * edge);
  for (const double bound : {3 * edge, std::numeric_limits<double>::infinity()}) {
    QueryOptions o;
    o.max_distance = bound;
    std::vector<SurfacePoint> one(x.size()), two(x.size());
    scene.closest_points(mv, x, y, z, one, o);
    closest_points_reach_first(scene, mv, x, y, z, two, 0.1 * edge, o);
    std::size_t near = 0, between = 0, none = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      ASSERT_EQ(one[i].where, two[i].where) << i;
      if (one[i].where == Location::none) {
        ++none;
        continue;
      }
      EXPECT_EQ(one[i].face, two[i].face);
      EXPECT_EQ(one[i].distance, two[i].distance);
      (one[i].distance <= 0.1 * edge ? near : between) += 1;
    }
    EXPECT_GT(between, 0u);
    // Queries declared coherent skip the Morton sort: the same answers.
    QueryOptions kept = o;
    kept.coherent = true;
    std::vector<SurfacePoint> in_order(x.size());
    scene.closest_points(mv, x, y, z, in_order, kept);
    for (std::size_t i = 0; i < x.size(); ++i) {
      ASSERT_EQ(in_order[i].face, one[i].face) << i;
      ASSERT_EQ(in_order[i].point, one[i].point) << i;
    }
    // Distances alone: the nearest face's exact distance (every face tried, for a sample), and
    // infinity where closest_points has no answer.
    std::vector<double> dist(x.size());
    closest_distances_reach_first(scene, mv, x, y, z, dist, 0.1 * edge, o);
    for (std::size_t i = 0; i < x.size(); ++i) {
      ASSERT_EQ(std::isinf(dist[i]), one[i].where == Location::none) << i;
      if (i % 10 != 0) continue;
      double best = std::numeric_limits<double>::infinity();
      const std::array<double, 3> q{x[i], y[i], z[i]};
      for (std::size_t f = 0; f < m.num_faces(); ++f) {
        const auto P = [&](uint32_t v) { return std::array<double, 3>{m.x[v], m.y[v], m.z[v]}; };
        best = std::min(best, closest_point_on_triangle(q, P(m.tri[3 * f]), P(m.tri[3 * f + 1]), P(m.tri[3 * f + 2])).dist2);
      }
      if (std::sqrt(best) <= bound) {
        EXPECT_EQ(dist[i], std::sqrt(best)) << i;
      }
    }
    if (std::isfinite(bound)) {
      EXPECT_GT(none, 0u);
    } else {
      EXPECT_EQ(none, 0u);
    }
    EXPECT_GT(near, 0u);
  }
}
TEST_P(SceneBuilds, RaysHitNearestInEitherSense) {
  const Mesh m = test::make_box(500000, 7000000, 0, 500010, 7000010, 10);
  const MeshView mv = view(m);
  const Scene scene(mv, GetParam());
  // From inside, below the centre: nearest along +-z is the bottom face 3 m away.
  const std::vector<double> x{500005.25, 500005.25, 500020}, y{7000005.5, 7000005.5, 7000005}, z{3, 3, 5};
  std::vector<SurfacePoint> both(3), fwd(3);
  scene.ray_hits(mv, x, y, z, {0, 0, 1}, RaySense::both, both);
  EXPECT_EQ(both[0].where, Location::face);
  EXPECT_NEAR(both[0].distance, 3.0, 1e-12);
  EXPECT_EQ(both[0].point[2], 0.0);
  EXPECT_NEAR(both[0].point[0], 500005.25, 1e-9);
  scene.ray_hits(mv, x, y, z, {0, 0, 1}, RaySense::forward, fwd);
  EXPECT_NEAR(fwd[0].distance, 7.0, 1e-12);
  EXPECT_EQ(both[2].where, Location::none);  // outside the box, vertical ray misses
}

TEST(Scene, BatchesAreDeterministic) {
  const Mesh m = generate_orebody({.seed = 2, .triangles = 20000});
  const MeshView mv = view(m);
  const Scene a(mv), b(mv);
  std::vector<double> x, y, z;
  for (std::size_t i = 0; i < m.num_vertices(); i += 7) x.push_back(m.x[i] + 1.3), y.push_back(m.y[i]), z.push_back(m.z[i] - 0.7);
  std::vector<SurfacePoint> ra(x.size()), rb(x.size());
  a.closest_points(mv, x, y, z, ra);
  b.closest_points(mv, x, y, z, rb);
  for (std::size_t i = 0; i < x.size(); ++i) {
    ASSERT_EQ(ra[i].face, rb[i].face);
    ASSERT_EQ(ra[i].distance, rb[i].distance);
  }
}

TEST_P(SceneBuilds, RefitFollowsMovedVertices) {
  Mesh m = test::make_box(0, 0, 0, 1, 1, 1);
  Scene scene(view(m), GetParam());
  for (double& z : m.z) z += 10;
  scene.refit(view(m));
  const std::vector<double> x{0.5}, y{0.5}, z{12};
  std::vector<SurfacePoint> out(1);
  scene.closest_points(view(m), x, y, z, out);
  EXPECT_NEAR(out[0].distance, 1.0, 1e-12);
}

TEST(SelfIntersection, CleanOrebodyHasNone) {
  const Mesh m = generate_orebody({.seed = 5, .triangles = 50000});
  EXPECT_TRUE(self_intersections(view(m)).empty());
}

// Two unit boxes overlapping by half a side: faces 0-11 the first, 12-23 the second.
static Mesh two_overlapping_boxes() {
  Mesh a = test::make_box(0, 0, 0, 1, 1, 1);
  const Mesh b = test::make_box(0.5, 0.5, 0.5, 1.5, 1.5, 1.5);
  const auto off = static_cast<uint32_t>(a.num_vertices());
  for (std::size_t i = 0; i < b.num_vertices(); ++i) a.add_vertex(b.x[i], b.y[i], b.z[i]);
  for (uint32_t t : b.tri) a.tri.push_back(t + off);
  return a;
}

TEST(SelfIntersection, FindsCrossingBoxesAndFolds) {
  const Mesh a = two_overlapping_boxes();
  const auto pairs = self_intersections(view(a));
  EXPECT_FALSE(pairs.empty());
  for (const auto& [f, g] : pairs) {
    EXPECT_LT(f, g);
    EXPECT_LT(f, 12u);  // every pair mixes the two boxes
    EXPECT_GE(g, 12u);
  }
  // The subset form finds the same pairs for the faces of the first box.
  std::vector<uint32_t> first(12);
  for (uint32_t i = 0; i < 12; ++i) first[i] = i;
  EXPECT_EQ(self_intersections_of(view(a), first), pairs);
  // Coincident boxes at mine coordinates: duplicated faces intersect.
  Mesh c = test::make_box(500000, 7000000, 0, 500001, 7000001, 1);
  const Mesh d = c;
  const auto off2 = static_cast<uint32_t>(c.num_vertices());
  for (std::size_t i = 0; i < d.num_vertices(); ++i) c.add_vertex(d.x[i], d.y[i], d.z[i]);
  for (uint32_t t : d.tri) c.tri.push_back(t + off2);
  EXPECT_FALSE(self_intersections(view(c)).empty());
}

// Skipped faces are out of the search (a triangle repeated many times, its repeats skipped,
// gives no pairs); a raised cancel flag stops the search before any block.
TEST(SelfIntersection, SkipsFacesAndStopsWhenCancelled) {
  const Mesh a = two_overlapping_boxes();
  ASSERT_FALSE(self_intersections(view(a)).empty());
  std::vector<uint8_t> skip(a.num_faces(), 0);
  for (std::size_t f = 12; f < skip.size(); ++f) skip[f] = 1;  // the second box out
  SelfIntersectionOptions so;
  so.skip_face = skip;
  EXPECT_TRUE(self_intersections(view(a), so).empty());
  std::atomic<bool> stop{true};
  SelfIntersectionOptions sc;
  sc.cancel = &stop;
  EXPECT_TRUE(self_intersections(view(a), sc).empty());
}

// Every improper pair by brute force: all face pairs whose double boxes overlap, decided exactly.
static std::vector<std::pair<uint32_t, uint32_t>> brute_force_pairs(const Mesh& m) {
  const std::size_t nf = m.num_faces();
  std::vector<std::array<double, 6>> box(nf);
  for (std::size_t f = 0; f < nf; ++f) {
    box[f] = {INFINITY, INFINITY, INFINITY, -INFINITY, -INFINITY, -INFINITY};
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = m.tri[3 * f + k];
      const double p[3] = {m.x[v], m.y[v], m.z[v]};
      for (int a = 0; a < 3; ++a) box[f][a] = std::min(box[f][a], p[a]), box[f][a + 3] = std::max(box[f][a + 3], p[a]);
    }
  }
  std::vector<std::pair<uint32_t, uint32_t>> out;
  for (uint32_t f = 0; f < nf; ++f)
    for (uint32_t g = f + 1; g < nf; ++g) {
      bool apart = false;
      for (int a = 0; a < 3 && !apart; ++a) apart = box[f][a + 3] < box[g][a] || box[g][a + 3] < box[f][a];
      if (apart) continue;
      Vec3d tf[3], tg[3];
      uint32_t vf[3], vg[3];
      for (int k = 0; k < 3; ++k) {
        vf[k] = m.tri[3 * f + k], vg[k] = m.tri[3 * g + k];
        tf[k] = {m.x[vf[k]], m.y[vf[k]], m.z[vf[k]]};
        tg[k] = {m.x[vg[k]], m.y[vg[k]], m.z[vg[k]]};
      }
      if (faces_intersect_improperly(tf, vf, tg, vg)) out.emplace_back(f, g);
    }
  return out;
}

// The whole-mesh check skips the pairs around vertices whose fan it certifies free of
// self-intersection (kernels/spatial/fan_certificate.hpp); these meshes fold fans (vertices pushed through the surface, dents, spikes),
// pinch a vertex and duplicate faces at mine coordinates, and the check must still find exactly
// the pairs the brute force finds.
TEST(SelfIntersection, FoldedFansMatchBruteForce) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 6; ++trial) {
    Mesh m = generate_orebody({.seed = static_cast<uint64_t>(20 + trial), .triangles = 2500});
    const double edge = mean_edge_length(view(m));
    std::uniform_int_distribution<std::size_t> pick(0, m.num_vertices() - 1);
    std::normal_distribution<double> push(0.0, (0.5 + trial) * edge);
    for (int i = 0; i < 10 + 10 * trial; ++i) {
      const std::size_t v = pick(rng);
      m.x[v] += push(rng), m.y[v] += push(rng), m.z[v] += push(rng);
    }
    if (trial % 2 == 1) m.add_face(m.tri[0], m.tri[1], m.tri[2]);  // a duplicate face
    if (trial % 3 == 2) {
      // Pinch: a second fan glued at one vertex (a closed tetrahedron sharing vertex 0).
      const uint32_t s = m.tri[0], base = static_cast<uint32_t>(m.num_vertices());
      m.add_vertex(m.x[s] + edge, m.y[s], m.z[s] + 0.2 * edge);
      m.add_vertex(m.x[s], m.y[s] + edge, m.z[s] + 0.2 * edge);
      m.add_vertex(m.x[s] - edge, m.y[s] - edge, m.z[s] + 0.2 * edge);
      m.add_face(s, base, base + 1), m.add_face(s, base + 1, base + 2), m.add_face(s, base + 2, base);
      m.add_face(base, base + 2, base + 1);
    }
    const auto expected = brute_force_pairs(m);
    EXPECT_EQ(self_intersections(view(m)), expected) << "trial " << trial;
    // The resident index's region check (one query per face) finds the same pairs
    // for every face, and for a region, the pairs that touch it.
    const Scene scene(view(m));
    std::vector<uint32_t> all(m.num_faces()), half;
    for (uint32_t f = 0; f < all.size(); ++f) all[f] = f;
    for (uint32_t f = 0; f < all.size(); f += 2) half.push_back(f);
    EXPECT_EQ(scene.intersecting_pairs(view(m), all), expected) << "trial " << trial;
    std::vector<std::pair<uint32_t, uint32_t>> touching;
    for (const auto& pr : expected)
      if (pr.first % 2 == 0 || pr.second % 2 == 0) touching.push_back(pr);
    EXPECT_EQ(scene.intersecting_pairs(view(m), half), touching) << "trial " << trial;
    EXPECT_EQ(self_intersections_of(view(m), half), touching) << "trial " << trial;
    if (trial % 2 == 0 && trial % 3 != 2) {
      // With the fans certified from the corner table (as the update does on a manifold
      // without pinched vertices), the pairs through certified corners are skipped and the
      // answer stays the same.
      const CornerTable ct = build_corner_table(m.tri, m.num_vertices());
      IndexScratch cert;
      cert.ensure(m.num_vertices());
      std::size_t certified = 0;
      for (uint32_t v = 0; v < m.num_vertices(); ++v) {
        uint32_t na[kMaxCertifiedFan], nb[kMaxCertifiedFan], k = 0;
        bool fits = true;
        for_each_fan_corner(ct, v, [&](uint32_t c) {
          if (k == kMaxCertifiedFan) fits = false;
          else na[k] = m.tri[next_corner(c)], nb[k] = m.tri[prev_corner(c)], ++k;
        });
        const bool ok = fits && fan_certified(view(m), v, na, nb, k);
        cert.set(v, ok ? 1 : 0);
        certified += ok ? 1 : 0;
      }
      EXPECT_GT(certified, m.num_vertices() / 2);
      EXPECT_EQ(scene.intersecting_pairs(view(m), half, &cert), touching) << "trial " << trial;
      EXPECT_EQ(scene.intersecting_pairs(view(m), all, &cert), expected) << "trial " << trial;
    }
    if (trial >= 2) {
      EXPECT_FALSE(expected.empty()) << "trial " << trial << " should fold something";
    }
  }
  // The clean lens: nothing found (and nothing by brute force either).
  const Mesh clean = generate_orebody({.seed = 3, .triangles = 2500});
  EXPECT_TRUE(brute_force_pairs(clean).empty());
  EXPECT_TRUE(self_intersections(view(clean)).empty());
}

// Faces that only touch, at mine coordinates: a spike whose tip lies exactly on a flat face, and
// a face whose edge lies exactly in another's plane. Their boxes meet in one plane only, so a
// float box rounded the wrong way on either side would lose the pair.
TEST(SelfIntersection, TouchingFacesAtMineCoordinatesAreFound) {
  for (double z0 : {0.1, 1234.5678901, -987.654321}) {
    Mesh m;
    const double x0 = 500000.3, y0 = 7000000.7;
    m.add_vertex(x0, y0, z0), m.add_vertex(x0 + 3, y0, z0), m.add_vertex(x0, y0 + 3, z0);  // flat face
    m.add_face(0, 1, 2);
    // Spike with its tip exactly on the flat face (a point strictly inside it).
    m.add_vertex(x0 + 0.5, y0 + 0.4, z0);
    m.add_vertex(x0 + 0.2, y0 + 0.1, z0 + 1), m.add_vertex(x0 + 0.9, y0 + 1.3, z0 + 1.5);
    m.add_face(3, 4, 5);
    // A face standing on the flat one's plane from below, edge in the plane.
    m.add_vertex(x0 + 1.0, y0 + 0.25, z0), m.add_vertex(x0 + 0.25, y0 + 1.0, z0), m.add_vertex(x0 + 0.6, y0 + 0.6, z0 - 2);
    m.add_face(6, 7, 8);
    const auto expected = brute_force_pairs(m);
    ASSERT_EQ(expected.size(), 2u) << "z0 " << z0;
    EXPECT_EQ(self_intersections(view(m)), expected) << "z0 " << z0;
    const std::vector<uint32_t> flat{0};
    EXPECT_EQ(self_intersections_of(view(m), flat), expected) << "z0 " << z0;
  }
}

// The box tree's float frame on meshes that strain it: every vertex at one point (zero-extent
// boxes, equal Morton codes), and coordinates so large that x - origin overflows float to
// infinity. The answer must still be the brute force's.
TEST(SelfIntersection, DegenerateAndExtremeCoordinatesMatchBruteForce) {
  Mesh point;
  for (int i = 0; i < 40; ++i) point.add_vertex(500000.25, 7000000.5, 120.0);
  for (uint32_t i = 0; i + 2 < 40; i += 3) point.add_face(i, i + 1, i + 2);
  EXPECT_EQ(self_intersections(view(point)), brute_force_pairs(point));

  Mesh huge = test::make_box(-1e300, -1e300, -1e300, 1e300, 1e300, 1e300);
  const Mesh inner = test::make_box(-1, -1, -1, 1e299, 1e299, 1e299);
  const auto off = static_cast<uint32_t>(huge.num_vertices());
  for (std::size_t i = 0; i < inner.num_vertices(); ++i) huge.add_vertex(inner.x[i], inner.y[i], inner.z[i]);
  for (uint32_t t : inner.tri) huge.tri.push_back(t + off);
  // A face crossing the big box's +x side.
  const auto b = static_cast<uint32_t>(huge.num_vertices());
  huge.add_vertex(5e299, 0, 0), huge.add_vertex(2e300, 1e299, 0), huge.add_vertex(2e300, -1e299, 1e299);
  huge.add_face(b, b + 1, b + 2);
  const auto expected = brute_force_pairs(huge);
  EXPECT_FALSE(expected.empty());
  EXPECT_EQ(self_intersections(view(huge)), expected);
}

TEST_P(SceneBuilds, PatchedIndexAnswersLikeAFreshOne) {
  Mesh m = generate_orebody({.seed = 12, .triangles = 20000});
  Scene patched(view(m), GetParam());
  // Move a cap of vertices outward and split some faces, as an update does.
  std::vector<uint32_t> changed;
  std::vector<uint8_t> moved(m.num_vertices(), 0);
  for (std::size_t v = 0; v < m.num_vertices(); ++v)
    if (m.z[v] > 320) m.z[v] += 7.5, moved[v] = 1;
  const std::size_t nf = m.num_faces();
  for (std::size_t f = 0; f < nf; ++f) {
    const uint32_t a = m.tri[3 * f], b = m.tri[3 * f + 1], c = m.tri[3 * f + 2];
    if (moved[a] || moved[b] || moved[c]) changed.push_back(static_cast<uint32_t>(f));
  }
  for (std::size_t f = 0; f < 500; f += 5) {  // face splits at centroids
    const uint32_t a = m.tri[3 * f], b = m.tri[3 * f + 1], c = m.tri[3 * f + 2];
    const auto w = static_cast<uint32_t>(m.num_vertices());
    m.add_vertex((m.x[a] + m.x[b] + m.x[c]) / 3, (m.y[a] + m.y[b] + m.y[c]) / 3, (m.z[a] + m.z[b] + m.z[c]) / 3);
    m.tri[3 * f + 2] = w;
    m.add_face(b, c, w);
    m.add_face(c, a, w);
    changed.push_back(static_cast<uint32_t>(f));
    changed.push_back(static_cast<uint32_t>(m.num_faces() - 2));
    changed.push_back(static_cast<uint32_t>(m.num_faces() - 1));
  }
  std::sort(changed.begin(), changed.end());
  changed.erase(std::unique(changed.begin(), changed.end()), changed.end());
  patched.update(view(m), changed);
  const Scene fresh(view(m));
  std::vector<double> x, y, z;
  for (std::size_t v = 0; v < m.num_vertices(); v += 3) x.push_back(m.x[v] + 0.7), y.push_back(m.y[v] - 0.4), z.push_back(m.z[v] + 2.1);
  std::vector<SurfacePoint> a(x.size()), b(x.size());
  patched.closest_points(view(m), x, y, z, a);
  fresh.closest_points(view(m), x, y, z, b);
  for (std::size_t i = 0; i < x.size(); ++i) {
    ASSERT_EQ(a[i].face, b[i].face) << i;
    ASSERT_EQ(a[i].distance, b[i].distance) << i;
  }
  patched.ray_hits(view(m), x, y, z, {0.1, 0.0, 1.0}, RaySense::both, a);
  fresh.ray_hits(view(m), x, y, z, {0.1, 0.0, 1.0}, RaySense::both, b);
  for (std::size_t i = 0; i < x.size(); ++i) {
    ASSERT_EQ(a[i].face, b[i].face) << i;
    ASSERT_EQ(a[i].distance, b[i].distance) << i;
  }
}

// Rays through the shared vertices and edges of a jittered grid at mine coordinates all hit, at
// the right height, in every build (the compact build's leaves test faces in double, with a
// slack so that a ray through an edge cannot miss both of its faces by a rounding).
TEST_P(SceneBuilds, RaysThroughEdgesAndVerticesAlwaysHit) {
  Mesh m;
  const int n = 30;
  auto px = [](int i, int j) { return 500000.37 + 1.1 * i + 0.013 * std::sin(1.7 * i + 0.3 * j); };
  auto py = [](int i, int j) { return 7000000.91 + 0.9 * j + 0.011 * std::cos(0.9 * i - 1.3 * j); };
  auto pz = [](int i, int j) { return 212.5 + 0.01 * i - 0.02 * j + 0.07 * std::sin(0.5 * i * j); };
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.add_vertex(px(i, j), py(i, j), pz(i, j));
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const auto v = static_cast<uint32_t>(j * (n + 1) + i);
      m.add_face(v, v + 1, v + n + 2);
      m.add_face(v, v + n + 2, v + n + 1);
    }
  const MeshView mv = view(m);
  const Scene scene(mv, GetParam());
  std::vector<double> x, y, z, h;
  for (int j = 1; j < n; ++j)
    for (int i = 1; i < n; ++i) {
      // the vertex, points along its edge to (i + 1, j) and along its diagonal to (i + 1, j + 1)
      x.push_back(px(i, j)), y.push_back(py(i, j)), z.push_back(300), h.push_back(pz(i, j));
      for (double t : {0.5, 1.0 / 3.0, 0.7}) {
        x.push_back((1 - t) * px(i, j) + t * px(i + 1, j)), y.push_back((1 - t) * py(i, j) + t * py(i + 1, j));
        z.push_back(300), h.push_back((1 - t) * pz(i, j) + t * pz(i + 1, j));
        x.push_back((1 - t) * px(i, j) + t * px(i + 1, j + 1)), y.push_back((1 - t) * py(i, j) + t * py(i + 1, j + 1));
        z.push_back(300), h.push_back((1 - t) * pz(i, j) + t * pz(i + 1, j + 1));
      }
    }
  std::vector<SurfacePoint> out(x.size());
  scene.ray_hits(mv, x, y, z, {0, 0, -1}, RaySense::forward, out);
  for (std::size_t q = 0; q < x.size(); ++q) {
    ASSERT_NE(out[q].where, Location::none) << "ray " << q << " missed";
    EXPECT_NEAR(out[q].point[2], h[q], 1e-7) << q;
    EXPECT_NEAR(out[q].distance, 300 - h[q], 1e-7) << q;
  }
}

// The region check against the resident index finds the pairs the whole-mesh check finds, in
// every build: a fold pushed through the other side of a thin orebody.
TEST_P(SceneBuilds, RegionPairsMatchTheWholeMeshCheck) {
  Mesh m = generate_orebody({.seed = 5, .triangles = 6000});
  double zmin = INFINITY, zmax = -INFINITY;
  for (double z : m.z) zmin = std::min(zmin, z), zmax = std::max(zmax, z);
  const double mid = 0.5 * (zmin + zmax);
  std::vector<uint32_t> region;
  // Push the top's highest vertices far down, through the bottom.
  std::vector<uint8_t> moved(m.num_vertices(), 0);
  for (std::size_t v = 0; v < m.num_vertices(); ++v)
    if (m.z[v] > zmax - 0.1 * (zmax - zmin)) m.z[v] = zmin - 0.2 * (mid - zmin), moved[v] = 1;
  for (std::size_t f = 0; f < m.num_faces(); ++f)
    if (moved[m.tri[3 * f]] || moved[m.tri[3 * f + 1]] || moved[m.tri[3 * f + 2]]) region.push_back(static_cast<uint32_t>(f));
  ASSERT_FALSE(region.empty());
  const Scene scene(view(m), GetParam());
  auto pairs = scene.intersecting_pairs(view(m), region);
  std::vector<std::pair<uint32_t, uint32_t>> expected;
  std::vector<uint8_t> in_region(m.num_faces(), 0);
  for (uint32_t f : region) in_region[f] = 1;
  for (const auto& pr : self_intersections(view(m)))
    if (in_region[pr.first] || in_region[pr.second]) expected.push_back(pr);
  ASSERT_FALSE(expected.empty());
  EXPECT_EQ(pairs, expected);
}
