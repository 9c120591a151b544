// Crash safety of the outputs (issue 27, part 5): `lode update --out X` killed with SIGKILL at
// random moments leaves X as the previous file byte for byte or the complete new one, and the
// temporary a killed writer could not remove is removed by the next run that writes X.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/inotify.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "lode/generate.hpp"
#include "lode/io.hpp"
#include "support/test_support.hpp"

namespace lode {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// fork + exec with the arguments built first: the test forks from two threads, and a child of a
// threaded process may only call async-signal-safe functions before exec (no allocation).
pid_t spawn_lode(const std::vector<std::string>& args) {
  std::vector<std::string> copy = args;
  std::string exe = LODE_BINARY;
  std::vector<char*> argv{exe.data()};
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, STDOUT_FILENO);
    ::dup2(null, STDERR_FILENO);
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

// Exit code, or 128 + signal.
int wait_for(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// Names in `dir` other than `keep`, leaving out those of the other sequence's output (`theirs`
// and its temporaries).
std::vector<std::string> others(const fs::path& dir, const std::string& keep, const std::string& theirs = {}) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name != keep && (theirs.empty() || name.rfind(theirs, 0) != 0)) names.push_back(name);
  }
  std::sort(names.begin(), names.end());
  return names;
}

// When, after the start of one uninterrupted run, its temporary appeared beside the output, was
// renamed over it, and the process ended (seconds), watched with inotify.
struct Window {
  double created = -1, renamed = -1, ended = -1;
};

Window watch_run(const std::vector<std::string>& args, const fs::path& dir, const std::string& out_name) {
  const int in = ::inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
  if (in < 0) throw std::runtime_error("inotify_init1 failed");
  ::inotify_add_watch(in, dir.c_str(), IN_CREATE | IN_MOVED_TO);
  Window w;
  const auto t0 = Clock::now();
  const pid_t pid = spawn_lode(args);
  auto seconds = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  for (;;) {
    pollfd p{in, POLLIN, 0};
    ::poll(&p, 1, 1);
    alignas(inotify_event) char buf[4096];
    for (ssize_t n; (n = ::read(in, buf, sizeof buf)) > 0;)
      for (ssize_t at = 0; at < n;) {
        const auto* e = reinterpret_cast<const inotify_event*>(buf + at);
        const std::string name = e->len ? e->name : "";
        if ((e->mask & IN_CREATE) && name.find(".tmp.") != std::string::npos && w.created < 0) w.created = seconds();
        if ((e->mask & IN_MOVED_TO) && name == out_name) w.renamed = seconds();
        at += static_cast<ssize_t>(sizeof(inotify_event) + e->len);
      }
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      w.ended = seconds();
      EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) <= 1) << "the uninterrupted update failed";
      break;
    }
  }
  ::close(in);
  return w;
}

// What one sequence of kills saw; `failure` is empty when every check held.
struct KillTally {
  int replaced = 0, kept = 0, finished = 0, temporaries_left = 0;
  std::string failure;
};

