// The update on data nobody here drew and on meshes that break naive embeddings: section edits
// of the repaired Babbitt wireframe (a fixed subset of scripts/update-sweep.py's sweep), loops
// through the fan poles of a UV-style lens, crossing sections digitised apart, and a densely
// digitised line. Every update that reports a valid output is checked on its own: the whole
// output is a valid closed manifold (lode check), every control point an output vertex bit for
// bit, every control segment on the output, and the input vertices it did not move bit-identical.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <set>
#include <utility>

#include "engine/src/mesh_view.hpp"
#include "kernels/geometry/measures.hpp"
#include "kernels/polyline/preprocess.hpp"
#include "kernels/spatial/scene.hpp"
#include "lode/check.hpp"
#include "lode/error.hpp"
#include "lode/generate.hpp"
#include "lode/io.hpp"
#include "lode/repair.hpp"
#include "lode/section.hpp"
#include "lode/update.hpp"
#include "support/test_support.hpp"

using namespace lode;

namespace {

// What an update that says its output is valid must hold, checked independently.
void expect_valid_output(const Mesh& before, const Polylines& lines, const UpdateResult& r, const std::string& what) {
  SCOPED_TRACE(what);
  const UpdateReport& rep = r.report;
  ASSERT_TRUE(rep.output_valid) << "self-intersecting pairs " << rep.self_intersecting_pairs << ", closed "
                                << rep.output_closed << ", manifold " << rep.output_manifold << ", segments covered "
                                << rep.segments_covered << " (max snap gap " << rep.max_snap_gap << "), found " << rep.self_intersections_found << " fixed "
                                << rep.self_intersections_fixed << ", remesh splits " << rep.remesh_splits << " flips "
                                << rep.remesh_flips << " moves " << rep.remesh_moves << ", ROI " << rep.roi_vertices;
  EXPECT_EQ(rep.snap_ratio, 1.0);
  const CheckReport chk = check(r.mesh);
  EXPECT_TRUE(chk.valid) << "border " << chk.border_edges << " non-manifold " << chk.non_manifold_edges << " self "
                         << chk.self_intersecting_pairs << " degenerate " << chk.degenerate_faces;
  EXPECT_TRUE(chk.closed);
  // The control points (the drawn lines after the pipeline's own preprocessing) are vertices.
  kernels::PreprocessParams pp;
  pp.sample_interval = kernels::mean_edge_length(view(before));
  pp.crossing_tolerance = 0.02 * pp.sample_interval;
  const kernels::ControlPolylines cp = kernels::preprocess_polylines(view(lines), pp).lines;
  std::set<std::array<double, 3>> verts;
  for (std::size_t v = 0; v < r.mesh.num_vertices(); ++v) verts.insert({r.mesh.x[v], r.mesh.y[v], r.mesh.z[v]});
  std::size_t missing = 0;
  for (std::size_t i = 0; i < cp.num_points(); ++i) missing += verts.count({cp.x[i], cp.y[i], cp.z[i]}) ? 0 : 1;
  EXPECT_EQ(missing, 0u);
  // Every drawn point on the output (within the 1 mm simplification, or half a merged gap).
  {
    const kernels::Scene scene(view(r.mesh));
    std::vector<double> d(lines.num_points());
    scene.closest_distances(view(r.mesh), lines.x, lines.y, lines.z, d);
    double worst = 0;
    for (double x : d) worst = std::max(worst, x);
    EXPECT_LE(worst, 1e-3 + 1e-7 + 0.5 * rep.max_crossing_gap);
  }
  // Locality: input ids stable, the vertices it did not move bit-identical, no more moved than
  // the ROI holds.
  ASSERT_GE(r.mesh.num_vertices(), before.num_vertices());
  std::size_t changed = 0;
  for (std::size_t v = 0; v < before.num_vertices(); ++v)
    changed += (r.mesh.x[v] == before.x[v] && r.mesh.y[v] == before.y[v] && r.mesh.z[v] == before.z[v]) ? 0 : 1;
  EXPECT_LE(changed, rep.roi_vertices);
  EXPECT_NEAR(rep.volume_after, chk.signed_volume, 1e-9 * std::fabs(rep.volume_after));
  // The quality report: every output face whose vertex set the input did not have is counted
  // as created (the report may count more: a face re-made from the same vertices), and its
  // histogram adds up.
  std::set<std::array<uint32_t, 3>> input_faces;
  for (std::size_t f = 0; f < before.num_faces(); ++f) {
    std::array<uint32_t, 3> t{before.tri[3 * f], before.tri[3 * f + 1], before.tri[3 * f + 2]};
    std::sort(t.begin(), t.end());
    input_faces.insert(t);
  }
  std::size_t new_faces = 0;
  for (std::size_t f = 0; f < r.mesh.num_faces(); ++f) {
    std::array<uint32_t, 3> t{r.mesh.tri[3 * f], r.mesh.tri[3 * f + 1], r.mesh.tri[3 * f + 2]};
    std::sort(t.begin(), t.end());
    new_faces += input_faces.count(t) ? 0 : 1;
  }
  EXPECT_GE(rep.quality_created.faces, new_faces);
  EXPECT_LE(rep.quality_created.faces, rep.quality_after.faces);
  std::size_t binned = 0;
  for (std::size_t b : rep.quality_created.histogram) binned += b;
  EXPECT_EQ(binned, rep.quality_created.faces);
  // The inherited ones (a created face under 20 degrees no worse than the input's worst face
  // at one of its input vertices), recounted from the two meshes: the report's created faces
  // under 20 degrees that are not inherited are at least those found here (it may count a
  // few more faces as created, never fewer).
  auto min_angle = [](const Mesh& m, const uint32_t* t) {
    double worst = 180;
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = t[k], b = t[(k + 1) % 3], c = t[(k + 2) % 3];
      const double ux = m.x[b] - m.x[a], uy = m.y[b] - m.y[a], uz = m.z[b] - m.z[a];
      const double vx = m.x[c] - m.x[a], vy = m.y[c] - m.y[a], vz = m.z[c] - m.z[a];
      const double cx = uy * vz - uz * vy, cy = uz * vx - ux * vz, cz = ux * vy - uy * vx;
      worst = std::min(worst, std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), ux * vx + uy * vy + uz * vz) * 180 / M_PI);
    }
    return worst;
  };
  std::vector<double> input_worst(before.num_vertices(), 180);
  for (std::size_t f = 0; f < before.num_faces(); ++f) {
    const double a = min_angle(before, &before.tri[3 * f]);
    for (int k = 0; k < 3; ++k) input_worst[before.tri[3 * f + k]] = std::min(input_worst[before.tri[3 * f + k]], a);
  }
  std::size_t low_not_inherited = 0;
  for (std::size_t f = 0; f < r.mesh.num_faces(); ++f) {
    std::array<uint32_t, 3> t{r.mesh.tri[3 * f], r.mesh.tri[3 * f + 1], r.mesh.tri[3 * f + 2]};
    std::sort(t.begin(), t.end());
    if (input_faces.count(t)) continue;
    const double a = min_angle(r.mesh, &r.mesh.tri[3 * f]);
    if (!(a < 20)) continue;
    bool inherited = false;
    for (uint32_t v : t) inherited = inherited || (v < before.num_vertices() && input_worst[v] <= a + 1e-6);
    low_not_inherited += inherited ? 0 : 1;
  }
  const std::size_t low = rep.quality_created.histogram[0] + rep.quality_created.histogram[1] + rep.quality_created.histogram[2];
  EXPECT_GE(low - rep.created_below_20_inherited + 2, low_not_inherited);
  EXPECT_LE(rep.created_below_5_inherited, rep.created_below_20_inherited);
}

