// Repair turns broken wireframes into valid closed manifolds (generated defects at mine
// coordinates, and the real Babbitt wireframe end to end: check -> repair -> update).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "lode/check.hpp"
#include "lode/generate.hpp"
#include "lode/io.hpp"
#include "lode/repair.hpp"
#include "lode/update.hpp"
#include "support/test_support.hpp"

using namespace lode;

namespace {

Mesh lens(uint64_t seed = 1, std::size_t tris = 8000) {
  GenerateParams g;
  g.seed = seed;
  g.triangles = tris;
  return generate_orebody(g);
}

void append(Mesh& a, const Mesh& b) {
  const auto off = static_cast<uint32_t>(a.num_vertices());
  for (std::size_t i = 0; i < b.num_vertices(); ++i) a.add_vertex(b.x[i], b.y[i], b.z[i]);
  for (uint32_t t : b.tri) a.tri.push_back(t + off);
}

void expect_valid(const RepairResult& r) {
  EXPECT_TRUE(r.report.final_check.valid) << "left: " << (r.report.not_repaired.empty() ? "" : r.report.not_repaired[0]);
  EXPECT_TRUE(r.report.not_repaired.empty());
  EXPECT_TRUE(r.report.final_check.oriented);
  EXPECT_TRUE(r.report.final_check.outward);
  const CheckReport again = check(r.mesh);
  EXPECT_TRUE(again.valid && again.closed && again.manifold);
}

}  // namespace

TEST(Repair, WeldsASeamOfDuplicatedVertices) {
  Mesh m = lens();
  // Give every face on the upper half its own copies of the seam vertices (z above the centre).
  std::map<uint32_t, uint32_t> copy;
  for (std::size_t f = 0; f < m.num_faces(); ++f) {
    double zc = 0;
    for (int k = 0; k < 3; ++k) zc += m.z[m.tri[3 * f + k]];
    if (zc / 3 < 250) continue;
    for (int k = 0; k < 3; ++k) {
      uint32_t& v = m.tri[3 * f + k];
      auto [it, ins] = copy.try_emplace(v, static_cast<uint32_t>(m.num_vertices()));
      if (ins) m.add_vertex(m.x[v], m.y[v], m.z[v]);
      v = it->second;
    }
  }
  ASSERT_FALSE(check(m).closed);
  const RepairResult r = repair(m);
  EXPECT_GT(r.report.vertices_welded, 100u);
  expect_valid(r);
}

TEST(Repair, CollapsesNeedlesAndDropsDuplicatesAndMembranes) {
  // A box split finely enough to have neighbours; its axis-aligned edges give exact midpoints.
  Mesh m = test::make_box(500000, 7000000, 0, 500010, 7000010, 10);
  // A T-junction needle on the edge of face 0.
  const uint32_t a = m.tri[0], b = m.tri[1], x = m.tri[2];
  const auto c = static_cast<uint32_t>(m.num_vertices());
  m.add_vertex(0.5 * (m.x[a] + m.x[b]), 0.5 * (m.y[a] + m.y[b]), 0.5 * (m.z[a] + m.z[b]));
  m.tri[0] = a, m.tri[1] = c, m.tri[2] = x;
  m.add_face(c, b, x);
  m.add_face(a, b, c);  // degenerate: c is on a-b... with the neighbour across a-b it closes up
  // Fix the orientation of the needle so edges pair: (a, b) is used by the neighbour as b -> a.
  std::swap(m.tri[m.tri.size() - 2], m.tri[m.tri.size() - 1]);
  // Duplicate faces, same order, and a membrane (a face and its reverse) on face 10.
  m.add_face(m.tri[15], m.tri[16], m.tri[17]);
  m.add_face(m.tri[15], m.tri[16], m.tri[17]);
  m.add_face(m.tri[16], m.tri[15], m.tri[17]);
  ASSERT_FALSE(check(m).valid);
  const RepairResult r = repair(m);
  EXPECT_GE(r.report.needles_collapsed, 1u);
  EXPECT_GE(r.report.duplicate_faces_removed, 3u);
  expect_valid(r);
}

TEST(Repair, UnifiesFlippedComponentsAndFillsHoles) {
  Mesh m = lens(2);
  Mesh other = lens(3);
  for (double& x : other.x) x += 2000;
  for (std::size_t f = 0; f < other.num_faces(); ++f) std::swap(other.tri[3 * f + 1], other.tri[3 * f + 2]);
  append(m, other);
  // Holes: drop a few faces here and there.
  std::vector<uint32_t> keep;
  for (std::size_t f = 0; f < m.num_faces(); ++f)
    if (f % 997 != 5 && f != 6 && f != 7) keep.insert(keep.end(), {m.tri[3 * f], m.tri[3 * f + 1], m.tri[3 * f + 2]});
  m.tri = keep;
  const CheckReport before = check(m);
  ASSERT_GT(before.border_edges, 0u);
  const RepairResult r = repair(m);
  EXPECT_GT(r.report.faces_reoriented, 0u);
  EXPECT_GE(r.report.holes_filled, 10u);
  EXPECT_EQ(r.report.final_check.components, 2u);
  expect_valid(r);
}

