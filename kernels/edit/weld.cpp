// Grid-hashed vertex welding; see weld.hpp.
#include "kernels/edit/weld.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <tuple>

#include "kernels/geometry/measures.hpp"

namespace lode::kernels {
namespace {

uint32_t find(std::vector<uint32_t>& p, uint32_t a) {
  while (p[a] != a) a = p[a] = p[p[a]];
  return a;
}
void unite(std::vector<uint32_t>& p, uint32_t a, uint32_t b) {
  a = find(p, a), b = find(p, b);
  if (a != b) p[std::max(a, b)] = std::min(a, b);
}

}  // namespace

Weld weld_vertices(std::span<const double> x, std::span<const double> y, std::span<const double> z, double tolerance,
                   const Checkpoint* checkpoint) {
  const std::size_t n = x.size();
  Weld w;
  std::vector<uint32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0u);
  if (n == 0) return w;
  const Box3 box = bounding_box(x, y, z);
  // Cells of side `tolerance` (or exact keys when tolerance <= 0), sorted, so neighbours are
  // found by binary search: deterministic and O(n log n).
  const double cell = tolerance > 0 ? tolerance : 0;
  struct Key {
    int64_t i, j, k;
    uint32_t v;
  };
  std::vector<Key> keys(n);
  for (uint32_t v = 0; v < n; ++v) {
    if (cell > 0) {
      keys[v] = {static_cast<int64_t>(std::floor((x[v] - box.lo[0]) / cell)),
                 static_cast<int64_t>(std::floor((y[v] - box.lo[1]) / cell)),
                 static_cast<int64_t>(std::floor((z[v] - box.lo[2]) / cell)), v};
    } else {
      // Exact: order by the coordinates themselves.
      keys[v] = {0, 0, 0, v};
    }
  }
  if (cell > 0) {
    std::sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) {
      return std::tie(a.i, a.j, a.k, a.v) < std::tie(b.i, b.j, b.k, b.v);
    });
    const double tol2 = tolerance * tolerance;
    auto range = [&](int64_t i, int64_t j, int64_t k) {
      const Key lo{i, j, k, 0}, hi{i, j, k, 0xFFFFFFFFu};
      auto cmp = [](const Key& a, const Key& b) { return std::tie(a.i, a.j, a.k, a.v) < std::tie(b.i, b.j, b.k, b.v); };
      return std::make_pair(std::lower_bound(keys.begin(), keys.end(), lo, cmp),
                            std::upper_bound(keys.begin(), keys.end(), hi, cmp));
    };
    WorkMeter meter(checkpoint, n, "vertex weld");
    for (std::size_t at = 0; at < n; ++at) {
      if (at % 4096 == 0) meter.add(std::min<std::size_t>(4096, n - at));
      const Key& a = keys[at];
      for (int64_t di = -1; di <= 1; ++di)
        for (int64_t dj = -1; dj <= 1; ++dj)
          for (int64_t dk = -1; dk <= 1; ++dk) {
            auto [b, e] = range(a.i + di, a.j + dj, a.k + dk);
            for (auto it = b; it != e; ++it) {
              if (it->v <= a.v) continue;
              const double dx = x[a.v] - x[it->v], dy = y[a.v] - y[it->v], dz = z[a.v] - z[it->v];
              if (dx * dx + dy * dy + dz * dz <= tol2) unite(parent, a.v, it->v);
            }
          }
    }
  } else {
    std::vector<uint32_t> order(n);
    std::iota(order.begin(), order.end(), 0u);
    std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
      return std::make_tuple(x[a], y[a], z[a], a) < std::make_tuple(x[b], y[b], z[b], b);
    });
    for (std::size_t i = 1; i < n; ++i) {
      const uint32_t a = order[i - 1], b = order[i];
      if (x[a] == x[b] && y[a] == y[b] && z[a] == z[b]) unite(parent, a, b);
    }
  }
  w.representative.resize(n);
  for (uint32_t v = 0; v < n; ++v) {
    w.representative[v] = find(parent, v);
    w.merged += w.representative[v] != v ? 1 : 0;
  }
  return w;
}

}  // namespace lode::kernels
