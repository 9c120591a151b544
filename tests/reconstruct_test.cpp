// Reconstruction on OpenVDB grids: a generated lens at l_rec within half a facet of its input
// away from features, a cube whose 12 edges and 8 corners stay exactly sharp, and the real Babbitt
// wireframe (holes, non-manifold edges, coincident faces) rebuilt into a closed manifold.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>

#include <tbb/global_control.h>

#include "engine/src/mesh_view.hpp"
#include "kernels/field/level_set.hpp"
#include "kernels/field/band_distance.hpp"
#include "kernels/geometry/closest_point.hpp"
#include "kernels/geometry/measures.hpp"
#include "kernels/spatial/scene.hpp"
#include "kernels/spatial/signed_distance.hpp"
#include "kernels/topology/corner_table.hpp"
#include "lode/check.hpp"
#include "lode/error.hpp"
#include "lode/generate.hpp"
#include "lode/io.hpp"
#include "lode/reconstruct.hpp"
#include "lode/repair.hpp"
#include "support/test_support.hpp"

using namespace lode;

TEST(Reconstruct, LensStaysWithinHalfAFacet) {
  GenerateParams g;
  g.triangles = 20000;
  const Mesh in = generate_orebody(g);
  ReconstructParams p;
  p.edge = 12;
  const ReconstructResult r = reconstruct(in, p);
  EXPECT_LT(r.report.hausdorff_away_from_features, 0.5 * p.edge);
  EXPECT_TRUE(r.report.closed);
  EXPECT_TRUE(r.report.manifold);
  EXPECT_EQ(r.report.self_intersecting_pairs, 0u);
  EXPECT_NEAR(r.report.edge_mean, p.edge, 0.25 * p.edge);
  EXPECT_NEAR(r.report.volume_after, r.report.volume_before, 0.01 * r.report.volume_before);
  const CheckReport c = check(r.mesh);
  EXPECT_TRUE(c.valid);
  EXPECT_TRUE(c.outward);
  // The report's own topology and volume (from a fresh corner table) say what `check` says.
  EXPECT_EQ(r.report.closed, c.closed);
  EXPECT_EQ(r.report.manifold, c.manifold);
  EXPECT_NEAR(r.report.volume_after, c.volume, 1e-9 * c.volume);
  // The output's side of the Hausdorff distance, measured here by a search for every sample
  // (the report takes the vertices left on a projection from the face they lie on).
  std::vector<double> qx, qy, qz;
  for (std::size_t v = 0; v < r.mesh.num_vertices(); ++v) qx.push_back(r.mesh.x[v]), qy.push_back(r.mesh.y[v]), qz.push_back(r.mesh.z[v]);
  for (std::size_t f = 0; f < r.mesh.num_faces(); ++f) {
    const uint32_t a = r.mesh.tri[3 * f], b = r.mesh.tri[3 * f + 1], d = r.mesh.tri[3 * f + 2];
    qx.push_back((r.mesh.x[a] + r.mesh.x[b] + r.mesh.x[d]) / 3), qy.push_back((r.mesh.y[a] + r.mesh.y[b] + r.mesh.y[d]) / 3);
    qz.push_back((r.mesh.z[a] + r.mesh.z[b] + r.mesh.z[d]) / 3);
  }
  std::vector<double> dist(qx.size());
  const kernels::Scene input_scene(view(in));
  input_scene.closest_distances(view(in), qx, qy, qz, dist);
  double worst = 0;
  for (double d : dist) worst = std::max(worst, d);
  EXPECT_EQ(r.report.hausdorff_output_to_input, worst);
  EXPECT_GT(worst, 0);
}

TEST(Reconstruct, CubeEdgesAndCornersStaySharp) {
  const double x0 = 500000, y0 = 7000000, side = 100;
  const Mesh cube = test::make_box(x0, y0, 0, x0 + side, y0 + side, side);
  ReconstructParams p;
  p.edge = 10;
  const ReconstructResult r = reconstruct(cube, p);
  EXPECT_EQ(r.report.feature_lines, 12u);
  EXPECT_EQ(r.report.feature_corners, 8u);
  EXPECT_EQ(r.report.features_snapped, 12u);
  EXPECT_LT(r.report.hausdorff, 1e-6);  // every vertex and face on the cube's faces
  const Mesh& m = r.mesh;
  // The 8 corners are vertices.
  std::set<std::array<double, 3>> verts;
  for (std::size_t v = 0; v < m.num_vertices(); ++v) verts.insert({m.x[v], m.y[v], m.z[v]});
  for (int i = 0; i < 8; ++i)
    EXPECT_TRUE(verts.count({i & 1 ? x0 + side : x0, i & 2 ? y0 + side : y0, i & 4 ? side : 0.0})) << "corner " << i;
  // Sharp: every triangle lies in one face plane of the cube (none cuts across an edge).
  auto planes = [&](uint32_t v) {
    std::set<int> s;
    const double c[3] = {m.x[v] - x0, m.y[v] - y0, m.z[v]};
    for (int a = 0; a < 3; ++a) {
      if (std::fabs(c[a]) < 1e-7) s.insert(2 * a);
      if (std::fabs(c[a] - side) < 1e-7) s.insert(2 * a + 1);
    }
    return s;
  };
  std::size_t cutting = 0;
  for (std::size_t f = 0; f < m.num_faces(); ++f) {
    const auto a = planes(m.tri[3 * f]), b = planes(m.tri[3 * f + 1]), c = planes(m.tri[3 * f + 2]);
    bool common = false;
    for (int q : a) common = common || (b.count(q) && c.count(q));
    cutting += common ? 0 : 1;
  }
  EXPECT_EQ(cutting, 0u);
  EXPECT_TRUE(check(m).valid);
}

