// Edit kernels on the corner table: face split, edge split (interior and border) and edge flip
// keep the table exactly what a fresh build gives, and a journal rolls every edit back.
#include <gtest/gtest.h>

#include "kernels/edit/edit_mesh.hpp"
#include "kernels/topology/corner_table.hpp"
#include "kernels/topology/neighbourhood.hpp"
#include "lode/generate.hpp"
#include "support/test_support.hpp"

using namespace lode;
using namespace lode::kernels;

namespace {

// The patched table must pair every edge as a fresh build does and keep each fan walkable.
void expect_consistent(const Mesh& m, const CornerTable& ct) {
  const CornerTable fresh = build_corner_table(m.tri, m.num_vertices());
  ASSERT_EQ(ct.opp.size(), fresh.opp.size());
  for (uint32_t c = 0; c < ct.opp.size(); ++c) {
    ASSERT_EQ(ct.edge_status[c], fresh.edge_status[c]) << "corner " << c;
    ASSERT_EQ(ct.opp[c], fresh.opp[c]) << "corner " << c;
  }
  const VertexCorners vc = build_vertex_corners(m.tri, m.num_vertices());
  for (uint32_t v = 0; v < m.num_vertices(); ++v) {
    const uint32_t n = for_each_fan_corner(ct, v, [](uint32_t) {});
    ASSERT_EQ(n, vc.offset[v + 1] - vc.offset[v]) << "vertex " << v;
    if (ct.vcorner[v] != kNoCorner && fresh.vcorner[v] != kNoCorner && swing_prev(fresh, fresh.vcorner[v]) == kNoCorner) {
      ASSERT_EQ(swing_prev(ct, ct.vcorner[v]), kNoCorner) << "border vertex " << v << " must start its fan";
    }
  }
}

// After roll_back: the mesh and its table bit for bit as they were.
void expect_restored(const Mesh& m, const CornerTable& ct, const Mesh& before, const CornerTable& ct_before) {
  EXPECT_TRUE(m == before);
  EXPECT_EQ(ct.opp, ct_before.opp);
  EXPECT_EQ(ct.vcorner, ct_before.vcorner);
  EXPECT_EQ(ct.edge_status, ct_before.edge_status);
}

Mesh grid(int n) {
  Mesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.add_vertex(500000.0 + i, 7000000.0 + j, 0.1 * i * j);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const auto a = static_cast<uint32_t>(j * (n + 1) + i);
      m.add_face(a, a + 1, a + n + 2);
      m.add_face(a, a + n + 2, a + n + 1);
    }
  return m;
}

}  // namespace

TEST(Edit, SplitsAndFlipsKeepTheCornerTableExact) {
  for (Mesh m : {generate_orebody({.seed = 3, .triangles = 2000}), grid(6)}) {
    CornerTable ct = build_corner_table(m.tri, m.num_vertices());
    EditMesh em{m.x, m.y, m.z, m.tri, ct};
    const Mesh before = m;
    const CornerTable ct_before = ct;
    EditJournal j;
    begin_journal(em, j);
    // Face splits at centroids, edge splits at midpoints (border ones too), flips.
    for (uint32_t f = 0; f < 40; f += 3) {
      const uint32_t a = m.tri[3 * f], b = m.tri[3 * f + 1], c = m.tri[3 * f + 2];
      split_face(em, f, (m.x[a] + m.x[b] + m.x[c]) / 3, (m.y[a] + m.y[b] + m.y[c]) / 3, (m.z[a] + m.z[b] + m.z[c]) / 3);
      expect_consistent(m, ct);
    }
    std::size_t border_splits = 0;
    for (uint32_t c = 0; c < 150; c += 7) {
      if (ct.edge_status[c] != EdgeStatus::manifold && ct.edge_status[c] != EdgeStatus::border) continue;
      border_splits += ct.edge_status[c] == EdgeStatus::border ? 1 : 0;
      const uint32_t a = m.tri[next_corner(c)], b = m.tri[prev_corner(c)];
      split_edge(em, c, 0.5 * (m.x[a] + m.x[b]), 0.5 * (m.y[a] + m.y[b]), 0.5 * (m.z[a] + m.z[b]));
      expect_consistent(m, ct);
    }
    std::size_t flips = 0;
    for (uint32_t c = 1; c < 300; c += 11) flips += flip_edge(em, c) ? 1 : 0;
    expect_consistent(m, ct);
    EXPECT_GT(flips, 5u);
    roll_back(em, j);
    expect_restored(m, ct, before, ct_before);
  }
}

TEST(Edit, FlipRefusesWhatWouldBreakTheMesh) {
  Mesh m = test::make_box(0, 0, 0, 1, 1, 1);
  CornerTable ct = build_corner_table(m.tri, m.num_vertices());
  EditMesh em{m.x, m.y, m.z, m.tri, ct};
  // On a box every flip target already exists as an edge of the other diagonal or is fine;
  // whatever is refused must leave the mesh unchanged, whatever is done must stay consistent.
  for (uint32_t c = 0; c < ct.opp.size(); ++c) {
    const Mesh before = m;
    if (!flip_edge(em, c)) {
      EXPECT_TRUE(m == before);
    }
    expect_consistent(m, ct);
  }
  Mesh g = grid(3);
  CornerTable gt = build_corner_table(g.tri, g.num_vertices());
  EditMesh eg{g.x, g.y, g.z, g.tri, gt};
  for (uint32_t c = 0; c < gt.opp.size(); ++c)
    if (gt.edge_status[c] == EdgeStatus::border) {
      EXPECT_FALSE(flip_edge(eg, c));
    }
}

