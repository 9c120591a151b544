// Constrained simplification (Li et al. 2021 section 2.5; quadric-error edge collapse): face
// targets, locked vertices keeping their bits, closed manifolds staying valid solids, no
// self-intersections, the error bound against the measured two-sided distance, determinism
// across thread counts, borders and features, real data, bad input and the CLI.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "engine/src/mesh_view.hpp"
#include "kernels/simplify/qem.hpp"
#include "kernels/spatial/scene.hpp"
#include "lode/check.hpp"
#include "lode/error.hpp"
#include "lode/generate.hpp"
#include "lode/io.hpp"
#include "lode/repair.hpp"
#include "lode/simplify.hpp"
#include "support/test_support.hpp"

using namespace lode;

namespace {

Mesh orebody(std::size_t triangles, uint64_t seed = 1) {
  GenerateParams g;
  g.seed = seed;
  g.triangles = triangles;
  return generate_orebody(g);
}

Polylines surface_lines(std::size_t triangles, uint64_t seed = 1) {
  GenerateParams g;
  g.seed = seed;
  g.triangles = triangles;
  GenerateLinesParams l;
  l.sections = 2;
  l.open_lines = 3;
  l.crossing_pairs = 1;
  l.offset = 0.0;
  l.points_per_line = 120;
  return generate_control_lines(g, l);
}

// Input vertices within d of a polyline, by brute force (independent of the kernel's grid).
std::vector<uint8_t> near_lines(const Mesh& m, const Polylines& p, double d) {
  std::vector<std::array<std::array<double, 3>, 2>> seg;
  for (std::size_t l = 0; l < p.num_polylines(); ++l) {
    const uint32_t b = p.start[l], e = p.start[l + 1];
    for (uint32_t i = b; i + 1 < e; ++i)
      seg.push_back({{{p.x[i], p.y[i], p.z[i]}, {p.x[i + 1], p.y[i + 1], p.z[i + 1]}}});
    if (p.closed[l] && e - b >= 3) seg.push_back({{{p.x[e - 1], p.y[e - 1], p.z[e - 1]}, {p.x[b], p.y[b], p.z[b]}}});
  }
  std::vector<uint8_t> out(m.num_vertices(), 0);
  for (std::size_t v = 0; v < m.num_vertices(); ++v) {
    for (const auto& s : seg) {
      const double ab[3] = {s[1][0] - s[0][0], s[1][1] - s[0][1], s[1][2] - s[0][2]};
      const double ap[3] = {m.x[v] - s[0][0], m.y[v] - s[0][1], m.z[v] - s[0][2]};
      const double l2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
      const double t = l2 > 0 ? std::clamp((ap[0] * ab[0] + ap[1] * ab[1] + ap[2] * ab[2]) / l2, 0.0, 1.0) : 0.0;
      const double dx = ap[0] - t * ab[0], dy = ap[1] - t * ab[1], dz = ap[2] - t * ab[2];
      if (dx * dx + dy * dy + dz * dz <= d * d) {
        out[v] = 1;
        break;
      }
    }
  }
  return out;
}

// Largest distance from the vertices and face centroids of `from` to the surface `to`.
double one_sided_distance(const Mesh& from, const Mesh& to) {
  std::vector<double> x(from.x), y(from.y), z(from.z);
  for (std::size_t f = 0; f < from.num_faces(); ++f) {
    const uint32_t a = from.tri[3 * f], b = from.tri[3 * f + 1], c = from.tri[3 * f + 2];
    x.push_back((from.x[a] + from.x[b] + from.x[c]) / 3);
    y.push_back((from.y[a] + from.y[b] + from.y[c]) / 3);
    z.push_back((from.z[a] + from.z[b] + from.z[c]) / 3);
  }
  const kernels::Scene scene(view(to));
  std::vector<kernels::SurfacePoint> sp(x.size());
  scene.closest_points(view(to), x, y, z, sp);
  double worst = 0;
  for (const auto& p : sp) worst = std::max(worst, p.distance);
  return worst;
}
double two_sided_distance(const Mesh& a, const Mesh& b) {
  return std::max(one_sided_distance(a, b), one_sided_distance(b, a));
}

// A cube of side `size` at mine coordinates, each face an n x n grid of squares split in two,
// outward-oriented, vertices shared along the edges.
Mesh subdivided_cube(int n, double size) {
  const double o[3] = {500000.25, 7000000.5, 120.0};
  Mesh m;
  std::map<std::array<int, 3>, uint32_t> ids;
  const auto vid = [&](std::array<int, 3> g) {
    auto [it, fresh] = ids.emplace(g, static_cast<uint32_t>(m.num_vertices()));
    if (fresh) m.add_vertex(o[0] + size * g[0] / n, o[1] + size * g[1] / n, o[2] + size * g[2] / n);
    return it->second;
  };
  // For each axis and side: the two in-plane axes in an order that makes (u x v) point outward.
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      int u = (axis + 1) % 3, v = (axis + 2) % 3;
      if (side == 0) std::swap(u, v);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          const auto at = [&](int a, int b) {
            std::array<int, 3> g{};
            g[axis] = side * n;
            g[u] = a;
            g[v] = b;
            return vid(g);
          };
          const uint32_t p00 = at(i, j), p10 = at(i + 1, j), p11 = at(i + 1, j + 1), p01 = at(i, j + 1);
          m.add_face(p00, p10, p11);
          m.add_face(p00, p11, p01);
        }
    }
  return m;
}

