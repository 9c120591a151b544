// `lode check` on generated defects, on the real caseron (valid) and Babbitt (defective)
// wireframes, and through the command line with its exit codes.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>

#include "lode/check.hpp"
#include "lode/error.hpp"
#include "lode/generate.hpp"
#include "lode/io.hpp"
#include "support/test_support.hpp"

using namespace lode;

TEST(Check, GeneratedOrebodyIsValid) {
  const Mesh m = generate_orebody({.seed = 11, .triangles = 20000});
  const CheckReport r = check(m);
  EXPECT_TRUE(r.valid);
  EXPECT_TRUE(r.closed);
  EXPECT_TRUE(r.manifold);
  EXPECT_TRUE(r.oriented);
  EXPECT_TRUE(r.outward);
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(r.self_intersecting_pairs, 0u);
  EXPECT_GT(r.signed_volume, 0);
  // Euler characteristic of a genus-0 closed surface.
  EXPECT_EQ(static_cast<long>(r.vertices) - static_cast<long>(r.faces) * 3 / 2 + static_cast<long>(r.faces), 2);
}

TEST(Check, BoxVolumeAndAreaAtMineCoordinates) {
  const Mesh m = test::make_box(500000.5, 7000000.25, 10, 500010.5, 7000020.25, 13);
  const CheckReport r = check(m);
  EXPECT_TRUE(r.valid);
  EXPECT_NEAR(r.signed_volume, 10.0 * 20.0 * 3.0, 1e-9);
  EXPECT_NEAR(r.area, 2 * (10.0 * 20 + 10 * 3 + 20 * 3), 1e-9);
  EXPECT_EQ(r.bbox_min[0], 500000.5);
  EXPECT_EQ(r.bbox_max[1], 7000020.25);
}

TEST(Check, ReportsEachDefectWhereItIs) {
  Mesh m = test::make_box(0, 0, 0, 1, 1, 1);
  m.tri.resize(33);          // drop one face: 3 border edges, one loop
  m.add_face(0, 2, 1);       // duplicate of face 0
  m.add_vertex(0, 0, 0);     // duplicate of vertex 0, unreferenced
  const CheckReport r = check(m);
  EXPECT_FALSE(r.valid);
  EXPECT_FALSE(r.closed);
  EXPECT_EQ(r.border_edges, 3u);
  EXPECT_EQ(r.boundary_loops, 1u);
  EXPECT_EQ(r.duplicate_faces, 1u);
  EXPECT_EQ(r.duplicate_face_list, std::vector<uint32_t>{11});
  EXPECT_EQ(r.unreferenced_vertices, 1u);
  EXPECT_EQ(r.duplicate_vertices, 0u);  // only referenced vertices count
  EXPECT_GT(r.non_manifold_edges, 0u);  // the duplicated face makes 3-face edges
}

TEST(Check, DetectsInsideOutAndFlippedAndDegenerate) {
  Mesh inv = test::make_box(0, 0, 0, 1, 1, 1);
  for (std::size_t f = 0; f < inv.num_faces(); ++f) std::swap(inv.tri[3 * f + 1], inv.tri[3 * f + 2]);
  CheckReport r = check(inv);
  EXPECT_TRUE(r.closed && r.manifold && r.oriented);
  EXPECT_FALSE(r.outward);
  EXPECT_EQ(r.faces_to_flip, 12u);
  EXPECT_NEAR(r.signed_volume, -1.0, 1e-12);
  EXPECT_NEAR(r.volume, 1.0, 1e-12);

  Mesh flip = test::make_box(0, 0, 0, 1, 1, 1);
  std::swap(flip.tri[1], flip.tri[2]);
  r = check(flip);
  EXPECT_EQ(r.flipped_edges, 3u);
  EXPECT_FALSE(r.oriented);
  EXPECT_TRUE(r.orientable);
  EXPECT_EQ(r.faces_to_flip, 1u);
  EXPECT_NEAR(r.volume, 1.0, 1e-12);

  Mesh deg = test::make_box(0, 0, 0, 1, 1, 1);
  deg.add_vertex(0.5, 0, 0);
  deg.add_face(0, 1, 8);  // collinear corners
  r = check(deg);
  EXPECT_EQ(r.degenerate_faces, 1u);
  EXPECT_EQ(r.degenerate_face_list, std::vector<uint32_t>{12});
}

TEST(Check, InvalidMeshIsRejectedWithTheElement) {
  Mesh m = test::make_box(0, 0, 0, 1, 1, 1);
  m.tri[7] = 99;
  try {
    (void)check(m);
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("face 2"), std::string::npos) << e.what();
  }
  Mesh n = test::make_box(0, 0, 0, 1, 1, 1);
  n.y[3] = std::nan("");
  EXPECT_THROW((void)check(n), InvalidInput);
}

