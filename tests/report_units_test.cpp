// Every length in a report says its unit (README, "Reports"): each command runs on one model and
// on the same model scaled by 4 about the origin (a power of two, so every coordinate and every
// figure computed from them scales exactly). A figure that grows by 4, 16 or 64 is a length, an
// area or a volume, and its key (or an enclosing key) must end in _m, _m2 or _m3; a figure so
// labelled must grow by exactly that factor. This catches a length added later without its
// unit, which a list of expected keys would not. The same runs with --units ft must use _ft,
// _ft2 and _ft3 throughout, and the text summaries name the unit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "lode/generate.hpp"
#include "lode/io.hpp"
#include "support/test_support.hpp"

namespace lode {
namespace {

using Json = nlohmann::ordered_json;
constexpr double kScale = 4.0;

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// The power of a length a key declares (1 for _m, 2 for _m2, 3 for _m3), 0 for another unit
// (seconds, degrees), -1 for none (the enclosing key's holds).
int declared_power(const std::string& key, const std::string& unit) {
  if (ends_with(key, "_" + unit)) return 1;
  if (ends_with(key, "_" + unit + "2")) return 2;
  if (ends_with(key, "_" + unit + "3")) return 3;
  if (ends_with(key, "_s") || ends_with(key, "_deg") || ends_with(key, "_rad")) return 0;
  return -1;
}

// Walks the report of the model (a) and of the model scaled by kScale (b) together.
void compare(const Json& a, const Json& b, const std::string& path, int power, std::vector<std::string>& problems) {
  if (a.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it) {
      if (!b.contains(it.key())) {
        problems.push_back(path + "/" + it.key() + ": missing in the scaled run's report");
        continue;
      }
      const int p = declared_power(it.key(), "m");
      compare(it.value(), b[it.key()], path + "/" + it.key(), p >= 0 ? p : power, problems);
    }
  } else if (a.is_array()) {
    if (!b.is_array() || a.size() != b.size()) {
      problems.push_back(path + ": arrays differ in length");
      return;
    }
    for (std::size_t i = 0; i < a.size(); ++i) compare(a[i], b[i], path + "[" + std::to_string(i) + "]", power, problems);
  } else if (a.is_number() && b.is_number()) {
    const double x = a.get<double>(), y = b.get<double>();
    if (power > 0) {
      const double want = x * std::pow(kScale, power);
      if (std::abs(y - want) > 1e-9 * std::max(std::abs(want), std::abs(y)) + 1e-300)
        problems.push_back(path + ": labelled as length^" + std::to_string(power) + " but went from " +
                           std::to_string(x) + " to " + std::to_string(y) + " when the model was scaled by 4");
    } else if (power < 0 && x != 0 && std::isfinite(x)) {
      for (int k = 1; k <= 3; ++k)
        if (std::abs(y / x - std::pow(kScale, k)) < 1e-9)
          problems.push_back(path + ": a length^" + std::to_string(k) + " without its unit (" + std::to_string(x) +
                             " -> " + std::to_string(y) + " when the model was scaled by 4)");
    }
  }
}

// Every key of the metre report, with _m/_m2/_m3 turned into _ft/_ft2/_ft3, is the feet report's.
void compare_keys(const Json& m, const Json& ft, const std::string& path, std::vector<std::string>& problems) {
  if (m.is_object()) {
    for (auto it = m.begin(); it != m.end(); ++it) {
      std::string key = it.key();
      const int p = declared_power(key, "m");
      if (p >= 1) key = key.substr(0, key.size() - (p == 1 ? 2 : 3)) + "_ft" + (p == 1 ? "" : std::to_string(p));
      if (!ft.contains(key)) {
        problems.push_back(path + "/" + it.key() + ": no " + key + " in the --units ft report");
        continue;
      }
      compare_keys(it.value(), ft[key], path + "/" + key, problems);
    }
  } else if (m.is_array() && ft.is_array() && m.size() == ft.size()) {
    for (std::size_t i = 0; i < m.size(); ++i) compare_keys(m[i], ft[i], path + "[" + std::to_string(i) + "]", problems);
  }
}

Mesh scaled(Mesh m, double s) {
  for (auto& v : m.x) v *= s;
  for (auto& v : m.y) v *= s;
  for (auto& v : m.z) v *= s;
  return m;
}

Polylines scaled(Polylines p, double s) {
  for (auto& v : p.x) v *= s;
  for (auto& v : p.y) v *= s;
  for (auto& v : p.z) v *= s;
  return p;
}

// One command's runs: `args` with {dir} for the run's folder and {len:X} for a length X given
// on the command line (scaled with the model).
struct Case {
  std::string name;
  std::vector<std::string> args;
};

std::vector<std::string> expand(const std::vector<std::string>& args, const std::filesystem::path& dir, double s) {
  std::vector<std::string> out;
  for (std::string a : args) {
    if (a.rfind("{len:", 0) == 0) {
      std::ostringstream v;
      v.precision(17);
      v << std::stod(a.substr(5, a.size() - 6)) * s;
      a = v.str();
    }
    for (std::size_t p; (p = a.find("{dir}")) != std::string::npos;) a.replace(p, 5, dir.string());
    out.push_back(a);
  }
  return out;
}

class ReportUnits : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    GenerateParams body;
    body.triangles = 3000;
    GenerateLinesParams lines;
    lines.sections = 2;
    lines.open_lines = 2;
    lines.crossing_pairs = 1;
    lines.points_per_line = 40;
    const Mesh mesh = generate_orebody(body);
    const Polylines ctl = generate_control_lines(body, lines);
    // Section loops across the lens for loft and model (closed strings, in order).
    GenerateLinesParams loops;
    loops.sections = 3;
    loops.open_lines = 0;
    loops.crossing_pairs = 0;
    loops.points_per_line = 40;
    const Polylines strings = generate_control_lines(body, loops);
    for (double s : {1.0, kScale}) {
      const std::filesystem::path d = dir_for(s);
      std::filesystem::create_directories(d);
      // OMF keeps float64 coordinates bit for bit, so the scaled inputs are exact.
      io::write_mesh(scaled(mesh, s), d / "lens.omf");
      io::write_polylines(scaled(ctl, s), d / "lines.omf");
      io::write_polylines(scaled(strings, s), d / "loops.omf");
    }
  }
  static void TearDownTestSuite() { if (!std::getenv("LODE_KEEP")) std::filesystem::remove_all(root()); }

  static std::filesystem::path root() {
    static const std::filesystem::path r =
        std::filesystem::temp_directory_path() / ("lode_report_units_" + std::to_string(::getpid()));
    return r;
  }
  static std::filesystem::path dir_for(double s) { return root() / (s == 1.0 ? "s1" : "s4"); }

  // Runs the case at scale 1 and kScale (--units m) and at scale 1 with --units ft; returns the
  // problems found in its report.
  static std::vector<std::string> check_case(const Case& c, std::string* summary_ft = nullptr) {
    std::vector<std::string> problems;
    Json reports[3];
    const double scales[3] = {1.0, kScale, 1.0};
    const char* units[3] = {"m", "m", "ft"};
    for (int k = 0; k < 3; ++k) {
      const std::filesystem::path d = dir_for(scales[k]);
      std::vector<std::string> args = expand(c.args, d, scales[k]);
      const std::string report = (d / (c.name + "_" + units[k] + ".json")).string();
      args.insert(args.end(), {"--report", report, "--units", units[k], "--threads", "1"});
      const test::RunResult r = test::run_lode(args);
      if (r.exit_code != 0 && r.exit_code != 1) {
        problems.push_back(c.name + ": exit " + std::to_string(r.exit_code) + ": " + r.err);
        return problems;
      }
      if (k == 2 && summary_ft) *summary_ft = r.err;
      reports[k] = Json::parse(test::read_text(report));
    }
    compare(reports[0], reports[1], c.name, -1, problems);
    compare_keys(reports[0], reports[2], c.name, problems);
    if (reports[0].value("units", "") != "m" || reports[2].value("units", "") != "ft")
      problems.push_back(c.name + ": the report's \"units\" is not the --units given");
    return problems;
  }
};

