// Mesh readers and writers (lode/io.hpp) on a 1M-triangle mesh at mine coordinates: read_mesh of
// binary PLY, OBJ and binary STL (the STL read includes exact welding), and the matching writes.
// The files are generated once into a temporary directory; each benchmark runs a few iterations.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <iterator>
#include <string>

#include <unistd.h>

#include "lode/io.hpp"
#include "support/bench_support.hpp"

namespace fs = std::filesystem;

namespace {

// A (n-1)^2 * 2 triangle height field at X ~ 500000, Y ~ 7000000 with a smooth relief, so that
// coordinates use all their digits like real survey data.
lode::Mesh make_grid(int n) {
  lode::Mesh m;
  m.x.reserve(static_cast<std::size_t>(n) * n);
  m.y.reserve(static_cast<std::size_t>(n) * n);
  m.z.reserve(static_cast<std::size_t>(n) * n);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const double x = 500000.0 + 1.37 * i;
      const double y = 7000000.0 + 1.41 * j;
      m.add_vertex(x, y, 350.0 + 25.0 * std::sin(i * 0.013) * std::cos(j * 0.017) + 0.001 * ((i * 7 + j * 13) % 97));
    }
  }
  m.tri.reserve(6 * static_cast<std::size_t>(n - 1) * (n - 1));
  for (int j = 0; j + 1 < n; ++j) {
    for (int i = 0; i + 1 < n; ++i) {
      const auto v = static_cast<uint32_t>(j * n + i);
      const auto row = static_cast<uint32_t>(n);
      m.add_face(v, v + 1, v + row + 1);
      m.add_face(v, v + row + 1, v + row);
    }
  }
  return m;
}

// The mesh and its files, made on first use and removed at exit.
struct Corpus {
  lode::Mesh mesh = make_grid(709);  // 1,002,528 triangles
  fs::path dir = fs::temp_directory_path() / ("lode_bench_io_" + std::to_string(::getpid()));

  Corpus() {
    fs::create_directories(dir);
    lode::io::write_mesh(mesh, dir / "grid.ply");
    lode::io::write_mesh(mesh, dir / "grid.obj");
    lode::io::write_mesh(mesh, dir / "grid.stl");
  }
  ~Corpus() {
    std::error_code ignored;
    fs::remove_all(dir, ignored);
  }
};

Corpus& corpus() {
  static Corpus c;
  return c;
}

void read(benchmark::State& state, const char* file) {
  const fs::path path = corpus().dir / file;
  std::size_t faces = 0;
  for (auto _ : state) {
    lode::Mesh m = lode::io::read_mesh(path);
    faces = m.num_faces();
    benchmark::DoNotOptimize(m.tri.data());
  }
  state.counters["triangles"] = static_cast<double>(faces);
  state.counters["triangles/s"] =
      benchmark::Counter(static_cast<double>(faces), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["MB"] = static_cast<double>(fs::file_size(path)) / 1e6;
}

void write(benchmark::State& state, const char* file) {
  const lode::Mesh& mesh = corpus().mesh;
  const fs::path path = corpus().dir / ("out_" + std::string(file));
  for (auto _ : state) lode::io::write_mesh(mesh, path);
  state.counters["triangles/s"] =
      benchmark::Counter(static_cast<double>(mesh.num_faces()), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_ReadPlyBinary(benchmark::State& state) { read(state, "grid.ply"); }
void BM_ReadObj(benchmark::State& state) { read(state, "grid.obj"); }
void BM_ReadStlBinary(benchmark::State& state) { read(state, "grid.stl"); }
void BM_WritePlyBinary(benchmark::State& state) { write(state, "grid.ply"); }
void BM_WriteObj(benchmark::State& state) { write(state, "grid.obj"); }
void BM_WriteStlBinary(benchmark::State& state) { write(state, "grid.stl"); }

}  // namespace

BENCHMARK(BM_ReadPlyBinary)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK(BM_ReadObj)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_ReadStlBinary)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK(BM_WritePlyBinary)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_WriteObj)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_WriteStlBinary)->Unit(benchmark::kMillisecond)->Iterations(3);

// Every mesh format on the suite's generated orebodies (100k, 1M; 4M in the full run): write,
// then read back. Args: triangles, format (index into kFormats).
namespace {

constexpr const char* kFormats[] = {"ply", "obj", "stl", "off", "ts", "dxf", "dtm"};

void orebody_formats(benchmark::internal::Benchmark* b) {
  for (std::size_t n : lode::bench::orebody_sizes())
    for (int f = 0; f < static_cast<int>(std::size(kFormats)); ++f) b->Args({static_cast<int64_t>(n), f});
}

fs::path orebody_file(std::size_t triangles, int format) {
  return corpus().dir / ("orebody_" + std::to_string(triangles) + "." + kFormats[format]);
}

void BM_WriteOrebody(benchmark::State& state) {
  const lode::Mesh& m = lode::bench::orebody(static_cast<std::size_t>(state.range(0)));
  const fs::path path = orebody_file(static_cast<std::size_t>(state.range(0)), static_cast<int>(state.range(1)));
  for (auto _ : state) lode::io::write_mesh(m, path);
  state.SetLabel(kFormats[state.range(1)]);
  state.counters["MB"] = static_cast<double>(fs::file_size(path)) / 1e6;
  state.counters["triangles/s"] =
      benchmark::Counter(static_cast<double>(m.num_faces()), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_ReadOrebody(benchmark::State& state) {
  const lode::Mesh& m = lode::bench::orebody(static_cast<std::size_t>(state.range(0)));
  const fs::path path = orebody_file(static_cast<std::size_t>(state.range(0)), static_cast<int>(state.range(1)));
  if (!fs::exists(path)) lode::io::write_mesh(m, path);
  double peak = 0;
  for (auto _ : state) {
    lode::bench::PeakMemory mem;
    lode::Mesh r = lode::io::read_mesh(path);
    benchmark::DoNotOptimize(r.tri.data());
    peak = std::max(peak, mem.bytes());
  }
  state.SetLabel(kFormats[state.range(1)]);
  state.counters["peak_bytes_per_triangle"] = peak / static_cast<double>(m.num_faces());
  state.counters["triangles/s"] =
      benchmark::Counter(static_cast<double>(m.num_faces()), benchmark::Counter::kIsIterationInvariantRate);
}

}  // namespace

BENCHMARK(BM_WriteOrebody)->Apply(orebody_formats)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);
BENCHMARK(BM_ReadOrebody)->Apply(orebody_formats)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);
