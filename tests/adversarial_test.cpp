// Adversarial inputs for every pipeline: each case ends in a correct result (whose report tells
// the truth about it) or a clear error (the right exception, or exit 2 with a message naming the
// culprit and no output written). Nothing may crash, hang or leave a partial file.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "lode/check.hpp"
#include "lode/error.hpp"
#include "lode/generate.hpp"
#include "lode/io.hpp"
#include "lode/repair.hpp"
#include "lode/snap.hpp"
#include "lode/update.hpp"
#include "support/test_support.hpp"

using namespace lode;

namespace {

const GenerateParams kBody = [] {
  GenerateParams g;
  g.seed = 21;
  g.triangles = 12000;
  return g;
}();

const Mesh& lens() {
  static const Mesh m = generate_orebody(kBody);
  return m;
}

// A polyline over the top of the lens at `height` metres above its centre plane.
Polylines over_top(std::initializer_list<std::array<double, 2>> xy, double above_surface) {
  const Mesh& m = lens();
  Polylines p;
  p.begin_polyline(false);
  for (const auto& q : xy) {
    // Height of the top surface near (x, y): the highest vertex within 15 m.
    double top = -INFINITY;
    for (std::size_t v = 0; v < m.num_vertices(); ++v)
      if (std::hypot(m.x[v] - (kBody.centre_x + q[0]), m.y[v] - (kBody.centre_y + q[1])) < 15) top = std::max(top, m.z[v]);
    if (!std::isfinite(top)) top = kBody.centre_z;
    p.add_point(kBody.centre_x + q[0], kBody.centre_y + q[1], top + above_surface);
  }
  return p;
}

// An update either throws one of Lode's errors, or returns a result whose report is true.
void expect_result_or_clear_error(const Mesh& mesh, const Polylines& lines, const UpdateParams& p = {},
                                  const std::string& what = "") {
  SCOPED_TRACE(what);
  try {
    const UpdateResult r = update(mesh, lines, p);
    EXPECT_EQ(r.report.snap_ratio, 1.0);
    const CheckReport c = check(r.mesh);
    EXPECT_EQ(r.report.output_closed, c.closed);
    EXPECT_EQ(r.report.output_manifold, c.manifold);
    // Pairs the report counts are the ones touching its region; the rest of the input was clean.
    EXPECT_EQ(r.report.self_intersecting_pairs == 0, c.self_intersecting_pairs == check(mesh).self_intersecting_pairs)
        << "report " << r.report.self_intersecting_pairs << " whole " << c.self_intersecting_pairs << " input "
        << check(mesh).self_intersecting_pairs;
  } catch (const Error& e) {
    EXPECT_FALSE(std::string(e.what()).empty());
  }
}

Mesh sheet(int n, double x0 = 500000.0, double y0 = 7000000.0, double scale = 1.0) {
  Mesh s;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) s.add_vertex(x0 + scale * i, y0 + scale * j, 0.05 * scale * std::sin(i * 0.7) * std::cos(j * 0.4));
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const auto a = static_cast<uint32_t>(j * (n + 1) + i);
      s.add_face(a, a + 1, a + n + 2);
      s.add_face(a, a + n + 2, a + n + 1);
    }
  return s;
}

}  // namespace

// ---- update: awkward control polylines ----

TEST(AdversarialUpdate, LinesFarFromTheModel) {
  expect_result_or_clear_error(lens(), over_top({{-100, 0}, {-50, 10}, {0, 20}, {50, 10}}, 400.0));
  UpdateParams strict;
  strict.max_distance = 50;
  EXPECT_THROW(update(lens(), over_top({{-100, 0}, {0, 20}}, 400.0), strict), ConstraintError);
}

