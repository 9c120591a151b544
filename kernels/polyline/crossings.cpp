// Crossings and shared crossing nodes; see crossings.hpp.
#include "kernels/polyline/crossings.hpp"

#include <tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>

#include "kernels/polyline/detail.hpp"

namespace lode::kernels {

using polyline_detail::finite;
using polyline_detail::point;
using polyline_detail::point_segment_dist2;

namespace {

// ---- segment bookkeeping ----

struct Topology {
  const PolylinesView& in;
  std::vector<uint32_t> first_seg;  // per polyline, size np + 1: its segments are [first_seg[p], first_seg[p+1])
  std::vector<uint32_t> seg_poly;   // per global segment

  explicit Topology(const PolylinesView& v) : in(v), first_seg(v.num_polylines() + 1, 0) {
    const std::size_t np = v.num_polylines();
    for (std::size_t p = 0; p < np; ++p)
      first_seg[p + 1] = first_seg[p] + static_cast<uint32_t>(nseg(static_cast<uint32_t>(p)));
    seg_poly.resize(first_seg[np]);
    for (uint32_t p = 0; p < np; ++p)
      for (uint32_t g = first_seg[p]; g < first_seg[p + 1]; ++g) seg_poly[g] = p;
  }
  [[nodiscard]] uint32_t begin(uint32_t p) const { return in.start[p]; }
  [[nodiscard]] uint32_t size(uint32_t p) const { return in.start[p + 1] - in.start[p]; }
  [[nodiscard]] bool closed(uint32_t p) const { return in.closed[p] != 0 && size(p) >= 3; }
  [[nodiscard]] std::size_t nseg(uint32_t p) const { return polyline_detail::num_segments(size(p), in.closed[p] != 0); }
  [[nodiscard]] uint32_t seg_start(uint32_t p, uint32_t k) const { return begin(p) + k; }
  [[nodiscard]] uint32_t seg_end(uint32_t p, uint32_t k) const { return begin(p) + (k + 1) % size(p); }
  [[nodiscard]] std::size_t num_segments() const { return seg_poly.size(); }
  // Neighbouring segment k + delta (delta = +-1), wrapping on closed loops; kNoNode where none.
  [[nodiscard]] uint32_t neighbour(uint32_t p, uint32_t k, int delta) const {
    const auto ns = static_cast<uint32_t>(nseg(p));
    if (delta > 0) return k + 1 < ns ? k + 1 : (closed(p) ? 0 : kNoNode);
    return k > 0 ? k - 1 : (closed(p) ? ns - 1 : kNoNode);
  }
  [[nodiscard]] double seg_length(uint32_t p, uint32_t k) const {
    return norm(point(in, seg_end(p, k)) - point(in, seg_start(p, k)));
  }
};

// Closest points of segments [p1, q1] and [p2, q2], all relative to one local origin.
struct Closest {
  double s, t;
  Vec3d c1, c2;
};

double clamp01(double v) { return v < 0 ? 0 : (v > 1 ? 1 : v); }

Closest closest_segments(const Vec3d& p1, const Vec3d& q1, const Vec3d& p2, const Vec3d& q2) {
  const Vec3d d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = dot(d1, d1), e = dot(d2, d2), f = dot(d2, r);
  double s = 0, t = 0;
  if (a == 0 && e == 0) {
    s = t = 0;
  } else if (a == 0) {
    t = clamp01(f / e);
  } else {
    const double c = dot(d1, r);
    if (e == 0) {
      s = clamp01(-c / a);
    } else {
      const double b = dot(d1, d2);
      // s of the closest points of the two lines as ((p2 - p1) x d2) . n / |n|^2 with n = d1 x d2:
      // Ericson's (b f - c e) / (a e - b^2) cancels catastrophically for nearly parallel lines.
      const Vec3d n = cross(d1, d2);
      const double nn = dot(n, n);
      s = nn > 0 ? clamp01(dot(cross(p2 - p1, d2), n) / nn) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = clamp01(-c / a);
      } else if (t > 1) {
        t = 1;
        s = clamp01((b - c) / a);
      }
    }
  }
  return {s, t, p1 + d1 * s, p2 + d2 * t};
}

struct Hit {
  uint32_t a, b, sa, sb;
  double ta, tb, gap;
  Vec3d mid;  // world coordinates
};

bool hit_less(const Hit& u, const Hit& v) {
  if (u.a != v.a) return u.a < v.a;
  if (u.b != v.b) return u.b < v.b;
  if (u.sa != v.sa) return u.sa < v.sa;
  return u.sb < v.sb;
}

uint32_t find_root(std::vector<uint32_t>& parent, uint32_t x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

// Links the larger root under the smaller, so each set's root is its smallest member.
void unite(std::vector<uint32_t>& parent, uint32_t u, uint32_t v) {
  u = find_root(parent, u);
  v = find_root(parent, v);
  if (u == v) return;
  if (u > v) std::swap(u, v);
  parent[v] = u;
}

// Visits the vertices of polyline p reachable along it within `limit` of arc length from the
// point at parameter t of segment k (both directions), as visit(point index, arc distance).
// Bounded by the polyline's size, so closed loops cannot make it spin.
template <class F>
void walk_near(const Topology& topo, uint32_t p, uint32_t k, double t, double limit, F&& visit) {
  const uint32_t n = topo.size(p);
  const double len = topo.seg_length(p, k);
  double arc = t * len;
  uint32_t seg = k;
  for (uint32_t steps = 0; steps < n && arc <= limit; ++steps) {
    visit(topo.seg_start(p, seg), arc);
    seg = topo.neighbour(p, seg, -1);
    if (seg == kNoNode) break;
    arc += topo.seg_length(p, seg);
  }
  arc = (1 - t) * len;
  seg = k;
  for (uint32_t steps = 0; steps < n && arc <= limit; ++steps) {
    visit(topo.seg_end(p, seg), arc);
    seg = topo.neighbour(p, seg, +1);
    if (seg == kNoNode) break;
    arc += topo.seg_length(p, seg);
  }
}

// Grid cell coordinates of 21 bits each, packed in one key.
constexpr uint32_t kCellBits = 21;
constexpr uint32_t kCellMax = (1u << kCellBits) - 1;

// A grid entry packs 32 bits of a hash of the cell above the segment index: half the bytes to
// sort of (cell, segment). Cells whose hashes collide just share a bucket and add a few
// candidate pairs, which the exact test then rejects; the search stays complete.
uint64_t entry(uint64_t cell, uint32_t seg) {
  uint64_t h = cell * 0x9e3779b97f4a7c15ull;
  h ^= h >> 29;
  h *= 0xbf58476d1ce4e5b9ull;
  h ^= h >> 32;
  return (h << 32) | seg;
}
uint32_t entry_seg(uint64_t e) { return static_cast<uint32_t>(e & 0xffffffffu); }
uint64_t entry_bucket(uint64_t e) { return e >> 32; }

// Cuts `n` items into fixed blocks of `block` and runs f(begin, end, block index), in parallel
// when there is more than one block. Fixed boundaries (not TBB's adaptive ones) let per-block
// outputs be concatenated in block order deterministically.
template <class F>
std::size_t fixed_blocks(std::size_t n, std::size_t block, F&& f) {
  const std::size_t nb = (n + block - 1) / block;
  parallel_blocks(nb, 1, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t i = lo; i < hi; ++i) f(i * block, std::min(n, (i + 1) * block), i);
  });
  return nb;
}