Mesh repaired_babbitt() {
  static const Mesh m = repair(io::read_mesh(test::real_path("babbitt/Mpz.stl"))).mesh;
  return m;
}

Polylines section_edit(const Mesh& m, int axis, double at, double offset, double step) {
  SectionParams p;
  p.axis = axis;
  p.at = at;
  p.offset = offset;
  p.step = step;
  return section(m, p).lines;
}

}  // namespace

// A fixed subset of the sweep (scripts/update-sweep.py runs all 153): sections at 0.3,
// 0.5 and 0.7 along x, y and z, pushed 15 ft in, 10 and 25 ft out, resampled at 15 ft.
TEST(UpdateRobust, BabbittSectionEdits) {
  const Mesh m = repaired_babbitt();
  ASSERT_TRUE(check(m).valid);
  std::size_t valid = 0, refused = 0, total = 0;
  std::array<std::size_t, 6> created{};  // the created faces' angle histogram, over the valid edits
  std::size_t inherited20 = 0, inherited5 = 0;  // of those under 20 (5) degrees, the input's own
  for (int axis = 0; axis < 3; ++axis)
    for (double at : {0.3, 0.5, 0.7})
      for (double offset : {-15.0, 10.0, 25.0}) {
        const std::string what = "axis " + std::to_string(axis) + " at " + std::to_string(at) + " offset " + std::to_string(offset);
        const Polylines edit = section_edit(m, axis, at, offset, 15.0);
        ++total;
        try {
          const UpdateResult r = update(m, edit);
          if (r.report.output_valid) {
            ++valid;
            expect_valid_output(m, edit, r, what);
            for (std::size_t b = 0; b < created.size(); ++b) created[b] += r.report.quality_created.histogram[b];
            inherited20 += r.report.created_below_20_inherited;
            inherited5 += r.report.created_below_5_inherited;
          } else {
            ++refused;  // ran, and says why the output is not valid (exit 1)
            EXPECT_TRUE(r.report.self_intersecting_pairs > 0 || !r.report.segments_covered) << what;
          }
        } catch (const ConstraintError& e) {
          ++refused;
          EXPECT_NE(std::string(e.what()).find("polyline"), std::string::npos) << what;
        }
      }
  EXPECT_EQ(valid + refused, total);
  // All 27 valid since the section offsets stopped doubling back (2026-12-22; the sweep as a
  // whole 153 of 153).
  EXPECT_EQ(valid, total) << valid << " of " << total;
  // The faces the edits created (bins 0-5, 5-10, 10-20, ... degrees): the collapses of the
  // embedding's needles and the apex snaps beside the chains, before the solve and again after
  // it, took this from 86% with every angle >= 20 degrees and 3.1% under 5 (the whole sweep) to
  // 96% and 0.28%; the chain slides after the solve and the target field from short control
  // segments to 97.3% (this subset: 97.1% and 0.21%; 99.25% with the inherited aside).
  std::size_t n = 0;
  for (std::size_t b : created) n += b;
  ASSERT_GT(n, 0u);
  const double good = static_cast<double>(n - created[0] - created[1] - created[2]) / static_cast<double>(n);
  const double needles = static_cast<double>(created[0]) / static_cast<double>(n);
  const double good_new = 1 - static_cast<double>(created[0] + created[1] + created[2] - inherited20) / static_cast<double>(n);
  std::cout << "created faces " << n << ": " << 100 * good << "% >= 20 deg, " << created[0] << " under 5 deg; the inherited ("
            << inherited20 << " under 20, " << inherited5 << " under 5) aside: " << 100 * good_new << "%, "
            << created[0] - inherited5 << " under 5\n";
  EXPECT_GE(good, 0.96);
  EXPECT_LE(needles, 0.003);
  // The line, where the input had no face as bad: 99%.
  EXPECT_GE(good_new, 0.99);
}

