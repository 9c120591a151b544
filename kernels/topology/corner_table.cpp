// Corner table construction; see corner_table.hpp for the representation.
//
// Edges are matched through the vertex-to-corner rows rather than by sorting all half-edges:
// the half-edge v -> w of corner c (at v) is looked up among the corners of w, whose rows hold
// a handful of entries each, so the whole build is O(F) and every step is a parallel pass with
// per-item results (deterministic whatever the thread count).
#include "kernels/topology/corner_table.hpp"

#include <unordered_map>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_scan.h>

#include <algorithm>
#include <atomic>
#include <cassert>

#include "kernels/core/parallel.hpp"

namespace lode::kernels {
namespace {

constexpr std::size_t kGrain = 16384;

}  // namespace

VertexCorners build_vertex_corners(std::span<const uint32_t> tri, std::size_t num_vertices) {
  const std::size_t nc = tri.size();
  VertexCorners vc;
  vc.offset.assign(num_vertices + 1, 0);
  vc.corners.resize(nc);

  // Count corners per vertex. std::atomic_ref keeps the counts in the offset array itself.
  parallel_blocks(nc, kGrain, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t c = lo; c < hi; ++c) {
      assert(tri[c] < num_vertices);
      std::atomic_ref<uint32_t>(vc.offset[tri[c] + 1]).fetch_add(1, std::memory_order_relaxed);
    }
  });

  // Exclusive scan of the counts into row offsets.
  tbb::parallel_scan(
      tbb::blocked_range<std::size_t>(1, num_vertices + 1, kGrain), uint32_t{0},
      [&](const tbb::blocked_range<std::size_t>& r, uint32_t sum, bool final_pass) {
        for (std::size_t i = r.begin(); i < r.end(); ++i) {
          sum += vc.offset[i];
          if (final_pass) vc.offset[i] = sum;
        }
        return sum;
      },
      [](uint32_t a, uint32_t b) { return a + b; });

  // Fill rows through per-row cursors; the order inside a row depends on scheduling, so each
  // row is sorted afterwards (rows are short: the vertex valence).
  std::vector<uint32_t> cursor(vc.offset.begin(), vc.offset.end() - 1);
  parallel_blocks(nc, kGrain, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t c = lo; c < hi; ++c) {
      const uint32_t slot = std::atomic_ref<uint32_t>(cursor[tri[c]]).fetch_add(1, std::memory_order_relaxed);
      vc.corners[slot] = static_cast<uint32_t>(c);
    }
  });
  parallel_blocks(num_vertices, kGrain, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t v = lo; v < hi; ++v) {
      if (vc.offset[v] == vc.offset[v + 1]) continue;  // no corners (also: no pointer arithmetic on an empty buffer)
      auto* b = vc.corners.data() + vc.offset[v];
      auto* e = vc.corners.data() + vc.offset[v + 1];
      // Insertion sort: rows are tiny and usually almost sorted already. A long row (a vertex of
      // very high valence, filled by several threads in turn) is sorted properly: insertion
      // sort is quadratic on it (300,000 repeats of one triangle took 7 s at 2 threads).
      if (e - b > 64) {
        std::sort(b, e);
        continue;
      }
      for (auto* i = b + 1; i < e; ++i) {
        const uint32_t key = *i;
        auto* j = i;
        while (j > b && *(j - 1) > key) {
          *j = *(j - 1);
          --j;
        }
        *j = key;
      }
    }
  });
  return vc;
}

CornerTable build_corner_table(std::span<const uint32_t> tri, std::size_t num_vertices) {
  return build_corner_table(tri, build_vertex_corners(tri, num_vertices));
}