template <class T>
std::vector<T> concat(std::vector<std::vector<T>>& parts) {
  std::size_t total = 0;
  for (const auto& v : parts) total += v.size();
  std::vector<T> out;
  out.reserve(total);
  for (auto& v : parts) {
    out.insert(out.end(), v.begin(), v.end());
    std::vector<T>().swap(v);
  }
  return out;
}

class Grid {
 public:
  Grid(const Topology& topo, Vec3d origin, double margin)
      : topo_(topo),
        origin_(origin),
        margin_(margin),
        lo_(topo.num_segments(), Vec3d{0, 0, 0}),
        hi_(topo.num_segments(), Vec3d{0, 0, 0}),
        ok_(topo.num_segments(), 0) {
    const std::size_t ns = topo.num_segments();
    std::vector<double> lengths;
    lengths.reserve(ns);
    Vec3d bmin{INFINITY, INFINITY, INFINITY}, bmax{-INFINITY, -INFINITY, -INFINITY};
    for (uint32_t g = 0; g < ns; ++g) {
      const uint32_t p = topo.seg_poly[g], k = g - topo.first_seg[p];
      const Vec3d u = point(topo.in, topo.seg_start(p, k)) - origin, v = point(topo.in, topo.seg_end(p, k)) - origin;
      ok_[g] = finite(u) && finite(v);
      if (!ok_[g]) continue;
      lo_[g] = {std::min(u.x, v.x) - margin, std::min(u.y, v.y) - margin, std::min(u.z, v.z) - margin};
      hi_[g] = {std::max(u.x, v.x) + margin, std::max(u.y, v.y) + margin, std::max(u.z, v.z) + margin};
      bmin = {std::min(bmin.x, lo_[g].x), std::min(bmin.y, lo_[g].y), std::min(bmin.z, lo_[g].z)};
      bmax = {std::max(bmax.x, hi_[g].x), std::max(bmax.y, hi_[g].y), std::max(bmax.z, hi_[g].z)};
      lengths.push_back(norm(v - u));
    }
    gmin_ = bmin;
    double h = 0;
    if (!lengths.empty()) {
      auto mid = lengths.begin() + static_cast<std::ptrdiff_t>(lengths.size() / 2);
      std::nth_element(lengths.begin(), mid, lengths.end());
      h = 4 * *mid;
    }
    const double extent = lengths.empty() ? 0 : std::max({bmax.x - bmin.x, bmax.y - bmin.y, bmax.z - bmin.z});
    // Cells at least twice the grown half-tolerance (a piece then spans at most 3 cells a side)
    // and few enough that a cell coordinate fits its 21 bits.
    // Fuzzing found (tests/data/fuzz_regressions/preprocess/): finite coordinates past ~1e154
    // make a segment length overflow to inf; h then fell back to 1 and a segment visited ~2^60
    // cells. So an overflowed median is ignored (the extent term bounds the cells instead), and
    // an extent that itself overflows gives h = inf: one cell holding everything (complete).
    h = std::max({std::isfinite(h) ? h : 0.0, 4 * margin, extent / static_cast<double>(kCellMax - 2)});
    if (!(h > 0)) h = 1;
    h_ = h;
    // Long segments cost entries in proportion to length / h; grow the cells while that
    // dominates, which bounds the entries by a multiple of the segment count.
    // The count is an upper bound from each segment's length and box, cheaper than visiting.
    for (int i = 0; i < 64; ++i) {
      const std::size_t count = deterministic_reduce(
          ns, 8192, std::size_t{0},
          [&](std::size_t b, std::size_t e) {
            std::size_t c = 0;
            for (std::size_t g = b; g < e; ++g) {
              if (!ok_[g]) continue;
              const std::size_t pieces = num_pieces(static_cast<uint32_t>(g));
              c += pieces > 1 ? 27 * pieces : box_cells(lo_[g], hi_[g]);
            }
            return c;
          },
          [](std::size_t x, std::size_t y) { return x + y; });
      if (count <= 16 * ns + 1024) break;
      h_ *= 2;
    }
  }

