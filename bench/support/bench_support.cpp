// Shared benchmark inputs; see bench_support.hpp.
#include "support/bench_support.hpp"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>
#include <tbb/info.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "engine/src/mesh_view.hpp"
#include "kernels/spatial/scene.hpp"
#include "kernels/topology/corner_table.hpp"
#include "kernels/topology/neighbourhood.hpp"
#include "lode/generate.hpp"

namespace lode::bench {

namespace {

// LODE_BENCH_THREADS, applied before main() so every benchmark of the process runs under it.
struct ThreadLimit {
  std::unique_ptr<tbb::global_control> control;
  int threads = 0;
  ThreadLimit() {
    threads = tbb::info::default_concurrency();
    if (const char* env = std::getenv("LODE_BENCH_THREADS")) {
      const int n = std::atoi(env);
      if (n > 0) {
        threads = n;
        control = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                        static_cast<std::size_t>(n));
      }
    }
    benchmark::AddCustomContext("lode_threads", std::to_string(threads));
    benchmark::AddCustomContext("lode_full_run", full_run() ? "1" : "0");
  }
};
const ThreadLimit& thread_limit() {
  static const ThreadLimit t;
  return t;
}
// Made at static initialisation (this file is always linked: every benchmark uses orebody()).
[[maybe_unused]] const ThreadLimit& g_thread_limit = thread_limit();

}  // namespace

const Mesh& orebody(std::size_t triangles) {
  static std::mutex mu;
  static std::map<std::size_t, std::unique_ptr<Mesh>> cache;
  std::lock_guard<std::mutex> lock(mu);
  auto& slot = cache[triangles];
  if (!slot) {
    GenerateParams p;
    p.triangles = triangles;
    slot = std::make_unique<Mesh>(generate_orebody(p));
  }
  return *slot;
}

bool full_run() {
  const char* env = std::getenv("LODE_BENCH_FULL");
  return env != nullptr && std::string(env) == "1";
}

std::vector<std::size_t> orebody_sizes() {
  std::vector<std::size_t> s{100000, 1000000};
  if (full_run()) s.push_back(4000000);
  if (const char* env = std::getenv("LODE_BENCH_MAX_TRIANGLES")) {
    const auto cap = static_cast<std::size_t>(std::strtoull(env, nullptr, 10));
    if (cap > 0) std::erase_if(s, [cap](std::size_t n) { return n > cap; });
    if (s.empty()) s.push_back(100000);
  }
  return s;
}

void sizes(benchmark::internal::Benchmark* b) {
  for (std::size_t n : orebody_sizes()) b->Arg(static_cast<int64_t>(n));
}

int threads() { return thread_limit().threads; }

Points points_near(const Mesh& m, std::size_t count, double max_offset, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, m.num_vertices() - 1);
  std::uniform_real_distribution<double> off(-max_offset / 1.7320508, max_offset / 1.7320508);
  Points p;
  p.x.resize(count), p.y.resize(count), p.z.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    const std::size_t v = pick(rng);
    p.x[i] = m.x[v] + off(rng);
    p.y[i] = m.y[v] + off(rng);
    p.z[i] = m.z[v] + off(rng);
  }
  return p;
}

Polylines plane_section(const Mesh& m, double nx, double ny, double nz, double d) {
  const std::size_t nv = m.num_vertices(), nf = m.num_faces();
  std::vector<double> s(nv);
  for (std::size_t v = 0; v < nv; ++v) {
    s[v] = nx * m.x[v] + ny * m.y[v] + nz * m.z[v] - d;
    if (s[v] == 0) throw std::runtime_error("plane_section: the plane passes through vertex " + std::to_string(v));
  }
  // Crossed edges (key: lower id, higher id) -> crossing id; per crossing its two faces.
  std::unordered_map<uint64_t, uint32_t> crossing;
  std::vector<std::array<uint32_t, 2>> faces_of;
  std::vector<std::array<double, 3>> point;
  std::vector<std::array<uint32_t, 2>> face_crossings;  // per crossed face, its two crossings
  std::vector<uint32_t> crossed_face;
  for (std::size_t f = 0; f < nf; ++f) {
    uint32_t found[2], k = 0;
    for (int e = 0; e < 3; ++e) {
      uint32_t a = m.tri[3 * f + e], b = m.tri[3 * f + (e + 1) % 3];
      if ((s[a] < 0) == (s[b] < 0)) continue;
      if (a > b) std::swap(a, b);
      const uint64_t key = (uint64_t{a} << 32) | b;
      auto [it, fresh] = crossing.try_emplace(key, static_cast<uint32_t>(point.size()));
      if (fresh) {
        const double t = s[a] / (s[a] - s[b]);
        point.push_back({m.x[a] + t * (m.x[b] - m.x[a]), m.y[a] + t * (m.y[b] - m.y[a]), m.z[a] + t * (m.z[b] - m.z[a])});
        faces_of.push_back({0xFFFFFFFFu, 0xFFFFFFFFu});
      }
      auto& fo = faces_of[it->second];
      if (fo[0] == 0xFFFFFFFFu) fo[0] = static_cast<uint32_t>(crossed_face.size());
      else fo[1] = static_cast<uint32_t>(crossed_face.size());
      if (k < 2) found[k] = it->second;
      ++k;
    }
    if (k == 0) continue;
    if (k != 2) throw std::runtime_error("plane_section: face " + std::to_string(f) + " crossed " + std::to_string(k) + " times");
    crossed_face.push_back(static_cast<uint32_t>(f));
    face_crossings.push_back({found[0], found[1]});
  }
  Polylines out;
  std::vector<uint8_t> used(point.size(), 0);
  for (uint32_t first = 0; first < point.size(); ++first) {
    if (used[first]) continue;
    out.begin_polyline(true);
    uint32_t c = first, via = faces_of[first][0];
    while (!used[c]) {
      used[c] = 1;
      out.add_point(point[c][0], point[c][1], point[c][2]);
      if (via == 0xFFFFFFFFu) throw std::runtime_error("plane_section: the mesh is open where the plane crosses it");
      const auto& fc = face_crossings[via];
      const uint32_t next = fc[0] == c ? fc[1] : fc[0];
      via = faces_of[next][0] == via ? faces_of[next][1] : faces_of[next][0];
      c = next;
    }
  }
  return out;
}

