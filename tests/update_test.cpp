// The update pipeline's guarantees on generated orebodies at mine coordinates: exact snap,
// locality, topology, no self-intersections, determinism, transactional resident model, and
// clear errors.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <cmath>
#include <set>
#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/src/mesh_view.hpp"
#include "kernels/geometry/measures.hpp"
#include "kernels/polyline/preprocess.hpp"
#include "kernels/spatial/scene.hpp"
#include "lode/check.hpp"
#include "lode/error.hpp"
#include "lode/generate.hpp"
#include "lode/io.hpp"
#include "lode/update.hpp"
#include "support/test_support.hpp"

using namespace lode;

namespace {

struct Case {
  Mesh mesh;
  Polylines lines;
};

Case make_case(uint64_t seed, std::size_t triangles, double offset, std::size_t sections = 3, std::size_t open = 3,
               std::size_t crossing = 1) {
  GenerateParams g;
  g.seed = seed;
  g.triangles = triangles;
  GenerateLinesParams l;
  l.offset = offset;
  l.sections = sections;
  l.open_lines = open;
  l.crossing_pairs = crossing;
  l.points_per_line = 120;
  return {generate_orebody(g), generate_control_lines(g, l)};
}

// The control points the pipeline works with (the drawn lines after preprocessing with the
// pipeline's defaults), computed independently here.
kernels::ControlPolylines control_points(const Mesh& before, const Polylines& lines) {
  kernels::PreprocessParams pp;
  pp.sample_interval = kernels::mean_edge_length(view(before));
  pp.crossing_tolerance = 0.02 * pp.sample_interval;
  return kernels::preprocess_polylines(view(lines), pp).lines;
}

// How many of the given points are bit-identical to an output vertex.
std::size_t points_that_are_vertices(const Mesh& m, std::span<const double> x, std::span<const double> y,
                                     std::span<const double> z) {
  std::set<std::array<double, 3>> verts;
  for (std::size_t v = 0; v < m.num_vertices(); ++v) verts.insert({m.x[v], m.y[v], m.z[v]});
  std::size_t n = 0;
  for (std::size_t i = 0; i < x.size(); ++i) n += verts.count({x[i], y[i], z[i]});
  return n;
}

// Largest distance from the drawn polylines' own points to the output surface.
double max_surface_gap(const Mesh& m, const Polylines& p) {
  const kernels::Scene scene(view(m));
  std::vector<kernels::SurfacePoint> out(p.num_points());
  scene.closest_points(view(m), p.x, p.y, p.z, out);
  double worst = 0;
  for (const auto& sp : out) worst = std::max(worst, sp.distance);
  return worst;
}

void expect_guarantees(const Mesh& before, const Polylines& lines, const UpdateResult& r) {
  const UpdateReport& rep = r.report;
  EXPECT_EQ(rep.snap_ratio, 1.0);
  EXPECT_LT(rep.max_snap_gap, 1e-7);
  EXPECT_TRUE(rep.output_valid);
  EXPECT_TRUE(rep.output_closed);
  EXPECT_TRUE(rep.output_manifold);
  EXPECT_EQ(rep.self_intersecting_pairs, 0u);
  // Every control point is an output vertex, bit for bit; every drawn point lies on the output
  // within the simplification tolerance (1 mm).
  const kernels::ControlPolylines cp = control_points(before, lines);
  EXPECT_EQ(points_that_are_vertices(r.mesh, cp.x, cp.y, cp.z), cp.num_points());
  EXPECT_LT(max_surface_gap(r.mesh, lines), 1.0e-3 + 1e-7);
  // Locality: vertices not moved keep their bits, and ids of the input vertices are stable.
  ASSERT_GE(r.mesh.num_vertices(), before.num_vertices());
  std::size_t same = 0;
  for (std::size_t v = 0; v < before.num_vertices(); ++v)
    same += (r.mesh.x[v] == before.x[v] && r.mesh.y[v] == before.y[v] && r.mesh.z[v] == before.z[v]) ? 1 : 0;
  EXPECT_EQ(same, before.num_vertices() - rep.vertices_moved);
  EXPECT_LE(rep.vertices_moved, rep.roi_vertices);
  // The whole output is a valid closed manifold without self-intersections.
  const CheckReport chk = check(r.mesh);
  EXPECT_TRUE(chk.valid) << "border " << chk.border_edges << " nm " << chk.non_manifold_edges << " self "
                         << chk.self_intersecting_pairs << " degenerate " << chk.degenerate_faces;
  EXPECT_TRUE(chk.oriented);
  EXPECT_EQ(chk.components, 1u);
  // The volumes the pipeline tracks incrementally agree with a full recomputation.
  EXPECT_NEAR(rep.volume_before, check(before).signed_volume, 1e-9 * std::fabs(rep.volume_before));
  EXPECT_NEAR(rep.volume_after, chk.signed_volume, 1e-9 * std::fabs(rep.volume_after));
}

}  // namespace

