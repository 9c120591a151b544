// Snapping and clipping (Zhong et al. 2022) on generated orebodies at mine coordinates: points
// and polylines inside the tolerance become exact mesh vertices and edges, the rest is listed;
// clipping keeps one side of a boundary, which becomes the mesh border exactly.
#include <gtest/gtest.h>

#include <array>
#include <fstream>
#include <iomanip>
#include <cmath>
#include <set>

#include "engine/src/mesh_view.hpp"
#include "kernels/spatial/scene.hpp"
#include "kernels/topology/corner_table.hpp"
#include "lode/check.hpp"
#include "lode/error.hpp"
#include "lode/generate.hpp"
#include "lode/io.hpp"
#include "lode/snap.hpp"
#include "support/test_support.hpp"

using namespace lode;

namespace {

GenerateParams body(uint64_t seed = 1, std::size_t tris = 30000) {
  GenerateParams g;
  g.seed = seed;
  g.triangles = tris;
  return g;
}

Polylines lines(const GenerateParams& g, double offset, std::size_t sections, std::size_t open, std::size_t crossing) {
  GenerateLinesParams l;
  l.offset = offset;
  l.sections = sections;
  l.open_lines = open;
  l.crossing_pairs = crossing;
  l.points_per_line = 60;
  return generate_control_lines(g, l);
}

std::set<std::array<double, 3>> vertex_set(const Mesh& m) {
  std::set<std::array<double, 3>> s;
  for (std::size_t v = 0; v < m.num_vertices(); ++v) s.insert({m.x[v], m.y[v], m.z[v]});
  return s;
}

double max_distance_to(const Mesh& m, const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& z) {
  const kernels::Scene scene(view(m));
  std::vector<kernels::SurfacePoint> sp(x.size());
  scene.closest_points(view(m), x, y, z, sp);
  double d = 0;
  for (const auto& p : sp) d = std::max(d, p.distance);
  return d;
}

}  // namespace

TEST(Snap, PointsInsideToleranceBecomeVerticesOthersAreListed) {
  const GenerateParams g = body();
  const Mesh m = generate_orebody(g);
  SnapInput in;
  // Points a little off the surface (near vertices, pushed up) and two far ones.
  for (std::size_t v = 7; v < m.num_vertices(); v += 500) {
    in.points.x.push_back(m.x[v] + 0.3), in.points.y.push_back(m.y[v] - 0.2), in.points.z.push_back(m.z[v] + 0.4);
  }
  const std::size_t near = in.points.size();
  in.points.x.push_back(m.x[0] + 500), in.points.y.push_back(m.y[0]), in.points.z.push_back(m.z[0]);
  in.points.x.push_back(m.x[1]), in.points.y.push_back(m.y[1]), in.points.z.push_back(m.z[1] + 300);
  const SnapResult r = snap(m, in);
  EXPECT_EQ(r.report.points_snapped, near);
  EXPECT_EQ(r.report.points_left, (std::vector<uint32_t>{static_cast<uint32_t>(near), static_cast<uint32_t>(near + 1)}));
  EXPECT_GT(r.report.max_gap_left, 100);
  const auto verts = vertex_set(r.mesh);
  for (std::size_t i = 0; i < near; ++i) EXPECT_TRUE(verts.count({in.points.x[i], in.points.y[i], in.points.z[i]})) << i;
  const CheckReport c = check(r.mesh);
  EXPECT_TRUE(c.valid);
  EXPECT_TRUE(c.oriented);
}

TEST(Snap, OpenClosedAndCrossingLinesSnapWithZeroGap) {
  const GenerateParams g = body(2);
  const Mesh m = generate_orebody(g);
  SnapInput in;
  in.lines = lines(g, 1.2, 2, 3, 1);
  const SnapResult r = snap(m, in);
  EXPECT_EQ(r.report.lines_snapped, in.lines.num_polylines());
  EXPECT_EQ(r.report.line_snap_ratio, 1.0);
  EXPECT_LT(r.report.max_gap, 1e-7);
  // Every drawn vertex is a mesh vertex and every segment lies on the surface.
  const auto verts = vertex_set(r.mesh);
  for (std::size_t i = 0; i < in.lines.num_points(); ++i)
    EXPECT_TRUE(verts.count({in.lines.x[i], in.lines.y[i], in.lines.z[i]})) << i;
  std::vector<double> mx, my, mz;
  for (std::size_t l = 0; l < in.lines.num_polylines(); ++l)
    for (uint32_t i = in.lines.start[l]; i + 1 < in.lines.start[l + 1]; ++i)
      for (double t : {0.25, 0.5, 0.75}) {
        mx.push_back(in.lines.x[i] + t * (in.lines.x[i + 1] - in.lines.x[i]));
        my.push_back(in.lines.y[i] + t * (in.lines.y[i + 1] - in.lines.y[i]));
        mz.push_back(in.lines.z[i] + t * (in.lines.z[i + 1] - in.lines.z[i]));
      }
  EXPECT_LT(max_distance_to(r.mesh, mx, my, mz), 1e-7);
  EXPECT_TRUE(check(r.mesh).valid);
}

