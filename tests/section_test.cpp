// `lode section`: plane sections of meshes at mine coordinates and of the real wireframes,
// their orientation and offsets, and the command's output and refusals.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "engine/src/mesh_view.hpp"
#include "kernels/spatial/scene.hpp"
#include "lode/check.hpp"
#include "lode/error.hpp"
#include "lode/generate.hpp"
#include "lode/io.hpp"
#include "lode/repair.hpp"
#include "lode/section.hpp"
#include "support/test_support.hpp"

using namespace lode;

namespace {

// Signed area of polyline i seen from +normal (axis k), shoelace in the other two axes.
double signed_area(const Polylines& p, std::size_t i, int k) {
  const std::vector<double>* c[3] = {&p.x, &p.y, &p.z};
  const auto& u = *c[(k + 1) % 3];
  const auto& v = *c[(k + 2) % 3];
  double a = 0;
  const uint32_t s = p.start[i], e = p.start[i + 1];
  for (uint32_t j = s; j < e; ++j) {
    const uint32_t n = j + 1 < e ? j + 1 : s;
    a += (u[j] - u[s]) * (v[n] - v[s]) - (u[n] - u[s]) * (v[j] - v[s]);
  }
  return 0.5 * a;
}

double max_distance_to(const Mesh& m, const Polylines& p) {
  const kernels::Scene scene(view(m));
  std::vector<double> d(p.num_points());
  scene.closest_distances(view(m), p.x, p.y, p.z, d);
  double worst = 0;
  for (double x : d) worst = std::max(worst, x);
  return worst;
}

}  // namespace

TEST(Section, BoxAtMineCoordinatesGivesOneCounterClockwiseLoop) {
  const Mesh box = test::make_box(500000.0, 7000000.0, 100.0, 500010.0, 7000020.0, 130.0);
  SectionParams p;
  p.axis = 2;
  p.at = 0.5;
  const SectionResult r = section(box, p);
  ASSERT_EQ(r.lines.num_polylines(), 1u);
  EXPECT_EQ(r.lines.closed[0], 1);
  EXPECT_EQ(r.report.loops, 1u);
  for (double z : r.lines.z) EXPECT_EQ(z, 115.0);  // exactly the plane's value
  // Counter-clockwise seen from +z (outward normal on the right), the box's cross-section.
  EXPECT_NEAR(signed_area(r.lines, 0, 2), 200.0, 1e-6);
  for (std::size_t i = 0; i < r.lines.num_points(); ++i) {
    EXPECT_TRUE(r.lines.x[i] == 500000.0 || r.lines.x[i] == 500010.0 || r.lines.y[i] == 7000000.0 ||
                r.lines.y[i] == 7000020.0);
  }
}

TEST(Section, PlaneThroughVerticesTakesEachOnce) {
  // At the top of the box every vertex of the top face lies on the plane: the loop is the top
  // outline, each corner once, bit for bit.
  const Mesh box = test::make_box(500000.0, 7000000.0, 100.0, 500010.0, 7000020.0, 130.0);
  SectionParams p;
  p.axis = 2;
  p.at = 1.0;
  const SectionResult r = section(box, p);
  ASSERT_EQ(r.lines.num_polylines(), 1u);
  ASSERT_EQ(r.lines.num_points(), 4u);
  std::set<std::array<double, 3>> corners;
  for (std::size_t i = 0; i < 4; ++i) corners.insert({r.lines.x[i], r.lines.y[i], r.lines.z[i]});
  EXPECT_EQ(corners.size(), 4u);
  for (const auto& c : corners) {
    EXPECT_TRUE(c[0] == 500000.0 || c[0] == 500010.0);
    EXPECT_TRUE(c[1] == 7000000.0 || c[1] == 7000020.0);
    EXPECT_EQ(c[2], 130.0);
  }
  // Below the bottom nothing is cut: refused, naming the plane.
  p.at = 0.0;
  EXPECT_THROW(section(box, p), InvalidInput);
}

TEST(Section, LensLoopsLieOnTheSurfaceAndOffsetsMoveThemOut) {
  GenerateParams g;
  g.triangles = 20000;
  const Mesh lens = generate_orebody(g);
  for (int axis = 0; axis < 3; ++axis) {
    SectionParams p;
    p.axis = axis;
    p.at = 0.4;
    const SectionResult r = section(lens, p);
    ASSERT_GE(r.lines.num_polylines(), 1u);
    for (uint8_t c : r.lines.closed) EXPECT_EQ(c, 1);
    EXPECT_LT(max_distance_to(lens, r.lines), 1e-6);
    // Pushed out by 5 m: the loop's area grows by about its perimeter times 5.
    double perimeter = 0;
    for (uint32_t j = r.lines.start[0]; j < r.lines.start[1]; ++j) {
      const uint32_t n = j + 1 < r.lines.start[1] ? j + 1 : r.lines.start[0];
      perimeter += std::hypot(r.lines.x[n] - r.lines.x[j], r.lines.y[n] - r.lines.y[j], r.lines.z[n] - r.lines.z[j]);
    }
    SectionParams out = p;
    out.offset = 5.0;
    const SectionResult o = section(lens, out);
    ASSERT_EQ(o.lines.num_polylines(), r.lines.num_polylines());
    const double a0 = signed_area(r.lines, 0, axis), a1 = signed_area(o.lines, 0, axis);
    EXPECT_GT(a0, 0) << axis;
    EXPECT_NEAR(a1 - a0, 5.0 * perimeter, 0.05 * 5.0 * perimeter) << axis;
    out.offset = -5.0;
    EXPECT_LT(signed_area(section(lens, out).lines, 0, axis), a0);
    // Resampled at 3 m: no segment longer than 3 m.
    out.offset = 0;
    out.step = 3.0;
    const SectionResult s = section(lens, out);
    for (std::size_t l = 0; l < s.lines.num_polylines(); ++l)
      for (uint32_t j = s.lines.start[l]; j < s.lines.start[l + 1]; ++j) {
        const uint32_t n = j + 1 < s.lines.start[l + 1] ? j + 1 : s.lines.start[l];
        EXPECT_LE(std::hypot(s.lines.x[n] - s.lines.x[j], s.lines.y[n] - s.lines.y[j], s.lines.z[n] - s.lines.z[j]), 3.0 + 1e-9);
      }
  }
}