TEST(Update, ClosedLoopsOpenLinesAndCrossingsSnapExactly) {
  const Case c = make_case(2, 40000, 4.0);
  const UpdateResult r = update(c.mesh, c.lines);
  expect_guarantees(c.mesh, c.lines, r);
  EXPECT_GT(r.report.crossings, 0u);
  EXPECT_GT(r.report.volume_after, r.report.volume_before);  // lines outside: the body grows
  EXPECT_GT(r.report.max_displacement, 3.0);
}

TEST(Update, LinesInsideTheBodyShrinkIt) {
  const Case c = make_case(3, 40000, -3.0);
  const UpdateResult r = update(c.mesh, c.lines);
  expect_guarantees(c.mesh, c.lines, r);
  EXPECT_LT(r.report.volume_after, r.report.volume_before);
}

TEST(Update, FarLinesWithAdaptiveRingsAndBiLaplacian) {
  const Case c = make_case(4, 40000, 12.0, 2, 2, 0);
  UpdateParams p;
  p.adaptive_rings = true;
  p.energy = Energy::bilaplacian;
  const UpdateResult r = update(c.mesh, c.lines, p);
  expect_guarantees(c.mesh, c.lines, r);
  UpdateParams fixed;
  fixed.energy = Energy::bilaplacian;
  EXPECT_GT(r.report.roi_vertices, update(c.mesh, c.lines, fixed).report.roi_vertices);
}

TEST(Update, UniformWeights) {
  const Case c = make_case(5, 30000, 3.0, 2, 2, 0);
  UpdateParams p;
  p.weights = Weights::uniform;
  expect_guarantees(c.mesh, c.lines, update(c.mesh, c.lines, p));
}

TEST(Update, DirectionalProjectionFallsBackToClosest) {
  const Case c = make_case(5, 30000, 3.0, 2, 2, 0);
  UpdateParams p;
  p.direction = std::array<double, 3>{0, 0, 1};
  const UpdateResult r = update(c.mesh, c.lines, p);
  expect_guarantees(c.mesh, c.lines, r);
  // Section loops wrap the rim, where vertical rays miss and the closest point is used: the
  // result still differs from a pure closest-point update on the lens top and bottom.
  EXPECT_FALSE(r.mesh == update(c.mesh, c.lines).mesh);
}

TEST(Update, SameBytesWithOneAndTwoThreads) {
  const Case c = make_case(6, 40000, 5.0);
  UpdateResult one, two;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = update(c.mesh, c.lines);
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    two = update(c.mesh, c.lines);
  }
  EXPECT_TRUE(one.mesh == two.mesh);
}

TEST(Update, ForceOutMaskKeepsVerticesStill) {
  const Case c = make_case(7, 30000, 4.0, 1, 0, 0);
  UpdateParams p;
  p.force_out.assign(c.mesh.num_vertices(), 0);
  // Freeze the upper half of the body.
  for (std::size_t v = 0; v < c.mesh.num_vertices(); ++v)
    if (c.mesh.z[v] > 250.0) p.force_out[v] = 1;
  const UpdateResult r = update(c.mesh, c.lines, p);
  EXPECT_EQ(r.report.snap_ratio, 1.0);
  for (std::size_t v = 0; v < c.mesh.num_vertices(); ++v) {
    if (!p.force_out[v]) continue;
    // Only chain vertices may move among frozen vertices (they always land on their line).
    if (r.mesh.x[v] != c.mesh.x[v] || r.mesh.y[v] != c.mesh.y[v] || r.mesh.z[v] != c.mesh.z[v]) {
      Polylines one;
      one.begin_polyline();
      one.add_point(r.mesh.x[v], r.mesh.y[v], r.mesh.z[v]);
      one.add_point(r.mesh.x[v], r.mesh.y[v], r.mesh.z[v] + 1e-3);
      double best = INFINITY;
      for (std::size_t l = 0; l < c.lines.num_polylines(); ++l)
        for (uint32_t i = c.lines.start[l]; i < c.lines.start[l + 1]; ++i) {
          const uint32_t j = i + 1 < c.lines.start[l + 1] ? i + 1 : c.lines.start[l];
          const double ax = c.lines.x[i], ay = c.lines.y[i], az = c.lines.z[i];
          const double bx = c.lines.x[j] - ax, by = c.lines.y[j] - ay, bz = c.lines.z[j] - az;
          const double px = r.mesh.x[v] - ax, py = r.mesh.y[v] - ay, pz = r.mesh.z[v] - az;
          const double l2 = bx * bx + by * by + bz * bz;
          const double t = l2 > 0 ? std::clamp((px * bx + py * by + pz * bz) / l2, 0.0, 1.0) : 0.0;
          const double dx = px - t * bx, dy = py - t * by, dz = pz - t * bz;
          best = std::min(best, std::sqrt(dx * dx + dy * dy + dz * dz));
        }
      EXPECT_LT(best, 1e-3) << "frozen vertex " << v << " moved off the lines";
    }
  }
}