TEST(Snap, LinesBeyondTheToleranceAreLeftWhole) {
  const GenerateParams g = body(3);
  const Mesh m = generate_orebody(g);
  SnapInput in;
  in.lines = lines(g, 1.0, 1, 1, 0);
  const Polylines far = lines(g, 40.0, 0, 1, 0);  // an open line 40 m out
  in.lines.begin_polyline(false);
  for (std::size_t i = 0; i < far.num_points(); ++i) in.lines.add_point(far.x[i], far.y[i] + 30, far.z[i]);
  SnapParams p;
  p.tolerance = 5.0;
  const SnapResult r = snap(m, in, p);
  EXPECT_EQ(r.report.lines_left, std::vector<uint32_t>{2});
  EXPECT_EQ(r.report.lines_snapped, 2u);
  EXPECT_GT(r.report.max_gap_left, 5.0);
}

TEST(Clip, ClosedBoundaryBecomesTheBorderAndSidesAreComplementary) {
  const GenerateParams g = body(4, 40000);
  const Mesh m = generate_orebody(g);
  SnapInput in;
  in.boundaries = lines(g, 0.2, 1, 0, 0);  // one section loop just outside the surface
  SnapParams right, left;
  left.keep_left = true;
  const SnapResult a = snap(m, in, right), b = snap(m, in, left);
  EXPECT_EQ(a.report.boundaries_snapped, 1u);
  EXPECT_EQ(a.report.faces_after_snap, b.report.faces_after_snap);
  EXPECT_EQ(a.report.faces_after_clip + b.report.faces_after_clip, a.report.faces_after_snap);
  for (const SnapResult* r : {&a, &b}) {
    const CheckReport c = check(r->mesh);
    EXPECT_EQ(c.boundary_loops, 1u);
    EXPECT_TRUE(c.manifold);
    EXPECT_TRUE(c.oriented);
    EXPECT_EQ(c.self_intersecting_pairs, 0u);
    // The boundary's vertices are all on the output border.
    const auto verts = vertex_set(r->mesh);
    for (std::size_t i = 0; i < in.boundaries.num_points(); ++i)
      EXPECT_TRUE(verts.count({in.boundaries.x[i], in.boundaries.y[i], in.boundaries.z[i]}));
  }
  // The default keeps the right side: for this loop (counter-clockwise about +x, seen from the
  // side it faces) that is the smaller western cap.
  EXPECT_LT(a.report.faces_after_clip, b.report.faces_after_clip);
}

TEST(Clip, OpenBoundaryMustRunBorderToBorder) {
  // A flat sheet at mine coordinates, cut by a line across it and by one ending inside.
  Mesh sheet;
  const int n = 20;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) sheet.add_vertex(500000.0 + i, 7000000.0 + j, 100.0);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const auto a = static_cast<uint32_t>(j * (n + 1) + i);
      sheet.add_face(a, a + 1, a + n + 2);
      sheet.add_face(a, a + n + 2, a + n + 1);
    }
  SnapInput across;
  across.boundaries.begin_polyline(false);
  across.boundaries.add_point(500000.0, 7000007.3, 100.0);
  across.boundaries.add_point(500020.0, 7000011.6, 100.0);
  const SnapResult r = snap(sheet, across);
  EXPECT_GT(r.report.faces_clipped, 0u);
  EXPECT_LT(r.report.faces_after_clip, r.report.faces_after_snap);
  EXPECT_TRUE(check(r.mesh).manifold);
  SnapInput inside;
  inside.boundaries.begin_polyline(false);
  inside.boundaries.add_point(500000.0, 7000007.3, 100.0);
  inside.boundaries.add_point(500010.0, 7000009.1, 100.0);
  EXPECT_THROW(snap(sheet, inside), InvalidInput);
  SnapInput crossing;
  crossing.boundaries.begin_polyline(true);
  for (auto [x, y] : {std::pair{2.0, 2.0}, {12.0, 12.0}, {12.0, 2.0}, {2.0, 12.0}})
    crossing.boundaries.add_point(500000.0 + x + 0.31, 7000000.0 + y + 0.17, 100.0);
  EXPECT_THROW(snap(sheet, crossing), InvalidInput);
}