// An open flat square sheet, n x n squares split in two, at mine coordinates.
Mesh sheet(int n, double size) {
  Mesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.add_vertex(500000.0 + size * i / n, 7000000.0 + size * j / n, 50.0);
  const auto at = [&](int i, int j) { return static_cast<uint32_t>(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.add_face(at(i, j), at(i + 1, j), at(i + 1, j + 1));
      m.add_face(at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
  return m;
}

void expect_valid_solid(const Mesh& m) {
  const CheckReport c = check(m);
  EXPECT_TRUE(c.valid) << "border " << c.border_edges << ", non-manifold " << c.non_manifold_edges << "/"
                       << c.non_manifold_vertices << ", degenerate " << c.degenerate_faces << ", duplicate "
                       << c.duplicate_faces << ", self-intersecting pairs " << c.self_intersecting_pairs;
  EXPECT_TRUE(c.closed);
  EXPECT_TRUE(c.manifold);
  EXPECT_TRUE(c.oriented);
  EXPECT_EQ(c.self_intersecting_pairs, 0u);
}

// Every locked input vertex maps to an output vertex at exactly its position, and no two
// locked vertices share one.
void expect_locked_kept(const Mesh& in, const SimplifyResult& r, const std::vector<uint8_t>& locked) {
  std::set<uint32_t> seen;
  std::size_t n = 0;
  for (std::size_t v = 0; v < in.num_vertices(); ++v) {
    if (!locked[v]) continue;
    ++n;
    const uint32_t o = r.vertex_map[v];
    ASSERT_LT(o, r.mesh.num_vertices()) << "locked vertex " << v << " was removed";
    EXPECT_EQ(r.mesh.x[o], in.x[v]);
    EXPECT_EQ(r.mesh.y[o], in.y[v]);
    EXPECT_EQ(r.mesh.z[o], in.z[v]);
    EXPECT_TRUE(seen.insert(o).second) << "two locked vertices merged at output vertex " << o;
  }
  EXPECT_GT(n, 0u);
}

}  // namespace

TEST(Simplify, GeneratedOrebodyReachesTheTargetAndStaysAValidSolid) {
  const Mesh m = orebody(60000);
  SimplifyParams p;
  p.ratio = 0.1;
  const SimplifyResult r = simplify(m, p);
  const SimplifyReport& rep = r.report;
  EXPECT_EQ(rep.input_faces, m.num_faces());
  EXPECT_EQ(rep.output_faces, r.mesh.num_faces());
  EXPECT_EQ(rep.output_vertices, r.mesh.num_vertices());
  EXPECT_EQ(rep.target_faces, static_cast<std::size_t>(std::llround(0.1 * static_cast<double>(m.num_faces()))));
  EXPECT_TRUE(rep.target_reached);
  EXPECT_LE(rep.output_faces, rep.target_faces);
  EXPECT_GE(static_cast<double>(rep.output_faces), 0.97 * static_cast<double>(rep.target_faces));
  EXPECT_EQ(rep.collapses, (m.num_faces() - rep.output_faces) / 2);  // closed: two faces per collapse
  EXPECT_GT(rep.max_error, 0.0);
  expect_valid_solid(r.mesh);
  const double v0 = check(m).volume, v1 = check(r.mesh).volume;
  EXPECT_NEAR(v1 / v0, 1.0, 0.01);
  // The vertex map points into the output, and output vertices are images of input vertices.
  std::vector<uint8_t> hit(r.mesh.num_vertices(), 0);
  for (uint32_t o : r.vertex_map) {
    ASSERT_LT(o, r.mesh.num_vertices());
    hit[o] = 1;
  }
  EXPECT_TRUE(std::all_of(hit.begin(), hit.end(), [](uint8_t h) { return h != 0; }));
  // Timings name the stages and end with the total.
  ASSERT_FALSE(rep.timings_s.empty());
  EXPECT_EQ(rep.timings_s.back().first, "total");
}

TEST(Simplify, VerticesNearTheLockLinesKeepTheirBitsAndSurvive) {
  const Mesh m = orebody(40000);
  SimplifyParams p;
  p.ratio = 0.1;
  p.lock_lines = surface_lines(40000);
  p.lock_distance = 6.0;
  const SimplifyResult r = simplify(m, p);
  const std::vector<uint8_t> locked = near_lines(m, p.lock_lines, p.lock_distance);
  EXPECT_EQ(r.report.locked_by_lines, static_cast<std::size_t>(std::count(locked.begin(), locked.end(), 1)));
  EXPECT_GT(r.report.locked_by_lines, 500u);
  expect_locked_kept(m, r, locked);
  expect_valid_solid(r.mesh);
  EXPECT_TRUE(r.report.target_reached) << r.report.output_faces << " faces for a target of " << r.report.target_faces;
}

TEST(Simplify, GivenLocksAndCollapsesIntoLockedVertices) {
  const Mesh m = orebody(20000, 3);
  SimplifyParams p;
  p.ratio = 0.2;
  p.lock_vertices.assign(m.num_vertices(), 0);
  for (std::size_t v = 0; v < m.num_vertices(); v += 11) p.lock_vertices[v] = 1;
  const SimplifyResult r = simplify(m, p);
  EXPECT_EQ(r.report.locked_given, (m.num_vertices() + 10) / 11);
  expect_locked_kept(m, r, p.lock_vertices);
  expect_valid_solid(r.mesh);
  // Some unlocked vertices merged into locked ones (the locked end keeps its place).
  std::size_t into_locked = 0;
  std::vector<uint32_t> locked_at(r.mesh.num_vertices(), 0xFFFFFFFFu);
  for (std::size_t v = 0; v < m.num_vertices(); ++v)
    if (p.lock_vertices[v]) locked_at[r.vertex_map[v]] = static_cast<uint32_t>(v);
  for (std::size_t v = 0; v < m.num_vertices(); ++v)
    if (!p.lock_vertices[v] && locked_at[r.vertex_map[v]] != 0xFFFFFFFFu) ++into_locked;
  EXPECT_GT(into_locked, 100u);
}

TEST(Simplify, ErrorBoundAgainstTheMeasuredTwoSidedDistance) {
  const Mesh m = orebody(30000, 2);
  for (double bound : {0.2, 1.0}) {
    SimplifyParams p;
    p.max_error = bound;  // no face target: as far as the bound allows
    const SimplifyResult r = simplify(m, p);
    EXPECT_EQ(r.report.target_faces, 0u);
    EXPECT_TRUE(r.report.target_reached);
    EXPECT_LE(r.report.max_error, bound);
    EXPECT_LT(r.report.output_faces, m.num_faces() / 2) << "bound " << bound;
    EXPECT_GT(r.report.refused_error, 0u);
    expect_valid_solid(r.mesh);
    // The quadric error is an RMS distance to the planes merged into a vertex, not a Hausdorff
    // bound; the measured two-sided distance stays within a small multiple of it.
    const double d = two_sided_distance(m, r.mesh);
    EXPECT_LE(d, 3.0 * bound) << "bound " << bound << ": measured " << d;
    RecordProperty("two_sided_distance_for_bound_" + std::to_string(bound), std::to_string(d));
  }
}

TEST(Simplify, TheSameBitsWithOneAndTwoThreads) {
  const Mesh m = orebody(30000, 5);
  SimplifyParams p;
  p.ratio = 0.15;
  p.lock_lines = surface_lines(30000, 5);
  p.lock_distance = 4.0;
  const auto run = [&](int threads) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
    return simplify(m, p);
  };
  const SimplifyResult a = run(1), b = run(2);
  EXPECT_TRUE(a.mesh == b.mesh);
  EXPECT_EQ(a.vertex_map, b.vertex_map);
  EXPECT_EQ(a.report.collapses, b.report.collapses);
  EXPECT_EQ(a.report.rounds, b.report.rounds);
  EXPECT_EQ(a.report.refused_flip, b.report.refused_flip);
  EXPECT_EQ(a.report.refused_self_intersection, b.report.refused_self_intersection);
  EXPECT_EQ(a.report.max_error, b.report.max_error);
}

TEST(Simplify, CubeEdgesAndCornersStayExact) {
  const double size = 10.0;
  const Mesh m = subdivided_cube(12, size);
  SimplifyParams p;
  p.ratio = 0.05;
  const SimplifyResult r = simplify(m, p);
  const double lo[3] = {500000.25, 7000000.5, 120.0};
  const double hi[3] = {lo[0] + size, lo[1] + size, lo[2] + size};
  // Vertices on the cube's edges (two coordinates at a bound) are feature vertices: kept exactly.
  std::vector<uint8_t> on_edge(m.num_vertices(), 0);
  for (std::size_t v = 0; v < m.num_vertices(); ++v) {
    const double c[3] = {m.x[v], m.y[v], m.z[v]};
    int at_bound = 0;
    for (int k = 0; k < 3; ++k) at_bound += (c[k] == lo[k] || c[k] == hi[k]) ? 1 : 0;
    on_edge[v] = at_bound >= 2 ? 1 : 0;
  }
  EXPECT_EQ(r.report.locked_features, static_cast<std::size_t>(std::count(on_edge.begin(), on_edge.end(), 1)));
  expect_locked_kept(m, r, on_edge);
  // Every output vertex still lies exactly on a face plane of the cube, the solid is valid and
  // its volume is the cube's.
  for (std::size_t v = 0; v < r.mesh.num_vertices(); ++v) {
    const double c[3] = {r.mesh.x[v], r.mesh.y[v], r.mesh.z[v]};
    int at_bound = 0;
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE(c[k], lo[k]);
      EXPECT_LE(c[k], hi[k]);
      at_bound += (c[k] == lo[k] || c[k] == hi[k]) ? 1 : 0;
    }
    EXPECT_GE(at_bound, 1) << "output vertex " << v << " left the cube's surface";
  }
  expect_valid_solid(r.mesh);
  EXPECT_NEAR(check(r.mesh).volume, size * size * size, 1e-6);
  EXPECT_LT(r.report.output_faces, m.num_faces() / 3);  // the flat face interiors went
}