TEST(ReconstructReal, BabbittBecomesAClosedManifold) {
  const Mesh raw = io::read_mesh(test::real_path("babbitt/Mpz.stl"));
  ASSERT_FALSE(check(raw).valid);  // border edges, non-manifold edges, coincident faces
  ReconstructParams p;
  p.edge = 120;  // feet
  const ReconstructResult r = reconstruct(raw, p);
  const CheckReport c = check(r.mesh);
  EXPECT_TRUE(c.closed);
  EXPECT_TRUE(c.manifold);
  EXPECT_EQ(c.self_intersecting_pairs, 0u);
  EXPECT_TRUE(c.valid);
  EXPECT_NEAR(c.volume, r.report.volume_before, 0.05 * r.report.volume_before);
  EXPECT_FALSE(r.report.sign_method.empty());
}

// A generated lens at mine coordinates and a grid a little finer than its facets (as
// `lode reconstruct` takes: l_rec / 1.1 with l_rec the mean edge).
struct LensGrid {
  explicit LensGrid(std::size_t triangles)
      : lens(generate_orebody({.triangles = triangles})), mv(view(lens)),
        origin(kernels::face_bounding_box(mv).centre()), voxel(0.9 * kernels::mean_edge_length(mv)) {}
  Mesh lens;
  kernels::MeshView mv;
  std::array<double, 3> origin;
  double voxel;
};

// A valid closed surface takes the pseudo-normal sign, anything else the winding number; where
// both apply they must give the same grid, so the same surface to the bit.
TEST(Reconstruct, SignMethodsAgreeOnAValidSurface) {
  const LensGrid grid(8000);
  const auto& [lens, mv, origin, voxel] = grid;
  const kernels::VertexCorners vc = kernels::build_vertex_corners(lens.tri, lens.num_vertices());
  const kernels::CornerTable ct = kernels::build_corner_table(lens.tri, vc);
  const kernels::PseudoNormals normals = kernels::build_pseudo_normals(mv, ct, vc);
  const kernels::FieldSurface by_winding = kernels::level_set_surface(mv, origin, voxel, 2);
  const kernels::FieldSurface by_normals = kernels::level_set_surface(mv, origin, voxel, 2, &normals);
  ASSERT_GT(by_winding.inside_voxels, 0u);
  EXPECT_GT(by_winding.winding_evaluations, 0u);
  EXPECT_EQ(by_normals.winding_evaluations, 0u);
  EXPECT_EQ(by_normals.active_voxels, by_winding.active_voxels);
  EXPECT_EQ(by_normals.sign_tests, by_normals.active_voxels);
  EXPECT_LT(by_winding.sign_tests, by_winding.active_voxels);
  EXPECT_EQ(by_normals.inside_voxels, by_winding.inside_voxels);
  EXPECT_EQ(by_normals.tri, by_winding.tri);
  EXPECT_EQ(by_normals.x, by_winding.x);
  EXPECT_EQ(by_normals.y, by_winding.y);
  EXPECT_EQ(by_normals.z, by_winding.z);

  ReconstructParams p;
  p.edge = voxel * 1.1;
  EXPECT_NE(reconstruct(lens, p).report.sign_method.find("pseudo-normal"), std::string::npos);
  // One face turned over: a closed manifold still, whose outward order is unique, so it is
  // turned back first and the pseudo-normal decides.
  Mesh flipped = lens;
  std::swap(flipped.tri[0], flipped.tri[1]);
  const ReconstructResult rf = reconstruct(flipped, p);
  EXPECT_EQ(rf.report.input_faces_reoriented, 1u);
  EXPECT_NE(rf.report.sign_method.find("pseudo-normal"), std::string::npos);
  // One face removed: open, so the winding number decides.
  Mesh open = lens;
  open.tri.resize(open.tri.size() - 3);
  const ReconstructResult ro = reconstruct(open, p);
  EXPECT_EQ(ro.report.input_faces_reoriented, 0u);
  EXPECT_NE(ro.report.sign_method.find("winding"), std::string::npos);
}
// The band's distances are the exact distances to the nearest face (checked against every face
// for a sample of voxels, at mine coordinates), every voxel nearer than the band is in it, and
// the surface extracted from it is closed with either sign, also with voxels smaller than the
// facets (where a face's grown box reaches leaves without a voxel in the band).
TEST(Reconstruct, BandDistancesAreExactAndTheSurfaceCloses) {
  const LensGrid grid(20000);
  const auto& [lens, mv, origin, voxel] = grid;
  const kernels::DistanceBand b = kernels::band_distance(mv, origin, voxel, 2);
  ASSERT_GT(b.active_voxels, 1000u);
  EXPECT_LT(b.distance_evaluations, b.leaf_face_pairs * 64);  // the lower bounds prune
  std::size_t checked = 0, wrong = 0;
  for (std::size_t l = 0; l < b.leaf.size(); l += 13) {
    for (std::size_t at = l % 7; at < kernels::kBandLeafVoxels; at += 7) {
      const std::array<double, 3> q{origin[0] + voxel * (b.leaf[l][0] + static_cast<double>(at >> 6)),
                                    origin[1] + voxel * (b.leaf[l][1] + static_cast<double>((at >> 3) & 7)),
                                    origin[2] + voxel * (b.leaf[l][2] + static_cast<double>(at & 7))};
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t f = 0; f < lens.num_faces(); ++f) {
        const auto P = [&](uint32_t v) { return std::array<double, 3>{lens.x[v], lens.y[v], lens.z[v]}; };
        best = std::min(best, kernels::closest_point_on_triangle(q, P(lens.tri[3 * f]), P(lens.tri[3 * f + 1]),
                                                                  P(lens.tri[3 * f + 2])).dist2);
      }
      best = std::sqrt(best);
      const float v = b.value[l * kernels::kBandLeafVoxels + at];
      ++checked;
      if (std::isfinite(v) != (best < 2 * voxel) || (std::isfinite(v) && std::fabs(v - best) > 1e-5 * voxel)) ++wrong;
    }
  }
  EXPECT_GT(checked, 500u);
  EXPECT_EQ(wrong, 0u);

  const kernels::VertexCorners vc = kernels::build_vertex_corners(lens.tri, lens.num_vertices());
  const kernels::CornerTable ct = kernels::build_corner_table(lens.tri, vc);
  const kernels::PseudoNormals normals = kernels::build_pseudo_normals(mv, ct, vc);
  for (const kernels::PseudoNormals* pn : {static_cast<const kernels::PseudoNormals*>(nullptr), &normals}) {
    const kernels::FieldSurface s = kernels::level_set_surface(mv, origin, voxel, 2, pn);
    Mesh m;
    m.x = s.x, m.y = s.y, m.z = s.z, m.tri = s.tri;
    const CheckReport c = check(m);
    EXPECT_TRUE(c.closed) << (pn ? "pseudo-normals" : "winding");
    EXPECT_TRUE(c.manifold);
    EXPECT_EQ(c.components, 1u);
  }
}