TEST(Section, SpacingGivesASeriesAcrossTheMesh) {
  GenerateParams g;
  g.triangles = 20000;
  const Mesh lens = generate_orebody(g);
  SectionParams p;
  p.axis = 0;
  p.at = 0.5;
  p.spacing = 100.0;  // the lens is 1200 m across x
  const SectionResult r = section(lens, p);
  // Every plane 100 m apart through the middle one, strictly inside the extent along x.
  const double lo = *std::min_element(lens.x.begin(), lens.x.end()), hi = *std::max_element(lens.x.begin(), lens.x.end());
  const double mid = 0.5 * (lo + hi);
  std::size_t expect = 0;
  for (int k = -20; k <= 20; ++k) expect += (mid + 100.0 * k > lo && mid + 100.0 * k < hi) ? 1 : 0;
  EXPECT_EQ(r.report.planes, expect);
  EXPECT_EQ(r.report.planes_cutting, r.report.planes);
  EXPECT_EQ(r.report.loops, r.lines.num_polylines());
  // A plane given by point and normal, not axis-aligned.
  SectionParams q;
  q.plane = SectionPlane{{g.centre_x, g.centre_y, g.centre_z}, {1, 1, 0.2}};
  const SectionResult s = section(lens, q);
  ASSERT_GE(s.lines.num_polylines(), 1u);
  EXPECT_LT(max_distance_to(lens, s.lines), 1e-6);
}

TEST(Section, OpenSurfaceGivesOpenLinesEndingAtTheBorder) {
  // A real fault surface (SCEC Rialto-Colton, native resolution): open lines.
  const Mesh fault = io::read_mesh(test::real_path("scec_cfm/PNRA-SJFZ-SBRN-Rialto_Colton_fault-CFM4_native.ts"));
  SectionParams p;
  p.axis = 2;
  p.at = 0.5;
  const SectionResult r = section(fault, p);
  ASSERT_GE(r.lines.num_polylines(), 1u);
  EXPECT_GE(r.report.open_lines, 1u);
  EXPECT_LT(max_distance_to(fault, r.lines), 1e-6);
}

TEST(Section, RepairedBabbittLoopsAreClosed) {
  const RepairResult fixed = repair(io::read_mesh(test::real_path("babbitt/Mpz.stl")));
  ASSERT_TRUE(check(fixed.mesh).valid);
  for (int axis = 0; axis < 3; ++axis)
    for (double at : {0.2, 0.5, 0.8}) {
      SectionParams p;
      p.axis = axis;
      p.at = at;
      const SectionResult r = section(fixed.mesh, p);
      EXPECT_EQ(r.report.open_lines, 0u) << axis << " " << at;
      EXPECT_GE(r.report.loops, 1u);
      EXPECT_LT(max_distance_to(fixed.mesh, r.lines), 1e-6);
    }
}

TEST(SectionCli, WritesLinesAndRefusesBadPlanes) {
  test::TempDir tmp;
  GenerateParams g;
  g.triangles = 5000;
  io::write_mesh(generate_orebody(g), tmp / "lens.ply");
  auto ok = test::run_lode({"section", "--mesh", (tmp / "lens.ply").string(), "--axis", "y", "--at", "0.3", "--offset",
                            "2", "--step", "10", "--out", (tmp / "s.csv").string(), "--report", (tmp / "r.json").string()});
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  const Polylines lines = io::read_polylines(tmp / "s.csv");
  EXPECT_GE(lines.num_polylines(), 1u);
  EXPECT_TRUE(std::filesystem::exists(tmp / "r.json"));
  // The plane misses the mesh: exit 2, nothing written.
  auto miss = test::run_lode({"section", "--mesh", (tmp / "lens.ply").string(), "--plane",
                              "0,0,0,0,0,1", "--out", (tmp / "miss.csv").string()});
  EXPECT_EQ(miss.exit_code, 2);
  EXPECT_NE(miss.err.find("no plane cuts the mesh"), std::string::npos) << miss.err;
  EXPECT_FALSE(std::filesystem::exists(tmp / "miss.csv"));
  auto bad = test::run_lode({"section", "--mesh", (tmp / "lens.ply").string(), "--plane", "1,2,x,0,0,1", "--out",
                             (tmp / "bad.csv").string()});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--plane"), std::string::npos) << bad.err;
  auto none = test::run_lode({"section", "--mesh", (tmp / "lens.ply").string(), "--out", (tmp / "none.csv").string()});
  EXPECT_EQ(none.exit_code, 2);
  auto mesh_out = test::run_lode({"section", "--mesh", (tmp / "lens.ply").string(), "--axis", "x", "--out",
                                  (tmp / "x.stl").string()});
  EXPECT_EQ(mesh_out.exit_code, 2);
}