TEST(SnapCli, ExitCodesAndReport) {
  test::TempDir tmp;
  const GenerateParams g = body(5, 20000);
  io::write_mesh(generate_orebody(g), tmp / "m.ply");
  io::write_polylines(lines(g, 1.0, 1, 1, 0), tmp / "l.csv");
  {
    std::ofstream f(tmp / "p.csv");
    f << "x,y,z\n" << std::setprecision(17) << g.centre_x << "," << g.centre_y << "," << g.centre_z + 5000 << "\n";
  }
  auto ok = test::run_lode({"snap", "--mesh", (tmp / "m.ply").string(), "--lines", (tmp / "l.csv").string(), "--out",
                            (tmp / "o.ply").string(), "--report", (tmp / "r.json").string()});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_NE(test::read_text(tmp / "r.json").find("\"line_snap_ratio\": 1.0"), std::string::npos);
  auto left = test::run_lode({"snap", "--mesh", (tmp / "m.ply").string(), "--points", (tmp / "p.csv").string(), "--out",
                              (tmp / "o2.ply").string()});
  EXPECT_EQ(left.exit_code, 1);  // the point 5 km away is left
}

// Real data: the coarse SCEC Community Fault Model mesh of the Rialto-Colton fault (GOCAD TSurf,
// 2000 m resolution) is snapped so that its upper border runs exactly through the mapped surface
// trace (GMT file, up to ~74 m off the mesh border), then clipped there.
TEST(SnapReal, ScecFaultUpperBorderRunsThroughTheMappedTrace) {
  const Mesh m = io::read_mesh(test::real_path("scec_cfm/PNRA-SJFZ-SBRN-Rialto_Colton_fault-CFM4_2000m.ts"));
  const Polylines trace = io::read_polylines(test::real_path("scec_cfm/PNRA-SJFZ-SBRN-Rialto_Colton_fault-CFM4_trace.utm"));
  ASSERT_EQ(m.num_faces(), 181u);
  ASSERT_EQ(trace.num_polylines(), 1u);
  SnapInput in;
  in.boundaries = trace;
  const SnapResult r = snap(m, in);
  ASSERT_EQ(r.report.boundaries_snapped, 1u);
  EXPECT_LT(r.report.max_gap, 1e-6);
  EXPECT_GT(r.report.faces_clipped, 0u);
  const CheckReport c = check(r.mesh);
  EXPECT_TRUE(c.manifold);
  EXPECT_TRUE(c.oriented);
  EXPECT_EQ(c.self_intersecting_pairs, 0u);
  EXPECT_EQ(c.boundary_loops, 1u);
  // Every trace point is a vertex of the output border, and every trace segment is covered by
  // border edges (the segment's middle lies on the output's border).
  const kernels::CornerTable ct = kernels::build_corner_table(r.mesh.tri, r.mesh.num_vertices());
  std::set<std::array<double, 3>> border;
  for (uint32_t cidx = 0; cidx < ct.edge_status.size(); ++cidx)
    if (ct.edge_status[cidx] == kernels::EdgeStatus::border)
      for (uint32_t v : {r.mesh.tri[kernels::next_corner(cidx)], r.mesh.tri[kernels::prev_corner(cidx)]})
        border.insert({r.mesh.x[v], r.mesh.y[v], r.mesh.z[v]});
  for (std::size_t i = 0; i < trace.num_points(); ++i)
    EXPECT_TRUE(border.count({trace.x[i], trace.y[i], trace.z[i]})) << "trace point " << i;
  std::vector<double> mx, my, mz;
  for (std::size_t i = 0; i + 1 < trace.num_points(); ++i) {
    mx.push_back(0.5 * (trace.x[i] + trace.x[i + 1]));
    my.push_back(0.5 * (trace.y[i] + trace.y[i + 1]));
    mz.push_back(0.5 * (trace.z[i] + trace.z[i + 1]));
  }
  EXPECT_LT(max_distance_to(r.mesh, mx, my, mz), 1e-6);
  // The fault below the trace is kept: nothing of the mesh is above the trace's highest point.
  double top = -INFINITY, trace_top = -INFINITY;
  for (double z : r.mesh.z) top = std::max(top, z);
  for (double z : trace.z) trace_top = std::max(trace_top, z);
  EXPECT_LE(top, trace_top + 1e-9);
}