double mean_edge_length(const Mesh& m) {
  double s = 0;
  for (std::size_t f = 0; f < m.num_faces(); ++f) {
    const uint32_t a = m.tri[3 * f], b = m.tri[3 * f + 1];
    s += std::hypot(m.x[a] - m.x[b], m.y[a] - m.y[b], m.z[a] - m.z[b]);
  }
  return m.num_faces() > 0 ? s / static_cast<double>(m.num_faces()) : 0.0;
}

DeformCase deform_case(const Mesh& m, uint32_t rings, double half_length, double lift) {
  const GenerateParams g;
  const kernels::CornerTable ct = kernels::build_corner_table(m.tri, m.num_vertices());
  // The band is 2 m wide or 1.5 mean edges where the mesh is coarser: on the 100k model the grid
  // lines nearest the centre plane lie about 4 m off it, and a 2 m band would catch no vertex.
  const double half_width = std::max(1.0, 0.75 * mean_edge_length(m));
  DeformCase c;
  for (uint32_t v = 0; v < m.num_vertices(); ++v)
    if (std::fabs(m.y[v] - g.centre_y) < half_width && std::fabs(m.x[v] - g.centre_x) < half_length) c.seeds.push_back(v);
  c.roi = kernels::k_ring(ct, m.tri, c.seeds, rings).vertices;
  c.ux.assign(c.seeds.size(), 0.0);
  c.uy.assign(c.seeds.size(), 0.0);
  c.uz.assign(c.seeds.size(), lift);
  return c;
}

Polylines fixed_roi_line(const Mesh& m, std::size_t points, double offset) {
  const double edge = mean_edge_length(m);
  const kernels::Scene scene(view(m));
  const GenerateParams g;
  std::vector<double> x(points), y(points, g.centre_y + 20.0), z(points, g.centre_z);
  for (std::size_t i = 0; i < points; ++i)
    x[i] = g.centre_x - 0.5 * edge * static_cast<double>(points) + edge * static_cast<double>(i);
  std::vector<kernels::SurfacePoint> hit(points);
  scene.ray_hits(view(m), x, y, z, {0, 0, 1}, kernels::RaySense::forward, hit);
  Polylines p;
  p.begin_polyline();
  for (std::size_t i = 0; i < points; ++i) p.add_point(x[i], y[i], hit[i].point[2] + offset);
  return p;
}

std::size_t rss_bytes() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmRSS:", 0) == 0) return static_cast<std::size_t>(std::stoul(line.substr(6))) * 1024;
  return 0;
}

void reset_peak_rss() {
#if defined(__GLIBC__)
  malloc_trim(0);
#endif
  std::ofstream out("/proc/self/clear_refs");
  out << "5";
}

std::size_t peak_rss_bytes() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmHWM:", 0) == 0) return static_cast<std::size_t>(std::stoul(line.substr(6))) * 1024;
  return 0;
}

Polylines acceptance_lines(std::size_t triangles, double offset) {
  GenerateParams g;
  g.triangles = triangles;
  GenerateLinesParams l;
  l.sections = 2;
  l.open_lines = 6;
  l.crossing_pairs = 1;
  l.offset = offset;
  return generate_control_lines(g, l);
}

UpdateReport time_resident_updates(benchmark::State& state, const Mesh& m, const Polylines& line) {
  UpdateReport rep;
  std::optional<Model> model;
  for (auto _ : state) {
    state.PauseTiming();
    model.reset();
    model.emplace(m);
    state.ResumeTiming();
    rep = model->update(line);
  }
  state.counters["roi_vertices"] = static_cast<double>(rep.roi_vertices);
  state.counters["valid"] = rep.output_valid ? 1 : 0;
  return rep;
}

}  // namespace lode::bench