// A line at 1e300 (or in another coordinate system) is not an edit of the model: refused as
// bad input naming the polyline and point, before anything overflows; nothing is written.
TEST(AdversarialUpdate, LineAtAnAbsurdDistanceIsRefused) {
  for (double far : {1e300, 1e12}) {
    Polylines line;
    line.begin_polyline(false);
    line.add_point(far, 7000000, 250);
    line.add_point(far, 7000010, 250);
    try {
      (void)update(lens(), line);
      ADD_FAILURE() << far << " accepted";
    } catch (const InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find("control polyline 0, point 0"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("coordinate system"), std::string::npos) << e.what();
    }
  }
  test::TempDir tmp;
  io::write_mesh(lens(), tmp.path() / "m.ply");
  {
    std::ofstream f(tmp.path() / "far.csv");
    f << "id,x,y,z\n0,1e300,7000000,250\n0,1e300,7000010,250\n";
  }
  const auto r = test::run_lode({"update", "--mesh", (tmp.path() / "m.ply").string(), "--lines",
                                 (tmp.path() / "far.csv").string(), "--out", (tmp.path() / "o.ply").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_FALSE(std::filesystem::exists(tmp.path() / "o.ply"));
  // A face count of 0 is refused in a line, not with the range of a double.
  const auto s = test::run_lode({"simplify", "--mesh", (tmp.path() / "m.ply").string(), "--faces", "0", "--out",
                                 (tmp.path() / "s.ply").string()});
  EXPECT_EQ(s.exit_code, 2);
  EXPECT_NE(s.err.find("--faces: must be at least 4 (given: 0)"), std::string::npos) << s.err;
  EXPECT_LT(s.err.size(), 200u) << s.err;
  // Every range reads the same way, with the option's real bounds.
  const std::string m = (tmp.path() / "m.ply").string();
  for (const auto& [args, message] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"simplify", "--mesh", m, "--faces", "3", "--out", "s.ply"}, "--faces: must be at least 4 (given: 3)"},
           {{"simplify", "--mesh", m, "--ratio", "1.5", "--out", "s.ply"}, "--ratio: must be between 0 and 1 (given: 1.5)"},
           {{"simplify", "--mesh", m, "--feature-angle", "200", "--ratio", "0.5", "--out", "s.ply"},
            "--feature-angle: must be between 0 and 180 (given: 200)"},
           {{"reconstruct", "--mesh", m, "--edge", "-1", "--out", "r.ply"}, "--edge: must be greater than 0 (given: -1)"},
           {{"check", "--mesh", m, "--threads", "-2"}, "--threads: must be 0 or more (given: -2)"},
           {{"generate", "--out", "g.ply", "--triangles", "5"}, "--triangles: must be at least 12 (given: 5)"},
           {{"model", "--lines", "l.csv", "--cell", "1", "--band", "0", "--out", "o.ply"},
            "--band: must be between 1 and 16 (given: 0)"}}) {
    const auto e = test::run_lode(args);
    EXPECT_EQ(e.exit_code, 2) << args[0] << " " << args[3];
    EXPECT_NE(e.err.find(message), std::string::npos) << e.err;
    EXPECT_LT(e.err.size(), 200u) << e.err;
  }
}

// A model at 1e150 (a unit or export gone wrong): every squared distance and volume overflows,
// and Embree's float frame cannot hold it. Every command refuses it naming a vertex, exit 2,
// nothing written (it was exit 1, "2010 control points farther than the maximum distance inf
// ... distance 0").
TEST(AdversarialUpdate, CoordinatesBeyondTheComputationAreRefused) {
  test::TempDir tmp;
  Mesh big = lens();
  Polylines lines = over_top({{-50, 0}, {50, 0}}, 2.0);
  for (auto* c : {&big.x, &big.y, &big.z, &lines.x, &lines.y, &lines.z})
    for (double& v : *c) v *= 1e150;
  io::write_mesh(big, tmp / "m.ply");
  io::write_polylines(lines, tmp / "l.csv");
  const std::string m = (tmp / "m.ply").string(), l = (tmp / "l.csv").string(), out = (tmp / "o.ply").string();
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {"update", "--mesh", m, "--lines", l, "--out", out},
           {"check", "--mesh", m},
           {"repair", "--mesh", m, "--out", out},
           {"simplify", "--mesh", m, "--ratio", "0.5", "--out", out},
           {"reconstruct", "--mesh", m, "--edge", "1e151", "--out", out},
           {"snap", "--mesh", m, "--lines", l, "--out", out}}) {
    const auto r = test::run_lode(args);
    EXPECT_EQ(r.exit_code, 2) << args[0] << ": " << r.err;
    EXPECT_NE(r.err.find("larger than 1e+15 model units"), std::string::npos) << args[0] << ": " << r.err;
    EXPECT_NE(r.err.find("vertex 0 at ("), std::string::npos) << args[0] << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << args[0];
  }
}