TEST(ReportUnitsWalker, FailsOnALengthWithoutItsUnit) {
  std::vector<std::string> problems;
  compare(Json{{"gap", 1.5}, {"faces", 10}}, Json{{"gap", 6.0}, {"faces", 10}}, "r", -1, problems);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_NE(problems[0].find("r/gap"), std::string::npos);
  problems.clear();
  compare(Json{{"area_m2", 2.0}, {"bbox_m", {{"min", {1.0, 2.0}}}}}, Json{{"area_m2", 32.0}, {"bbox_m", {{"min", {4.0, 8.0}}}}},
          "r", -1, problems);
  EXPECT_TRUE(problems.empty());
  compare(Json{{"volume_m3", 2.0}}, Json{{"volume_m3", 32.0}}, "r", -1, problems);
  EXPECT_EQ(problems.size(), 1u);  // labelled a volume, scaled as an area
}

TEST_F(ReportUnits, EveryCommandsReportLabelsItsLengths) {
  const std::vector<Case> cases = {
      {"check", {"check", "--mesh", "{dir}/lens.omf"}},
      {"repair", {"repair", "--mesh", "{dir}/lens.omf", "--out", "{dir}/repaired.ply"}},
      {"update", {"update", "--mesh", "{dir}/lens.omf", "--lines", "{dir}/lines.omf", "--out", "{dir}/updated.ply"}},
      {"snap", {"snap", "--mesh", "{dir}/lens.omf", "--lines", "{dir}/lines.omf", "--out", "{dir}/snapped.ply"}},
      {"simplify",
       {"simplify", "--mesh", "{dir}/lens.omf", "--ratio", "0.5", "--max-error", "{len:50}", "--lock-lines",
        "{dir}/lines.omf", "--lock-distance", "{len:5}", "--out", "{dir}/simplified.ply"}},
      {"reconstruct", {"reconstruct", "--mesh", "{dir}/lens.omf", "--edge", "{len:60}", "--out", "{dir}/rebuilt.ply"}},
      {"section",
       {"section", "--mesh", "{dir}/lens.omf", "--axis", "x", "--offset", "{len:2}", "--step", "{len:20}", "--out",
        "{dir}/section.csv"}},
      {"model", {"model", "--lines", "{dir}/loops.omf", "--cell", "{len:40}", "--out", "{dir}/model.ply"}},
      {"loft", {"loft", "--lines", "{dir}/loops.omf", "--out", "{dir}/loft.ply"}},
  };
  for (const Case& c : cases) {
    std::string summary;
    const std::vector<std::string> problems = check_case(c, &summary);
    for (const std::string& p : problems) ADD_FAILURE() << p;
    // The text summary names the unit too (loft's counts nothing but faces and strings).
    if (c.name != "loft" && c.name != "repair" && c.name != "section")
      EXPECT_NE(summary.find(" ft"), std::string::npos) << c.name << ": " << summary;
    EXPECT_EQ(summary.find(" m;"), std::string::npos) << c.name << ": " << summary;
  }
}

