// `lode section`: plane sections of meshes at mine coordinates and of the real wireframes,
// their orientation and offsets, and the command's output and refusals.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "engine/src/mesh_view.hpp"
#include "kernels/polyline/plane_section.hpp"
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

// Points of polyline i where the line turns straight back (its two segments overlap), and pairs
// of segments that are not neighbours and cross or touch (in the plane of axis k).
std::pair<std::size_t, std::size_t> folds(const Polylines& p, std::size_t i, int k) {
  const std::vector<double>* c[3] = {&p.x, &p.y, &p.z};
  const auto& u = *c[(k + 1) % 3];
  const auto& v = *c[(k + 2) % 3];
  const uint32_t s = p.start[i], e = p.start[i + 1], n = e - s;
  const bool closed = p.closed[i] != 0;
  auto nx = [&](uint32_t j) { return s + (j - s + 1) % n; };
  std::size_t back = 0, cross = 0;
  for (uint32_t j = s; j < e; ++j) {
    if (!closed && (j == s || j + 1 == e)) continue;
    const uint32_t a = j == s ? e - 1 : j - 1, c2 = nx(j);
    const double ax = u[j] - u[a], ay = v[j] - v[a], bx = u[c2] - u[j], by = v[c2] - v[j];
    if (ax * bx + ay * by < 0 && std::fabs(ax * by - ay * bx) <= 1e-9 * std::hypot(ax, ay) * std::hypot(bx, by)) ++back;
  }
  const uint32_t segs = closed ? n : n - 1;
  auto orient = [&](uint32_t a, uint32_t b, uint32_t q) {
    const double d = (u[b] - u[a]) * (v[q] - v[a]) - (v[b] - v[a]) * (u[q] - u[a]);
    return (d > 0) - (d < 0);
  };
  for (uint32_t x = 0; x < segs; ++x)
    for (uint32_t y = x + 2; y < segs; ++y) {
      if (closed && x == 0 && y == segs - 1) continue;
      const uint32_t a = s + x, b = nx(a), q = s + y, r = nx(q);
      const int o1 = orient(a, b, q), o2 = orient(a, b, r), o3 = orient(q, r, a), o4 = orient(q, r, b);
      // A point of one segment on the other (collinear and within its box) or a proper crossing.
      auto on = [&](uint32_t p0, uint32_t p1, uint32_t t) {
        return std::min(u[p0], u[p1]) <= u[t] && u[t] <= std::max(u[p0], u[p1]) && std::min(v[p0], v[p1]) <= v[t] &&
               v[t] <= std::max(v[p0], v[p1]);
      };
      if ((o1 * o2 < 0 && o3 * o4 < 0) || (o1 == 0 && on(a, b, q)) || (o2 == 0 && on(a, b, r)) ||
          (o3 == 0 && on(q, r, a)) || (o4 == 0 && on(q, r, b)))
        ++cross;
    }
  return {back, cross};
}

}  // namespace

// A corner cut by a 2 mm segment, pushed in by 15: the short segment's moved copy would come
// out reversed (its two mitres pass each other) and leave a spike doubling back; it goes, and
// the corner is the crossing of its neighbours' moved lines.
TEST(SectionOffset, ShortSegmentAtACornerPushedInLeavesNoSpike) {
  kernels::SectionLines l;
  const double pts[][2] = {{0, 0}, {100, 0}, {100, 99.998}, {99.998, 100}, {0, 100}};
  for (const auto& q : pts) l.x.push_back(500000 + q[0]), l.y.push_back(7000000 + q[1]), l.z.push_back(250);
  l.start.push_back(5);
  l.closed.push_back(1);
  kernels::Plane pl;
  pl.point = {500000, 7000000, 250};
  pl.normal = {0, 0, 1};
  pl.axis = 2;
  EXPECT_EQ(kernels::offset_section_lines(l, 0, pl, -15.0), 0u);
  ASSERT_EQ(l.num_polylines(), 1u);
  ASSERT_EQ(l.x.size(), 4u);
  const double want[][2] = {{15, 15}, {85, 15}, {85, 85}, {15, 85}};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(l.x[i] - 500000, want[i][0], 1e-6) << i;
    EXPECT_NEAR(l.y[i] - 7000000, want[i][1], 1e-6) << i;
  }
  // Pushed in farther than it is wide, the loop vanishes.
  kernels::SectionLines gone;
  for (const auto& q : pts) gone.x.push_back(q[0]), gone.y.push_back(q[1]), gone.z.push_back(0);
  gone.start.push_back(5);
  gone.closed.push_back(1);
  EXPECT_EQ(kernels::offset_section_lines(gone, 0, pl, -60.0), 1u);
  EXPECT_EQ(gone.num_polylines(), 0u);
}