// 200,000 points within a metre (the fuzzer's old finding: 108 s, then out of memory): the
// crossing search counts its candidate pairs first and refuses the tangle as bad input.
TEST(AdversarialUpdate, TangleOfTwoHundredThousandPointsIsRefused) {
  Polylines tangle;
  tangle.begin_polyline(false);
  uint64_t state = 12345;
  auto next = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) / 9007199254740992.0 - 0.5;
  };
  const GenerateParams& g = kBody;
  for (int i = 0; i < 200000; ++i) tangle.add_point(g.centre_x + next(), g.centre_y + next(), g.centre_z + 15 + next());
  try {
    (void)update(lens(), tangle);
    ADD_FAILURE() << "a tangle was accepted";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("tangle"), std::string::npos) << e.what();
  }
}

TEST(AdversarialUpdate, SelfCrossingDoublingBackRepeatedAndCollinear) {
  // A figure of eight crossing itself.
  Polylines eight;
  eight.begin_polyline(false);
  for (int k = 0; k <= 40; ++k) {
    const double t = 2 * std::numbers::pi * k / 40.0;
    eight.add_point(kBody.centre_x + 120 * std::sin(t), kBody.centre_y + 60 * std::sin(2 * t), kBody.centre_z + 95);
  }
  expect_result_or_clear_error(lens(), eight);
  // Out and back along the same path.
  expect_result_or_clear_error(lens(), over_top({{-80, 0}, {0, 0}, {80, 0}, {0, 0}, {-80, 0}}, 3.0));
  // Repeated and collinear points.
  expect_result_or_clear_error(lens(), over_top({{-80, 5}, {-80, 5}, {-40, 5}, {-40, 5}, {0, 5}, {40, 5}, {40, 5}}, 2.0));
}

TEST(AdversarialUpdate, LongerThanTheModelAndTinyAngleCrossings) {
  expect_result_or_clear_error(lens(), over_top({{-900, 0}, {-300, 0}, {0, 0}, {300, 0}, {900, 0}}, 3.0));
  Polylines two = over_top({{-150, -10}, {150, 10}}, 3.0);
  const Polylines b = over_top({{-150, 10}, {150, -10}}, 3.0);  // crosses at about 7.6 degrees
  two.begin_polyline(false);
  for (std::size_t i = 0; i < b.num_points(); ++i) two.add_point(b.x[i], b.y[i], b.z[i]);
  Polylines tiny = over_top({{-150, -0.5}, {150, 0.5}}, 3.0);  // about 0.2 degrees
  const Polylines c = over_top({{-150, 0.5}, {150, -0.5}}, 3.0);
  tiny.begin_polyline(false);
  for (std::size_t i = 0; i < c.num_points(); ++i) tiny.add_point(c.x[i], c.y[i], c.z[i]);
  expect_result_or_clear_error(lens(), two);
  expect_result_or_clear_error(lens(), tiny);
}