// A UV-style lens whose poles are fans of 300 thin triangles around a cone apex: loops through
// both poles pushed 1, 2 and 3 m out and 2 m in.
TEST(UpdateRobust, LoopsThroughFanPoles) {
  const Mesh lens = test::make_fan_pole_lens(300, 40, 3.0);
  const CheckReport c0 = check(lens);
  ASSERT_TRUE(c0.valid);
  for (double offset : {1.0, 2.0, 3.0, -2.0}) {
    SectionParams p;
    p.plane = SectionPlane{{500000.37, 7000000.81, 250.0}, {1, 0, 0}};  // holds the polar axis
    p.offset = offset;
    p.step = 2.0;
    const Polylines loop = section(lens, p).lines;
    ASSERT_EQ(loop.num_polylines(), 1u);
    const UpdateResult r = update(lens, loop);
    EXPECT_TRUE(r.report.output_valid) << offset << ": " << r.report.self_intersecting_pairs << " pairs";
    if (r.report.output_valid) expect_valid_output(lens, loop, r, "offset " + std::to_string(offset));
  }
}

// A cross-section and a long-section digitised separately: at their plan crossing the long
// section runs 1.5 m above the cross-section. The crossing is merged into one node and
// reported; 10 m apart with a crossing tolerance of 2 m the update is refused, naming both.
TEST(UpdateRobust, CrossingSectionsApartAreMergedOrRefused) {
  GenerateParams g;
  g.triangles = 20000;
  const Mesh lens = generate_orebody(g);
  auto two = [&](double lift) {
    SectionParams cross;
    cross.plane = SectionPlane{{g.centre_x + 3.1, g.centre_y, g.centre_z}, {1, 0, 0}};
    cross.offset = 2.0;
    cross.step = 8.0;
    SectionParams along = cross;
    along.plane = SectionPlane{{g.centre_x, g.centre_y - 2.3, g.centre_z}, {0, 1, 0}};
    Polylines a = section(lens, cross).lines, b = section(lens, along).lines;
    for (double& z : b.z) z += lift;
    Polylines both = a;
    for (std::size_t l = 0; l < b.num_polylines(); ++l) {
      both.begin_polyline(b.closed[l] != 0);
      for (uint32_t i = b.start[l]; i < b.start[l + 1]; ++i) both.add_point(b.x[i], b.y[i], b.z[i]);
    }
    return both;
  };
  const Polylines near = two(1.5);
  const UpdateResult r = update(lens, near);
  ASSERT_GE(r.report.crossing_merges.size(), 2u);  // the top and the bottom of the lens
  for (const CrossingMerge& mg : r.report.crossing_merges) {
    EXPECT_NE(mg.polyline, mg.other_polyline);
    EXPECT_NEAR(mg.gap, 1.5, 0.3);
  }
  expect_valid_output(lens, near, r, "1.5 m apart");
  UpdateParams strict;
  strict.crossing_tolerance = 2.0;
  try {
    (void)update(lens, two(10.0), strict);
    ADD_FAILURE() << "a 10 m gap passed a 2 m crossing tolerance";
  } catch (const ConstraintError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("polyline 0"), std::string::npos) << msg;
    EXPECT_NE(msg.find("polyline 1"), std::string::npos) << msg;
    EXPECT_NE(msg.find("crossing tolerance"), std::string::npos) << msg;
  }
}