// A small loop (a section through a bump a few decimetres wide) pushed in by metres: its moved
// segments can all keep their directions while the loop comes out turned inside out, wider than
// it was (a 0.55 m loop of a worn soak model came out 7.5 m across and the update refused the
// line); it vanishes instead, and the report says so.
TEST(SectionOffset, SmallLoopPushedInFarVanishesRatherThanTurnInsideOut) {
  kernels::Plane pl;
  pl.point = {500000, 7000000, 250};
  pl.normal = {0, 0, 1};
  pl.axis = 2;
  {
    // The loop of the worn soak model (x, z in the plane y = 6999972.17, the repeated last point
    // left out): 16 m long and thin. Pushed in by 2.66 m it came out turned inside out, 2.2 m
    // across, and the update refused the line ("turns straight back on itself").
    const double xz[][2] = {
      {499433.7694399272, 249.57441496300538}, {499434.36628376617, 248.91615778154897},
      {499435.03426776076, 247.9330561681533}, {499434.99113440426, 245.97213057730474},
      {499436.11980171024, 245.12608851139976}, {499434.3239028642, 245.1531991403249},
      {499433.4324227687, 245.40784129213253}, {499432.7261755597, 245.43662044261654},
      {499431.87137189525, 245.51621731436646}, {499431.7374639152, 245.53116541041783},
      {499429.7987393805, 245.68742060155807}, {499428.30906903767, 245.73794975250794},
      {499427.313405574, 245.83048665652728}, {499426.1544680389, 246.08047590700133},
      {499424.26909527683, 246.06249460972447}, {499423.56160849833, 246.1499719588095},
      {499423.4019167261, 246.11541466786778}, {499423.30848287366, 246.11819598182157},
      {499423.1983628475, 246.15897290837168}, {499422.49131182116, 246.56439396488216},
      {499421.9183372163, 246.91128758890437}, {499421.6019124863, 247.06624858233184},
      {499421.54222454596, 247.10936798587136}, {499420.6202090748, 247.7297342035203},
      {499420.39098820474, 247.92684986289473}, {499420.35281329753, 248.01349996265478},
      {499420.40550471446, 248.19426169579032}, {499420.9849113874, 248.61101608973624},
      {499421.2331510492, 248.27078649453955}, {499421.96989385085, 248.41391469292677},
      {499424.1621671686, 248.73930195923867}, {499424.8154947697, 248.80104181648127},
      {499425.3468578541, 248.94032616556538}, {499424.9420625574, 249.1612096418903},
      {499425.3275715506, 249.19672292426526}, {499426.8193308112, 250.75153087518876},
      {499426.7461909266, 250.87989387764281}, {499426.86191396357, 250.89300693090127},
      {499426.9006486253, 250.93439898467093}, {499426.9286065809, 250.99442323035626},
      {499427.45567902044, 252.03632945931957}, {499428.2271519868, 251.96417407761155},
      {499429.2215542372, 251.73274833232085}, {499431.1145027265, 250.92748747630574},
      {499431.40386361134, 250.64152793089514}, {499431.79034130985, 250.6569860463599},
      {499432.21121380804, 250.58835847107684}, {499432.5774817501, 250.4981505964058},
      {499432.7310092396, 250.33622572991666}, {499432.9213481361, 249.8449633158742},
      {499434.05609719455, 250.36584894091197}};
    const std::size_t n = sizeof xz / sizeof xz[0];
    kernels::Plane py;
    py.point = {499427.6, 6999972.173849957, 248.3};
    py.normal = {0, 1, 0};
    py.axis = 1;
    kernels::SectionLines in, out;
    for (std::size_t i = 0; i < n; ++i) in.x.push_back(xz[i][0]), in.y.push_back(6999972.173849957), in.z.push_back(xz[i][1]);
    in.start.push_back(static_cast<uint32_t>(n));
    in.closed.push_back(1);
    out = in;
    // One way of the plane's normal shrinks it (and takes it away), the other grows it.
    const std::size_t a = kernels::offset_section_lines(in, 0, py, -2.66246), b = kernels::offset_section_lines(out, 0, py, 2.66246);
    EXPECT_EQ(a + b, 1u);
    EXPECT_EQ(in.num_polylines() + out.num_polylines(), 1u);
  }
  for (int sides : {3, 4, 5, 7, 12, 40})
    for (double push : {0.3, 1.0, 2.66, 10.0}) {
      kernels::SectionLines l;
      for (int i = 0; i < sides; ++i) {
        const double a = 2 * 3.14159265358979 * i / sides;
        l.x.push_back(500000 + 0.275 * std::cos(a)), l.y.push_back(7000000 + 0.275 * std::sin(a)), l.z.push_back(250);
      }
      l.start.push_back(static_cast<uint32_t>(sides));
      l.closed.push_back(1);
      EXPECT_EQ(kernels::offset_section_lines(l, 0, pl, -push), 1u) << sides << " sides, pushed in " << push;
      EXPECT_EQ(l.num_polylines(), 0u) << sides << " sides, pushed in " << push;
    }
}