TEST(Simplify, OpenSheetKeepsItsBorder) {
  const Mesh m = sheet(30, 100.0);
  const CheckReport before = check(m);
  SimplifyParams p;
  p.ratio = 0.2;
  const SimplifyResult r = simplify(m, p);
  EXPECT_EQ(r.report.locked_borders, 4u * 30u);
  std::vector<uint8_t> border(m.num_vertices(), 0);
  for (const auto& [a, b] : before.border_edge_list) border[a] = border[b] = 1;
  // (check lists at most 100 border edges; the sheet has 120, so mark the rest by position)
  for (std::size_t v = 0; v < m.num_vertices(); ++v)
    if (m.x[v] == 500000.0 || m.x[v] == 500100.0 || m.y[v] == 7000000.0 || m.y[v] == 7000100.0) border[v] = 1;
  expect_locked_kept(m, r, border);
  const CheckReport after = check(r.mesh);
  EXPECT_EQ(after.border_edges, before.border_edges);
  EXPECT_TRUE(after.manifold);
  EXPECT_EQ(after.self_intersecting_pairs, 0u);
  EXPECT_EQ(after.degenerate_faces, 0u);
  EXPECT_NEAR(after.area, before.area, 1e-6 * before.area);
  EXPECT_LE(r.report.output_faces, r.report.target_faces + 2);

  // Free borders: vertices slide along the border (constraint planes), the sheet stays flat,
  // manifold and open, with fewer border edges.
  p.lock_borders = false;
  const SimplifyResult f = simplify(m, p);
  const CheckReport free = check(f.mesh);
  EXPECT_TRUE(free.manifold);
  EXPECT_EQ(free.self_intersecting_pairs, 0u);
  EXPECT_EQ(free.boundary_loops, 1u);
  EXPECT_LT(free.border_edges, before.border_edges);
  for (std::size_t v = 0; v < f.mesh.num_vertices(); ++v) EXPECT_EQ(f.mesh.z[v], 50.0);
  EXPECT_NEAR(free.area, before.area, 0.02 * before.area);
}