TEST(AdversarialUpdate, ControlPointsExactlyOnVerticesAndEdges) {
  const Mesh& m = lens();
  Polylines p;
  p.begin_polyline(false);
  // Consecutive vertices of the mesh along a row of the grid, and the middles of their edges.
  uint32_t v = 0;
  for (std::size_t i = 1; i < m.num_vertices(); ++i)
    if (m.z[i] > m.z[v]) v = static_cast<uint32_t>(i);
  const uint32_t f = [&] {
    for (uint32_t k = 0; k < m.num_faces(); ++k)
      if (m.tri[3 * k] == v) return k;
    return 0u;
  }();
  const uint32_t a = m.tri[3 * f], b = m.tri[3 * f + 1], c = m.tri[3 * f + 2];
  p.add_point(m.x[a], m.y[a], m.z[a]);
  p.add_point(0.5 * (m.x[a] + m.x[b]), 0.5 * (m.y[a] + m.y[b]), 0.5 * (m.z[a] + m.z[b]));
  p.add_point(m.x[b], m.y[b], m.z[b]);
  p.add_point(m.x[c], m.y[c], m.z[c]);
  const UpdateResult r = update(m, p);
  EXPECT_EQ(r.report.snap_ratio, 1.0);
  EXPECT_TRUE(r.report.output_valid);
  EXPECT_LT(r.report.max_displacement, 1e-9);  // the line lies on the surface already (to rounding)
}

TEST(AdversarialUpdate, RingRadiusZeroHugeAndWholeModel) {
  const Polylines l = over_top({{-60, 0}, {0, 15}, {60, 0}}, 2.0);
  for (uint32_t rings : {0u, 1u, 100000u}) {
    UpdateParams p;
    p.rings = rings;
    expect_result_or_clear_error(lens(), l, p);
  }
  UpdateParams all;
  all.rings = 100000;
  const UpdateResult r = update(lens(), l, all);
  EXPECT_EQ(r.report.roi_vertices, r.report.output_vertices);  // the ROI is the whole model
}

// ---- update: awkward models ----

TEST(AdversarialUpdate, TinyDegenerateOpenNonManifoldAndMultiComponentModels) {
  Mesh one;
  one.add_vertex(500000, 7000000, 0), one.add_vertex(500010, 7000000, 0), one.add_vertex(500000, 7000010, 0);
  one.add_face(0, 1, 2);
  Polylines l1;
  l1.begin_polyline(false);
  l1.add_point(500002, 7000002, 0.5);
  l1.add_point(500005, 7000003, 0.5);
  expect_result_or_clear_error(one, l1, {}, "single triangle");

  Mesh flat = one;  // zero area: collinear corners
  flat.y[2] = 7000000;
  flat.x[2] = 500005;
  expect_result_or_clear_error(flat, l1, {}, "zero area");

  Mesh dup = lens();
  dup.add_face(dup.tri[0], dup.tri[1], dup.tri[2]);
  expect_result_or_clear_error(dup, over_top({{-60, 0}, {60, 0}}, 2.0), {}, "duplicate faces");

  const Mesh open = sheet(30);
  Polylines l2;
  l2.begin_polyline(false);
  for (int i = 0; i <= 10; ++i) l2.add_point(500003.3 + 2.1 * i, 7000014.6 + 0.3 * i, 0.8);
  const UpdateResult ro = update(open, l2);
  EXPECT_EQ(ro.report.snap_ratio, 1.0);
  EXPECT_TRUE(ro.report.output_valid);
  EXPECT_FALSE(ro.report.output_closed);  // open in, open out

  Mesh bowtie = test::make_box(500000, 7000000, 0, 500010, 7000010, 10);
  const Mesh second = test::make_box(500010, 7000010, 10, 500020, 7000020, 20);
  for (std::size_t v = 0; v < second.num_vertices(); ++v) bowtie.add_vertex(second.x[v], second.y[v], second.z[v]);
  for (uint32_t t : second.tri) bowtie.tri.push_back(t == 0 ? 7 : t + 8);  // shares the corner vertex 7
  Polylines l3;
  l3.begin_polyline(false);
  l3.add_point(500002, 7000002, 10.5);
  l3.add_point(500008, 7000003, 10.5);
  expect_result_or_clear_error(bowtie, l3, {}, "bow-tie");

  Mesh two = lens();
  const Mesh other = lens();
  const auto off = static_cast<uint32_t>(two.num_vertices());
  for (std::size_t v = 0; v < other.num_vertices(); ++v) two.add_vertex(other.x[v] + 3000, other.y[v], other.z[v]);
  for (uint32_t t : other.tri) two.tri.push_back(t + off);
  const UpdateResult rt = update(two, over_top({{-60, 0}, {60, 0}}, 2.0));
  EXPECT_TRUE(rt.report.output_valid);
  for (std::size_t v = off; v < off + other.num_vertices(); ++v) ASSERT_EQ(rt.mesh.x[v], two.x[v]);  // the other body is untouched
}

