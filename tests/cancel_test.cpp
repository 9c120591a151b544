// Cancellation inside long kernels (issue 27, part 7): SIGTERM sent to a command while one of
// its long kernels runs (seen on its progress line, through a pseudo-terminal) ends it with
// exit 130 and nothing written, within 0.5 s on an idle machine (2 s asserted: CI is loaded);
// and RunControl::cancel raised in the library stops the pipeline with lode::Cancelled as soon.
// The latencies measured are printed.
#include <gtest/gtest.h>

#include <signal.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <iostream>
#include <regex>
#include <string>
#include <vector>

#include "lode/check.hpp"
#include "lode/error.hpp"
#include "lode/generate.hpp"
#include "lode/io.hpp"
#include "lode/reconstruct.hpp"
#include "lode/repair.hpp"
#include "lode/simplify.hpp"
#include "support/terminal.hpp"
#include "support/test_support.hpp"

namespace lode {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

#if defined(__SANITIZE_ADDRESS__)
constexpr std::size_t kFaces = 100000;  // ASan runs ~4x slower: the same stages, as long
#else
constexpr std::size_t kFaces = 400000;
#endif
constexpr double kHardBound = 2.0;  // seconds; the aim is 0.5 on an idle machine

class Cancel : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = new test::TempDir;
    GenerateParams body;
    body.triangles = kFaces;
    mesh_ = new Mesh(generate_orebody(body));
    io::write_mesh(*mesh_, *tmp_ / "m.ply");
    io::write_mesh(*mesh_, *tmp_ / "m.obj");
    io::write_polylines(generate_control_lines(body, {}), *tmp_ / "l.csv");
  }
  static void TearDownTestSuite() {
    delete mesh_;
    delete tmp_;
  }
  static std::string path(const std::string& name) { return (*tmp_ / name).string(); }
  static test::TempDir* tmp_;
  static Mesh* mesh_;
};
test::TempDir* Cancel::tmp_ = nullptr;
Mesh* Cancel::mesh_ = nullptr;

// True once the progress line of `command` shows `stage` at a percentage strictly between lo
// and hi: a report from inside the stage's kernel, not from its boundaries.
bool shows(const std::string& output, const std::string& command, const std::string& stage, int lo, int hi) {
  const std::regex frame(command + R"( \[[#.]{30}\] +(\d+)% )" + stage + "\033");
  for (auto it = std::sregex_iterator(output.begin(), output.end(), frame); it != std::sregex_iterator(); ++it) {
    const int percent = std::stoi((*it)[1]);
    if (percent > lo && percent < hi) return true;
  }
  return false;
}

TEST_F(Cancel, SigtermInsideLongKernelsEndsTheCommandAtOnce) {
  struct Case {
    std::string what;
    std::vector<std::string> args;
    std::string stage;
    int lo, hi;  // the stage's percentages strictly inside
    std::string out;
  };
  const std::vector<Case> cases = {
      {"check, self-intersection search", {"check", "--mesh", path("m.ply")}, "self_intersections", 50, 100, ""},
      {"simplify, collapse rounds", {"simplify", "--mesh", path("m.ply"), "--ratio", "0.05", "--out", path("s.ply")},
       "collapse", 12, 95, "s.ply"},
      {"repair, vertex weld", {"repair", "--mesh", path("m.ply"), "--out", path("r.ply")}, "weld", 0, 10, "r.ply"},
      {"reconstruct, distance band", {"reconstruct", "--mesh", path("m.ply"), "--edge", "4", "--out", path("c.ply")},
       "level_set", 10, 40, "c.ply"},
      {"update, after the embedding", {"update", "--mesh", path("m.ply"), "--lines", path("l.csv"), "--out", path("u.ply")},
       "embed", 34, 36, "u.ply"},
      {"update, self-intersection search",
       {"update", "--mesh", path("m.ply"), "--lines", path("l.csv"), "--out", path("u.ply")}, "self_intersections", 85,
       95, "u.ply"},
      {"model, the field's band", {"model", "--lines", path("l.csv"), "--cell", "6", "--out", path("o.ply")}, "fit", 29,
       31, "o.ply"},
      {"convert, reading an OBJ", {"convert", path("m.obj"), path("v.ply")}, "read m.obj", -1, 1, "v.ply"},
  };
  std::string figures;
  for (const Case& c : cases) {
    const std::string command = c.args[0];
    const auto r = test::run_lode_on_terminal(c.args, [&](const std::string& output) {
      return shows(output, command, c.stage, c.lo, c.hi) ? SIGTERM : 0;
    });
    ASSERT_GE(r.signal_to_exit_s, 0) << c.what << ": the stage was never seen running: " << r.output;
    EXPECT_EQ(r.exit_code, 130) << c.what << ": " << r.output;
    EXPECT_NE(r.output.find("interrupted; nothing was written"), std::string::npos) << c.what << ": " << r.output;
    EXPECT_LT(r.signal_to_exit_s, kHardBound) << c.what;
    if (!c.out.empty()) {
      EXPECT_FALSE(fs::exists(*tmp_ / c.out)) << c.what;
    }
    figures += "  " + c.what + ": signal at " + std::to_string(r.signal_at_s) + " s, exit after " +
               std::to_string(r.signal_to_exit_s) + " s\n";
  }
  // Nothing of a cancelled run is left beside the inputs (no output, no temporary).
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(tmp_->path())) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"l.csv", "m.obj", "m.ply"}));
  std::cout << "SIGTERM to exit, " << kFaces << "-face lens:\n" << figures;
}

