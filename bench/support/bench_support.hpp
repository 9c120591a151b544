// Inputs shared by the benchmarks: generated orebodies of a given size (made once per process),
// query points near their surface, plane sections, the deformation case, and the suite's common
// knobs (model sizes, thread count, peak memory).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "lode/mesh.hpp"
#include "lode/update.hpp"

namespace benchmark {
class State;
}

namespace benchmark::internal {
class Benchmark;
}

namespace lode::bench {

/// The generated orebody with about `triangles` faces (seed 1), cached for the process.
const Mesh& orebody(std::size_t triangles);

/// Model sizes of the suite: 100k and 1M triangles, and 4M in the full run (LODE_BENCH_FULL=1,
/// what `scripts/bench.sh --full` sets); LODE_BENCH_MAX_TRIANGLES=N drops the sizes above N
/// (`scripts/bench.sh --quick`: 100k only). Benchmarks written for one size keep it.
std::vector<std::size_t> orebody_sizes();
bool full_run();
/// Adds every size of orebody_sizes() as an Arg: BENCHMARK(BM_X)->Apply(bench::sizes).
void sizes(benchmark::internal::Benchmark* b);

/// Threads the benchmarks run with: LODE_BENCH_THREADS when set (a tbb::global_control made at
/// start-up holds it for the whole process), otherwise every core. Also written into the
/// benchmark context ("lode_threads") of the JSON output.
int threads();

struct Points {
  std::vector<double> x, y, z;
};

/// `count` points within `max_offset` metres of the mesh surface (vertices pushed along a
/// deterministic pseudo-random offset).
Points points_near(const Mesh& m, std::size_t count, double max_offset, unsigned seed = 1);

/// The closed polyline where the plane n.p = d crosses the mesh, with its points exactly on the
/// mesh's edges (one per crossed edge, in walking order): a boundary that lies on the surface,
/// so snapping it only embeds it. The plane must cross the mesh in one loop and miss every vertex
/// (pick an offset with decimals). Throws std::runtime_error otherwise.
Polylines plane_section(const Mesh& m, double nx, double ny, double nz, double d);

/// Mean length of the first edge of each face (a cheap, unbiased estimate of the mean edge).
double mean_edge_length(const Mesh& m);

/// The deformation case of the suite (and of the CGAL comparison): seeds are the vertices in a
/// band across the lens (|y - centre_y| < max(1 m, 0.75 mean edge), |x - centre_x| < half_length), moved by
/// (0, 0, lift); the ROI is the `rings`-ring around them (seeds included, seeds first).
struct DeformCase {
  std::vector<uint32_t> seeds, roi;
  std::vector<double> ux, uy, uz;  ///< per seed
};
DeformCase deform_case(const Mesh& m, uint32_t rings, double half_length = 300, double lift = 4.0);

/// One open control line of `points` points spaced one mean edge apart along x, `offset`
/// metres above the top of the lens near its centre: the same ROI in vertices (about a thousand
/// for 60 points) whatever the model size. More points, a proportionally larger ROI.
Polylines fixed_roi_line(const Mesh& m, std::size_t points, double offset);

/// The update issue's acceptance lines on the generated orebody of `triangles` faces: 2 section
/// loops, 6 open lines and one crossing pair, `offset` model units outside the surface (0: on it).
Polylines acceptance_lines(std::size_t triangles, double offset);

/// Times resident updates alone: each iteration builds a fresh lode::Model of `m` outside the
/// timing (so every update starts from the same model) and times `update(line)`. Sets the
/// roi_vertices and valid counters; returns the last report for stage counters.
UpdateReport time_resident_updates(benchmark::State& state, const Mesh& m, const Polylines& line);

/// Peak resident set size of this process in bytes (VmHWM).
std::size_t peak_rss_bytes();
/// Current resident set size in bytes (VmRSS).
std::size_t rss_bytes();
/// Returns the heap's free pages to the system (glibc malloc_trim) and then resets the peak to
/// the current size (Linux /proc/self/clear_refs "5"), so a benchmark measures its own peak.
/// Without the trim, pages an earlier benchmark freed stay resident and the next one's peak
/// reads low: BM_UpdateCommand read 74 MB after BM_ModelUpdate and 105 MB run alone.
void reset_peak_rss();

/// Peak memory of a region above what the process held when it began: construct, run the
/// work, then read bytes().
class PeakMemory {
 public:
  PeakMemory() : base_((reset_peak_rss(), rss_bytes())) {}
  [[nodiscard]] double bytes() const {
    const std::size_t p = peak_rss_bytes();
    return p > base_ ? static_cast<double>(p - base_) : 0.0;
  }

 private:
  std::size_t base_;
};

}  // namespace lode::bench