namespace {

// A hollow lens: an outer shell of `outer` triangles and an inner one 1 m inside it, of `inner`
// triangles, facing the cavity.
Mesh nested_shells(std::size_t outer, std::size_t inner) {
  GenerateParams g;
  g.triangles = outer;
  g.bump = 0.0;
  Mesh m = generate_orebody(g);
  GenerateParams h = g;
  h.triangles = inner;
  h.semi_x -= 1.0, h.semi_y -= 1.0, h.semi_z -= 1.0;
  const Mesh in = generate_orebody(h);
  const auto off = static_cast<uint32_t>(m.num_vertices());
  for (std::size_t v = 0; v < in.num_vertices(); ++v) m.add_vertex(in.x[v], in.y[v], in.z[v]);
  for (std::size_t f = 0; f < in.num_faces(); ++f) m.add_face(in.tri[3 * f] + off, in.tri[3 * f + 2] + off, in.tri[3 * f + 1] + off);
  return m;
}

// Simplifying the outer shell cuts chords inward by more than the gap, through the inner shell,
// unless every collapse is tested exactly against the faces near it: with the tests the result
// is a valid solid and refusals were needed; without them it pierces the inner shell.
void expect_the_tests_keep_the_shells_apart(const Mesh& m, double ratio, std::size_t min_refused) {
  ASSERT_TRUE(check(m).valid);
  SimplifyParams p;
  p.ratio = ratio;
  p.feature_angle_deg = 180;  // the rim is sharp; let it simplify too
  const SimplifyResult r = simplify(m, p);
  EXPECT_GT(r.report.refused_self_intersection, min_refused);
  EXPECT_TRUE(r.report.target_reached);
  expect_valid_solid(r.mesh);
  p.check_self_intersections = false;
  const SimplifyResult u = simplify(m, p);
  EXPECT_GT(check(u.mesh).self_intersecting_pairs, min_refused);
}

}  // namespace

