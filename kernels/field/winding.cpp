// Dipole tree for fast winding numbers; see winding.hpp.
#include "kernels/field/winding.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include "kernels/core/huge_page_allocator.hpp"
#include "kernels/core/parallel.hpp"

namespace lode::kernels {
namespace {

using P3 = std::array<double, 3>;
P3 sub(const P3& a, const P3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot(const P3& a, const P3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
P3 cross(const P3& a, const P3& b) { return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; }
double norm(const P3& a) { return std::sqrt(dot(a, a)); }

// Solid angle of triangle (a, b, c) seen from the origin, divided by 4 pi.
double solid_angle(const P3& a, const P3& b, const P3& c) {
  const double la = norm(a), lb = norm(b), lc = norm(c);
  const double num = dot(a, cross(b, c));
  const double den = la * lb * lc + dot(a, b) * lc + dot(b, c) * la + dot(c, a) * lb;
  return std::atan2(num, den) / (2 * std::numbers::pi);
}

constexpr uint32_t kLeaf = 8;

}  // namespace

// Nodes of the subtree over `count` faces: the layout is fixed by the counts alone (median
// splits), so subtrees can be built concurrently into their own slots of one array.
uint32_t subtree_nodes(uint32_t count, int depth) {
  if (count <= kLeaf || depth > 60) return 1;
  return 1 + subtree_nodes(count / 2, depth + 1) + subtree_nodes(count - count / 2, depth + 1);
}

WindingTree::WindingTree(const MeshView& m, const std::array<double, 3>& o) {
  const std::size_t nf = m.num_faces();
  // Arrays of tens of megabytes at a million faces, written once: huge pages (a first-touch
  // fault per 4 KiB page cost more than the work here).
  std::vector<P3, HugePageAllocator<P3>> centroid(nf);
  parallel_blocks(nf, 16384, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t f = lo; f < hi; ++f) {
      const uint32_t a = m.tri[3 * f], b = m.tri[3 * f + 1], c = m.tri[3 * f + 2];
      centroid[f] = {((m.x[a] - o[0]) + (m.x[b] - o[0]) + (m.x[c] - o[0])) / 3,
                     ((m.y[a] - o[1]) + (m.y[b] - o[1]) + (m.y[c] - o[1])) / 3,
                     ((m.z[a] - o[2]) + (m.z[b] - o[2]) + (m.z[c] - o[2])) / 3};
    }
  });
  std::vector<uint32_t, HugePageAllocator<uint32_t>> order(nf);
  std::iota(order.begin(), order.end(), 0u);
  // Node 0 is reserved (children 0 means leaf); the tree is laid out depth first from node 1.
  nodes_.assign(1 + (nf > 0 ? subtree_nodes(static_cast<uint32_t>(nf), 0) : 0), Node{});
  if (nf > 0) build(1, 0, static_cast<uint32_t>(nf), order, centroid, 0);
  tri_.resize(nf);
  parallel_blocks(nf, 16384, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t i = lo; i < hi; ++i)
      for (int k = 0; k < 3; ++k) {
        const uint32_t v = m.tri[3 * std::size_t{order[i]} + static_cast<std::size_t>(k)];
        tri_[i][k] = {m.x[v] - o[0], m.y[v] - o[1], m.z[v] - o[2]};
      }
  });
  // Cluster moments from the faces in tree order; each node reads only its own faces, so the
  // nodes are independent and the sums are the same whatever the threads.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(1, nodes_.size(), 64), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t n = range.begin(); n < range.end(); ++n) {
      Node& node = nodes_[n];
      P3 area{0, 0, 0}, c{0, 0, 0};
      double total = 0;
      for (uint32_t i = node.first; i < node.first + node.count; ++i) {
        const auto& t = tri_[i];
        const P3 an = cross(sub(t[1], t[0]), sub(t[2], t[0]));
        const double a = 0.5 * norm(an);
        for (int k = 0; k < 3; ++k) area[k] += 0.5 * an[k], c[k] += a * (t[0][k] + t[1][k] + t[2][k]) / 3;
        total += a;
      }
      if (total > 0)
        for (int k = 0; k < 3; ++k) c[k] /= total;
      else
        for (int k = 0; k < 3; ++k) c[k] = tri_[node.first][0][k];
      double r = 0;
      for (uint32_t i = node.first; i < node.first + node.count; ++i)
        for (const P3& p : tri_[i]) r = std::max(r, norm(sub(p, c)));
      node.centre = c, node.area = area, node.radius = r;
    }
  });
}

void WindingTree::build(uint32_t id, uint32_t first, uint32_t count, std::span<uint32_t> order, std::span<const P3> centroid,
                        int depth) {
  nodes_[id].first = first;
  nodes_[id].count = count;
  if (count <= kLeaf || depth > 60) return;
  // Split at the median along the widest axis of the centroids.
  P3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  for (uint32_t i = first; i < first + count; ++i)
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], centroid[order[i]][k]), hi[k] = std::max(hi[k], centroid[order[i]][k]);
  int axis = 0;
  for (int k = 1; k < 3; ++k)
    if (hi[k] - lo[k] > hi[axis] - lo[axis]) axis = k;
  const uint32_t mid = first + count / 2;
  std::nth_element(order.begin() + first, order.begin() + mid, order.begin() + first + count,
                   [&](uint32_t a, uint32_t b) { return centroid[a][axis] < centroid[b][axis] || (centroid[a][axis] == centroid[b][axis] && a < b); });
  const uint32_t l = id + 1, r = l + subtree_nodes(mid - first, depth + 1);
  nodes_[id].left = l;
  nodes_[id].right = r;
  // The halves are disjoint ranges of `order` and of the nodes: large ones are built concurrently.
  if (count > 32768) {
    tbb::parallel_invoke([&] { build(l, first, mid - first, order, centroid, depth + 1); },
                         [&] { build(r, mid, first + count - mid, order, centroid, depth + 1); });
  } else {
    build(l, first, mid - first, order, centroid, depth + 1);
    build(r, mid, first + count - mid, order, centroid, depth + 1);
  }
}

double WindingTree::winding(const std::array<double, 3>& p, double beta) const {
  if (nodes_.size() <= 1) return 0;
  double w = 0;
  uint32_t stack[128];
  int top = 0;
  stack[top++] = 1;
  while (top > 0) {
    const Node& n = nodes_[stack[--top]];
    const P3 d = sub(n.centre, p);
    const double dist = norm(d);
    if (dist > beta * n.radius && dist > 0) {
      w += dot(n.area, d) / (4 * std::numbers::pi * dist * dist * dist);
      continue;
    }
    if (n.left == 0) {
      for (uint32_t i = n.first; i < n.first + n.count; ++i) {
        const auto& t = tri_[i];
        w += solid_angle(sub(t[0], p), sub(t[1], p), sub(t[2], p));
      }
      continue;
    }
    if (top + 2 > 128) continue;
    stack[top++] = n.left;
    stack[top++] = n.right;
  }
  return w;
}

}  // namespace lode::kernels