TEST_F(ReportUnits, BatchJobReportsAndFiguresLabelTheirLengths) {
  Json reports[3], summaries[3];
  const double scales[3] = {1.0, kScale, 1.0};
  const char* units[3] = {"m", "m", "ft"};
  for (int k = 0; k < 3; ++k) {
    const std::filesystem::path d = dir_for(scales[k]);
    const std::string u = units[k];
    Json jobs = Json::array();
    jobs.push_back({{"command", "check"}, {"params", {{"mesh", "lens.omf"}, {"units", u}}}, {"report", "b_check_" + u + ".json"}});
    jobs.push_back({{"command", "update"},
                    {"params", {{"mesh", "lens.omf"}, {"lines", "lines.omf"}, {"out", "b_up_" + u + ".ply"}, {"units", u}}},
                    {"report", "b_update_" + u + ".json"}});
    jobs.push_back({{"command", "snap"},
                    {"params", {{"mesh", "lens.omf"}, {"lines", "lines.omf"}, {"out", "b_snap_" + u + ".ply"}, {"units", u}}},
                    {"report", "b_snap_" + u + ".json"}});
    jobs.push_back({{"command", "simplify"},
                    {"params", {{"mesh", "lens.omf"}, {"ratio", 0.5}, {"out", "b_si_" + u + ".ply"}, {"units", u}}},
                    {"report", "b_simplify_" + u + ".json"}});
    {
      std::ofstream f(d / ("manifest_" + u + ".json"));
      f << Json{{"jobs", jobs}}.dump(2);
    }
    const std::string summary = (d / ("summary_" + u + ".json")).string();
    const test::RunResult r = test::run_lode({"batch", (d / ("manifest_" + u + ".json")).string(), "--summary",
                                              summary, "--threads", "1", "--jobs", "1"});
    ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.err << r.out;
    summaries[k] = Json::parse(test::read_text(summary));
    Json all;
    for (const char* job : {"check", "update", "snap", "simplify"})
      all[job] = Json::parse(test::read_text(d / (std::string("b_") + job + "_" + u + ".json")));
    reports[k] = all;
  }
  std::vector<std::string> problems;
  // The summary's paths differ (s1/, s4/); its figures are what is compared.
  Json figures[3];
  for (int k = 0; k < 3; ++k)
    for (const auto& job : summaries[k]["jobs"]) {
      figures[k].push_back(job["figures"]);
      EXPECT_EQ(job.value("units", ""), units[k]);
    }
  compare(figures[0], figures[1], "batch figures", -1, problems);
  compare_keys(figures[0], figures[2], "batch figures", problems);
  compare(reports[0], reports[1], "batch", -1, problems);
  compare_keys(reports[0], reports[2], "batch", problems);
  for (const std::string& p : problems) ADD_FAILURE() << p;
}

}  // namespace
}  // namespace lode