TEST(Simplify, NestedShellsNeedTheSelfIntersectionTests) {
  expect_the_tests_keep_the_shells_apart(nested_shells(20000, 20000), 0.05, 100);
}

TEST(Simplify, NestedShellsOfDifferentSizesNeedTheSelfIntersectionTests) {
  // A coarse inner shell: its faces are several times wider than the face grid's cells (sized
  // by the mean edge, which the fine outer shell sets), so the grid keeps them as wide entries
  // in every cell they meet; the collapses of the outer shell must still see them.
  expect_the_tests_keep_the_shells_apart(nested_shells(20000, 1500), 0.08, 20);
}

TEST(Simplify, SameFacingNestedShellsAreKeptApartToo) {
  // Both shells face outwards (not a solid with a cavity): over the top, every face near a
  // collapse of the outer shell faces up, so only the shells being different components keeps
  // the one-sheet proof from standing in for the tests there.
  Mesh m = nested_shells(20000, 20000);
  const std::size_t half = m.num_faces() / 2;
  for (std::size_t f = half; f < m.num_faces(); ++f) std::swap(m.tri[3 * f + 1], m.tri[3 * f + 2]);
  ASSERT_EQ(check(m).self_intersecting_pairs, 0u);
  SimplifyParams p;
  p.ratio = 0.05;
  p.feature_angle_deg = 180;
  const SimplifyResult r = simplify(m, p);
  EXPECT_GT(r.report.refused_self_intersection, 100u);
  EXPECT_EQ(check(r.mesh).self_intersecting_pairs, 0u);
}

TEST(Simplify, ShellsJoinedByATunnelAreOneComponentAndKeptApart) {
  // The hollow lens with a tunnel through its wall at the top: one closed, embedded component,
  // so only which way the faces face (the outer shell up, the cavity's roof down) keeps the
  // one-sheet proof from standing in for the tests where the two shells are close.
  Mesh m = nested_shells(20000, 20000);
  const std::size_t half = m.num_faces() / 2;
  std::size_t top = 0;  // the outer face highest up; the inner shell has the same grid
  const auto zc = [&](std::size_t f) { return m.z[m.tri[3 * f]] + m.z[m.tri[3 * f + 1]] + m.z[m.tri[3 * f + 2]]; };
  for (std::size_t f = 0; f < half; ++f)
    if (zc(f) > zc(top)) top = f;
  const uint32_t a = m.tri[3 * top], b = m.tri[3 * top + 1], c = m.tri[3 * top + 2];
  const uint32_t in = static_cast<uint32_t>(half + top);
  const uint32_t a2 = m.tri[3 * in], c2 = m.tri[3 * in + 1], b2 = m.tri[3 * in + 2];  // reversed
  Mesh t;
  t.x = m.x, t.y = m.y, t.z = m.z;
  for (std::size_t f = 0; f < m.num_faces(); ++f)
    if (f != top && f != in) t.add_face(m.tri[3 * f], m.tri[3 * f + 1], m.tri[3 * f + 2]);
  for (const auto& [p0, p1, q0, q1] : {std::array{a, b, a2, b2}, std::array{b, c, b2, c2}, std::array{c, a, c2, a2}}) {
    t.add_face(p0, p1, q1);
    t.add_face(p0, q1, q0);
  }
  const CheckReport before = check(t);
  ASSERT_TRUE(before.valid);
  ASSERT_EQ(before.components, 1u);
  SimplifyParams p;
  p.ratio = 0.05;
  p.feature_angle_deg = 180;
  const SimplifyResult r = simplify(t, p);
  EXPECT_GT(r.report.refused_self_intersection, 100u);
  expect_valid_solid(r.mesh);
}

// The kernel on an orebody at mine coordinates with locks, with and without the one-sheet proof.
struct ProofRun {
  kernels::QemResult with, without;
};
ProofRun run_with_and_without_the_proof(const Mesh& m, std::size_t faces, const std::vector<uint8_t>& locked) {
  kernels::QemParams p;
  p.target_faces = faces;
  ProofRun r{kernels::simplify_qem(view(m), locked, p), {}};
  p.one_sheet_proof = false;
  r.without = kernels::simplify_qem(view(m), locked, p);
  return r;
}

// Both decide exactly, so the output is the same bits (and a valid solid).
void expect_the_same_bits(const ProofRun& r) {
  EXPECT_TRUE(r.with.x == r.without.x && r.with.y == r.without.y && r.with.z == r.without.z);
  EXPECT_EQ(r.with.tri, r.without.tri);
  EXPECT_EQ(r.with.stats.refused_self_intersection, r.without.stats.refused_self_intersection);
  EXPECT_EQ(r.without.stats.one_sheet_proofs, 0u);
  Mesh out;
  out.x = r.with.x, out.y = r.with.y, out.z = r.with.z, out.tri = r.with.tri;
  expect_valid_solid(out);
}