// 20,000 points 11 mm apart, wandering across the top of a lens 0.3 m above it.
TEST(UpdateRobust, DenselyDigitisedLine) {
  GenerateParams g;
  g.triangles = 20000;
  const Mesh lens = generate_orebody(g);
  const kernels::Scene scene(view(lens));
  const std::size_t n = 20000;
  std::vector<double> x(n), y(n), z(n, g.centre_z + 1000);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = g.centre_x - 110 + 0.011 * static_cast<double>(i);
    y[i] = g.centre_y + 0.5 * std::sin(0.02 * static_cast<double>(i));
  }
  std::vector<kernels::SurfacePoint> hit(n);
  scene.ray_hits(view(lens), x, y, z, {0, 0, -1}, kernels::RaySense::forward, hit);
  Polylines line;
  line.begin_polyline(false);
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_NE(hit[i].where, kernels::Location::none);
    line.add_point(x[i], y[i], hit[i].point[2] + 0.3);
  }
  const UpdateResult r = update(lens, line);
  expect_valid_output(lens, line, r, "dense line");
}

// A line that turns straight back on itself (a zero-width spike) cannot lie on any surface:
// refused as bad input naming the polyline, before anything is done.
TEST(UpdateRobust, LineDoublingBackIsRefused) {
  GenerateParams g;
  g.triangles = 2000;
  const Mesh lens = generate_orebody(g);
  Polylines line;
  line.begin_polyline(false);
  const double z = g.centre_z;
  line.add_point(g.centre_x - 40, g.centre_y, z);
  line.add_point(g.centre_x, g.centre_y, z);
  line.add_point(g.centre_x + 20, g.centre_y, z);
  line.add_point(g.centre_x + 10, g.centre_y, z);  // back along the same line
  line.add_point(g.centre_x + 10, g.centre_y + 30, z);
  try {
    (void)update(lens, line);
    ADD_FAILURE() << "a line doubling back was accepted";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("turns straight back"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("polyline 0"), std::string::npos) << e.what();
  }
}