TEST(AdversarialUpdate, CoordinatesOfTenMillionAndNearZero) {
  for (double x0 : {1e7, 0.0}) {
    const double scale = x0 == 0 ? 1e-3 : 1.0;  // near zero: a millimetre-sized model
    const Mesh m = sheet(25, x0, x0 == 0 ? 0.0 : 1e7, scale);
    Polylines l;
    l.begin_polyline(false);
    for (int i = 0; i <= 8; ++i) l.add_point(x0 + scale * (4.3 + 2.0 * i), (x0 == 0 ? 0.0 : 1e7) + scale * 11.7, 0.6 * scale);
    const UpdateResult r = update(m, l);
    EXPECT_EQ(r.report.snap_ratio, 1.0) << x0;
    EXPECT_TRUE(r.report.output_valid) << x0;
    EXPECT_LT(r.report.max_snap_gap, 1e-9 * 25 * scale * 10) << x0;
  }
}

TEST(AdversarialUpdate, EmptyInputs) {
  EXPECT_THROW(update(lens(), Polylines{}), InvalidInput);
  EXPECT_THROW(update(Mesh{}, over_top({{0, 0}, {10, 0}}, 1.0)), InvalidInput);
  Polylines single;
  single.begin_polyline(false);
  single.add_point(kBody.centre_x, kBody.centre_y, kBody.centre_z);
  EXPECT_THROW(update(lens(), single), InvalidInput);  // one point is not a polyline
}

// ---- snap and clip ----

TEST(AdversarialSnap, DuplicateAndNearlyCoincidentPoints) {
  const Mesh& m = lens();
  SnapInput in;
  for (int k = 0; k < 2; ++k) in.points.x.push_back(m.x[10] + 0.2), in.points.y.push_back(m.y[10]), in.points.z.push_back(m.z[10] + 0.1);
  in.points.x.push_back(m.x[10] + 0.201), in.points.y.push_back(m.y[10]), in.points.z.push_back(m.z[10] + 0.1);
  in.points.x.push_back(m.x[50]), in.points.y.push_back(m.y[50]), in.points.z.push_back(m.z[50]);  // exactly on a vertex
  const SnapResult r = snap(m, in);
  EXPECT_EQ(r.report.points_snapped, 4u);
  EXPECT_TRUE(check(r.mesh).valid);
}

TEST(AdversarialSnap, BoundariesThatCannotClip) {
  const Mesh s = sheet(20);
  SnapInput back;  // doubling back on itself
  back.boundaries.begin_polyline(false);
  back.boundaries.add_point(500000.0, 7000005.5, 0);
  back.boundaries.add_point(500020.0, 7000005.5, 0);
  back.boundaries.add_point(500000.0, 7000005.5, 0);
  EXPECT_THROW(snap(s, back), Error);
  SnapInput far;
  far.boundaries.begin_polyline(true);
  for (auto [x, y] : {std::pair{0.0, 0.0}, {5.0, 0.0}, {5.0, 5.0}})
    far.boundaries.add_point(500000.0 + x, 7000000.0 + y, 500.0);
  const SnapResult r = snap(s, far);  // too far: left, nothing clipped
  EXPECT_EQ(r.report.boundaries_left, std::vector<uint32_t>{0});
  EXPECT_EQ(r.report.faces_clipped, 0u);
  EXPECT_EQ(r.mesh.num_faces(), s.num_faces());
}

// ---- check and files through the command line ----