TEST(Simplify, TheOneSheetProofGivesTheVerdictsOfTheTests) {
  // Both decide exactly, so the output is the same bits; the proof must also do the work.
  const Mesh m = orebody(100000, 3);
  const ProofRun r = run_with_and_without_the_proof(m, 10000, near_lines(m, surface_lines(m.num_faces()), 4.0));
  expect_the_same_bits(r);
  EXPECT_GT(r.with.stats.one_sheet_proofs, r.with.stats.collapses / 2);
}

TEST(Simplify, TheOneSheetProofGivesTheVerdictsOfTheTestsOnRealData) {
  // The Babbitt wireframe, repaired into a closed manifold: sharp features, thin parts and
  // faces of every direction, so the proof stands in for fewer of the tests (11,988 of 25,498
  // collapses here); the rest are tested, with the same verdicts.
  const RepairResult fixed = repair(io::read_mesh(test::real_path("babbitt/Mpz.stl")));
  ASSERT_TRUE(check(fixed.mesh).valid);
  const ProofRun r = run_with_and_without_the_proof(fixed.mesh, fixed.mesh.num_faces() / 5,
                                                    std::vector<uint8_t>(fixed.mesh.num_vertices(), 0));
  expect_the_same_bits(r);
  EXPECT_GT(r.with.stats.one_sheet_proofs, r.with.stats.collapses / 4);
}

// The kernel with and without compaction (renumbering the live vertices and faces densely):
// the same collapses, so the same bits, the input-to-output vertex map included.
void expect_compaction_changes_no_bit(const Mesh& m, std::size_t faces, const std::vector<uint8_t>& locked) {
  kernels::QemParams p;
  p.target_faces = faces;
  const kernels::QemResult with = kernels::simplify_qem(view(m), locked, p);
  p.compact = false;
  const kernels::QemResult without = kernels::simplify_qem(view(m), locked, p);
  EXPECT_GT(with.stats.compactions, 0u);
  EXPECT_EQ(without.stats.compactions, 0u);
  EXPECT_TRUE(with.x == without.x && with.y == without.y && with.z == without.z);
  EXPECT_EQ(with.tri, without.tri);
  EXPECT_EQ(with.vertex_map, without.vertex_map);
  EXPECT_EQ(with.stats.collapses, without.stats.collapses);
  EXPECT_EQ(with.stats.refused_link + with.stats.refused_flip + with.stats.refused_quality,
            without.stats.refused_link + without.stats.refused_flip + without.stats.refused_quality);
  EXPECT_EQ(with.stats.rounds, without.stats.rounds);
}

TEST(Simplify, CompactionChangesNoBit) {
  const Mesh m = orebody(60000, 5);
  expect_compaction_changes_no_bit(m, 4000, near_lines(m, surface_lines(m.num_faces()), 4.0));
}

TEST(Simplify, CompactionChangesNoBitOnRealData) {
  // The Babbitt wireframe as it comes (borders, non-manifold edges, several components: frozen
  // and border vertices, refused collapses) and an open fault surface (long borders).
  const Mesh babbitt = io::read_mesh(test::real_path("babbitt/Mpz.stl"));
  expect_compaction_changes_no_bit(babbitt, babbitt.num_faces() / 5, std::vector<uint8_t>(babbitt.num_vertices(), 0));
  const Mesh fault = io::read_mesh(test::real_path("scec_cfm/PNRA-SJFZ-SBRN-Rialto_Colton_fault-CFM4_native.ts"));
  expect_compaction_changes_no_bit(fault, fault.num_faces() / 8, std::vector<uint8_t>(fault.num_vertices(), 0));
}

TEST(Simplify, NoOneSheetProofOnASelfIntersectingComponent) {
  // One vertex of the top pushed down through the bottom: the lens is no longer embedded, so
  // faces facing one way near a collapse prove nothing (a sheet may then cross itself).
  Mesh m = orebody(20000, 3);
  test::push_top_down(m, 400.0);
  const std::size_t before = check(m).self_intersecting_pairs;
  ASSERT_GT(before, 0u);
  const ProofRun r = run_with_and_without_the_proof(m, 4000, std::vector<uint8_t>(m.num_vertices(), 0));
  EXPECT_EQ(r.with.stats.one_sheet_proofs, 0u);
  EXPECT_EQ(r.with.tri, r.without.tri);
}