// The wear case of the two tests below: a short piece of one of the lens's generated lines (2 m
// out), and the same piece 1 m lower: taken in turn, every update moves the surface there.
std::pair<Polylines, Polylines> back_and_forth(const GenerateParams& body) {
  const Polylines all = generate_control_lines(body, {.offset = 2});
  Polylines a, b;
  a.begin_polyline(), b.begin_polyline();
  const uint32_t s = all.start[4];
  for (uint32_t i = 90; i < 110; i += 4) {
    a.add_point(all.x[s + i], all.y[s + i], all.z[s + i]);
    b.add_point(all.x[s + i], all.y[s + i], all.z[s + i] - 1.0);
  }
  return {a, b};
}

// A resident model serving many edits of one part: the same short line pushed back and forth 1 m,
// 400 times. Each update may collapse away what earlier ones made (their chain vertices, the
// needles beside them), so every push applies, every result is valid and the part keeps its
// density instead of every edit's vertices (before, the 60th push was refused and every one
// after it); the vertices the model was built from keep their ids: those beyond the edits'
// reach have the same id and bits at the end.
TEST(UpdateRobust, ResidentModelDoesNotWear) {
  const GenerateParams body{.seed = 1, .triangles = 500};
  const auto [a, b] = back_and_forth(body);
  const Mesh input = generate_orebody(body);
  Model model(input);
  UpdateParams p;
  p.rings = 2;
  std::size_t at_100 = 0;
  for (int i = 0; i < 400; ++i) {
    const Mesh before = model.mesh();
    UpdateReport r;
    ASSERT_NO_THROW(r = model.update(i % 2 == 0 ? a : b, p)) << "update " << i << " refused";
    ASSERT_TRUE(r.output_valid) << "update " << i;
    const Mesh& now = model.mesh();
    ASSERT_GE(now.num_vertices(), input.num_vertices());
    if (i == 100) at_100 = now.num_vertices();
  }
  const Mesh& end = model.mesh();
  EXPECT_TRUE(check(end).valid);
  EXPECT_LE(end.num_vertices(), at_100 + at_100 / 5) << "the part kept growing: " << at_100 << " vertices after 100 updates";
  // Beyond the ROI's reach (rings + 1 of the input's longest edges from the line, with the
  // push) every vertex of the input keeps its id and its bits: compactions renumber only what
  // updates made.
  double longest = 0;
  for (std::size_t f = 0; f < input.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const uint32_t u = input.tri[3 * f + k], w = input.tri[3 * f + (k + 1) % 3];
      longest = std::max(longest, std::hypot(input.x[u] - input.x[w], input.y[u] - input.y[w], input.z[u] - input.z[w]));
    }
  const double reach = (p.rings + 1) * longest + 1.0;
  std::size_t far = 0;
  for (std::size_t v = 0; v < input.num_vertices(); ++v) {
    double d = INFINITY;
    for (uint32_t i = 0; i < a.num_points(); ++i) d = std::min(d, std::hypot(input.x[v] - a.x[i], input.y[v] - a.y[i], input.z[v] - a.z[i]));
    if (d <= reach + 20.0) continue;  // 20 m: the line's points are 4 apart along it, ~20 m
    ++far;
    ASSERT_TRUE(end.x[v] == input.x[v] && end.y[v] == input.y[v] && end.z[v] == input.z[v]) << "vertex " << v;
  }
  EXPECT_GT(far, input.num_vertices() / 8);  // 49 of 218 here
  std::cout << "400 updates applied; " << input.num_vertices() << " -> " << at_100 << " (after 100) -> " << end.num_vertices()
            << " vertices\n";
}