  [[nodiscard]] bool ok(uint32_t g) const { return ok_[g]; }
  [[nodiscard]] bool boxes_overlap(uint32_t g1, uint32_t g2) const {
    return lo_[g1].x <= hi_[g2].x && lo_[g2].x <= hi_[g1].x && lo_[g1].y <= hi_[g2].y && lo_[g2].y <= hi_[g1].y &&
           lo_[g1].z <= hi_[g2].z && lo_[g2].z <= hi_[g1].z;
  }

  // Pieces no longer than a cell that segment g is cut into.
  [[nodiscard]] std::size_t num_pieces(uint32_t g) const {
    const Vec3d d = hi_[g] - lo_[g];
    const double pieces_d = std::ceil(std::max({d.x, d.y, d.z}) / h_);
    return pieces_d > 1 ? static_cast<std::size_t>(std::min(pieces_d, 4.0 * kCellMax)) : 1;
  }

  // Calls f(cell key) for the cells touched by the grown boxes of the segment's pieces; each
  // cell once when the segment is a single piece, possibly repeated otherwise (returns whether
  // repeats are possible).
  template <class F>
  bool visit_cells(uint32_t g, F&& f) const {
    const uint32_t p = topo_.seg_poly[g], k = g - topo_.first_seg[p];
    const Vec3d u = point(topo_.in, topo_.seg_start(p, k)) - origin_;
    const Vec3d e = point(topo_.in, topo_.seg_end(p, k)) - origin_ - u;
    const std::size_t pieces = num_pieces(g);
    Vec3d a = u;
    for (std::size_t j = 1; j <= pieces; ++j) {
      const Vec3d b = j == pieces ? u + e : u + e * (static_cast<double>(j) / static_cast<double>(pieces));
      const std::array<uint32_t, 3> c0{cell(std::min(a.x, b.x) - margin_, gmin_.x), cell(std::min(a.y, b.y) - margin_, gmin_.y),
                                       cell(std::min(a.z, b.z) - margin_, gmin_.z)};
      const std::array<uint32_t, 3> c1{cell(std::max(a.x, b.x) + margin_, gmin_.x), cell(std::max(a.y, b.y) + margin_, gmin_.y),
                                       cell(std::max(a.z, b.z) + margin_, gmin_.z)};
      for (uint32_t iz = c0[2]; iz <= c1[2]; ++iz)
        for (uint32_t iy = c0[1]; iy <= c1[1]; ++iy)
          for (uint32_t ix = c0[0]; ix <= c1[0]; ++ix)
            f(static_cast<uint64_t>(ix) | (static_cast<uint64_t>(iy) << kCellBits) |
              (static_cast<uint64_t>(iz) << (2 * kCellBits)));
      a = b;
    }
    return pieces > 1;
  }

 private:
  [[nodiscard]] std::size_t box_cells(const Vec3d& lo, const Vec3d& hi) const {
    return std::size_t{cell(hi.x, gmin_.x) - cell(lo.x, gmin_.x) + 1} * (cell(hi.y, gmin_.y) - cell(lo.y, gmin_.y) + 1) *
           (cell(hi.z, gmin_.z) - cell(lo.z, gmin_.z) + 1);
  }