TEST(Simplify, RealCaseronStaysValid) {
  const Mesh m = io::read_mesh(test::real_path("blastsight/caseron.off"));
  SimplifyParams p;
  p.ratio = 0.5;
  const SimplifyResult r = simplify(m, p);
  EXPECT_GT(r.report.faces_reoriented, 0u);  // its triangles come in mixed order
  EXPECT_GT(r.report.locked_features, 0u);
  expect_valid_solid(r.mesh);
  EXPECT_LE(r.report.output_faces, m.num_faces());
  // Without feature locks it may simplify further; it stays a valid solid either way.
  p.feature_angle_deg = 180;
  const SimplifyResult f = simplify(m, p);
  expect_valid_solid(f.mesh);
  EXPECT_LE(f.report.output_faces, r.report.output_faces);
}

TEST(Simplify, RealBabbittKeepsItsDefectsAndAddsNone) {
  const Mesh m = io::read_mesh(test::real_path("babbitt/Mpz.stl"));
  const CheckReport before = check(m);
  SimplifyParams p;
  p.ratio = 0.3;
  const SimplifyResult r = simplify(m, p);
  const CheckReport after = check(r.mesh);
  EXPECT_TRUE(r.report.target_reached);
  EXPECT_GT(r.report.locked_vertices, 0u);
  // Its defects stay where they are (their vertices are frozen or locked) and none is added.
  EXPECT_EQ(after.border_edges, before.border_edges);  // borders locked
  EXPECT_EQ(after.non_manifold_edges, before.non_manifold_edges);
  EXPECT_LE(after.non_manifold_vertices, before.non_manifold_vertices);
  EXPECT_LE(after.self_intersecting_pairs, before.self_intersecting_pairs);
  EXPECT_LE(after.degenerate_faces, before.degenerate_faces);
  EXPECT_LE(after.duplicate_faces, before.duplicate_faces);
  EXPECT_EQ(after.components, before.components);
}

TEST(Simplify, KernelKeepsLockedVerticesAndMapsEveryVertex) {
  const Mesh m = orebody(10000, 7);
  std::vector<uint8_t> locked(m.num_vertices(), 0);
  for (std::size_t v = 0; v < m.num_vertices(); v += 7) locked[v] = 1;
  kernels::QemParams p;
  p.target_faces = 3000;
  const kernels::QemResult r = kernels::simplify_qem(view(m), locked, p);
  EXPECT_LE(r.stats.output_faces, 3000u);
  EXPECT_EQ(r.tri.size(), 3 * r.stats.output_faces);
  EXPECT_EQ(r.stats.locked_vertices, (m.num_vertices() + 6) / 7);
  for (std::size_t v = 0; v < m.num_vertices(); ++v) {
    const uint32_t o = r.vertex_map[v];
    ASSERT_LT(o, r.x.size());
    if (!locked[v]) continue;
    EXPECT_EQ(r.x[o], m.x[v]);
    EXPECT_EQ(r.y[o], m.y[v]);
    EXPECT_EQ(r.z[o], m.z[v]);
  }
  Mesh out;
  out.x = r.x, out.y = r.y, out.z = r.z, out.tri = r.tri;
  expect_valid_solid(out);
}

TEST(Simplify, BadInputIsRejected) {
  const Mesh m = test::make_box(0, 0, 0, 1, 1, 1);
  SimplifyParams none;
  EXPECT_THROW((void)simplify(m, none), InvalidInput);  // no target at all
  SimplifyParams bad_ratio;
  bad_ratio.ratio = 1.5;
  EXPECT_THROW((void)simplify(m, bad_ratio), InvalidInput);
  SimplifyParams bad_error;
  bad_error.max_error = -1;
  EXPECT_THROW((void)simplify(m, bad_error), InvalidInput);
  SimplifyParams bad_mask;
  bad_mask.ratio = 0.5;
  bad_mask.lock_vertices.assign(3, 1);
  EXPECT_THROW((void)simplify(m, bad_mask), InvalidInput);
  SimplifyParams bad_distance;
  bad_distance.ratio = 0.5;
  bad_distance.lock_distance = -2;
  EXPECT_THROW((void)simplify(m, bad_distance), InvalidInput);
  SimplifyParams bad_lines;
  bad_lines.ratio = 0.5;
  bad_lines.lock_lines.begin_polyline();
  bad_lines.lock_lines.add_point(0, 0, std::nan(""));
  EXPECT_THROW((void)simplify(m, bad_lines), InvalidInput);
  Mesh nan = m;
  nan.x[2] = std::nan("");
  SimplifyParams ok;
  ok.ratio = 0.5;
  EXPECT_THROW((void)simplify(nan, ok), InvalidInput);
  Mesh out_of_range = m;
  out_of_range.tri[4] = 99;
  EXPECT_THROW((void)simplify(out_of_range, ok), InvalidInput);
  // The plain box: every vertex is a corner (feature), so nothing can go, and that is fine.
  const SimplifyResult r = simplify(m, ok);
  EXPECT_EQ(r.report.output_faces, 12u);
  EXPECT_FALSE(r.report.target_reached);
}

