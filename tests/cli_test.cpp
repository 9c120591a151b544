// The `lode` command's shared behaviour: convert between formats, generate, --threads, usage
// errors with exit 2, and outputs that never replace inputs.
#include <gtest/gtest.h>

#include "lode/check.hpp"
#include "lode/io.hpp"
#include "support/test_support.hpp"

using namespace lode;

TEST(ConvertCli, RoundTripsThroughEveryMeshFormat) {
  test::TempDir tmp;
  const auto src = test::real_path("blastsight/caseron.off");
  auto a = test::run_lode({"convert", src.string(), (tmp / "c.ply").string()});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  auto b = test::run_lode({"convert", (tmp / "c.ply").string(), (tmp / "c.obj").string(), "--threads", "1"});
  ASSERT_EQ(b.exit_code, 0) << b.err;
  auto c = test::run_lode({"convert", (tmp / "c.obj").string(), (tmp / "c.off").string(), "--quiet"});
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_TRUE(c.err.empty());
  EXPECT_TRUE(io::read_mesh(src) == io::read_mesh(tmp / "c.off"));  // doubles survive bit for bit
  auto stl = test::run_lode({"convert", (tmp / "c.off").string(), (tmp / "c.stl").string()});
  ASSERT_EQ(stl.exit_code, 0) << stl.err;
  EXPECT_EQ(io::read_mesh(tmp / "c.stl").num_faces(), 20u);
}

TEST(ConvertCli, BadUsageAndUnknownFormatsExitTwo) {
  test::TempDir tmp;
  EXPECT_EQ(test::run_lode({}).exit_code, 2);
  EXPECT_EQ(test::run_lode({"nonsense"}).exit_code, 2);
  EXPECT_EQ(test::run_lode({"check"}).exit_code, 2);  // --mesh is required
  EXPECT_EQ(test::run_lode({"check", "--mesh", "x.ply", "--threads", "-3"}).exit_code, 2);
  auto unknown = test::run_lode({"convert", test::real_path("blastsight/caseron.off").string(), (tmp / "x.xyz").string()});
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(tmp / "x.xyz"));
  auto missing_dir = test::run_lode({"convert", test::real_path("blastsight/caseron.off").string(), (tmp / "no/such/dir/x.ply").string()});
  EXPECT_EQ(missing_dir.exit_code, 2);
  EXPECT_NE(missing_dir.err.find("no/such/dir"), std::string::npos) << missing_dir.err;
}

TEST(GenerateCli, DeterministicFromTheSeed) {
  test::TempDir tmp;
  for (const char* name : {"a.ply", "b.ply"}) {
    auto r = test::run_lode({"generate", "--triangles", "5000", "--seed", "4", "--out", (tmp / name).string(),
                             "--lines-out", (tmp / (std::string(name) + ".csv")).string(), "--quiet"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  EXPECT_EQ(test::read_text(tmp / "a.ply"), test::read_text(tmp / "b.ply"));
  EXPECT_EQ(test::read_text(tmp / "a.ply.csv"), test::read_text(tmp / "b.ply.csv"));
  const Mesh m = io::read_mesh(tmp / "a.ply");
  EXPECT_NEAR(static_cast<double>(m.num_faces()), 5000.0, 500.0);
  EXPECT_TRUE(check(m).valid);
  EXPECT_GT(m.x[0], 4e5);  // mine coordinates
  EXPECT_GT(m.y[0], 6e6);
}

TEST(RepairCli, RepairsBabbittAndReportsWhatIsLeft) {
  test::TempDir tmp;
  auto ok = test::run_lode({"repair", "--mesh", test::real_path("babbitt/Mpz.stl").string(), "--out",
                            (tmp / "mpz.ply").string(), "--report", (tmp / "r.json").string()});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  const std::string report = test::read_text(tmp / "r.json");
  EXPECT_NE(report.find("\"membranes_removed\": 3"), std::string::npos);
  EXPECT_NE(report.find("\"not_repaired\": []"), std::string::npos);
  EXPECT_EQ(test::run_lode({"check", "--mesh", (tmp / "mpz.ply").string(), "-q"}).exit_code, 0);
  // An open sheet (a big hole that is its border) cannot be closed within the hole limit: exit 1.
  Mesh sheet;
  for (int j = 0; j <= 30; ++j)
    for (int i = 0; i <= 30; ++i) sheet.add_vertex(500000 + i, 7000000 + j, 0);
  for (uint32_t j = 0; j < 30; ++j)
    for (uint32_t i = 0; i < 30; ++i) {
      const uint32_t a = j * 31 + i;
      sheet.add_face(a, a + 1, a + 32);
      sheet.add_face(a, a + 32, a + 31);
    }
  io::write_mesh(sheet, tmp / "sheet.ply");
  auto open = test::run_lode({"repair", "--mesh", (tmp / "sheet.ply").string(), "--out", (tmp / "s2.ply").string()});
  EXPECT_EQ(open.exit_code, 1);
  EXPECT_NE(open.err.find("border edges"), std::string::npos) << open.err;
  EXPECT_TRUE(std::filesystem::exists(tmp / "s2.ply"));
}