  [[nodiscard]] uint32_t cell(double v, double lo) const {
    // One mapping for counting and for filling: any monotone one keeps the search complete.
    // A division, not a product with 1 / h: fuzzing found (tests/data/fuzz_regressions/preprocess/
    // preprocess-timeout-candidate-pairs) that a denormal h makes 1 / h infinite, every cell
    // index 0 or kCellMax, and a single segment visit 2^63 cells.
    const double c = std::floor((v - lo) / h_);
    if (!(c > 0)) return 0;
    return c < kCellMax ? static_cast<uint32_t>(c) : kCellMax;
  }

  const Topology& topo_;
  Vec3d origin_;
  double margin_;
  double h_ = 1;
  Vec3d gmin_{0, 0, 0};
  std::vector<Vec3d> lo_, hi_;
  std::vector<uint8_t> ok_;
};

// Candidate segment pairs (g1 < g2 packed as g1 << 32 | g2) sharing a cell, with overlapping
// grown boxes, and not consecutive segments of one polyline; sorted and unique.
std::vector<uint64_t> candidate_pairs(const Topology& topo, const Grid& grid) {
  const std::size_t ns = topo.num_segments();
  constexpr std::size_t kBlock = 2048;
  std::vector<std::vector<uint64_t>> parts((ns + kBlock - 1) / kBlock);
  fixed_blocks(ns, kBlock, [&](std::size_t lo, std::size_t hi, std::size_t blk) {
    std::vector<uint64_t> cells;
    for (std::size_t g = lo; g < hi; ++g) {
      if (!grid.ok(static_cast<uint32_t>(g))) continue;
      cells.clear();
      if (grid.visit_cells(static_cast<uint32_t>(g), [&](uint64_t c) { cells.push_back(c); })) {
        std::sort(cells.begin(), cells.end());
        cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
      }
      for (const uint64_t c : cells) parts[blk].push_back(entry(c, static_cast<uint32_t>(g)));
    }
  });
  std::vector<uint64_t> entries = concat(parts);
  tbb::parallel_sort(entries.begin(), entries.end());
  entries.erase(std::unique(entries.begin(), entries.end()), entries.end());  // two cells, one hash

  std::vector<uint32_t> run_start;
  for (std::size_t i = 0; i < entries.size(); ++i)
    if (i == 0 || entry_bucket(entries[i]) != entry_bucket(entries[i - 1])) run_start.push_back(static_cast<uint32_t>(i));
  run_start.push_back(static_cast<uint32_t>(entries.size()));
  const std::size_t nruns = run_start.size() - 1;
  {
    // The pairs the buckets would give, counted before any is made: a tangle of hundreds of
    // thousands of segments within the tolerance of each other in one small region would need
    // them all (time and memory quadratic in the segments).
    std::size_t total = 0;
    const std::size_t budget = 128 * ns + 16000000;
    for (std::size_t r = 0; r < nruns; ++r) {
      const std::size_t k = run_start[r + 1] - run_start[r];
      total += k * (k - 1) / 2;
      if (total > budget) throw TooManyCrossings(ns, total);
    }
  }
  constexpr std::size_t kRunBlock = 1024;
  std::vector<std::vector<uint64_t>> pair_parts((nruns + kRunBlock - 1) / kRunBlock);
  fixed_blocks(nruns, kRunBlock, [&](std::size_t lo, std::size_t hi, std::size_t blk) {
    auto& out = pair_parts[blk];
    for (std::size_t r = lo; r < hi; ++r) {
      for (uint32_t i = run_start[r]; i < run_start[r + 1]; ++i) {
        const uint32_t g1 = entry_seg(entries[i]), p1 = topo.seg_poly[g1];
        // Consecutive segments of p1: g1 + 1, and for a closed loop its first and last segment.
        const uint32_t wrap = topo.closed(p1) && g1 == topo.first_seg[p1] ? topo.first_seg[p1 + 1] - 1 : kNoNode;
        for (uint32_t j = i + 1; j < run_start[r + 1]; ++j) {
          const uint32_t g2 = entry_seg(entries[j]);  // g1 < g2 (entries sorted and unique)
          if ((g2 == g1 + 1 && topo.seg_poly[g2] == p1) || g2 == wrap) continue;
          if (!grid.boxes_overlap(g1, g2)) continue;
          out.push_back(static_cast<uint64_t>(g1) << 32 | g2);
        }
      }
    }
  });
  std::vector<uint64_t> pairs = concat(pair_parts);
  tbb::parallel_sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  return pairs;
}

class CrossingFinder {
 public:
  CrossingFinder(const PolylinesView& in, double tol) : topo_(in), tol_(tol), tol2_(tol * tol) {
    // Arc length along each polyline up to each segment, for the self-contact rule.
    cum_.resize(topo_.num_segments() + in.num_polylines());
    for (uint32_t p = 0; p < in.num_polylines(); ++p) {
      const uint32_t base = topo_.first_seg[p] + p;
      cum_[base] = 0;
      const auto ns = static_cast<uint32_t>(topo_.nseg(p));
      for (uint32_t k = 0; k < ns; ++k) cum_[base + k + 1] = cum_[base + k] + topo_.seg_length(p, k);
    }
  }

