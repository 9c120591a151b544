// Shared test helpers; see test_support.hpp.
#include "test_support.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

namespace lode::test {

void push_top_down(Mesh& m, double depth) {
  std::size_t top = 0;
  for (std::size_t v = 1; v < m.num_vertices(); ++v)
    if (m.z[v] > m.z[top]) top = v;
  m.z[top] -= depth;
}

Mesh make_fan_pole_lens(uint32_t around, uint32_t rings, double apex) {
  const double cx = 500000.37, cy = 7000000.81, cz = 250.0, a = 60, b = 40, c = 15;
  Mesh m;
  const double pi = 3.14159265358979323846;
  auto radius = [&](double theta, double phi) { return 1.0 + 0.06 * std::sin(3 * phi) * std::sin(2 * theta) * std::sin(2 * theta); };
  m.add_vertex(cx, cy, cz + c + apex);  // north pole
  for (uint32_t i = 1; i <= rings; ++i) {
    const double theta = pi * i / (rings + 1);
    for (uint32_t j = 0; j < around; ++j) {
      const double phi = 2 * pi * j / around;
      const double r = radius(theta, phi);
      m.add_vertex(cx + a * r * std::sin(theta) * std::cos(phi), cy + b * r * std::sin(theta) * std::sin(phi),
                   cz + c * r * std::cos(theta));
    }
  }
  m.add_vertex(cx, cy, cz - c - apex);  // south pole
  const uint32_t south = static_cast<uint32_t>(m.num_vertices() - 1);
  auto at = [&](uint32_t i, uint32_t j) { return 1 + (i - 1) * around + j % around; };
  for (uint32_t j = 0; j < around; ++j) m.add_face(0, at(1, j), at(1, j + 1));
  for (uint32_t i = 1; i < rings; ++i)
    for (uint32_t j = 0; j < around; ++j) {
      m.add_face(at(i, j), at(i + 1, j), at(i + 1, j + 1));
      m.add_face(at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
  for (uint32_t j = 0; j < around; ++j) m.add_face(south, at(rings, j + 1), at(rings, j));
  return m;
}

Mesh make_box(double x0, double y0, double z0, double x1, double y1, double z1) {
  Mesh m;
  for (int i = 0; i < 8; ++i) m.add_vertex(i & 1 ? x1 : x0, i & 2 ? y1 : y0, i & 4 ? z1 : z0);
  // Two triangles per side, counter-clockwise seen from outside.
  const uint32_t f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                             {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& t : f) m.add_face(t[0], t[1], t[2]);
  return m;
}

TempDir::TempDir() {
  static std::atomic<int> counter{0};
  path_ = std::filesystem::temp_directory_path() /
          ("lode-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  std::filesystem::remove_all(path_);
  std::filesystem::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::permissions(path_, std::filesystem::perms::owner_all, std::filesystem::perm_options::add, ec);
  std::filesystem::remove_all(path_, ec);
}

std::filesystem::path data_path(const std::string& relative) { return std::filesystem::path(LODE_TEST_DATA_DIR) / relative; }

std::filesystem::path real_dir() { return std::filesystem::path(LODE_REAL_DATA_DIR); }

std::filesystem::path real_path(const std::string& relative) {
  const std::filesystem::path p = real_dir() / relative;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(p, ec))
    throw std::runtime_error("real sample missing: " + p.string() +
                             " (the tests read ../shared/data/real beside the source tree)");
  return p;
}

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

RunResult run_lode(const std::vector<std::string>& args) { return run_lode_signalled(args, 0, 0); }

RunResult run_lode_signalled(const std::vector<std::string>& args, int signal, int delay_ms) {
  TempDir tmp;
  const auto out_path = tmp / "stdout", err_path = tmp / "stderr";
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    std::vector<char*> argv;
    std::string exe = LODE_BINARY;
    argv.push_back(exe.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (!std::freopen(out_path.c_str(), "w", stdout) || !std::freopen(err_path.c_str(), "w", stderr)) ::_exit(127);
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  if (signal != 0) {
    ::usleep(static_cast<useconds_t>(delay_ms) * 1000);
    ::kill(pid, signal);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  RunResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = read_text(out_path);
  r.err = read_text(err_path);
  return r;
}

}  // namespace lode::test