// Collapses of the vertices an edit made: the table stays what a fresh build gives after each
// one and after the compaction, the surface stays a closed manifold, the input's vertices keep
// their ids and bits, and the journal rolls it all back.
TEST(Edit, CollapsesAndCompactionKeepTheCornerTableExact) {
  Mesh m = generate_orebody({.seed = 5, .triangles = 2000});
  CornerTable ct = build_corner_table(m.tri, m.num_vertices());
  EditMesh em{m.x, m.y, m.z, m.tri, ct};
  const Mesh before = m;
  const CornerTable ct_before = ct;
  EditJournal j;
  begin_journal(em, j);
  const auto first = static_cast<uint32_t>(m.num_vertices());
  for (uint32_t f = 0; f < 600; f += 5) {
    const uint32_t a = m.tri[3 * f], b = m.tri[3 * f + 1], c = m.tri[3 * f + 2];
    split_face(em, f, (m.x[a] + m.x[b] + m.x[c]) / 3, (m.y[a] + m.y[b] + m.y[c]) / 3, (m.z[a] + m.z[b] + m.z[c]) / 3);
  }
  const std::size_t made = m.num_vertices() - first;
  ASSERT_GT(made, 100u);
  std::vector<uint32_t> dead;
  for (uint32_t u = first; u < m.num_vertices(); u += 2) {
    std::vector<uint32_t> ring;
    one_ring(ct, m.tri, u, ring);
    for (uint32_t w : ring)
      if (collapse_edge(em, u, w)) {
        dead.push_back(u);
        break;
      }
    expect_consistent(m, ct);
  }
  ASSERT_GT(dead.size(), 20u);
  const std::size_t faces_before_compaction = m.num_faces();
  const std::vector<uint32_t> remap = compact_vertices(em, dead, first);
  expect_consistent(m, ct);
  EXPECT_EQ(m.num_vertices(), first + made - dead.size());
  EXPECT_EQ(m.num_faces(), faces_before_compaction);
  EXPECT_EQ(m.num_faces(), before.num_faces() + 2 * (made - dead.size()));  // Euler: closed, same genus
  for (uint32_t c = 0; c < ct.edge_status.size(); ++c) ASSERT_EQ(ct.edge_status[c], EdgeStatus::manifold) << "corner " << c;
  for (uint32_t v = 0; v < first; ++v) ASSERT_TRUE(m.x[v] == before.x[v] && m.y[v] == before.y[v] && m.z[v] == before.z[v]);
  for (uint32_t v : dead) EXPECT_EQ(remap[v - first], kNoVertex);
  std::size_t kept = 0;
  for (uint32_t r : remap)
    if (r != kNoVertex) {
      ++kept;
      EXPECT_GE(r, first);
      EXPECT_LT(r, m.num_vertices());
    }
  EXPECT_EQ(kept, made - dead.size());
  for (uint32_t v = 0; v < m.num_vertices(); ++v) EXPECT_GT(for_each_fan_corner(ct, v, [](uint32_t) {}), 2u) << v;
  roll_back(em, j);
  expect_restored(m, ct, before, ct_before);
}

TEST(Edit, CollapseRefusesWhatWouldBreakTheMesh) {
  // A tetrahedron: every collapse would fold two faces onto each other.
  Mesh t;
  t.add_vertex(0, 0, 0), t.add_vertex(1, 0, 0), t.add_vertex(0, 1, 0), t.add_vertex(0, 0, 1);
  t.add_face(0, 2, 1), t.add_face(0, 1, 3), t.add_face(0, 3, 2), t.add_face(1, 2, 3);
  CornerTable tt = build_corner_table(t.tri, t.num_vertices());
  EditMesh et{t.x, t.y, t.z, t.tri, tt};
  const Mesh tb = t;
  for (uint32_t u = 0; u < 4; ++u)
    for (uint32_t w = 0; w < 4; ++w) EXPECT_FALSE(collapse_edge(et, u, w)) << u << "->" << w;
  EXPECT_TRUE(t == tb);
  // On a border and between vertices that are not neighbours: refused, nothing changed.
  Mesh g = grid(4);
  CornerTable gt = build_corner_table(g.tri, g.num_vertices());
  EditMesh eg{g.x, g.y, g.z, g.tri, gt};
  const Mesh gb = g;
  EXPECT_FALSE(collapse_edge(eg, 0, 1));    // border edge
  EXPECT_FALSE(collapse_edge(eg, 6, 8));    // not an edge
  EXPECT_FALSE(collapse_edge(eg, 6, 1));    // w on the border
  EXPECT_TRUE(g == gb);
  EXPECT_TRUE(collapse_edge(eg, 12, 6));    // interior: allowed
  expect_consistent(g, gt);
}