// A resident model never keeps an invalid result: the same short line pushed back and forth
// 1 m, with the remesh's collapses off, wears the part it crosses (each update leaves its
// chain's vertices there) until a push would leave self-intersections; that update must be
// refused with the model bit for bit as it was (positions and faces), and every update that is
// not refused must be valid. (With the collapses on, the default, an update may remove what
// earlier ones made and the part does not wear: ResidentModelDoesNotWear.)
TEST(UpdateRobust, ResidentModelRefusesAnInvalidResultAndIsUnchanged) {
  const GenerateParams body{.seed = 1, .triangles = 500};
  const auto [a, b] = back_and_forth(body);
  Model model(generate_orebody(body));
  UpdateParams p;
  p.rings = 2;
  p.remesh_collapse = false;
  std::size_t applied = 0, refused = 0;
  int first_refused = -1;
  for (int i = 0; i < 80; ++i) {
    const Mesh before = model.mesh();
    try {
      const UpdateReport r = model.update(i % 2 == 0 ? a : b, p);
      ++applied;
      ASSERT_TRUE(r.output_valid) << "update " << i;
    } catch (const ConstraintError& e) {
      ++refused;
      if (first_refused < 0) first_refused = i;
      EXPECT_NE(std::string(e.what()).find("the model is unchanged"), std::string::npos) << e.what();
      const Mesh& now = model.mesh();
      ASSERT_EQ(now.num_vertices(), before.num_vertices()) << "update " << i;
      ASSERT_TRUE(now.tri == before.tri) << "update " << i;
      for (std::size_t v = 0; v < now.num_vertices(); ++v)
        ASSERT_TRUE(now.x[v] == before.x[v] && now.y[v] == before.y[v] && now.z[v] == before.z[v])
            << "update " << i << ": vertex " << v << " moved by a refused update";
    }
  }
  EXPECT_GT(applied, 20u);
  EXPECT_GT(refused, 0u) << "the wear case no longer wears: the refusal above went untested";
  EXPECT_TRUE(check(model.mesh()).valid);
  // Asked to keep it (what the one-shot update does, so the command can write it for
  // inspection and exit 1), the same model replayed to that update keeps it and says so.
  ASSERT_GE(first_refused, 0);
  Model replay(generate_orebody(body));
  for (int i = 0; i < first_refused; ++i) replay.update(i % 2 == 0 ? a : b, p);
  p.keep_invalid = true;
  const UpdateReport kept = replay.update(first_refused % 2 == 0 ? a : b, p);
  EXPECT_FALSE(kept.output_valid);
  EXPECT_FALSE(check(replay.mesh()).valid);
}
