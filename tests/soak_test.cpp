// The test-sized soak (issue 27, part 4): one resident model takes 200 successive edits, each a
// section cut at a random position (lode::section) pushed -3..+3 m, with a fixed seed. Every
// result is valid (the update's own certificate each time, the whole mesh checked every 100
// edits), and every vertex farther from the edited line than the ROI can reach keeps its
// position bit for bit; the time and resident memory of the edits are printed. LODE_SOAK_EDITS=N
// runs N edits instead, LODE_SOAK_TRACE=1 prints each edit's time, faces and RSS (the curve).
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <random>
#include <string>
#include <unordered_set>

#include <unistd.h>
#include <vector>

#include "lode/check.hpp"
#include "lode/error.hpp"
#include "lode/generate.hpp"
#include "lode/section.hpp"
#include "lode/update.hpp"

namespace lode {
namespace {

// The resident set size of this process, in MB (Linux /proc/self/statm).
double rss_mb() {
  std::ifstream statm("/proc/self/statm");
  std::size_t pages = 0, resident = 0;
  statm >> pages >> resident;
  return static_cast<double>(resident) * static_cast<double>(::sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

struct PositionHash {
  std::size_t operator()(const std::array<uint64_t, 3>& p) const noexcept {
    return std::hash<uint64_t>{}(p[0] * 0x9E3779B97F4A7C15ull ^ p[1] * 0xC2B2AE3D27D4EB4Full ^ p[2]);
  }
};

std::array<uint64_t, 3> bits_of(const Mesh& m, std::size_t v) {
  return {std::bit_cast<uint64_t>(m.x[v]), std::bit_cast<uint64_t>(m.y[v]), std::bit_cast<uint64_t>(m.z[v])};
}

// Distance from (x, y, z) to the nearest segment of `lines`.
double distance_to(const Polylines& lines, double x, double y, double z) {
  double best = INFINITY;
  for (std::size_t l = 0; l < lines.num_polylines(); ++l) {
    const uint32_t b = lines.start[l], e = lines.start[l + 1];
    const uint32_t n = e - b;
    for (uint32_t i = 0; i + 1 < n + (lines.closed[l] ? 1u : 0u); ++i) {
      const uint32_t p = b + i, q = b + (i + 1) % n;
      const double ux = lines.x[q] - lines.x[p], uy = lines.y[q] - lines.y[p], uz = lines.z[q] - lines.z[p];
      const double wx = x - lines.x[p], wy = y - lines.y[p], wz = z - lines.z[p];
      const double uu = ux * ux + uy * uy + uz * uz;
      const double t = uu > 0 ? std::clamp((wx * ux + wy * uy + wz * uz) / uu, 0.0, 1.0) : 0.0;
      const double dx = wx - t * ux, dy = wy - t * uy, dz = wz - t * uz;
      best = std::min(best, std::sqrt(dx * dx + dy * dy + dz * dz));
    }
  }
  return best;
}

std::size_t after_faces(const Model& m) { return m.mesh().num_faces(); }

TEST(Soak, TwoHundredSectionEditsOfOneResidentModel) {
  GenerateParams body;
  body.triangles = 12000;
  Model model(generate_orebody(body));
  const std::size_t start_faces = model.mesh().num_faces();
  std::mt19937_64 rng(27);
  std::uniform_real_distribution<double> at(0.15, 0.85), push(-3.0, 3.0);
  std::uniform_int_distribution<int> axis(0, 1);
  UpdateParams params;
  params.rings = 4;
#if defined(__SANITIZE_ADDRESS__)
  constexpr int kDefaultEdits = 60;  // ~4x slower under ASan: 200 edits would take ~40 s
#else
  constexpr int kDefaultEdits = 200;  // ~10 s here
#endif
  const int kEdits = std::getenv("LODE_SOAK_EDITS") ? std::atoi(std::getenv("LODE_SOAK_EDITS")) : kDefaultEdits;
  const int check_every = std::min(100, std::max(1, kEdits / 2));
  const double step = [&] {
    const Mesh& m = model.mesh();
    double sum = 0;
    for (std::size_t f = 0; f < m.num_faces(); ++f)
      for (int c = 0; c < 3; ++c) {
        const uint32_t a = m.tri[3 * f + c], b = m.tri[3 * f + (c + 1) % 3];
        sum += std::hypot(m.x[a] - m.x[b], m.y[a] - m.y[b], m.z[a] - m.z[b]);
      }
    return sum / (3.0 * static_cast<double>(m.num_faces()));
  }();
  std::vector<double> seconds, rss;
  int refused = 0;
  for (int k = 0; k < kEdits; ++k) {
    const Mesh& before = model.mesh();
    SectionParams sp;
    sp.axis = axis(rng);
    sp.at = at(rng);
    sp.offset = push(rng);
    sp.step = step;  // the line's points about an edge apart, as a geologist's digitised line
    const SectionResult cut = section(before, sp);
    // How far an edit can reach: r_def rings of edges, each at most the longest edge near the
    // line (the remesh splits longer ones), beyond the offset. Generous: the mean edge is ~8 m.
    double longest = 0;
    for (std::size_t f = 0; f < before.num_faces(); ++f)
      for (int c = 0; c < 3; ++c) {
        const uint32_t a = before.tri[3 * f + c], b = before.tri[3 * f + (c + 1) % 3];
        longest = std::max(longest, std::hypot(before.x[a] - before.x[b], before.y[a] - before.y[b], before.z[a] - before.z[b]));
      }
    const double reach = (params.rings + 2) * longest + std::fabs(sp.offset) + 1.0;
    std::vector<std::array<uint64_t, 3>> far;
    for (std::size_t v = 0; v < before.num_vertices(); ++v)
      if (distance_to(cut.lines, before.x[v], before.y[v], before.z[v]) > reach) far.push_back(bits_of(before, v));
    const auto t0 = std::chrono::steady_clock::now();
    UpdateReport r;
    try {
      r = model.update(cut.lines, params);
    } catch (const ConstraintError&) {
      // A push the model cannot take is refused and leaves it as it was (adb313b); counted.
      ++refused;
      continue;
    }
    seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    rss.push_back(rss_mb());
    if (std::getenv("LODE_SOAK_TRACE"))
      std::cout << k << " " << seconds.back() << " s " << after_faces(model) << " faces " << rss.back() << " MB " << cut.lines.num_points() << " points\n";
    ASSERT_TRUE(r.output_valid) << "edit " << k;
    const Mesh& after = model.mesh();
    std::unordered_set<std::array<uint64_t, 3>, PositionHash> now;
    for (std::size_t v = 0; v < after.num_vertices(); ++v) now.insert(bits_of(after, v));
    std::size_t moved = 0;
    for (const auto& p : far) moved += now.count(p) ? 0 : 1;
    ASSERT_EQ(moved, 0u) << "edit " << k << ": vertices beyond " << reach << " m of the line changed";
    if ((k + 1) % check_every == 0) {
      const CheckReport c = check(after);
      ASSERT_TRUE(c.valid && c.closed && c.manifold)
          << "edit " << k << ": the whole mesh is not valid";
    }
  }
  // Every one of these edits is feasible; and since an update may collapse away what earlier
  // ones made, the model keeps about its density (each edit used to leave its chain's vertices:
  // 12.6k -> 114k faces over 200 edits; now ~1.5x).
  ASSERT_LE(refused, kEdits / 50) << refused << " of " << kEdits << " edits refused";
  EXPECT_LE(model.mesh().num_faces(), 2 * start_faces) << "the model grew from " << start_faces << " faces";
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  const std::size_t n = seconds.size(), q = std::max<std::size_t>(n / 4, 1);
  std::cout << n << " edits applied, " << refused << " refused; median " << 1e3 * median(seconds) << " ms (first quarter "
            << 1e3 * median({seconds.begin(), seconds.begin() + q}) << ", last " << 1e3 * median({seconds.end() - q, seconds.end()})
            << "); RSS " << rss[q] << " MB after edit " << q << ", " << rss.back() << " MB at the end; "
            << model.mesh().num_faces() << " faces at the end\n";
}

}  // namespace
}  // namespace lode
