// The progress line (issue 27, part 9): on a terminal every command draws one line on stderr,
// "<command> [####....]  45% <stage>", from its pipeline's stages and from the kernels inside
// long stages; none with --quiet or when stderr is not a terminal. Driven through a
// pseudo-terminal (support/terminal.hpp).
#include <gtest/gtest.h>

#include <regex>
#include <string>
#include <vector>

#include "lode/generate.hpp"
#include "lode/io.hpp"
#include "support/terminal.hpp"
#include "support/test_support.hpp"

namespace lode {
namespace {

struct Frame {
  int percent = 0;
  std::string stage;
};

// The frames of `command`'s progress line, in the order drawn.
std::vector<Frame> frames_of(const std::string& output, const std::string& command) {
  std::vector<Frame> frames;
  const std::regex frame("^" + command + R"( \[[#.]{30}\] +(\d+)% (.*)$)");
  std::size_t at = 0;
  while ((at = output.find('\r', at)) != std::string::npos) {
    ++at;
    const std::size_t end = output.find_first_of("\r\n", at);
    std::string line = output.substr(at, end == std::string::npos ? std::string::npos : end - at);
    if (const std::size_t erase = line.find("\033[K"); erase != std::string::npos) line.erase(erase);
    std::smatch m;
    if (std::regex_match(line, m, frame)) frames.push_back({std::stoi(m[1]), m[2]});
  }
  return frames;
}

class ProgressLine : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = new test::TempDir;
    GenerateParams body;
#if defined(__SANITIZE_ADDRESS__)
    body.triangles = 50000;  // ASan is ~4x slower; the search still reports from inside
#else
    body.triangles = 200000;
#endif
    io::write_mesh(generate_orebody(body), *tmp_ / "m.ply");
    GenerateLinesParams lines;
    lines.sections = 1, lines.open_lines = 1, lines.crossing_pairs = 0;
    io::write_polylines(generate_control_lines(body, lines), *tmp_ / "l.csv");
  }
  static void TearDownTestSuite() { delete tmp_; }
  static std::string path(const std::string& name) { return (*tmp_ / name).string(); }
  static test::TempDir* tmp_;
};
test::TempDir* ProgressLine::tmp_ = nullptr;

TEST_F(ProgressLine, StagesAdvanceOnATerminal) {
  const auto r = test::run_lode_on_terminal({"check", "--mesh", path("m.ply")});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<Frame> frames = frames_of(r.output, "check");
  ASSERT_FALSE(frames.empty()) << r.output;
  std::vector<std::string> stages;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (i) {
      EXPECT_GE(frames[i].percent, frames[i - 1].percent) << frames[i].stage;
    }
    if (stages.empty() || stages.back() != frames[i].stage) stages.push_back(frames[i].stage);
  }
  const std::vector<std::string> expected = {"read m.ply", "topology", "faces_and_vertices", "measures", "self_intersections"};
  EXPECT_EQ(stages, expected) << r.output;
  // The self-intersection search reports from inside: fractions between its stage's ends.
  int inside = 0;
  for (const Frame& f : frames) inside += f.stage == "self_intersections" && f.percent > 50 && f.percent < 100;
  EXPECT_GE(inside, 2) << r.output;
  // The bar is erased before the summary, which starts a clean line.
  EXPECT_NE(r.output.find("\r\033[K" + path("m.ply") + ": "), std::string::npos) << r.output;
}

TEST_F(ProgressLine, NoneWhenQuietOrNotATerminal) {
  const auto quiet = test::run_lode_on_terminal({"check", "--mesh", path("m.ply"), "--quiet"});
  EXPECT_EQ(quiet.exit_code, 0);
  EXPECT_EQ(quiet.output.find("check ["), std::string::npos) << quiet.output;
  const auto piped = test::run_lode({"check", "--mesh", path("m.ply")});
  EXPECT_EQ(piped.exit_code, 0);
  EXPECT_EQ(piped.err.find("check ["), std::string::npos) << piped.err;
  EXPECT_EQ(piped.err.find('\r'), std::string::npos) << piped.err;
  EXPECT_NE(piped.err.find("m.ply: "), std::string::npos) << piped.err;  // the summary still comes
}

TEST_F(ProgressLine, EveryCommandDrawsItsStages) {
  const std::vector<std::vector<std::string>> runs = {
      {"check", "--mesh", path("m.ply")},
      {"update", "--mesh", path("m.ply"), "--lines", path("l.csv"), "--out", path("u.ply")},
      {"snap", "--mesh", path("m.ply"), "--lines", path("l.csv"), "--out", path("s.ply")},
      {"simplify", "--mesh", path("m.ply"), "--ratio", "0.5", "--out", path("q.ply")},
      {"repair", "--mesh", path("m.ply"), "--out", path("r.ply")},
      {"reconstruct", "--mesh", path("m.ply"), "--edge", "20", "--out", path("c.ply")},
      {"section", "--mesh", path("m.ply"), "--axis", "x", "--spacing", "100", "--out", path("sec.csv")},
      {"convert", path("m.ply"), path("m.obj")},
  };
  for (const auto& args : runs) {
    const auto r = test::run_lode_on_terminal(args);
    EXPECT_LE(r.exit_code, 1) << args[0] << ": " << r.output;
    const std::vector<Frame> frames = frames_of(r.output, args[0]);
    std::vector<std::string> stages;
    for (const Frame& f : frames)
      if (stages.empty() || stages.back() != f.stage) stages.push_back(f.stage);
    // The read, then the pipeline's own stages (convert has no pipeline: only its read).
    ASSERT_FALSE(stages.empty()) << args[0] << ": " << r.output;
    EXPECT_EQ(stages.front().rfind("read ", 0), 0u) << args[0] << ": " << r.output;
    if (args[0] != "convert") {
      EXPECT_GE(stages.size(), 3u) << args[0] << ": " << r.output;
    }
  }
}

}  // namespace
}  // namespace lode