TEST(Model, ResidentUpdatesAccumulateAndFailuresLeaveItUntouched) {
  const Case c = make_case(8, 30000, 3.0, 1, 1, 0);
  Model model(c.mesh);
  const UpdateReport first = model.update(c.lines);
  EXPECT_EQ(first.snap_ratio, 1.0);
  const Mesh after_first = model.mesh();
  // A second update on the already-updated resident model (lines pushed further out).
  GenerateParams g;
  g.seed = 8;
  g.triangles = 30000;
  GenerateLinesParams l;
  l.offset = 6.0;
  l.sections = 1;
  l.open_lines = 1;
  l.crossing_pairs = 0;
  l.points_per_line = 120;
  const Polylines further = generate_control_lines(g, l);
  const UpdateReport second = model.update(further);
  EXPECT_EQ(second.snap_ratio, 1.0);
  EXPECT_TRUE(second.output_valid);
  EXPECT_TRUE(check(model.mesh()).valid);
  EXPECT_EQ(second.volume_before, first.volume_after);
  EXPECT_NEAR(second.volume_after, check(model.mesh()).signed_volume, 1e-9 * second.volume_after);
  // A failing update (a point beyond the maximum distance) leaves the model bit-identical.
  const Mesh before_fail = model.mesh();
  Polylines bad = further;
  bad.z[0] += 1000;
  UpdateParams p;
  p.max_distance = 50;
  EXPECT_THROW(model.update(bad, p), ConstraintError);
  EXPECT_TRUE(model.mesh() == before_fail);
  (void)after_first;
}

TEST(Update, ClearErrors) {
  const Case c = make_case(9, 5000, 3.0, 1, 0, 0);
  Polylines empty;
  EXPECT_THROW(update(c.mesh, empty), InvalidInput);
  Polylines nan = c.lines;
  nan.x[3] = std::nan("");
  try {
    (void)update(c.mesh, nan);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("point 3"), std::string::npos) << e.what();
  }
  Mesh broken = c.mesh;
  broken.tri.pop_back();
  EXPECT_THROW(update(broken, c.lines), InvalidInput);
  UpdateParams far;
  far.max_distance = 1.0;
  try {
    (void)update(c.mesh, c.lines, far);
    FAIL();
  } catch (const ConstraintError& e) {
    EXPECT_NE(std::string(e.what()).find("polyline 0 point"), std::string::npos) << e.what();
  }
}