// One large oblique face (a real wireframe's long sliver): its band is listed by the leaves near
// its plane only, not the whole volume of its box, and every voxel nearer than the band is in it
// with its exact distance.
TEST(Reconstruct, LargeObliqueFaceListsOnlyLeavesNearItsPlane) {
  Mesh m;
  m.x = {500000.0, 500180.0, 500020.0}, m.y = {7000000.0, 7000030.0, 7000170.0}, m.z = {100.0, 250.0, 190.0};
  m.tri = {0, 1, 2};
  const kernels::MeshView mv = view(m);
  const std::array<double, 3> origin{500090.3, 7000085.1, 175.7};
  const double voxel = 1.0;
  const kernels::DistanceBand b = kernels::band_distance(mv, origin, voxel, 2);
  std::map<std::array<int32_t, 3>, std::size_t> leaf;
  for (std::size_t l = 0; l < b.leaf.size(); ++l) leaf[b.leaf[l]] = l;
  // The face's box spans about 23 x 22 x 19 = 9,600 leaves; those near its plane about 1,100.
  EXPECT_LT(b.leaf_face_pairs, 2000u);
  const auto P = [&](uint32_t v) { return std::array<double, 3>{m.x[v], m.y[v], m.z[v]}; };
  std::size_t inside_band = 0, wrong = 0;
  for (int i = -95; i <= 95; i += 3)
    for (int j = -90; j <= 90; j += 3)
      for (int k = -80; k <= 80; k += 1) {
        const std::array<double, 3> q{origin[0] + i * voxel, origin[1] + j * voxel, origin[2] + k * voxel};
        const double d = std::sqrt(kernels::closest_point_on_triangle(q, P(0), P(1), P(2)).dist2);
        const auto fl = [](int v) { return v >= 0 ? v / 8 * 8 : -((-v + 7) / 8) * 8; };
        const auto it = leaf.find({fl(i), fl(j), fl(k)});
        const float v = it == leaf.end() ? std::numeric_limits<float>::infinity()
                                         : b.value[it->second * kernels::kBandLeafVoxels +
                                                   static_cast<std::size_t>((i - fl(i)) * 64 + (j - fl(j)) * 8 + (k - fl(k)))];
        if (d < 2 * voxel) ++inside_band;
        if (std::isfinite(v) != (d < 2 * voxel) || (std::isfinite(v) && std::fabs(v - d) > 1e-6)) ++wrong;
      }
  EXPECT_GT(inside_band, 1000u);
  EXPECT_EQ(wrong, 0u);
}