// The readers poll ReadOptions::cancel while they parse (every 65,536 lines or binary records):
// with the flag raised, reading the 400k-face lens as text OBJ (600k lines), binary PLY and
// binary STL stops with Cancelled naming the file and where it stopped; with it lowered the same
// reads give the mesh. (Before, a read ran to its end whatever the flag: seconds at 10M faces.)
TEST_F(Cancel, ReadersStopInsideTheParse) {
  const fs::path stl = *tmp_ / "m.stl";
  io::write_mesh(*mesh_, stl);
  for (const fs::path& file : {*tmp_ / "m.obj", *tmp_ / "m.ply", stl}) {
    std::atomic<bool> cancel{true};
    io::ReadOptions o;
    o.cancel = &cancel;
    try {
      (void)io::read_mesh(file, o);
      ADD_FAILURE() << file << ": read whole with the cancel flag raised";
    } catch (const Cancelled& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("interrupted while reading " + file.string()), std::string::npos) << what;
      EXPECT_TRUE(what.find("(at line 65536)") != std::string::npos || what.find("(at face 65536)") != std::string::npos ||
                  what.find("(at facet 65536)") != std::string::npos)
          << what;
    }
    cancel.store(false);
    EXPECT_EQ(io::read_mesh(file, o).num_faces(), mesh_->num_faces()) << file;
  }
  fs::remove(stl);
}

// In the library: the progress callback raises the cancel flag at the first report from inside
// the stage's kernel; the pipeline must throw Cancelled soon after.
TEST_F(Cancel, RunControlStopsThePipelineInsideTheKernel) {
  struct Case {
    std::string what, stage;
    double end;  // the fraction the stage's boundary reports: anything below is from inside
    std::function<void(const RunControl&)> run;
  };
  const std::vector<Case> cases = {
      {"check", "self_intersections", 1.0,
       [&](const RunControl& rc) {
         CheckParams p;
         p.control = rc;
         check(*mesh_, p);
       }},
      {"simplify", "collapse", 0.95,
       [&](const RunControl& rc) {
         SimplifyParams p;
         p.ratio = 0.05;
         p.control = rc;
         simplify(*mesh_, p);
       }},
      {"repair", "weld", 0.1,
       [&](const RunControl& rc) {
         RepairParams p;
         p.control = rc;
         repair(*mesh_, p);
       }},
      {"reconstruct", "level_set", 0.4,
       [&](const RunControl& rc) {
         ReconstructParams p;
         p.edge = 4;
         p.control = rc;
         reconstruct(*mesh_, p);
       }},
  };
  std::string figures;
  for (const Case& c : cases) {
    std::atomic<bool> cancel{false};
    Clock::time_point raised{};
    RunControl rc;
    rc.cancel = &cancel;
    rc.progress = [&](std::string_view stage, double fraction) {
      if (stage == c.stage && fraction < c.end && !cancel.load()) {
        raised = Clock::now();
        cancel.store(true);
      }
    };
    bool cancelled = false;
    try {
      c.run(rc);
    } catch (const Cancelled&) {
      cancelled = true;
    }
    ASSERT_TRUE(cancel.load()) << c.what << ": no report from inside stage " << c.stage;
    const double latency = std::chrono::duration<double>(Clock::now() - raised).count();
    EXPECT_TRUE(cancelled) << c.what << " finished although cancelled";
    EXPECT_LT(latency, kHardBound) << c.what;
    figures += "  " + c.what + " (" + c.stage + "): Cancelled after " + std::to_string(latency) + " s\n";
  }
  std::cout << "RunControl::cancel to lode::Cancelled, " << kFaces << "-face lens:\n" << figures;
}

}  // namespace
}  // namespace lode
