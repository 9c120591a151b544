// Regression inputs of the fuzzers (tests/fuzz/, run by scripts/fuzz.sh): every file under
// tests/data/fuzz_regressions/<harness>/ goes through the harness's own code path
// (tests/fuzz/fuzz_targets.hpp) and must come back without a crash and without a broken promise
// (lode::fuzz::Violation escaping); exceptions derived from lode::Error are caught there and are
// fine. The seed corpora tests/fuzz/corpus/<harness>/ are run the same way, so a seed that a
// change of a reader or kernel starts crashing on is caught without a fuzz run; and so are the
// real samples of ../shared/data/real (scripts/fuzz.sh's second seed folder; never copied into
// the project), each through the harnesses that read its format.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "fuzz/fuzz_targets.hpp"
#include "support/test_support.hpp"

namespace {

namespace fs = std::filesystem;
using Target = void (*)(std::string_view);

const std::vector<std::pair<std::string, Target>>& targets() {
  static const std::vector<std::pair<std::string, Target>> t = {
      {"obj", lode::fuzz::run_obj},       {"ply", lode::fuzz::run_ply},
      {"stl", lode::fuzz::run_stl},       {"off", lode::fuzz::run_off},
      {"csv", lode::fuzz::run_csv},       {"gocad", lode::fuzz::run_gocad},
      {"dxf", lode::fuzz::run_dxf},       {"str", lode::fuzz::run_str},
      {"dtm", lode::fuzz::run_dtm},       {"gmt", lode::fuzz::run_gmt},
      {"points", lode::fuzz::run_points}, {"preprocess", lode::fuzz::run_preprocess},
      {"check", lode::fuzz::run_check},   {"update", lode::fuzz::run_update},
      {"omf", lode::fuzz::run_omf},       {"omf1", lode::fuzz::run_omf1},
      {"parquet", lode::fuzz::run_parquet}, {"vtp", lode::fuzz::run_vtp},
  };
  return t;
}

const fs::path kRegressions = fs::path(LODE_TEST_DATA_DIR) / "fuzz_regressions";
const fs::path kSeeds = fs::path(LODE_TEST_DATA_DIR) / ".." / "fuzz" / "corpus";

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> files;
  if (!fs::is_directory(dir)) return files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

void run_all(Target target, const std::vector<fs::path>& files) {
  for (const fs::path& f : files) {
    SCOPED_TRACE(f.string());
    const std::string bytes = read_all(f);
    EXPECT_NO_THROW(target(bytes));
  }
}

class FuzzInputs : public ::testing::TestWithParam<std::pair<std::string, Target>> {};

TEST_P(FuzzInputs, RegressionInputsRunClean) {
  const auto& [name, target] = GetParam();
  const std::vector<fs::path> files = files_in(kRegressions / name);
  if (files.empty()) GTEST_SKIP() << "no regression inputs for " << name;
  run_all(target, files);
}

TEST_P(FuzzInputs, SeedCorpusRunsClean) {
  const auto& [name, target] = GetParam();
  const std::vector<fs::path> files = files_in(kSeeds / name);
  EXPECT_FALSE(files.empty()) << "no seed corpus in " << (kSeeds / name).string();
  run_all(target, files);
}

INSTANTIATE_TEST_SUITE_P(Harnesses, FuzzInputs, ::testing::ValuesIn(targets()),
                         [](const ::testing::TestParamInfo<std::pair<std::string, Target>>& p) {
                           return p.param.first;
                         });

// The harnesses that read a real sample's format, by its extension ("" when none does yet).
std::vector<std::string> harnesses_for(const fs::path& p) {
  const std::string ext = p.extension().string();
  if (ext == ".stl") return {"stl"};
  if (ext == ".off") return {"off"};
  if (ext == ".obj") return {"obj", "points"};
  if (ext == ".dxf") return {"dxf"};
  if (ext == ".ts" || ext == ".pl") return {"gocad"};
  if (ext == ".utm" || ext == ".gmt") return {"gmt"};
  if (ext == ".str") return {"str"};
  if (ext == ".dtm") return {"dtm"};
  if (ext == ".csv") return {"csv", "points"};
  if (ext == ".omf") return {"omf", "omf1"};
  if (ext == ".vtp") return {"vtp"};
  if (p.filename() == "surpac_strings.txt") return {"str"};  // a Surpac string file despite its name
  return {};
}

// Each harness's input for a real file: the points harness takes a format byte first (0 CSV,
// 1 OBJ), the DTM harness the .dtm, a NUL and its .str, the check harness a mode byte (3: an OFF
// file, every check on) and a scale byte before an OFF file.
std::string harness_input(const std::string& harness, const fs::path& p) {
  const std::string bytes = read_all(p);
  if (harness == "points") return std::string(1, p.extension() == ".obj" ? '\1' : '\0') + bytes;
  if (harness == "dtm") {
    fs::path str = p;
    str.replace_extension(".str");
    return bytes + std::string(1, '\0') + (fs::exists(str) ? read_all(str) : std::string());
  }
  return bytes;
}

TEST(FuzzRealSamples, EveryRealSampleRunsCleanThroughItsHarnesses) {
  const fs::path dir = lode::test::real_dir();
  ASSERT_TRUE(fs::is_directory(dir)) << "no real samples at " << dir.string() << " (../shared beside the source tree)";
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::size_t runs = 0;
  for (const fs::path& f : files) {
    for (const std::string& h : harnesses_for(f)) {
      const auto t = std::find_if(targets().begin(), targets().end(), [&](const auto& x) { return x.first == h; });
      ASSERT_NE(t, targets().end()) << h;
      SCOPED_TRACE(h + ": " + f.string());
      EXPECT_NO_THROW(t->second(harness_input(h, f)));
      ++runs;
    }
    if (f.extension() == ".off") {  // the check harness on every real OFF mesh, all checks on
      SCOPED_TRACE("check: " + f.string());
      EXPECT_NO_THROW(lode::fuzz::run_check(std::string{char((31 << 3) | 3), '\0'} + read_all(f)));
      ++runs;
    }
  }
  // Babbitt's STL and CSVs, caseron's OFF and DXF, the GOCAD faults and lines, the GMT trace,
  // the Surpac strings and DTM, the bunny's OBJ at least.
  EXPECT_GE(runs, 20u) << "fewer real samples than expected under " << dir.string();
}

// Every regression folder names a harness (a typo would silently skip its inputs).
TEST(FuzzRegressions, FoldersNameHarnesses) {
  if (!fs::is_directory(kRegressions)) GTEST_SKIP() << "no fuzz regressions yet";
  for (const auto& e : fs::directory_iterator(kRegressions)) {
    if (!e.is_directory()) continue;
    const std::string name = e.path().filename().string();
    const bool known = std::any_of(targets().begin(), targets().end(), [&](const auto& t) { return t.first == name; });
    EXPECT_TRUE(known) << name << " is not a harness of tests/fuzz/";
  }
}

}  // namespace
