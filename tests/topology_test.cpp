// Corner table, neighbourhoods, components, boundary loops and manifold tests.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "kernels/topology/boundary_loops.hpp"
#include "kernels/topology/components.hpp"
#include "kernels/topology/corner_table.hpp"
#include "kernels/topology/manifold.hpp"
#include "kernels/topology/neighbourhood.hpp"
#include "kernels/topology/orientation.hpp"
#include "engine/src/mesh_view.hpp"
#include "lode/generate.hpp"
#include "support/test_support.hpp"

using namespace lode;
using namespace lode::kernels;

namespace {

std::size_t count_status(const CornerTable& ct, EdgeStatus s) {
  return static_cast<std::size_t>(std::count(ct.edge_status.begin(), ct.edge_status.end(), s));
}

// A w x h grid of quads split into triangles: an open disc with a single boundary loop.
Mesh make_grid(int w, int h) {
  Mesh m;
  for (int j = 0; j <= h; ++j)
    for (int i = 0; i <= w; ++i) m.add_vertex(i, j, 0);
  auto id = [&](int i, int j) { return static_cast<uint32_t>(j * (w + 1) + i); };
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      m.add_face(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      m.add_face(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  return m;
}

}  // namespace

TEST(CornerTable, ClosedBoxIsFullyPairedAndSymmetric) {
  const Mesh m = test::make_box(0, 0, 0, 1, 1, 1);
  const CornerTable ct = build_corner_table(m.tri, m.num_vertices());
  ASSERT_EQ(ct.opp.size(), 36u);
  EXPECT_EQ(count_status(ct, EdgeStatus::manifold), 36u);
  for (uint32_t c = 0; c < 36; ++c) {
    ASSERT_NE(ct.opp[c], kNoCorner);
    EXPECT_EQ(ct.opp[ct.opp[c]], c);
    // The shared edge has the same two vertices, in opposite directions.
    const uint32_t o = ct.opp[c];
    EXPECT_EQ(m.tri[next_corner(c)], m.tri[prev_corner(o)]);
    EXPECT_EQ(m.tri[prev_corner(c)], m.tri[next_corner(o)]);
  }
}

TEST(CornerTable, FanWalkVisitsEveryFaceOfAVertex) {
  const Mesh m = generate_orebody({.seed = 3, .triangles = 3000});
  const VertexCorners vc = build_vertex_corners(m.tri, m.num_vertices());
  const CornerTable ct = build_corner_table(m.tri, vc);
  for (uint32_t v = 0; v < m.num_vertices(); ++v) {
    std::set<uint32_t> fan;
    for_each_fan_corner(ct, v, [&](uint32_t c) {
      EXPECT_EQ(m.tri[c], v);
      fan.insert(c);
    });
    EXPECT_EQ(fan.size(), vc.offset[v + 1] - vc.offset[v]) << "vertex " << v;
  }
}

TEST(CornerTable, OpenGridHasBorderAndOneLoop) {
  const Mesh m = make_grid(5, 4);
  const CornerTable ct = build_corner_table(m.tri, m.num_vertices());
  EXPECT_EQ(count_status(ct, EdgeStatus::border), 2u * (5 + 4));
  const BoundaryLoops loops = boundary_loops(ct, m.tri);
  ASSERT_EQ(loops.num_loops(), 1u);
  EXPECT_TRUE(loops.closed[0]);
  EXPECT_EQ(loops.start[1] - loops.start[0], 18u);
  // Border vertices start their fan at the border: the one-ring still holds all neighbours.
  std::vector<uint32_t> ring;
  one_ring(ct, m.tri, 0, ring);  // corner vertex (0,0): neighbours (1,0), (1,1), (0,1)
  std::sort(ring.begin(), ring.end());
  EXPECT_EQ(ring, (std::vector<uint32_t>{1, 6, 7}));
  ring.clear();
  one_ring(ct, m.tri, 8, ring);  // interior vertex (2,1): six neighbours
  EXPECT_EQ(ring.size(), 6u);
}

TEST(CornerTable, NonManifoldEdgeIsClassifiedNotPaired) {
  // Three triangles on one edge (0,1).
  Mesh m;
  m.add_vertex(0, 0, 0), m.add_vertex(1, 0, 0), m.add_vertex(0.5, 1, 0), m.add_vertex(0.5, -1, 0),
      m.add_vertex(0.5, 0, 1);
  m.add_face(0, 1, 2), m.add_face(1, 0, 3), m.add_face(0, 1, 4);
  const VertexCorners vc = build_vertex_corners(m.tri, m.num_vertices());
  const CornerTable ct = build_corner_table(m.tri, vc);
  EXPECT_EQ(count_status(ct, EdgeStatus::non_manifold), 3u);
  for (uint32_t c = 0; c < ct.opp.size(); ++c)
    if (ct.edge_status[c] == EdgeStatus::non_manifold) {
      EXPECT_EQ(ct.opp[c], kNoCorner);
    }
  EXPECT_TRUE(non_manifold_vertices(m.tri, vc).empty());  // an edge defect, not a pinch
}

TEST(CornerTable, FlippedFaceIsDetected) {
  Mesh m = test::make_box(0, 0, 0, 1, 1, 1);
  std::swap(m.tri[1], m.tri[2]);  // flip face 0
  const CornerTable ct = build_corner_table(m.tri, m.num_vertices());
  EXPECT_EQ(count_status(ct, EdgeStatus::flipped), 6u);  // its 3 edges, seen from both faces
}

TEST(CornerTable, BowTieVertexIsNonManifold) {
  // Two triangles touching only at vertex 0.
  Mesh m;
  m.add_vertex(0, 0, 0), m.add_vertex(1, 0, 0), m.add_vertex(1, 1, 0), m.add_vertex(-1, 0, 0),
      m.add_vertex(-1, -1, 0);
  m.add_face(0, 1, 2), m.add_face(0, 3, 4);
  const VertexCorners vc = build_vertex_corners(m.tri, m.num_vertices());
  const CornerTable ct = build_corner_table(m.tri, vc);
  EXPECT_EQ(non_manifold_vertices(m.tri, vc), std::vector<uint32_t>{0});
  const BoundaryLoops loops = boundary_loops(ct, m.tri);
  EXPECT_EQ(loops.num_loops(), 2u);
  EXPECT_EQ(connected_components(m.tri, m.num_vertices()).count, 1u);  // joined through the vertex
}

TEST(CornerTable, DegenerateFaceNeverLoops) {
  Mesh m;
  m.add_vertex(0, 0, 0), m.add_vertex(1, 0, 0), m.add_vertex(0, 1, 0);
  m.add_face(0, 0, 1), m.add_face(0, 1, 2), m.add_face(2, 2, 2);
  const VertexCorners vc = build_vertex_corners(m.tri, m.num_vertices());
  const CornerTable ct = build_corner_table(m.tri, vc);
  EXPECT_GE(count_status(ct, EdgeStatus::degenerate), 4u);
  std::vector<uint32_t> ring;
  for (uint32_t v = 0; v < 3; ++v) one_ring(ct, m.tri, v, ring);
  (void)boundary_loops(ct, m.tri);
  (void)non_manifold_vertices(m.tri, vc);
  SUCCEED();
}

TEST(Components, CountsSeparateBodiesDeterministically) {
  Mesh a = test::make_box(0, 0, 0, 1, 1, 1);
  const Mesh b = test::make_box(5, 5, 5, 6, 6, 6);
  const auto off = static_cast<uint32_t>(a.num_vertices());
  for (std::size_t i = 0; i < b.num_vertices(); ++i) a.add_vertex(b.x[i], b.y[i], b.z[i]);
  for (uint32_t t : b.tri) a.tri.push_back(t + off);
  const Components c = connected_components(a.tri, a.num_vertices());
  EXPECT_EQ(c.count, 2u);
  EXPECT_EQ(c.faces_per_component, (std::vector<uint32_t>{12, 12}));
  EXPECT_EQ(c.face_component[0], 0u);
  EXPECT_EQ(c.face_component[12], 1u);
}

// Three closed bodies at mine coordinates, interleaved in face order, the middle one inside out:
// the orientation turns exactly its faces and sums the three volumes, on the all-manifold path
// (no walk) and on the walk (one face of another body written backwards), with the same answer.
TEST(Orientation, TurnsInsideOutBodiesOnBothPaths) {
  const double x0 = 500000, y0 = 7000000;
  const Mesh boxes[3] = {test::make_box(x0, y0, 0, x0 + 10, y0 + 20, 30), test::make_box(x0 + 50, y0, 0, x0 + 52, y0 + 3, 4),
                         test::make_box(x0, y0 + 100, 0, x0 + 5, y0 + 105, 5)};
  Mesh m;
  std::vector<uint32_t> off;
  for (const Mesh& b : boxes) {
    off.push_back(static_cast<uint32_t>(m.num_vertices()));
    for (std::size_t i = 0; i < b.num_vertices(); ++i) m.add_vertex(b.x[i], b.y[i], b.z[i]);
  }
  std::vector<int> body;
  for (uint32_t f = 0; f < 12; ++f)
    for (int k = 0; k < 3; ++k) {
      const uint32_t* t = &boxes[k].tri[3 * f];
      if (k == 1) m.add_face(off[k] + t[0], off[k] + t[2], off[k] + t[1]);  // inside out
      else m.add_face(off[k] + t[0], off[k] + t[1], off[k] + t[2]);
      body.push_back(k);
    }
  const double volume = 10.0 * 20 * 30 + 2.0 * 3 * 4 + 5.0 * 5 * 5;
  for (bool walk : {false, true}) {
    Mesh mm = m;
    if (walk) std::swap(mm.tri[0], mm.tri[1]);  // face 0 (body 0) backwards: a flipped edge
    const VertexCorners vc = build_vertex_corners(mm.tri, mm.num_vertices());
    const CornerTable ct = build_corner_table(mm.tri, vc);
    const Orientation o = orient_consistently(view(mm), ct, vc);
    EXPECT_EQ(o.conflicts, 0u);
    EXPECT_NEAR(o.volume, volume, 1e-6) << (walk ? "walk" : "all-manifold path");
    for (std::size_t f = 0; f < mm.num_faces(); ++f)
      EXPECT_EQ(o.flip[f], (body[f] == 1) != (walk && f == 0) ? 1 : 0) << "face " << f << (walk ? " (walk)" : "");
    EXPECT_EQ(o.flipped_faces, walk ? 13u : 12u);
  }
}

// Forty small bodies with their faces interleaved (every block meets all of them), every third
// inside out: each inverted body's faces turn, the volume is the sum.
TEST(Orientation, ManyInterleavedBodies) {
  constexpr int kBodies = 40;
  Mesh m;
  std::vector<Mesh> boxes;
  std::vector<uint32_t> off;
  double volume = 0;
  for (int k = 0; k < kBodies; ++k) {
    const double x0 = 500000 + 10.0 * k, y0 = 7000000, s = 1.0 + 0.1 * k;
    boxes.push_back(test::make_box(x0, y0, 0, x0 + s, y0 + s, s));
    volume += s * s * s;
    off.push_back(static_cast<uint32_t>(m.num_vertices()));
    for (std::size_t i = 0; i < boxes.back().num_vertices(); ++i) m.add_vertex(boxes.back().x[i], boxes.back().y[i], boxes.back().z[i]);
  }
  std::vector<int> body;
  for (uint32_t f = 0; f < 12; ++f)
    for (int k = 0; k < kBodies; ++k) {
      const uint32_t* t = &boxes[k].tri[3 * f];
      if (k % 3 == 0) m.add_face(off[k] + t[0], off[k] + t[2], off[k] + t[1]);
      else m.add_face(off[k] + t[0], off[k] + t[1], off[k] + t[2]);
      body.push_back(k);
    }
  const VertexCorners vc = build_vertex_corners(m.tri, m.num_vertices());
  const CornerTable ct = build_corner_table(m.tri, vc);
  const Orientation o = orient_consistently(view(m), ct, vc);
  EXPECT_NEAR(o.volume, volume, 1e-6);
  for (std::size_t f = 0; f < m.num_faces(); ++f) EXPECT_EQ(o.flip[f], body[f] % 3 == 0 ? 1 : 0) << "face " << f;
}

TEST(KRing, RingDistancesGrowByOne) {
  const Mesh m = make_grid(20, 20);
  const CornerTable ct = build_corner_table(m.tri, m.num_vertices());
  const uint32_t centre = 10 * 21 + 10;
  const KRing kr = k_ring(ct, m.tri, std::vector<uint32_t>{centre}, 3);
  EXPECT_EQ(kr.ring[centre], 0u);
  for (uint32_t v : kr.vertices) EXPECT_LE(kr.ring[v], 3u);
  // On this triangulation the 1-ring of an interior vertex has 6 vertices.
  EXPECT_EQ(std::count(kr.ring.begin(), kr.ring.end(), 1u), 6);
  // A vertex 5 grid steps away is outside the 3-ring.
  EXPECT_EQ(kr.ring[centre + 5], KRing::kUnreached);
  // Blocking a vertex keeps the search out of it.
  std::vector<uint8_t> blocked(m.num_vertices(), 0);
  blocked[centre + 1] = 1;
  const KRing kb = k_ring(ct, m.tri, std::vector<uint32_t>{centre}, 3, blocked);
  EXPECT_EQ(kb.ring[centre + 1], KRing::kUnreached);
}

TEST(KRing, PerSeedRadiusLimitsEachSeed) {
  const Mesh m = make_grid(30, 10);
  const CornerTable ct = build_corner_table(m.tri, m.num_vertices());
  const uint32_t a = 5 * 31 + 5, b = 5 * 31 + 25;
  const std::vector<uint32_t> seeds{a, b}, radius{1, 4};
  const KRing kr = k_ring(ct, m.tri, seeds, 4, {}, radius);
  EXPECT_NE(kr.ring[b + 4], KRing::kUnreached);
  EXPECT_EQ(kr.ring[a + 2], KRing::kUnreached);
  EXPECT_NE(kr.ring[a + 1], KRing::kUnreached);
}