CornerTable build_corner_table(std::span<const uint32_t> tri, const VertexCorners& vc) {
  const std::size_t nc = tri.size();
  const std::size_t nv = vc.offset.size() - 1;
  CornerTable ct;
  ct.opp.assign(nc, kNoCorner);
  ct.edge_status.assign(nc, EdgeStatus::border);
  ct.vcorner.assign(nv, kNoCorner);

  // Vertices of very high valence (a triangle repeated 300,000 times, a fan of a whole
  // model): their corners sorted by the half-edge's far vertex, so counting the copies of one
  // half-edge there is a binary search; scanning every corner of such a vertex for every one
  // of its corners would be quadratic in the valence.
  constexpr uint32_t kBigValence = 64;
  std::unordered_map<uint32_t, std::vector<std::pair<uint32_t, uint32_t>>> big;  // v -> (w, corner), sorted
  for (std::size_t v = 0; v < nv; ++v)
    if (vc.offset[v + 1] - vc.offset[v] > kBigValence) {
      auto& list = big[static_cast<uint32_t>(v)];
      for (uint32_t k = vc.offset[v]; k < vc.offset[v + 1]; ++k)
        list.emplace_back(tri[next_corner(vc.corners[k])], vc.corners[k]);
      std::sort(list.begin(), list.end());
    }
  // The half-edges a -> b among the corners of a: how many, and one of them other than `not_c`.
  auto half_edges = [&](uint32_t a, uint32_t b, uint32_t not_c, uint32_t& count, uint32_t& one) {
    count = 0, one = kNoCorner;
    if (vc.offset[a + 1] - vc.offset[a] > kBigValence) {
      const auto& list = big.at(a);
      const auto lo = std::lower_bound(list.begin(), list.end(), std::make_pair(b, uint32_t{0}));
      const auto hi = std::upper_bound(lo, list.end(), std::make_pair(b, kNoCorner));
      count = static_cast<uint32_t>(hi - lo);
      for (auto it = lo; it != hi && it - lo < 2; ++it)
        if (it->second != not_c) one = it->second;  // (which one matters only when there are one or two)
      return;
    }
    for (uint32_t k = vc.offset[a]; k < vc.offset[a + 1]; ++k) {
      const uint32_t c2 = vc.corners[k];
      if (tri[next_corner(c2)] == b) {
        ++count;
        if (c2 != not_c) one = c2;
      }
    }
  };

  // Pair edges. Corner c at v owns the half-edge v -> w (w = tri[next(c)]), which is the edge
  // opposite prev(c). Each corner writes only opp/edge_status of its own prev(c).
  parallel_blocks(nc, kGrain, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t ci = lo; ci < hi; ++ci) {
      const auto c = static_cast<uint32_t>(ci);
      const uint32_t v = tri[c];
      const uint32_t w = tri[next_corner(c)];
      const uint32_t e = prev_corner(c);
      if (v == w) {
        ct.edge_status[e] = EdgeStatus::degenerate;
        continue;
      }
      // Same-direction copies of v -> w (c itself included) among the corners of v, and the
      // opposite-direction half-edges w -> v among the corners of w.
      uint32_t same = 0, same_other = kNoCorner, opposite = 0, twin = kNoCorner;
      half_edges(v, w, c, same, same_other);
      half_edges(w, v, kNoCorner, opposite, twin);
      if (same == 1 && opposite == 1) {
        ct.opp[e] = prev_corner(twin);
        ct.edge_status[e] = EdgeStatus::manifold;
      } else if (same == 1 && opposite == 0) {
        ct.edge_status[e] = EdgeStatus::border;
      } else if (same == 2 && opposite == 0) {
        (void)same_other;
        ct.edge_status[e] = EdgeStatus::flipped;
      } else {
        ct.edge_status[e] = EdgeStatus::non_manifold;
      }
    }
  });

  // One corner per vertex: the start of its fan when the fan is open, else its lowest corner.
  parallel_blocks(nv, kGrain, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t v = lo; v < hi; ++v) {
      const uint32_t row = vc.offset[v], row_end = vc.offset[v + 1];
      if (row == row_end) continue;
      const uint32_t first = vc.corners[row];
      uint32_t c = first;
      // Bounded by the row length: swing_prev is injective, so the walk either returns to
      // `first` or stops at an open end, but a bound keeps defective input from ever looping.
      for (uint32_t steps = row_end - row; steps > 0; --steps) {
        const uint32_t p = swing_prev(ct, c);
        if (p == kNoCorner || p == first) break;
        c = p;
      }
      ct.vcorner[v] = swing_prev(ct, c) == kNoCorner ? c : first;
    }
  });
  return ct;
}

}  // namespace lode::kernels