// `kills` runs of update, each writing the other of `bytes_a` and `bytes_b` into `dir/out_name`
// (which holds bytes_a at the start) and killed after a delay drawn from `rng`.
KillTally kill_runs(int kills, uint64_t seed, const fs::path& dir, const std::string& out_name, const std::string& theirs,
                    const std::function<std::vector<std::string>(bool to_b)>& args, const std::string& bytes_a,
                    const std::string& bytes_b, const Window& window) {
  KillTally t;
  std::mt19937_64 rng(seed);
  // A quarter of the kills at a moment anywhere in a run, a quarter as soon as this run's rename
  // is seen, the rest at a moment after this run's temporary appears (both seen with inotify,
  // so a loaded machine, where the write may take ten times as long as it did alone, does not
  // shift them off the write): during the write, the rename, and the run's last moments.
  std::uniform_real_distribution<double> anywhere(0.0, window.ended);
  std::uniform_real_distribution<double> into_write(0.0, 1.5 * (window.renamed - window.created) + 0.001);
  const int in = ::inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
  if (in < 0) throw std::runtime_error("inotify_init1 failed");
  ::inotify_add_watch(in, dir.c_str(), IN_CREATE | IN_MOVED_TO);
  const fs::path x = dir / out_name;
  bool holds_a = true;
  for (int k = 0; k < kills; ++k) {
    const bool at_write = k % 4 != 0, after_rename = k % 4 == 1;
    const double delay = after_rename ? 0.0 : at_write ? into_write(rng) : anywhere(rng);
    const std::string where = "kill " + std::to_string(k) +
                              (after_rename ? " after the rename + " : at_write ? " after the write began + " : " at ") +
                              std::to_string(delay) + " s in " + dir.string();
    {
      // Events of earlier runs (a rename just before a kill) must not stand for this run's.
      alignas(inotify_event) char stale[4096];
      while (::read(in, stale, sizeof stale) > 0) {
      }
    }
    const pid_t pid = spawn_lode(args(holds_a));
    if (at_write) {
      const std::string mine = out_name + ".tmp." + std::to_string(pid) + ".";
      for (bool seen = false; !seen;) {
        pollfd p{in, POLLIN, 0};
        ::poll(&p, 1, 1);
        alignas(inotify_event) char buf[4096];
        for (ssize_t n; (n = ::read(in, buf, sizeof buf)) > 0;)
          for (ssize_t at = 0; at < n;) {
            const auto* e = reinterpret_cast<const inotify_event*>(buf + at);
            if (e->len && !after_rename && (e->mask & IN_CREATE) && std::string(e->name).rfind(mine, 0) == 0) seen = true;
            if (e->len && after_rename && (e->mask & IN_MOVED_TO) && e->name == out_name) seen = true;
            at += static_cast<ssize_t>(sizeof(inotify_event) + e->len);
          }
        siginfo_t info{};
        if (!seen && ::waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0 &&
            info.si_pid == pid)
          break;  // it ended without writing (wait_for below reaps it)
      }
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(delay));
    ::kill(pid, SIGKILL);
    const int code = wait_for(pid);
    const std::string now = test::read_text(x);
    if (now == (holds_a ? bytes_b : bytes_a)) {
      holds_a = !holds_a, ++t.replaced;
    } else if (now == (holds_a ? bytes_a : bytes_b)) {
      ++t.kept;
    } else {
      t.failure = where + ": X is neither the old file nor the new one (" + std::to_string(now.size()) + " bytes)";
      return t;
    }
    const std::vector<std::string> left = others(dir, out_name, theirs);
    if (code != 128 + SIGKILL) {  // it finished first, so it removed every stale temporary
      ++t.finished;
      if (code != 0 && code != 1) t.failure = where + ": the run that finished says " + std::to_string(code);
      if (!left.empty()) t.failure = where + ": a completed run left " + left.front() + " beside X";
      if (!t.failure.empty()) return t;
      continue;
    }
    // Killed: only the temporaries of runs killed since the last one that got to its write.
    const std::string mine = out_name + ".tmp." + std::to_string(pid) + ".";
    for (const std::string& name : left) {
      if (name.rfind(out_name + ".tmp.", 0) != 0) {
        t.failure = where + ": " + name + " appeared beside X";
        return t;
      }
      if (name.rfind(mine, 0) == 0) ++t.temporaries_left;
    }
  }
  ::close(in);
  // The next run that writes X removes what the killed ones left, and writes the new file whole.
  const int code = wait_for(spawn_lode(args(holds_a)));
  if (code > 1) t.failure = dir.string() + ": the last run says " + std::to_string(code);
  else if (test::read_text(x) != (holds_a ? bytes_b : bytes_a)) t.failure = dir.string() + ": the last run's X is wrong";
  else if (!others(dir, out_name, theirs).empty()) t.failure = dir.string() + ": the last run left " + others(dir, out_name, theirs).front();
  return t;
}