  std::vector<Crossing> run() {
    std::vector<Hit> hits = segment_hits();
    std::vector<Hit> reps = zone_representatives(hits);
    return make_crossings(reps);
  }

 private:
  [[nodiscard]] double cum(uint32_t p, uint32_t k) const { return cum_[topo_.first_seg[p] + p + k]; }

  // True when segments k1 and k2 of polyline p are the same, consecutive, or joined by at most
  // 2 * tolerance of polyline (either way round a closed loop): their contact is the polyline's
  // own shape, not a crossing.
  [[nodiscard]] bool self_near(uint32_t p, uint32_t k1, uint32_t k2) const {
    if (k1 == k2) return true;
    if (k1 > k2) std::swap(k1, k2);
    if (topo_.neighbour(p, k1, +1) == k2 || topo_.neighbour(p, k1, -1) == k2) return true;
    const double limit = 2 * tol_;
    if (cum(p, k2) - cum(p, k1 + 1) <= limit) return true;
    if (topo_.closed(p)) {
      const auto ns = static_cast<uint32_t>(topo_.nseg(p));
      if (cum(p, ns) - cum(p, k2 + 1) + cum(p, k1) <= limit) return true;
    }
    return false;
  }

  [[nodiscard]] bool within(double d2) const { return tol_ > 0 ? d2 <= tol2_ : d2 == 0; }

  // Squared distance from vertex v to segment k of polyline p, relative to the segment start.
  [[nodiscard]] double vertex_segment_dist2(uint32_t v, uint32_t p, uint32_t k) const {
    const Vec3d o = point(topo_.in, topo_.seg_start(p, k));
    return point_segment_dist2(point(topo_.in, v) - o, Vec3d{0, 0, 0}, point(topo_.in, topo_.seg_end(p, k)) - o);
  }

  std::vector<Hit> segment_hits() {
    const PolylinesView& in = topo_.in;
    Vec3d origin{0, 0, 0};
    double scale = 0;
    bool have_origin = false;
    for (std::size_t i = 0; i < in.num_points(); ++i) {
      const Vec3d q = point(in, i);
      if (!finite(q)) continue;
      if (!have_origin) origin = q, have_origin = true;
      scale = std::max({scale, std::abs(q.x), std::abs(q.y), std::abs(q.z)});
    }
    // Boxes grow by half the tolerance (two segments within it then have overlapping boxes) plus
    // a few ulps of the coordinates for the rounding of the differences to the origin.
    const double margin = 0.5 * tol_ + 16 * std::numeric_limits<double>::epsilon() * scale;
    const Grid grid(topo_, origin, margin);
    const std::vector<uint64_t> pairs = candidate_pairs(topo_, grid);

    constexpr std::size_t kBlock = 4096;
    std::vector<std::vector<Hit>> parts((pairs.size() + kBlock - 1) / kBlock);
    fixed_blocks(pairs.size(), kBlock, [&](std::size_t lo, std::size_t hi, std::size_t blk) {
      for (std::size_t i = lo; i < hi; ++i) {
        const auto g1 = static_cast<uint32_t>(pairs[i] >> 32), g2 = static_cast<uint32_t>(pairs[i] & 0xffffffffu);
        const uint32_t p1 = topo_.seg_poly[g1], p2 = topo_.seg_poly[g2];
        const uint32_t k1 = g1 - topo_.first_seg[p1], k2 = g2 - topo_.first_seg[p2];
        if (p1 == p2 && self_near(p1, k1, k2)) continue;
        const Vec3d o = point(in, topo_.seg_start(p1, k1));
        const Closest c = closest_segments(Vec3d{0, 0, 0}, point(in, topo_.seg_end(p1, k1)) - o,
                                           point(in, topo_.seg_start(p2, k2)) - o, point(in, topo_.seg_end(p2, k2)) - o);
        const double d2 = squared_norm(c.c1 - c.c2);
        if (!within(d2)) continue;
        parts[blk].push_back({p1, p2, k1, k2, c.s, c.t, std::sqrt(d2), o + (c.c1 + c.c2) * 0.5});
      }
    });
    std::vector<Hit> hits = concat(parts);
    std::sort(hits.begin(), hits.end(), hit_less);
    return hits;
  }

