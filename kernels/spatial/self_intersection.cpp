// Candidate pairs from a Morton-ordered box tree (kernels/spatial/face_box_tree.hpp), decided
// exactly; see self_intersection.hpp.
#include "kernels/spatial/self_intersection.hpp"

#include <tbb/parallel_sort.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#include "kernels/core/parallel.hpp"
#include "kernels/geometry/measures.hpp"
#include "kernels/geometry/tri_tri_intersect.hpp"
#include "kernels/spatial/face_box_tree.hpp"
#include "kernels/spatial/fan_certificate.hpp"
#include "kernels/topology/corner_table.hpp"

namespace lode::kernels {
namespace {

// One candidate pair, decided exactly (skipped faces dropped first). The whole-mesh form drops
// the pairs around a certified fan before this, from its corners in tree order.
struct PairTest {
  const MeshView& m;
  std::span<const uint8_t> skip;

  [[nodiscard]] bool operator()(uint32_t f, uint32_t g) const {
    if (!skip.empty() && (skip[f] || skip[g])) return false;
    uint32_t vf[3], vg[3];
    for (int k = 0; k < 3; ++k) vf[k] = m.tri[3 * f + k], vg[k] = m.tri[3 * g + k];
    Vec3d tf[3], tg[3];
    for (int k = 0; k < 3; ++k) {
      tf[k] = {m.x[vf[k]], m.y[vf[k]], m.z[vf[k]]};
      tg[k] = {m.x[vg[k]], m.y[vg[k]], m.z[vg[k]]};
    }
    return faces_intersect_improperly(tf, vf, tg, vg);
  }
};

// Faces whose boxes touch a cell of a 64^3 grid (over the mesh's box) that a box of `subset`
// touches; increasing ids.
std::vector<uint32_t> faces_near(const MeshView& m, std::span<const uint32_t> subset) {
  constexpr int kCells = 64;
  const Box3 box = face_bounding_box(m);
  double inv[3];
  for (int a = 0; a < 3; ++a) {
    const double ext = box.hi[a] - box.lo[a];
    inv[a] = ext > 0 ? kCells / ext : 0;
  }
  auto cell_range = [&](uint32_t f, int lo[3], int hi[3]) {
    for (int a = 0; a < 3; ++a) {
      const std::span<const double>& c = a == 0 ? m.x : (a == 1 ? m.y : m.z);
      const double v0 = c[m.tri[3 * f]], v1 = c[m.tri[3 * f + 1]], v2 = c[m.tri[3 * f + 2]];
      const double mn = std::min({v0, v1, v2}), mx = std::max({v0, v1, v2});
      lo[a] = std::clamp(static_cast<int>(std::floor((mn - box.lo[a]) * inv[a])) - 1, 0, kCells - 1);
      hi[a] = std::clamp(static_cast<int>(std::floor((mx - box.lo[a]) * inv[a])) + 1, 0, kCells - 1);
    }
  };
  std::vector<uint8_t> marked(kCells * kCells * kCells, 0);
  for (uint32_t f : subset) {
    int lo[3], hi[3];
    cell_range(f, lo, hi);
    for (int i = lo[0]; i <= hi[0]; ++i)
      for (int j = lo[1]; j <= hi[1]; ++j)
        for (int k = lo[2]; k <= hi[2]; ++k) marked[(i * kCells + j) * kCells + k] = 1;
  }
  std::vector<uint8_t> keep(m.num_faces(), 0);
  parallel_blocks(m.num_faces(), 16384, [&](std::size_t b, std::size_t e) {
    for (std::size_t f = b; f < e; ++f) {
      int lo[3], hi[3];
      cell_range(static_cast<uint32_t>(f), lo, hi);
      bool hit = false;
      for (int i = lo[0]; i <= hi[0] && !hit; ++i)
        for (int j = lo[1]; j <= hi[1] && !hit; ++j)
          for (int k = lo[2]; k <= hi[2] && !hit; ++k) hit = marked[(i * kCells + j) * kCells + k] != 0;
      keep[f] = hit ? 1 : 0;
    }
  });
  std::vector<uint32_t> out;
  for (std::size_t f = 0; f < keep.size(); ++f)
    if (keep[f]) out.push_back(static_cast<uint32_t>(f));
  return out;
}

// Per vertex: 1 when its fan is certified (kernels/spatial/fan_certificate.hpp), so no pair of
// faces through it needs the exact test (they are most of the candidates: every face collides
// with the dozen faces around its corners). The faces at each vertex come from a vertex ->
// corner incidence over the whole mesh, so every face at the vertex is seen (a pinched vertex's
// two fans fail the one-cycle condition).
std::vector<uint8_t> certified_fans(const MeshView& m, const VertexCorners* given) {
  const std::size_t nv = m.num_vertices();
  VertexCorners built;
  if (!given) built = build_vertex_corners(m.tri, nv);
  const VertexCorners& vc = given ? *given : built;
  std::vector<uint8_t> ok(nv, 0);
  parallel_blocks(nv, 8192, [&](std::size_t lo, std::size_t hi) {
    uint32_t na[kMaxCertifiedFan], nb[kMaxCertifiedFan];
    for (std::size_t v = lo; v < hi; ++v) {
      const uint32_t k = vc.offset[v + 1] - vc.offset[v];
      if (k > kMaxCertifiedFan) continue;
      for (uint32_t i = 0; i < k; ++i) {
        const uint32_t c = vc.corners[vc.offset[v] + i];
        na[i] = m.tri[next_corner(c)];
        nb[i] = m.tri[prev_corner(c)];
      }
      ok[v] = fan_certified(m, static_cast<uint32_t>(v), na, nb, k) ? 1 : 0;
    }
  });
  return ok;
}

// Per-block pair lists joined in block order, sorted, cut at the limit: the same list whatever
// the thread count (each block keeps at most max_pairs, so a limit also bounds the memory).
std::vector<std::pair<uint32_t, uint32_t>> join(std::vector<std::vector<std::pair<uint32_t, uint32_t>>>& found,
                                                std::size_t max_pairs) {
  std::vector<std::pair<uint32_t, uint32_t>> pairs;
  for (auto& v : found) pairs.insert(pairs.end(), v.begin(), v.end());
  tbb::parallel_sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  if (pairs.size() > max_pairs) pairs.resize(max_pairs);
  return pairs;
}

constexpr std::size_t kBlock = 512;

// A tree position's face corners, with bit i of `certified` set when corner i's fan is: the
// pair loop reads these in tree order (a third of the box-overlapping pairs, some 7 million at
// 1M faces, are dropped here through a certified shared corner), where the faces' own corners
// would be a look-up through the order into the index buffer for each of the two faces.
struct Corners {
  uint32_t v[3];
  uint32_t certified;
};
// A leaf's face boxes by coordinate (lanes past the leaf's end never overlap anything), so that
// one box is tested against the whole leaf in a few vector compares: the pair loop is some 20
// million box tests at 1M faces, most of them between the faces of one leaf or two.
struct LeafBoxes {
  float lo[3][FaceBoxTree::kLeafFaces], hi[3][FaceBoxTree::kLeafFaces];
};
/// Bit i set when b overlaps the leaf's box i.
uint32_t overlaps(const FloatBox& b, const LeafBoxes& l) noexcept {
  uint8_t hit[FaceBoxTree::kLeafFaces];
  for (std::size_t i = 0; i < FaceBoxTree::kLeafFaces; ++i)
    hit[i] = static_cast<uint8_t>(static_cast<int>(b.hi[0] >= l.lo[0][i]) & static_cast<int>(l.hi[0][i] >= b.lo[0]) &
                                  static_cast<int>(b.hi[1] >= l.lo[1][i]) & static_cast<int>(l.hi[1][i] >= b.lo[1]) &
                                  static_cast<int>(b.hi[2] >= l.lo[2][i]) & static_cast<int>(l.hi[2][i] >= b.lo[2]));
  uint32_t m = 0;
  for (std::size_t i = 0; i < FaceBoxTree::kLeafFaces; ++i) m |= static_cast<uint32_t>(hit[i]) << i;
  return m;
}

bool share_certified(const Corners& a, const Corners& b) noexcept {
  for (int i = 0; i < 3; ++i)
    if (((a.certified >> i) & 1u) && (a.v[i] == b.v[0] || a.v[i] == b.v[1] || a.v[i] == b.v[2])) return true;
  return false;
}

}  // namespace

std::vector<std::pair<uint32_t, uint32_t>> self_intersections(const MeshView& mesh,
                                                              const SelfIntersectionOptions& options) {
  if (mesh.num_faces() < 2) return {};
  // Skipped faces stay out of the tree (not only out of the tests): a soup of one triangle
  // repeated 300,000 times, its repeats skipped, would still pair every leaf with every leaf.
  std::vector<uint32_t> kept;
  if (!options.skip_face.empty()) {
    for (std::size_t f = 0; f < mesh.num_faces(); ++f)
      if (!options.skip_face[f]) kept.push_back(static_cast<uint32_t>(f));
    if (kept.size() < 2) return {};
    if (kept.size() == mesh.num_faces()) kept.clear();  // all of them: the plain tree
  }
  const FaceBoxTree tree(mesh, kept);
  const std::vector<uint8_t> certified = certified_fans(mesh, options.vertex_corners);
  const PairTest test{mesh, options.skip_face};
  std::vector<Corners, HugePageNoInitAllocator<Corners>> corners(tree.size());  // written whole next
  parallel_blocks(tree.size(), 8192, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t p = lo; p < hi; ++p) {
      const uint32_t f = tree.face(p);
      Corners& c = corners[p];
      c.certified = 0;
      for (int k = 0; k < 3; ++k) {
        c.v[k] = mesh.tri[3 * std::size_t{f} + static_cast<std::size_t>(k)];
        c.certified |= static_cast<uint32_t>(certified[c.v[k]]) << k;
      }
    }
  });
  // Each leaf queries the leaves from its own on, so every overlapping pair of faces is met
  // once; one query per leaf instead of per face opens far fewer nodes.
  const std::size_t n = tree.leaves(), nblocks = (n + kBlock - 1) / kBlock;
  std::vector<LeafBoxes, HugePageNoInitAllocator<LeafBoxes>> leaf_boxes(n);  // written whole next
  parallel_blocks(n, 1024, [&](std::size_t lo, std::size_t hi) {
    constexpr float kInf = std::numeric_limits<float>::infinity();
    for (std::size_t l = lo; l < hi; ++l)
      for (std::size_t i = 0; i < FaceBoxTree::kLeafFaces; ++i) {
        const std::size_t p = l * FaceBoxTree::kLeafFaces + i;
        for (int k = 0; k < 3; ++k) {
          leaf_boxes[l].lo[k][i] = p < tree.size() ? tree.box(p).lo[k] : kInf;
          leaf_boxes[l].hi[k][i] = p < tree.size() ? tree.box(p).hi[k] : -kInf;
        }
      }
  });
  std::vector<std::vector<std::pair<uint32_t, uint32_t>>> found(nblocks);
  WorkMeter meter(options.checkpoint, nblocks, "self-intersection search");
  parallel_blocks(nblocks, 1, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t b = b0; b < b1; ++b) {
      if (options.cancel && options.cancel->load(std::memory_order_relaxed)) return;
      meter.add(1);
      auto& out = found[b];
      for (std::size_t l = b * kBlock; l < std::min(n, (b + 1) * kBlock) && out.size() < options.max_pairs; ++l) {
        const std::size_t p0 = l * FaceBoxTree::kLeafFaces, p1 = tree.leaf_end(l);
        const FloatBox& own = tree.leaf_box(l);
        tree.for_each_leaf_overlap(own, l, [&](std::size_t other) {
          // Pairs whose boxes overlap (mask bits), then the corner and exact tests.
          const std::size_t q0 = other * FaceBoxTree::kLeafFaces;
          const auto decide = [&](std::size_t p, uint32_t mask) {
            for (; mask != 0; mask &= mask - 1) {
              const std::size_t q = q0 + static_cast<std::size_t>(std::countr_zero(mask));
              if (share_certified(corners[p], corners[q])) continue;
              const uint32_t f = tree.face(p), g = tree.face(q);
              if (test(f, g) && out.size() < options.max_pairs) out.emplace_back(std::min(f, g), std::max(f, g));
            }
          };
          if (other == l) {
            for (std::size_t p = p0; p < p1; ++p) {
              const uint32_t after = ~((2u << (p - p0)) - 1u);  // the faces after p only
              decide(p, overlaps(tree.box(p), leaf_boxes[l]) & after);
            }
            return;
          }
          // Two leaves overlap in a sliver, usually: only the faces of this one that reach into
          // the other leaf's box are tested against its faces.
          const FloatBox& theirs = tree.leaf_box(other);
          for (std::size_t p = p0; p < p1; ++p)
            if (boxes_overlap(tree.box(p), theirs)) decide(p, overlaps(tree.box(p), leaf_boxes[other]));
        });
      }
    }
  });
  return join(found, options.max_pairs);
}