TEST(Repair, SplitsABowTieVertexIntoTwoSolids) {
  Mesh m = test::make_box(500000, 7000000, 0, 500010, 7000010, 10);
  Mesh b = test::make_box(500010, 7000010, 10, 500020, 7000020, 20);  // touches at one corner
  append(m, b);
  // Weld the shared corner so the two boxes are one non-manifold mesh.
  RepairParams exact;
  exact.merge_tolerance = 0;
  RepairParams weld_only;
  weld_only.fill_holes = false;
  weld_only.resolve_self_intersections = false;
  const CheckReport before = check(repair(m, weld_only).mesh);
  EXPECT_GT(before.non_manifold_vertices + before.self_intersecting_pairs, 0u);
  const RepairResult r = repair(m, exact);
  EXPECT_EQ(r.report.non_manifold_vertices_split, 1u);
  EXPECT_EQ(r.report.final_check.components, 2u);
  expect_valid(r);
}

TEST(Repair, RelaxesASpikeThroughTheBody) {
  Mesh m = lens(4, 20000);
  test::push_top_down(m, 400);  // through the bottom of the lens
  ASSERT_GT(check(m).self_intersecting_pairs, 0u);
  const RepairResult r = repair(m);
  EXPECT_GT(r.report.self_intersections_found, 0u);
  EXPECT_EQ(r.report.self_intersections_left, 0u);
  expect_valid(r);
}

// The real Babbitt wireframe (NRRI via pygslib, feet, X ~ 2.3e6): check finds its defects,
// repair makes it valid, and an update from a section outline pushed outward runs on it.
TEST(RepairReal, BabbittCheckRepairUpdate) {
  const Mesh raw = io::read_mesh(test::real_path("babbitt/Mpz.stl"));
  const CheckReport before = check(raw);
  ASSERT_FALSE(before.valid);
  const RepairResult rep = repair(raw);
  EXPECT_EQ(rep.report.membranes_removed, 3u);
  EXPECT_EQ(rep.report.holes_filled, 1u);
  expect_valid(rep);
  const Mesh& m = rep.mesh;
  // Section at mid height: chain the plane's crossings of the faces into loops.
  const double zmid = 0.5 * (rep.report.final_check.bbox_min[2] + rep.report.final_check.bbox_max[2]);
  std::map<std::pair<uint32_t, uint32_t>, std::array<double, 3>> point_on_edge;
  std::map<std::pair<uint32_t, uint32_t>, std::vector<std::pair<uint32_t, uint32_t>>> links;
  auto key = [](uint32_t a, uint32_t b) { return std::make_pair(std::min(a, b), std::max(a, b)); };
  for (std::size_t f = 0; f < m.num_faces(); ++f) {
    std::vector<std::pair<uint32_t, uint32_t>> crossed;
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = m.tri[3 * f + k], b = m.tri[3 * f + (k + 1) % 3];
      if ((m.z[a] < zmid) == (m.z[b] < zmid)) continue;
      const double t = (zmid - m.z[a]) / (m.z[b] - m.z[a]);
      point_on_edge[key(a, b)] = {m.x[a] + t * (m.x[b] - m.x[a]), m.y[a] + t * (m.y[b] - m.y[a]), zmid};
      crossed.push_back(key(a, b));
    }
    if (crossed.size() == 2) {
      links[crossed[0]].push_back(crossed[1]);
      links[crossed[1]].push_back(crossed[0]);
    }
  }
  std::set<std::pair<uint32_t, uint32_t>> used;
  std::vector<std::array<double, 3>> best;
  for (const auto& [start, nb] : links) {
    if (used.count(start)) continue;
    std::vector<std::array<double, 3>> loop;
    auto cur = start, prev = start;
    for (std::size_t guard = 0; guard < links.size(); ++guard) {
      used.insert(cur);
      loop.push_back(point_on_edge[cur]);
      const auto& n = links[cur];
      auto next = n[0] == prev && n.size() > 1 ? n[1] : n[0];
      if (used.count(next)) break;
      prev = cur, cur = next;
    }
    if (loop.size() > best.size()) best = loop;
  }
  ASSERT_GT(best.size(), 20u);
  double cx = 0, cy = 0;
  for (const auto& p : best) cx += p[0], cy += p[1];
  cx /= static_cast<double>(best.size()), cy /= static_cast<double>(best.size());
  Polylines section;
  section.begin_polyline(true);
  for (std::size_t i = 0; i < best.size(); i += 3) {  // a digitised outline is sparser than the mesh
    const double dx = best[i][0] - cx, dy = best[i][1] - cy, r = std::hypot(dx, dy);
    section.add_point(best[i][0] + 8.0 * dx / r, best[i][1] + 8.0 * dy / r, zmid);  // 8 ft outward
  }
  const UpdateResult up = update(m, section);
  EXPECT_EQ(up.report.snap_ratio, 1.0);
  EXPECT_LT(up.report.max_snap_gap, 1e-6);
  EXPECT_GT(up.report.vertices_moved, 0u);
  EXPECT_TRUE(up.report.output_closed);
  EXPECT_TRUE(up.report.output_manifold);
  const CheckReport after = check(up.mesh);
  EXPECT_TRUE(after.closed && after.manifold);
  EXPECT_EQ(after.self_intersecting_pairs, up.report.self_intersecting_pairs);
}