  // Groups the hits into contact zones and returns each zone's closest pair, dropping zones that
  // run into a polyline's own neighbourhood.
  std::vector<Hit> zone_representatives(const std::vector<Hit>& hits) {
    const auto nh = static_cast<uint32_t>(hits.size());
    std::vector<uint32_t> parent(nh);
    std::iota(parent.begin(), parent.end(), uint32_t{0});
    std::vector<uint8_t> local(nh, 0);
    auto find = [&](uint32_t a, uint32_t b, uint32_t sa, uint32_t sb) -> uint32_t {
      if (a == b && sa > sb) std::swap(sa, sb);
      const Hit key{a, b, sa, sb, 0, 0, 0, {0, 0, 0}};
      auto it = std::lower_bound(hits.begin(), hits.end(), key, hit_less);
      if (it == hits.end() || it->a != a || it->b != b || it->sa != sa || it->sb != sb) return kNoNode;
      return static_cast<uint32_t>(it - hits.begin());
    };
    for (uint32_t h = 0; h < nh; ++h) {
      const Hit& u = hits[h];
      for (int side = 0; side < 2; ++side) {
        // Move along polyline `mp` (segment ms) while the other one stays at segment os of op.
        const uint32_t mp = side ? u.b : u.a, ms = side ? u.sb : u.sa;
        const uint32_t op = side ? u.a : u.b, os = side ? u.sa : u.sb;
        for (const int delta : {-1, +1}) {
          const uint32_t nk = topo_.neighbour(mp, ms, delta);
          if (nk == kNoNode) continue;
          const uint32_t shared = delta > 0 ? topo_.seg_end(mp, ms) : topo_.seg_start(mp, ms);
          if (!within(vertex_segment_dist2(shared, op, os))) continue;
          if (mp == op && self_near(mp, nk, os)) {
            local[h] = 1;
            continue;
          }
          const uint32_t w = side ? find(op, mp, os, nk) : find(mp, op, nk, os);
          if (w != kNoNode) unite(parent, h, w);
        }
      }
    }
    std::vector<uint32_t> best(nh, kNoNode);
    std::vector<uint8_t> zone_local(nh, 0);
    for (uint32_t h = 0; h < nh; ++h) {
      const uint32_t r = find_root(parent, h);
      zone_local[r] |= local[h];
      if (best[r] == kNoNode || hits[h].gap < hits[best[r]].gap) best[r] = h;
    }
    std::vector<Hit> reps;
    for (uint32_t h = 0; h < nh; ++h)
      if (find_root(parent, h) == h && !zone_local[h]) reps.push_back(hits[best[h]]);
    std::sort(reps.begin(), reps.end(), hit_less);
    return reps;
  }

  std::vector<Crossing> make_crossings(const std::vector<Hit>& reps) {
    const PolylinesView& in = topo_.in;
    const auto nc = static_cast<uint32_t>(reps.size());
    std::vector<Crossing> out(nc);
    for (uint32_t i = 0; i < nc; ++i) {
      const Hit& h = reps[i];
      Crossing& c = out[i];
      c.a = h.a, c.b = h.b, c.seg_a = h.sa, c.seg_b = h.sb, c.t_a = h.ta, c.t_b = h.tb, c.gap = h.gap;
      // Reuse the nearest vertex of either polyline within the tolerance of the midpoint.
      Vec3d pos = h.mid;
      double best = INFINITY;
      uint32_t at = kNoNode;
      auto consider = [&](uint32_t v, double) {
        const double d2 = squared_norm(point(in, v) - h.mid);
        if (within(d2) && d2 < best) best = d2, at = v;
      };
      walk_near(topo_, h.a, h.sa, h.ta, 1.5 * tol_, consider);
      walk_near(topo_, h.b, h.sb, h.tb, 1.5 * tol_, consider);
      if (at != kNoNode) {
        pos = point(in, at);
        c.reuses_vertex = 1;
      }
      c.x = pos.x, c.y = pos.y, c.z = pos.z;
    }
    // Merge nodes within the tolerance of each other (single linkage) through a hash of cells of
    // the tolerance's size: neighbours are in the 27 cells around.
    std::vector<uint32_t> parent(nc);
    std::iota(parent.begin(), parent.end(), uint32_t{0});
    if (nc > 1) {
      const Vec3d o{out[0].x, out[0].y, out[0].z};
      const double cell = tol_ > 0 ? tol_ : 1.0;
      using Key = std::array<int64_t, 3>;
      auto key_of = [&](const Crossing& c) {
        auto k = [&](double v) {
          const double q = std::floor(v / cell);
          constexpr double kLim = 4e18;
          return static_cast<int64_t>(q < -kLim ? -kLim : (q > kLim ? kLim : q));
        };
        return Key{k(c.x - o.x), k(c.y - o.y), k(c.z - o.z)};
      };
      std::vector<std::pair<Key, uint32_t>> cells(nc);
      for (uint32_t i = 0; i < nc; ++i) cells[i] = {key_of(out[i]), i};
      std::sort(cells.begin(), cells.end());
      for (uint32_t i = 0; i < nc; ++i) {
        const Key k = key_of(out[i]);
        for (int64_t dz = -1; dz <= 1; ++dz)
          for (int64_t dy = -1; dy <= 1; ++dy)
            for (int64_t dx = -1; dx <= 1; ++dx) {
              const Key nk{k[0] + dx, k[1] + dy, k[2] + dz};
              auto it = std::lower_bound(cells.begin(), cells.end(), std::make_pair(nk, uint32_t{0}));
              for (; it != cells.end() && it->first == nk; ++it) {
                const uint32_t j = it->second;
                if (j <= i) continue;
                const Vec3d d{out[j].x - out[i].x, out[j].y - out[i].y, out[j].z - out[i].z};
                if (within(squared_norm(d))) unite(parent, i, j);
              }
            }
      }
    }
    // One position per group: prefer an existing vertex, then the smallest gap, then the first.
    std::vector<uint32_t> chosen(nc, kNoNode), group(nc, kNoNode);
    uint32_t groups = 0;
    for (uint32_t i = 0; i < nc; ++i) {
      const uint32_t r = find_root(parent, i);
      if (group[r] == kNoNode) group[r] = groups++;  // roots are the smallest members: first-seen order
      const uint32_t c = chosen[r];
      if (c == kNoNode || out[i].reuses_vertex > out[c].reuses_vertex ||
          (out[i].reuses_vertex == out[c].reuses_vertex && out[i].gap < out[c].gap))
        chosen[r] = i;
    }
    std::vector<Crossing> result = out;
    for (uint32_t i = 0; i < nc; ++i) {
      const uint32_t r = find_root(parent, i);
      const Crossing& c = out[chosen[r]];
      result[i].x = c.x, result[i].y = c.y, result[i].z = c.z;
      result[i].reuses_vertex = c.reuses_vertex;
      result[i].group = group[r];
    }
    return result;
  }