std::vector<std::pair<uint32_t, uint32_t>> self_intersections_of(const MeshView& mesh, std::span<const uint32_t> faces,
                                                                 const SelfIntersectionOptions& options) {
  if (mesh.num_faces() < 2 || faces.empty()) return {};
  // The other side of each pair can only be a face near the subset: a coarse grid over the mesh
  // marks the cells the subset's boxes touch, and only faces touching a marked cell enter the
  // tree (a linear scan instead of a tree over the whole mesh).
  const std::vector<uint32_t> near = faces_near(mesh, faces);
  const FaceBoxTree tree(mesh, near);
  std::vector<uint8_t> in_subset(mesh.num_faces(), 0);
  for (uint32_t f : faces) in_subset[f] = 1;
  const PairTest test{mesh, options.skip_face};
  const std::size_t nblocks = (faces.size() + kBlock - 1) / kBlock;
  std::vector<std::vector<std::pair<uint32_t, uint32_t>>> found(nblocks);
  WorkMeter meter(options.checkpoint, nblocks, "self-intersection search");
  parallel_blocks(nblocks, 1, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t b = b0; b < b1; ++b) {
      meter.add(1);
      auto& out = found[b];
      for (std::size_t i = b * kBlock; i < std::min(faces.size(), (b + 1) * kBlock) && out.size() < options.max_pairs; ++i) {
        const uint32_t f = faces[i];
        tree.for_each_overlap(tree.box_of(mesh, f), 0, [&](std::size_t q) {
          const uint32_t g = tree.face(q);
          // A pair inside the subset is decided from its lower face only.
          if (g == f || (in_subset[g] && g < f)) return;
          if (test(f, g) && out.size() < options.max_pairs) out.emplace_back(std::min(f, g), std::max(f, g));
        });
      }
    }
  });
  return join(found, options.max_pairs);
}

}  // namespace lode::kernels