TEST(Check, RealCaseronIsValid) {
  const Mesh m = io::read_mesh(test::real_path("blastsight/caseron.off"));
  const CheckReport r = check(m);
  EXPECT_EQ(r.vertices, 12u);
  EXPECT_EQ(r.faces, 20u);
  EXPECT_TRUE(r.valid);
  // Its triangles come in mixed order: reported, and unified for the volume.
  EXPECT_FALSE(r.oriented);
  EXPECT_EQ(r.flipped_edges, 10u);
  EXPECT_TRUE(r.orientable);
  EXPECT_NEAR(r.volume, 68380.19, 0.01);
}

// One triangle repeated 300,000 times beside one that crosses it: the repeats are counted
// (duplicates, and the pairs they make with each other and with the crossing face), not
// enumerated pair by pair, which took more than ten minutes; the counts are exact.
TEST(Check, TriangleRepeatedThreeHundredThousandTimes) {
  Mesh m;
  for (const auto& p : std::vector<std::array<double, 3>>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.2, 0.2, -1}, {0.2, 0.2, 1}, {5, 5, 5}})
    m.x.push_back(p[0]), m.y.push_back(p[1]), m.z.push_back(p[2]);
  const std::size_t n = 300000;
  for (std::size_t i = 0; i < n; ++i) m.tri.insert(m.tri.end(), {0, 1, 2});
  m.tri.insert(m.tri.end(), {3, 4, 5});
  const CheckReport r = check(m);
  EXPECT_EQ(r.duplicate_faces, n - 1);
  EXPECT_EQ(r.self_intersecting_pairs, n * (n - 1) / 2 + n);  // among the repeats, and each with the crossing face
  EXPECT_EQ(r.non_manifold_edges > 0, true);
  EXPECT_FALSE(r.valid);
  ASSERT_FALSE(r.self_intersecting_pair_list.empty());
  for (const auto& [f, g] : r.self_intersecting_pair_list) {  // a sample of them, each a real pair
    EXPECT_LT(f, g);
    EXPECT_LE(g, n);
  }
}

TEST(Check, RealBabbittDefectsAreReported) {
  const Mesh m = io::read_mesh(test::real_path("babbitt/Mpz.stl"));
  const CheckReport r = check(m);
  EXPECT_EQ(r.faces, 63749u);
  EXPECT_FALSE(r.valid);
  EXPECT_GT(r.border_edges, 0u);
  EXPECT_GT(r.non_manifold_edges, 0u);
  EXPECT_GT(r.self_intersecting_pairs, 0u);
  EXPECT_FALSE(r.border_edge_list.empty());
  EXPECT_FALSE(r.self_intersecting_pair_list.empty());
}

TEST(CheckCli, ExitCodesAndReport) {
  test::TempDir tmp;
  const auto report = tmp / "caseron.json";
  auto ok = test::run_lode({"check", "--mesh", test::real_path("blastsight/caseron.off").string(), "--report", report.string()});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  const auto j = nlohmann::json::parse(test::read_text(report));
  EXPECT_TRUE(j["valid"].get<bool>());
  EXPECT_EQ(j["faces"].get<int>(), 20);
  EXPECT_TRUE(j["timings_s"].contains("total"));

  auto bad = test::run_lode({"check", "--mesh", test::real_path("babbitt/Mpz.stl").string(), "--quiet"});
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_TRUE(bad.err.empty()) << bad.err;

  const auto junk = tmp / "junk.ply";
  {
    std::ofstream f(junk);
    f << "this is not a ply file\n";
  }
  const auto jr = tmp / "junk.json";
  auto unreadable = test::run_lode({"check", "--mesh", junk.string(), "--report", jr.string()});
  EXPECT_EQ(unreadable.exit_code, 2);
  EXPECT_NE(unreadable.err.find("junk.ply"), std::string::npos) << unreadable.err;
  EXPECT_FALSE(std::filesystem::exists(jr));

  auto missing = test::run_lode({"check", "--mesh", (tmp / "nope.obj").string()});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("nope.obj"), std::string::npos);

  // The report may never replace the input.
  auto same = test::run_lode({"check", "--mesh", junk.string(), "--report", junk.string()});
  EXPECT_EQ(same.exit_code, 2);
  EXPECT_EQ(test::read_text(junk), "this is not a ply file\n");
}

TEST(CheckCli, HelpDescribesOptions) {
  auto h = test::run_lode({"check", "--help"});
  EXPECT_EQ(h.exit_code, 0);
  EXPECT_NE(h.out.find("--threads"), std::string::npos);
  EXPECT_NE(h.out.find("--report"), std::string::npos);
  auto top = test::run_lode({"--help"});
  EXPECT_EQ(top.exit_code, 0);
  EXPECT_NE(top.out.find("check"), std::string::npos);
}