// The guard after the offset and the resampling: a point where the line turns straight back
// goes (until none is left), and a loop left with fewer than three points goes too.
TEST(SectionOffset, SpikesAreRemovedAndDegenerateLoopsGo) {
  kernels::SectionLines l;
  // A square with a spike at its third corner (out to x = 120 and straight back), then a loop
  // that is only a segment there and back.
  const double sq[][2] = {{0, 0}, {100, 0}, {120, 0}, {100, 0}, {100, 100}, {0, 100}};
  for (const auto& q : sq) l.x.push_back(500000 + q[0]), l.y.push_back(7000000 + q[1]), l.z.push_back(250);
  l.start.push_back(6);
  l.closed.push_back(1);
  const double seg[][2] = {{0, 200}, {50, 200}, {0, 200}};
  for (const auto& q : seg) l.x.push_back(500000 + q[0]), l.y.push_back(7000000 + q[1]), l.z.push_back(250);
  l.start.push_back(9);
  l.closed.push_back(1);
  EXPECT_EQ(kernels::remove_spikes(l, 0), 1u);
  ASSERT_EQ(l.num_polylines(), 1u);
  const double want[][2] = {{0, 0}, {100, 0}, {100, 100}, {0, 100}};
  ASSERT_EQ(l.x.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(l.x[i], 500000 + want[i][0]) << i;
    EXPECT_EQ(l.y[i], 7000000 + want[i][1]) << i;
  }
}

// Every section of the repaired Babbitt wireframe the update sweep uses, pushed in and out:
// no line turns straight back on itself or crosses itself.
TEST(SectionOffset, BabbittPushedLinesAreSimple) {
  const RepairResult fixed = repair(io::read_mesh(test::real_path("babbitt/Mpz.stl")));
  for (int axis = 0; axis < 3; ++axis)
    for (double at = 0.1; at < 0.91; at += 0.05)
      for (double offset : {-25.0, -15.0, 10.0, 25.0}) {
        SectionParams p;
        p.axis = axis;
        p.at = at;
        p.offset = offset;
        p.step = 15;
        const SectionResult r = section(fixed.mesh, p);
        for (std::size_t i = 0; i < r.lines.num_polylines(); ++i) {
          const auto [back, cross] = folds(r.lines, i, axis);
          EXPECT_EQ(back, 0u) << axis << " " << at << " " << offset << " line " << i;
          EXPECT_EQ(cross, 0u) << axis << " " << at << " " << offset << " line " << i;
        }
      }
}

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