// Soups the band must survive: a lone open triangle, a box with a zero-area face, a repeated
// face and a long sliver added, at mine coordinates. Each either reconstructs into a closed
// manifold with finite coordinates or is refused with InvalidInput; none crashes.
TEST(Reconstruct, DefectiveSoupsCloseOrAreRefused) {
  std::vector<Mesh> soups;
  {
    Mesh t;
    t.x = {500000.0, 500040.0, 500010.0}, t.y = {7000000.0, 7000005.0, 7000035.0}, t.z = {100.0, 104.0, 98.0};
    t.tri = {0, 1, 2};
    soups.push_back(t);
  }
  {
    Mesh b = test::make_box(500000.0, 7000000.0, 100.0, 500030.0, 7000020.0, 112.0);
    const uint32_t n = static_cast<uint32_t>(b.num_vertices());
    b.x.push_back(0.5 * (b.x[0] + b.x[1])), b.y.push_back(0.5 * (b.y[0] + b.y[1])), b.z.push_back(0.5 * (b.z[0] + b.z[1]));
    b.tri.insert(b.tri.end(), {0, 1, n});                                // zero area
    b.tri.insert(b.tri.end(), {b.tri[3], b.tri[4], b.tri[5]});           // repeated face
    b.x.push_back(500060.0), b.y.push_back(7000001.0), b.z.push_back(106.0);
    b.tri.insert(b.tri.end(), {0, 1, n + 1});                            // a long sliver sticking out
    soups.push_back(b);
  }
  std::size_t reconstructed = 0;
  for (std::size_t i = 0; i < soups.size(); ++i) {
    ReconstructParams p;
    p.edge = 2.0;
    try {
      const ReconstructResult r = reconstruct(soups[i], p);
      ++reconstructed;
      ASSERT_GT(r.mesh.num_faces(), 0u) << i;
      for (std::size_t v = 0; v < r.mesh.num_vertices(); ++v)
        ASSERT_TRUE(std::isfinite(r.mesh.x[v]) && std::isfinite(r.mesh.y[v]) && std::isfinite(r.mesh.z[v])) << i;
      const CheckReport c = check(r.mesh);
      EXPECT_TRUE(c.closed) << i;
      EXPECT_TRUE(c.manifold) << i;
      EXPECT_NE(r.report.sign_method.find("winding"), std::string::npos) << i;
    } catch (const InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find("reconstruct"), std::string::npos) << i << ": " << e.what();
      EXPECT_EQ(i, 0u) << "the defective box is closed enough to rebuild: " << e.what();
    }
  }
  EXPECT_GE(reconstructed, 1u);
}

// ---- Quality and validity (issue 24) ----

namespace {

// The smallest angle of every face, recomputed here (atan2 of |u x v| and u.v: another formula
// than the report's arc cosine), for checking the report's own quality figures.
struct Quality {
  double share20 = 0;
  std::size_t under5 = 0, degenerate = 0;
  double min_angle = 180;
};
Quality quality_of(const Mesh& m) {
  Quality q;
  std::size_t under20 = 0;
  for (std::size_t f = 0; f < m.num_faces(); ++f) {
    double best = 180;
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = m.tri[3 * f + k], b = m.tri[3 * f + (k + 1) % 3], c = m.tri[3 * f + (k + 2) % 3];
      const double ux = m.x[b] - m.x[a], uy = m.y[b] - m.y[a], uz = m.z[b] - m.z[a];
      const double vx = m.x[c] - m.x[a], vy = m.y[c] - m.y[a], vz = m.z[c] - m.z[a];
      const double cx = uy * vz - uz * vy, cy = uz * vx - ux * vz, cz = ux * vy - uy * vx;
      best = std::min(best, std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), ux * vx + uy * vy + uz * vz) * 180 / M_PI);
    }
    q.min_angle = std::min(q.min_angle, best);
    under20 += best < 20 ? 1 : 0;
    q.under5 += best < 5 ? 1 : 0;
    q.degenerate += best < 1e-3 ? 1 : 0;
  }
  q.share20 = 1.0 - static_cast<double>(under20) / static_cast<double>(m.num_faces());
  return q;
}

// The report's validity and quality figures agree with `check` and with the recount above.
void expect_report_matches(const ReconstructResult& r, const char* what) {
  const CheckReport c = check(r.mesh);
  const Quality q = quality_of(r.mesh);
  EXPECT_EQ(r.report.valid, c.valid && c.outward && c.self_intersecting_pairs == 0 && q.degenerate == 0) << what << ": " << r.report.defects;
  EXPECT_EQ(r.report.closed, c.closed) << what;
  EXPECT_EQ(r.report.manifold, c.manifold) << what;
  EXPECT_EQ(r.report.self_intersecting_pairs, c.self_intersecting_pairs) << what;
  EXPECT_EQ(r.report.degenerate_faces, q.degenerate) << what;
  EXPECT_NEAR(r.report.share_min_angle_20, q.share20, 1e-9) << what;
  EXPECT_EQ(r.report.faces_under_5, q.under5) << what;
  EXPECT_NEAR(r.report.min_angle_deg, q.min_angle, 1e-6) << what;
  std::size_t histogram = 0;
  for (std::size_t n : r.report.angle_histogram) histogram += n;
  EXPECT_EQ(histogram, r.mesh.num_faces()) << what;
}

}  // namespace