TEST(Simplify, CancellationStops) {
  const Mesh m = orebody(5000);
  std::atomic<bool> cancel{true};
  SimplifyParams p;
  p.ratio = 0.5;
  p.control.cancel = &cancel;
  EXPECT_THROW((void)simplify(m, p), Cancelled);
}

TEST(SimplifyCli, ExitCodesReportAndDeterminism) {
  test::TempDir tmp;
  const auto mesh = tmp / "m.ply", lines = tmp / "l.csv";
  io::write_mesh(orebody(20000), mesh);
  io::write_polylines(surface_lines(20000), lines);
  const auto out1 = tmp / "o1.ply", out2 = tmp / "o2.ply", report = tmp / "r.json";
  auto a = test::run_lode({"simplify", "--mesh", mesh.string(), "--ratio", "0.1", "--lock-lines", lines.string(),
                           "--lock-distance", "5", "--out", out1.string(), "--report", report.string(), "--threads",
                           "1"});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_NE(a.err.find("faces"), std::string::npos);
  auto b = test::run_lode({"simplify", "--mesh", mesh.string(), "--ratio", "0.1", "--lock-lines", lines.string(),
                           "--lock-distance", "5", "--out", out2.string(), "--threads", "2", "--quiet"});
  ASSERT_EQ(b.exit_code, 0) << b.err;
  EXPECT_TRUE(b.err.empty()) << b.err;
  EXPECT_EQ(test::read_text(out1), test::read_text(out2));  // the same bytes with 1 and 2 threads
  const auto j = nlohmann::json::parse(test::read_text(report));
  EXPECT_EQ(j["command"], "simplify");
  EXPECT_TRUE(j["target_reached"].get<bool>());
  EXPECT_LE(j["output"]["faces"].get<std::size_t>(), j["target_faces"].get<std::size_t>());
  EXPECT_GT(j["locked_vertices"]["lines"].get<std::size_t>(), 0u);
  EXPECT_GT(j["self_intersection_proofs"].get<std::size_t>(), j["collapses"].get<std::size_t>() / 2);
  EXPECT_TRUE(j["output_check"]["valid"].get<bool>());
  EXPECT_TRUE(j["refused"].contains("self_intersection"));
  EXPECT_TRUE(j["timings_s"].contains("total"));
  EXPECT_EQ(io::read_mesh(out1).num_faces(), j["output"]["faces"].get<std::size_t>());

  // --max-error alone, and with --faces as a second limit.
  EXPECT_EQ(test::run_lode({"simplify", "--mesh", mesh.string(), "--max-error", "0.5", "--out",
                            (tmp / "e.obj").string(), "--quiet"})
                .exit_code,
            0);
  EXPECT_EQ(test::run_lode({"simplify", "--mesh", mesh.string(), "--faces", "5000", "--max-error", "100", "--out",
                            (tmp / "e2.off").string(), "--quiet"})
                .exit_code,
            0);

  // Bad usage and input: exit 2, nothing written.
  const auto none = tmp / "none.ply";
  EXPECT_EQ(test::run_lode({"simplify", "--mesh", mesh.string(), "--out", none.string()}).exit_code, 2);
  EXPECT_EQ(test::run_lode({"simplify", "--mesh", mesh.string(), "--ratio", "0.5", "--faces", "10", "--out",
                            none.string()})
                .exit_code,
            2);
  EXPECT_EQ(test::run_lode({"simplify", "--mesh", mesh.string(), "--ratio", "1.5", "--out", none.string()}).exit_code,
            2);
  EXPECT_EQ(test::run_lode({"simplify", "--mesh", mesh.string(), "--ratio", "0.5", "--lock-lines", lines.string(),
                            "--out", none.string()})
                .exit_code,
            2);
  EXPECT_EQ(test::run_lode({"simplify", "--mesh", (tmp / "missing.ply").string(), "--ratio", "0.5", "--out",
                            none.string()})
                .exit_code,
            2);
  EXPECT_EQ(test::run_lode({"simplify", "--mesh", mesh.string(), "--ratio", "0.5", "--out", (tmp / "x.xyz").string()})
                .exit_code,
            2);
  EXPECT_FALSE(std::filesystem::exists(none));
  const std::string before = test::read_text(mesh);
  EXPECT_EQ(test::run_lode({"simplify", "--mesh", mesh.string(), "--ratio", "0.5", "--out", mesh.string()}).exit_code,
            2);
  EXPECT_EQ(test::read_text(mesh), before);

  // A face target the locks do not allow: ran, but the target is not reached (exit 1).
  auto c = test::run_lode({"simplify", "--mesh", test::real_path("blastsight/caseron.off").string(), "--faces", "4", "--out",
                           (tmp / "c.ply").string(), "--quiet"});
  EXPECT_EQ(c.exit_code, 1) << c.err;
  EXPECT_TRUE(std::filesystem::exists(tmp / "c.ply"));
}