  Topology topo_;
  double tol_, tol2_;
  std::vector<double> cum_;
};

}  // namespace

std::vector<Crossing> find_crossings(const PolylinesView& in, double tolerance) {
  assert(tolerance >= 0 && std::isfinite(tolerance));
  assert(well_formed(in));
  if (!(tolerance >= 0) || !std::isfinite(tolerance)) tolerance = 0;  // release builds: be safe
  CrossingFinder finder(in, tolerance);
  return finder.run();
}

void assign_crossing_nodes(const ControlPolylines& p, std::span<Crossing> crossings) {
  struct Node {
    double x, y, z;
    uint32_t id;
  };
  std::vector<Node> nodes;
  for (std::size_t i = 0; i < p.num_points(); ++i)
    if (p.key_kind[i] & kKeyCrossing) nodes.push_back({p.x[i], p.y[i], p.z[i], p.node[i]});
  auto less = [](const Node& u, const Node& v) {
    if (u.x != v.x) return u.x < v.x;
    if (u.y != v.y) return u.y < v.y;
    return u.z < v.z;
  };
  std::sort(nodes.begin(), nodes.end(), less);
  for (Crossing& c : crossings) {
    const Node key{c.x, c.y, c.z, 0};
    auto it = std::lower_bound(nodes.begin(), nodes.end(), key, less);
    c.node = (it != nodes.end() && it->x == c.x && it->y == c.y && it->z == c.z) ? it->id : kNoNode;
  }
}