// A bumpy lens whose poles close fans of thin triangles and stand up as cone apexes: valid,
// no needles, within half a facet both ways. At l_rec = its mean edge, with the crease arcs at
// the apexes' feet (4 lines of 218 input edges, ~0.05 l_rec apart) kept vertex for vertex, 0.9%
// of the faces were under 20 degrees, beside those arcs; thinned to within 0.05 l_rec
// (ReconstructParams::feature_tolerance), every face is >= 20 degrees.
TEST(ReconstructQuality, FanPoleLens) {
  const Mesh in = test::make_fan_pole_lens();
  ReconstructParams p;
  p.edge = kernels::mean_edge_length(view(in));
  const ReconstructResult r = reconstruct(in, p);
  expect_report_matches(r, "fan-pole lens");
  EXPECT_TRUE(r.report.valid) << r.report.defects;
  EXPECT_GE(r.report.share_min_angle_20, 0.995);
  EXPECT_EQ(r.report.faces_under_5, 0u);
  EXPECT_GT(r.report.feature_points_dropped, 0u);
  EXPECT_GE(r.report.share_edges_in_range, 0.96);
  std::printf("fan-pole lens: %zu faces, share >= 20 deg %.4f, under 5 deg %zu, Hausdorff %.3f l_rec (away from features %.3f)\n",
              r.report.output_faces, r.report.share_min_angle_20, r.report.faces_under_5, r.report.hausdorff / p.edge,
              r.report.hausdorff_away_from_features / p.edge);
  EXPECT_LE(r.report.hausdorff_away_from_features, 0.5 * p.edge);
  EXPECT_LE(r.report.hausdorff, 0.5 * p.edge);
  EXPECT_EQ(r.report.far_samples_input_to_output + r.report.far_samples_output_to_input, 0u);
  // The two raised poles are apexes (0-dimensional features): output vertices at their input
  // coordinates, to the bit.
  EXPECT_GE(r.report.apexes, 2u);
  EXPECT_EQ(r.report.apexes_snapped, r.report.apexes);
  std::size_t top = 0, bottom = 0;
  for (std::size_t v = 1; v < in.num_vertices(); ++v) {
    if (in.z[v] > in.z[top]) top = v;
    if (in.z[v] < in.z[bottom]) bottom = v;
  }
  for (std::size_t pole : {top, bottom}) {
    bool found = false;
    for (std::size_t v = 0; v < r.mesh.num_vertices() && !found; ++v)
      found = r.mesh.x[v] == in.x[pole] && r.mesh.y[v] == in.y[pole] && r.mesh.z[v] == in.z[pole];
    EXPECT_TRUE(found) << "pole " << pole;
  }
}

// The cube at l_rec = side / 10: no needle beside its snapped edges, valid, exact.
TEST(ReconstructQuality, CubeHasNoNeedles) {
  const Mesh cube = test::make_box(500000, 7000000, 0, 500100, 7000100, 100);
  ReconstructParams p;
  p.edge = 10;
  const ReconstructResult r = reconstruct(cube, p);
  expect_report_matches(r, "cube");
  EXPECT_TRUE(r.report.valid) << r.report.defects;
  EXPECT_EQ(r.report.faces_under_5, 0u);
  EXPECT_GE(r.report.share_min_angle_20, 0.995);
  EXPECT_LE(r.report.hausdorff, 0.5 * p.edge);
  EXPECT_EQ(r.report.far_samples_input_to_output + r.report.far_samples_output_to_input, 0u);
  EXPECT_EQ(r.report.samples_output, r.mesh.num_vertices() + r.mesh.num_faces());
}