TEST(UpdateCli, WritesOutputAndReportOrNothing) {
  test::TempDir tmp;
  const Case c = make_case(10, 20000, 4.0, 2, 1, 1);
  io::write_mesh(c.mesh, tmp / "ore.ply");
  io::write_polylines(c.lines, tmp / "lines.csv");
  auto ok = test::run_lode({"update", "--mesh", (tmp / "ore.ply").string(), "--lines", (tmp / "lines.csv").string(),
                            "--out", (tmp / "out.obj").string(), "--report", (tmp / "r.json").string()});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  const auto j = nlohmann::json::parse(test::read_text(tmp / "r.json"));
  for (const char* key : {"input", "output", "polylines", "samples", "deformation_points", "roi_vertices",
                          "vertices_moved", "max_displacement_m", "max_snap_gap_m", "snap_ratio", "volume_before_m3",
                          "volume_after_m3", "output_valid", "timings_s"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["snap_ratio"].get<double>(), 1.0);
  EXPECT_TRUE(j["timings_s"].contains("total"));
  EXPECT_EQ(io::read_mesh(tmp / "out.obj").num_faces(), j["output"]["faces"].get<std::size_t>());

  // Too far: exit 1, nothing written.
  auto far = test::run_lode({"update", "--mesh", (tmp / "ore.ply").string(), "--lines", (tmp / "lines.csv").string(),
                             "--out", (tmp / "far.ply").string(), "--max-distance", "0.5"});
  EXPECT_EQ(far.exit_code, 1);
  EXPECT_FALSE(std::filesystem::exists(tmp / "far.ply"));
  // Output over an input: exit 2, input untouched.
  const std::string before = test::read_text(tmp / "lines.csv");
  auto same = test::run_lode({"update", "--mesh", (tmp / "ore.ply").string(), "--lines", (tmp / "lines.csv").string(),
                              "--out", (tmp / "lines.csv").string()});
  EXPECT_EQ(same.exit_code, 2);
  EXPECT_EQ(test::read_text(tmp / "lines.csv"), before);
  // Garbage lines file: exit 2 naming it.
  {
    std::ofstream f(tmp / "junk.csv");
    f << "id,x,y,z\n1,abc,2,3\n";
  }
  auto junk = test::run_lode({"update", "--mesh", (tmp / "ore.ply").string(), "--lines", (tmp / "junk.csv").string(),
                              "--out", (tmp / "j.ply").string()});
  EXPECT_EQ(junk.exit_code, 2);
  EXPECT_NE(junk.err.find("junk.csv"), std::string::npos) << junk.err;
  EXPECT_FALSE(std::filesystem::exists(tmp / "j.ply"));
}

// Real data: the caseron stope (BlastSight, ../shared/data/real/blastsight), whose triangles come in mixed
// order, updated from a horizontal section outline through its middle pushed 1.5 m outward.
TEST(UpdateReal, CaseronSectionPushedOutward) {
  const Mesh m = io::read_mesh(test::real_path("blastsight/caseron.off"));
  // The section at z = 0: where each edge crosses the plane, ordered by angle around the axis.
  std::vector<std::array<double, 3>> pts;
  std::set<std::pair<uint32_t, uint32_t>> seen;
  for (std::size_t f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      uint32_t a = m.tri[3 * f + k], b = m.tri[3 * f + (k + 1) % 3];
      if (a > b) std::swap(a, b);
      if (!seen.insert({a, b}).second) continue;
      if ((m.z[a] < 0) == (m.z[b] < 0)) continue;
      const double t = m.z[a] / (m.z[a] - m.z[b]);
      pts.push_back({m.x[a] + t * (m.x[b] - m.x[a]), m.y[a] + t * (m.y[b] - m.y[a]), 0.0});
    }
  ASSERT_GE(pts.size(), 4u);
  double cx = 0, cy = 0;
  for (const auto& p : pts) cx += p[0], cy += p[1];
  cx /= static_cast<double>(pts.size()), cy /= static_cast<double>(pts.size());
  std::sort(pts.begin(), pts.end(), [&](const auto& a, const auto& b) {
    return std::atan2(a[1] - cy, a[0] - cx) < std::atan2(b[1] - cy, b[0] - cx);
  });
  Polylines loop;
  loop.begin_polyline(true);
  for (const auto& p : pts) {
    const double dx = p[0] - cx, dy = p[1] - cy, r = std::hypot(dx, dy);
    loop.add_point(p[0] + 1.5 * dx / r, p[1] + 1.5 * dy / r, 0.0);
  }
  UpdateParams params;
  params.sample_interval = 4.0;  // much finer than the stope's 30 m triangles
  const UpdateResult r = update(m, loop, params);
  EXPECT_GT(r.report.faces_reoriented, 0u);
  EXPECT_EQ(r.report.snap_ratio, 1.0);
  EXPECT_LT(r.report.max_snap_gap, 1e-7);
  EXPECT_TRUE(r.report.output_valid);
  const CheckReport chk = check(r.mesh);
  EXPECT_TRUE(chk.valid);
  EXPECT_TRUE(chk.oriented);
  EXPECT_GT(chk.volume, check(m).volume);  // pushed outward: the stope grows
}

TEST(Update, SimplifyAfterwardsKeepsTheControlPolylinesExact) {
  const Case c = make_case(12, 30000, 4.0, 2, 2, 0);
  UpdateParams p;
  p.simplify_ratio = 0.4;
  const UpdateResult r = update(c.mesh, c.lines, p);
  EXPECT_TRUE(r.report.simplified);
  EXPECT_LT(r.report.output_faces, r.report.simplify_faces_before / 2);
  const kernels::ControlPolylines cp = control_points(c.mesh, c.lines);
  EXPECT_EQ(points_that_are_vertices(r.mesh, cp.x, cp.y, cp.z), cp.num_points());  // locked through the simplification
  EXPECT_LT(max_surface_gap(r.mesh, c.lines), 1.0e-3 + 1e-7);
  EXPECT_TRUE(check(r.mesh).valid);
}