TEST(CrashSafety, KilledUpdateLeavesThePreviousFileOrTheNewOne) {
  test::TempDir tmp;
  GenerateParams body;
  body.triangles = 5000;  // a run is then mostly the process start (~0.1 s): 200 kills in ~10 s
  io::write_mesh(generate_orebody(body), tmp / "mesh.ply");
  GenerateLinesParams la, lb;
  la.sections = lb.sections = 1;
  la.open_lines = lb.open_lines = 0;
  la.crossing_pairs = lb.crossing_pairs = 0;
  la.points_per_line = lb.points_per_line = 50;
  la.offset = 4.0, lb.offset = -3.0;
  io::write_polylines(generate_control_lines(body, la), tmp / "a.csv");
  io::write_polylines(generate_control_lines(body, lb), tmp / "b.csv");
  // Two sequences of kills side by side, each on its own output: half the wall time (the test
  // mostly waits), and writers of two targets in one directory must not take each other's
  // temporaries for stale ones.
  const fs::path dir = tmp / "out";
  fs::create_directories(dir);
  // ASCII OBJ: the write takes long enough (some ms) for kills to land inside it.
  const std::string names[2] = {"x.obj", "y.obj"};
  auto args_for = [&](const std::string& out_name) {
    return [&tmp, &dir, out_name](bool to_b) {
      return std::vector<std::string>{"update", "--mesh", (tmp / "mesh.ply").string(), "--lines",
                                      (tmp / (to_b ? "b.csv" : "a.csv")).string(), "--out", (dir / out_name).string(),
                                      "--threads", "1"};
    };
  };
  const auto x_args = args_for(names[0]);

  // The two outputs X alternates between, and when a run writes them.
  std::vector<Window> windows;
  windows.push_back(watch_run(x_args(false), dir, names[0]));
  const std::string bytes_a = test::read_text(dir / names[0]);
  windows.push_back(watch_run(x_args(true), dir, names[0]));
  const std::string bytes_b = test::read_text(dir / names[0]);
  windows.push_back(watch_run(x_args(false), dir, names[0]));
  ASSERT_EQ(test::read_text(dir / names[0]), bytes_a) << "update is not deterministic: the test cannot tell old from new";
  ASSERT_NE(bytes_a, bytes_b);
  fs::copy_file(dir / names[0], dir / names[1]);
  auto median = [&](double Window::*field) {
    std::vector<double> v;
    for (const Window& w : windows) v.push_back(w.*field);
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  const Window window{median(&Window::created), median(&Window::renamed), median(&Window::ended)};
  ASSERT_GT(window.created, 0);
  ASSERT_GE(window.renamed, window.created);

#if defined(__SANITIZE_ADDRESS__)
  const int kills = 60;  // each run is ~4x slower under ASan; 60 still lands many inside the write
#else
  const int kills = 200;
#endif
  KillTally tally[2];
  {
    std::thread other([&] { tally[1] = kill_runs(kills / 2, 2701, dir, names[1], names[0], args_for(names[1]), bytes_a, bytes_b, window); });
    tally[0] = kill_runs(kills - kills / 2, 27, dir, names[0], names[1], x_args, bytes_a, bytes_b, window);
    other.join();
  }
  ASSERT_EQ(tally[0].failure, "");
  ASSERT_EQ(tally[1].failure, "");
  KillTally all;
  for (const KillTally& t : tally) {
    all.replaced += t.replaced, all.kept += t.kept, all.finished += t.finished;
    all.temporaries_left += t.temporaries_left;
  }
  std::cout << kills << " kills: " << all.replaced << " wrote the new file, " << all.kept << " left the old one ("
            << all.finished << " runs finished first); " << all.temporaries_left
            << " left a temporary, removed by a later run. Run " << window.ended << " s, temporary from "
            << window.created << " s to its rename at " << window.renamed << " s\n";
  // A test whose kills never landed mid-write would prove nothing about atomicity.
  EXPECT_GT(all.temporaries_left, 0) << "no kill landed during the write";
  EXPECT_GT(all.replaced, 0);
  EXPECT_GT(all.kept, 0);
}

}  // namespace
}  // namespace lode