TEST(AdversarialFiles, EmptyTruncatedDirectoryMissingAndUnwritable) {
  test::TempDir tmp;
  io::write_mesh(lens(), tmp / "ok.ply");
  io::write_polylines(over_top({{-50, 0}, {50, 0}}, 2.0), tmp / "l.csv");
  { std::ofstream(tmp / "empty.ply"); }
  {
    const std::string full = test::read_text(tmp / "ok.ply");
    std::ofstream(tmp / "cut.ply", std::ios::binary) << full.substr(0, full.size() / 2);
  }
  std::filesystem::create_directories(tmp / "adir.ply");
  for (const std::string bad : {"empty.ply", "cut.ply", "adir.ply", "missing.ply"}) {
    for (const std::string cmd : {"check", "update", "repair", "snap"}) {
      std::vector<std::string> args{cmd, "--mesh", (tmp / bad).string()};
      if (cmd == "update") args.insert(args.end(), {"--lines", (tmp / "l.csv").string()});
      if (cmd == "snap") args.insert(args.end(), {"--lines", (tmp / "l.csv").string()});
      if (cmd != "check") args.insert(args.end(), {"--out", (tmp / ("o_" + cmd + ".ply")).string()});
      const auto r = test::run_lode(args);
      EXPECT_EQ(r.exit_code, 2) << cmd << " " << bad << ": " << r.err;
      EXPECT_NE(r.err.find(bad), std::string::npos) << cmd << " " << bad << ": " << r.err;
      EXPECT_FALSE(std::filesystem::exists(tmp / ("o_" + cmd + ".ply")));
    }
  }
  // Outputs that cannot be written: a missing directory, and a path through a regular file.
  for (const std::string& out : {(tmp / "no/such/o.ply").string(), (tmp / "ok.ply/o.ply").string()}) {
    const auto r = test::run_lode({"update", "--mesh", (tmp / "ok.ply").string(), "--lines", (tmp / "l.csv").string(), "--out", out});
    EXPECT_EQ(r.exit_code, 2) << out << ": " << r.err;
  }
  // Nothing else appeared in the directory (no temporary files left behind).
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(tmp.path())) files += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(files, 4u);  // ok.ply, l.csv, empty.ply, cut.ply
}

TEST(AdversarialFiles, InterruptedRunLeavesNothing) {
  test::TempDir tmp;
  GenerateParams big;
  big.triangles = 600000;
  io::write_mesh(generate_orebody(big), tmp / "big.ply");
  GenerateLinesParams gl;
  io::write_polylines(generate_control_lines(big, gl), tmp / "l.csv");
  for (int sig : {SIGTERM, SIGINT}) {
    const auto r = test::run_lode_signalled({"update", "--mesh", (tmp / "big.ply").string(), "--lines",
                                             (tmp / "l.csv").string(), "--out", (tmp / "out.ply").string()},
                                            sig, 150);
    if (r.exit_code == 0) {  // the machine was fast enough to finish first: the output is whole
      EXPECT_NO_THROW(io::read_mesh(tmp / "out.ply"));
      std::filesystem::remove(tmp / "out.ply");
      continue;
    }
    // 130: our handler stopped the run at a stage boundary; 128 + signal: the signal came before
    // main() installed it (a loaded machine) and killed the process outright. Either way, no file.
    EXPECT_TRUE(r.exit_code == 130 || r.exit_code == 128 + sig) << r.exit_code << " " << r.err;
    EXPECT_FALSE(std::filesystem::exists(tmp / "out.ply")) << r.exit_code << " " << r.err;
  }
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(tmp.path())) files += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(files, 2u);
}

TEST(AdversarialFiles, MaxMemoryGuardRefusesClearly) {
  test::TempDir tmp;
  io::write_mesh(lens(), tmp / "m.ply");
  const auto r = test::run_lode({"check", "--mesh", (tmp / "m.ply").string(), "--max-memory", "0.5"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--max-memory"), std::string::npos) << r.err;
  EXPECT_EQ(test::run_lode({"check", "--mesh", (tmp / "m.ply").string(), "--max-memory", "4096", "-q"}).exit_code, 0);
}