// The repaired Babbitt wireframe (the case of issue 24: 4e-13 degree angles before): valid,
// no degenerate face, >= 99.5% of the faces with every angle >= 20 degrees.
TEST(ReconstructReal, RepairedBabbittIsValidWithoutNeedles) {
  const Mesh raw = io::read_mesh(test::real_path("babbitt/Mpz.stl"));
  const RepairResult fixed = repair(raw);
  ReconstructParams p;
  p.edge = 40;  // feet (the 20 makes 1.6M faces: the same code, four times the time)
  const ReconstructResult r = reconstruct(fixed.mesh, p);
  expect_report_matches(r, "babbitt");
  EXPECT_TRUE(r.report.valid) << r.report.defects;
  EXPECT_EQ(r.report.degenerate_faces, 0u);
  EXPECT_GE(r.report.share_min_angle_20, 0.995);
  // Faces under 5 degrees: most lie between kept feature lines closer together than l_rec
  // (their three vertices on lines); the rest, with a free vertex, are a few in 10^4.
  EXPECT_LE(r.report.faces_under_5, r.report.faces_under_5_on_features + r.report.output_faces / 2000);
  EXPECT_EQ(r.report.apexes_snapped, r.report.apexes);
  std::printf("babbitt: %zu apexes kept of %zu, %zu of %zu feature lines snapped\n", r.report.apexes_snapped, r.report.apexes,
              r.report.features_snapped, r.report.feature_lines);
  std::printf("babbitt: samples beyond l_rec/2: %zu of %zu input, %zu of %zu output\n", r.report.far_samples_input_to_output,
              r.report.samples_input, r.report.far_samples_output_to_input, r.report.samples_output);
  // Issue 24's Hausdorff bound (l_rec / 2) holds for every output sample; of the input's, those
  // beyond it (171 of 95,616 at 40 ft, the worst 3.8 l_rec) lie on parts thinner than the
  // 36 ft voxel, which the level set cannot hold (docs/reconstruct.md).
  EXPECT_EQ(r.report.far_samples_output_to_input, 0u);
  EXPECT_LE(r.report.hausdorff_output_to_input, 0.5 * p.edge);
  // Feature lines snapped: 541 of 591 (lines shorter than half a facet are dropped; with two
  // facets, as before, far fewer were kept).
  EXPECT_GE(10 * r.report.features_snapped, 9 * r.report.feature_lines);
  EXPECT_LE(r.report.far_samples_input_to_output, r.report.samples_input / 400);
  std::printf("babbitt at %g ft: %zu faces, share >= 20 deg %.4f, under 5 deg %zu (%zu at fixed vertices), min angle %.3g, "
              "%zu between feature lines, Hausdorff %.3f l_rec (away from features %.3f)\n",
              p.edge, r.report.output_faces, r.report.share_min_angle_20, r.report.faces_under_5, r.report.faces_under_5_at_fixed,
              r.report.min_angle_deg, r.report.faces_under_5_on_features, r.report.hausdorff / p.edge, r.report.hausdorff_away_from_features / p.edge);
}

// The needle repair works serially in a fixed order on lists found in fixed parallel blocks:
// the same bytes with 1 and 8 threads on a mesh with features (the fan-pole lens's crease arcs).
TEST(ReconstructQuality, SameBytesWhateverTheThreadCount) {
  const Mesh in = test::make_fan_pole_lens();
  ReconstructParams p;
  p.edge = kernels::mean_edge_length(view(in));
  std::vector<ReconstructResult> out;
  for (std::size_t t : {1u, 8u}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, t);
    out.push_back(reconstruct(in, p));
  }
  EXPECT_GT(out[0].report.needle_flips + out[0].report.needle_collapses + out[0].report.needle_moves, 0u);
  EXPECT_TRUE(out[0].mesh == out[1].mesh);
  EXPECT_EQ(out[0].report.share_min_angle_20, out[1].report.share_min_angle_20);
}

// A machined part (an L-shaped bracket at mine coordinates: 18 sharp edges, one of them
// concave, 12 corners) made of a few large triangles, as CAD exports are: every corner an
// output vertex at its input coordinates, valid, no needle, within half a facet both ways.
TEST(ReconstructQuality, CadBracketKeepsCornersAndEdges) {
  const double x0 = 500000.25, y0 = 7000000.5, h = 60;
  const double px[6] = {0, 100, 100, 40, 40, 0}, py[6] = {0, 0, 40, 40, 100, 100};  // counter-clockwise
  Mesh m;
  for (double z : {0.0, h})
    for (int i = 0; i < 6; ++i) m.x.push_back(x0 + px[i]), m.y.push_back(y0 + py[i]), m.z.push_back(z);
  // Caps as fans from the profile's first vertex (the L is star-shaped from it): the top one
  // counter-clockwise from above, the bottom one reversed.
  for (uint32_t i = 1; i + 1 < 6; ++i) {
    m.add_face(6, 6 + i, 6 + i + 1);
    m.add_face(0, i + 1, i);
  }
  for (uint32_t i = 0; i < 6; ++i) {
    const uint32_t j = (i + 1) % 6;
    m.add_face(i, j, 6 + j);
    m.add_face(i, 6 + j, 6 + i);
  }
  ASSERT_TRUE(check(m).valid);
  ReconstructParams p;
  p.edge = 6;
  const ReconstructResult r = reconstruct(m, p);
  expect_report_matches(r, "bracket");
  EXPECT_TRUE(r.report.valid) << r.report.defects;
  EXPECT_EQ(r.report.feature_corners, 12u);
  EXPECT_EQ(r.report.features_snapped, r.report.feature_lines);
  EXPECT_EQ(r.report.faces_under_5, 0u);
  EXPECT_GE(r.report.share_min_angle_20, 0.995);
  EXPECT_LE(r.report.hausdorff, 0.5 * p.edge);
  std::set<std::array<double, 3>> verts;
  for (std::size_t v = 0; v < r.mesh.num_vertices(); ++v) verts.insert({r.mesh.x[v], r.mesh.y[v], r.mesh.z[v]});
  for (std::size_t v = 0; v < m.num_vertices(); ++v) EXPECT_TRUE(verts.count({m.x[v], m.y[v], m.z[v]})) << "corner " << v;
  std::printf("bracket: %zu faces, share >= 20 deg %.4f, under 5 deg %zu, Hausdorff %.3f l_rec\n", r.report.output_faces,
              r.report.share_min_angle_20, r.report.faces_under_5, r.report.hausdorff / p.edge);
}