InsertResult insert_crossing_nodes(const ControlPolylines& in, std::span<Crossing> crossings, double tolerance) {
  assert(tolerance >= 0);
  const PolylinesView view = in.view();
  const Topology topo(view);
  const double tol2 = tolerance * tolerance;

  struct Request {
    uint32_t poly, seg;
    double t;
    uint32_t group, crossing;
  };
  std::vector<Request> req;
  req.reserve(2 * crossings.size());
  for (uint32_t i = 0; i < crossings.size(); ++i) {
    const Crossing& c = crossings[i];
    assert(c.a < in.num_polylines() && c.b < in.num_polylines() && c.seg_a < topo.nseg(c.a) && c.seg_b < topo.nseg(c.b));
    req.push_back({c.a, c.seg_a, c.t_a, c.group, i});
    req.push_back({c.b, c.seg_b, c.t_b, c.group, i});
  }
  std::sort(req.begin(), req.end(), [](const Request& u, const Request& v) {
    if (u.poly != v.poly) return u.poly < v.poly;
    if (u.seg != v.seg) return u.seg < v.seg;
    if (u.t != v.t) return u.t < v.t;
    if (u.group != v.group) return u.group < v.group;
    return u.crossing < v.crossing;
  });
  std::vector<uint32_t> first_req(in.num_polylines() + 1, 0);
  for (const Request& r : req) ++first_req[r.poly + 1];
  for (std::size_t p = 0; p < in.num_polylines(); ++p) first_req[p + 1] += first_req[p];

  std::vector<std::size_t> inserted(in.num_polylines(), 0), snapped(in.num_polylines(), 0);
  std::vector<polyline_detail::Piece> pieces =
      polyline_detail::map_polylines(in, [&](std::size_t pl, polyline_detail::Piece& out) {
        const auto p = static_cast<uint32_t>(pl);
        const uint32_t b = in.start[p], n = in.start[p + 1] - b;
        const uint32_t r0 = first_req[p], r1 = first_req[p + 1];
        out.reserve(n + (r1 - r0));
        if (r0 == r1) {
          for (uint32_t k = 0; k < n; ++k) out.push(point(in, b + k), in.key_kind[b + k]);
          return;
        }
        // Arc position of each request, to drop a second request of one group at one place (three
        // polylines through one node give each of them two crossings there).
        const auto ns = static_cast<uint32_t>(topo.nseg(p));
        std::vector<double> cum(ns + 1, 0);
        for (uint32_t k = 0; k < ns; ++k) cum[k + 1] = cum[k] + topo.seg_length(p, k);
        std::vector<uint32_t> order(r1 - r0);
        std::iota(order.begin(), order.end(), r0);
        auto arc = [&](uint32_t r) { return cum[req[r].seg] + req[r].t * (cum[req[r].seg + 1] - cum[req[r].seg]); };
        std::sort(order.begin(), order.end(), [&](uint32_t u, uint32_t v) {
          if (req[u].group != req[v].group) return req[u].group < req[v].group;
          return u < v;  // (seg, t) order, i.e. by arc
        });
        std::vector<uint8_t> skip(r1 - r0, 0);
        const double same_place = 2 * tolerance;
        for (std::size_t i = 0; i < order.size();) {
          std::size_t j = i + 1;
          while (j < order.size() && req[order[j]].group == req[order[i]].group) ++j;
          uint32_t last = order[i];
          for (std::size_t k = i + 1; k < j; ++k) {
            if (arc(order[k]) - arc(last) <= same_place) {
              skip[order[k] - r0] = 1;
            } else {
              last = order[k];
            }
          }
          if (topo.closed(p) && last != order[i] && cum[ns] - arc(last) + arc(order[i]) <= same_place)
            skip[last - r0] = 1;
          i = j;
        }

        std::vector<uint32_t> vertex_group(n, kNoNode);
        std::vector<Vec3d> pos(n);
        for (uint32_t k = 0; k < n; ++k) pos[k] = point(in, b + k);
        struct Insert {
          uint32_t seg;
          Vec3d at;
        };
        std::vector<Insert> inserts;  // stays in (seg, t) order
        for (uint32_t r = r0; r < r1; ++r) {
          if (skip[r - r0]) continue;
          const Request& q = req[r];
          const Crossing& c = crossings[q.crossing];
          const Vec3d node{c.x, c.y, c.z};
          bool done = false;
          uint32_t cand = kNoNode;
          double best = INFINITY;
          walk_near(topo, p, q.seg, q.t, 3 * tolerance, [&](uint32_t v, double) {
            const uint32_t k = v - b;
            if (vertex_group[k] == q.group) done = true;
            if (vertex_group[k] != kNoNode) return;
            const double d2 = squared_norm(pos[k] - node);
            const bool near = tolerance > 0 ? d2 <= tol2 : pos[k] == node;
            if (near && d2 < best) best = d2, cand = k;
          });
          if (done) continue;
          if (cand != kNoNode) {
            vertex_group[cand] = q.group;
            pos[cand] = node;
            ++snapped[p];
          } else {
            inserts.push_back({q.seg, node});
            ++inserted[p];
          }
        }
        std::size_t next = 0;
        for (uint32_t k = 0; k < n; ++k) {
          const auto kind = static_cast<uint8_t>(in.key_kind[b + k] | (vertex_group[k] != kNoNode ? kKeyCrossing : 0));
          out.push(pos[k], kind);
          for (; next < inserts.size() && inserts[next].seg == k; ++next) out.push(inserts[next].at, kKeyCrossing);
        }
        // A node landing exactly on a neighbour (rounding of t at a vertex with a zero
        // tolerance, a snapped vertex next to an inserted one) would leave a zero-length segment:
        // fold such repeats into one point, unless that would leave too few points.
        polyline_detail::Piece clean;
        clean.reserve(out.size());
        for (std::size_t i = 0; i < out.size(); ++i) {
          const Vec3d q{out.x[i], out.y[i], out.z[i]};
          if (clean.size() > 0) {
            const std::size_t l = clean.size() - 1;
            if (Vec3d{clean.x[l], clean.y[l], clean.z[l]} == q) {
              clean.kind[l] |= out.kind[i];
              continue;
            }
          }
          clean.push(q, out.kind[i]);
        }
        if (in.closed[p] && clean.size() > 1 &&
            Vec3d{clean.x.back(), clean.y.back(), clean.z.back()} == Vec3d{clean.x[0], clean.y[0], clean.z[0]}) {
          clean.kind[0] |= clean.kind.back();
          clean.x.pop_back(), clean.y.pop_back(), clean.z.pop_back(), clean.kind.pop_back();
        }
        if (clean.size() >= polyline_detail::min_points(in.closed[p] != 0)) out = std::move(clean);
      });
  InsertResult r;
  for (std::size_t p = 0; p < in.num_polylines(); ++p) {
    r.points_inserted += inserted[p];
    r.points_snapped += snapped[p];
  }
  r.lines = polyline_detail::assemble(in, pieces);
  assign_crossing_nodes(r.lines, crossings);
  return r;
}

}  // namespace lode::kernels