// A fandisk-like part (test::make_cad_part: creases of 52-90 degrees between curved faces, ten
// corners where three creases meet) at mine coordinates: every corner an output vertex at its
// input coordinates, every crease snapped, valid, within half a facet both ways, and the
// report's quality lines met.
TEST(ReconstructQuality, FandiskLikePartKeepsCreasesAndCorners) {
  const Mesh in = test::make_cad_part();
  {
    const CheckReport c = check(in);
    ASSERT_TRUE(c.valid) << "border " << c.border_edges << " nm " << c.non_manifold_edges << " nmv " << c.non_manifold_vertices
                         << " flipped " << c.flipped_edges << " degenerate " << c.degenerate_faces << " dup " << c.duplicate_vertices
                         << " si " << c.self_intersecting_pairs << " volume " << c.signed_volume;
  }
  ReconstructParams p;
  p.edge = 4;
  const ReconstructResult r = reconstruct(in, p);
  expect_report_matches(r, "cad part");
  std::printf("cad part: %zu faces, %zu lines (%zu snapped, %zu left), %zu corners, %zu apexes, share >= 20 deg %.4f, under 5 deg %zu "
              "(%zu at fixed), edges in range %.4f, Hausdorff %.3f l_rec (in->out %.3f, out->in %.3f)\n",
              r.report.output_faces, r.report.feature_lines, r.report.features_snapped, r.report.features_left,
              r.report.feature_corners, r.report.apexes, r.report.share_min_angle_20, r.report.faces_under_5,
              r.report.faces_under_5_at_fixed, r.report.share_edges_in_range, r.report.hausdorff / p.edge,
              r.report.hausdorff_input_to_output / p.edge, r.report.hausdorff_output_to_input / p.edge);
  EXPECT_TRUE(r.report.valid) << r.report.defects;
  EXPECT_EQ(r.report.feature_corners, 10u);
  EXPECT_EQ(r.report.features_left, 0u);
  EXPECT_EQ(r.report.features_snapped, r.report.feature_lines);
  EXPECT_EQ(r.report.faces_under_5, 0u);
  EXPECT_GE(r.report.share_min_angle_20, 0.995);
  EXPECT_GE(r.report.share_edges_in_range, 0.95);
  EXPECT_LE(r.report.hausdorff, 0.5 * p.edge);
  EXPECT_EQ(r.report.far_samples_input_to_output + r.report.far_samples_output_to_input, 0u);
  EXPECT_EQ(r.report.samples_input, in.num_vertices() + in.num_faces());
  // The ten corners (the profile's corners at the bottom and on the curved top) are output
  // vertices at their input coordinates, to the bit.
  std::set<std::array<double, 3>> verts;
  for (std::size_t v = 0; v < r.mesh.num_vertices(); ++v) verts.insert({r.mesh.x[v], r.mesh.y[v], r.mesh.z[v]});
  const double cx[5] = {0, 100, 100, 70, 0}, cy[5] = {0, 0, 45, 60, 60};
  std::size_t corners = 0;
  for (int k = 0; k < 5; ++k) {
    // The vertical edge through this profile corner: its lowest and highest vertices.
    double lo = INFINITY, hi = -INFINITY;
    for (std::size_t v = 0; v < in.num_vertices(); ++v)
      if (in.x[v] == 500000.25 + cx[k] && in.y[v] == 7000000.5 + cy[k]) lo = std::min(lo, in.z[v]), hi = std::max(hi, in.z[v]);
    for (double z : {lo, hi})
      if (std::isfinite(z)) {
        ++corners;
        EXPECT_TRUE(verts.count({500000.25 + cx[k], 7000000.5 + cy[k], z})) << "corner " << k << " at z " << z;
      }
  }
  EXPECT_EQ(corners, 10u);
}

// Leaving the sampled distances out (report_distances = false, `--no-distances`) changes neither
// the mesh nor the validity and quality figures; the distance figures stay 0.
TEST(ReconstructQuality, DistancesLeftOutChangeNothingElse) {
  const Mesh in = test::make_cad_part(4.0);
  ReconstructParams p;
  p.edge = 4;
  const ReconstructResult with = reconstruct(in, p);
  p.report_distances = false;
  const ReconstructResult without = reconstruct(in, p);
  EXPECT_TRUE(with.mesh == without.mesh);
  EXPECT_GT(with.report.hausdorff, 0);
  EXPECT_EQ(without.report.hausdorff, 0);
  EXPECT_EQ(without.report.samples_input + without.report.samples_output, 0u);
  EXPECT_EQ(with.report.valid, without.report.valid);
  EXPECT_EQ(with.report.share_min_angle_20, without.report.share_min_angle_20);
  EXPECT_EQ(with.report.faces_under_5, without.report.faces_under_5);
  EXPECT_EQ(with.report.angle_histogram, without.report.angle_histogram);
}

// A real blast solid written in mixed face order (blastsight's caseron: 20 faces, 6 reversed,
// sharp edges and corners): reconstructed from its consistent outward orientation, valid, its
// volume kept and within half a facet both ways (the winding numbers of the mixed faces lost 78%
// of the volume and left border edges).
TEST(ReconstructReal, MixedOrderCaseronIsReorientedFirst) {
  const Mesh in = io::read_mesh(test::real_path("blastsight/caseron.off"));
  ASSERT_FALSE(check(in).oriented);
  ReconstructParams p;
  p.edge = 5;
  const ReconstructResult r = reconstruct(in, p);
  EXPECT_EQ(r.report.input_faces_reoriented, 6u);
  EXPECT_TRUE(r.report.valid) << r.report.defects;
  EXPECT_TRUE(check(r.mesh).valid);
  EXPECT_NEAR(r.report.volume_after, r.report.volume_before, 0.01 * r.report.volume_before);
  EXPECT_LE(r.report.hausdorff, 0.5 * p.edge);
  EXPECT_EQ(r.report.faces_under_5, 0u);
  EXPECT_GE(r.report.share_min_angle_20, 0.995);
  std::printf("caseron: %zu faces, share >= 20 deg %.4f, under 5 deg %zu, Hausdorff %.3f l_rec, lines %zu snapped of %zu\n",
              r.report.output_faces, r.report.share_min_angle_20, r.report.faces_under_5, r.report.hausdorff / p.edge,
              r.report.features_snapped, r.report.feature_lines);
}

// The OMF bunny's OBJ lists 34,817 vertices no face uses (up to 732 m off its surface): the
// report samples only the surface (its Hausdorff figure was 18 l_rec from those points alone).
TEST(ReconstructReal, BunnySamplesOnlyReferencedVertices) {
  const Mesh in = io::read_mesh(test::real_path("omf/bunny.obj"));
  CheckParams cp;
  cp.self_intersections = false;
  const CheckReport c = check(in, cp);
  ASSERT_GT(c.unreferenced_vertices, 0u);
  ReconstructParams p;
  p.edge = 40;  // metres
  const ReconstructResult r = reconstruct(in, p);
  EXPECT_TRUE(r.report.valid) << r.report.defects;
  EXPECT_EQ(r.report.samples_input, in.num_vertices() - c.unreferenced_vertices + in.num_faces());
  EXPECT_LE(r.report.hausdorff, 0.5 * p.edge);
  EXPECT_EQ(r.report.faces_under_5, 0u);
  EXPECT_GE(r.report.share_min_angle_20, 0.995);
  std::printf("bunny at %g m: %zu faces, share >= 20 deg %.4f, under 5 deg %zu, Hausdorff %.3f l_rec\n", p.edge,
              r.report.output_faces, r.report.share_min_angle_20, r.report.faces_under_5, r.report.hausdorff / p.edge);
}

// The bunny at 80 m: its feature lines include short ones repeating a piece of a longer one, so
// two points of the projective polylines fall on one place of a face; the embedding left them
// apart and its segment recovery failed ("a projective polyline cannot be laid in face 4130"),
// and every feature was left. They are one point now: the snap lays the lines.
TEST(ReconstructReal, BunnyAt80mSnapsItsFeatures) {
  const Mesh in = io::read_mesh(test::real_path("omf/bunny.obj"));
  ReconstructParams p;
  p.edge = 80;  // metres
  p.report_distances = false;
  const ReconstructResult r = reconstruct(in, p);
  EXPECT_TRUE(r.report.valid) << r.report.defects;
  EXPECT_EQ(r.report.features_error, "");
  EXPECT_GT(2 * r.report.features_snapped, r.report.feature_lines);  // 177 of 328
  EXPECT_EQ(r.report.faces_under_5, 0u);
}

// The same part at other facet sides (not tuned to one l_rec): 3 and 6 m. (At 2.5 m, just over
// the part's own 2 m triangles, 3 faces under 5 degrees are left beside a straight bottom rim:
// docs/reconstruct.md.)
TEST(ReconstructQuality, FandiskLikePartAtOtherEdges) {
  const Mesh in = test::make_cad_part();
  for (double edge : {3.0, 6.0}) {
    ReconstructParams p;
    p.edge = edge;
    const ReconstructResult r = reconstruct(in, p);
    EXPECT_TRUE(r.report.valid) << edge << ": " << r.report.defects;
    EXPECT_EQ(r.report.features_snapped, r.report.feature_lines) << edge;
    EXPECT_EQ(r.report.faces_under_5, 0u) << edge;
    EXPECT_GE(r.report.share_min_angle_20, 0.995) << edge;
    EXPECT_LE(r.report.hausdorff, 0.5 * p.edge) << edge;
    std::printf("cad part at %g: %zu faces, share >= 20 deg %.4f, Hausdorff %.3f l_rec\n", edge, r.report.output_faces,
                r.report.share_min_angle_20, r.report.hausdorff / edge);
  }
}
