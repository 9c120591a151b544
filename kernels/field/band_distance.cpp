// Exact narrow-band distance by per-leaf binning of faces; see band_distance.hpp.
#include "kernels/field/band_distance.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "kernels/core/huge_page_allocator.hpp"
#include "kernels/core/parallel.hpp"
#include "kernels/core/radix_sort.hpp"
#include "kernels/geometry/closest_point.hpp"
#include "kernels/topology/corner_table.hpp"

namespace lode::kernels {
namespace {

using P3 = std::array<double, 3>;

// Leaf coordinates (index / 8) packed 21 bits per axis, offset so that the key orders like
// (x, y, z).
constexpr int64_t kKeyBias = int64_t{1} << 20;
uint64_t leaf_key(int64_t lx, int64_t ly, int64_t lz) noexcept {
  return (static_cast<uint64_t>(lx + kKeyBias) << 42) | (static_cast<uint64_t>(ly + kKeyBias) << 21) |
         static_cast<uint64_t>(lz + kKeyBias);
}
std::array<int32_t, 3> key_origin(uint64_t k) noexcept {
  constexpr uint64_t mask = (uint64_t{1} << 21) - 1;
  return {static_cast<int32_t>((static_cast<int64_t>((k >> 42) & mask) - kKeyBias) * 8),
          static_cast<int32_t>((static_cast<int64_t>((k >> 21) & mask) - kKeyBias) * 8),
          static_cast<int32_t>((static_cast<int64_t>(k & mask) - kKeyBias) * 8)};
}
// floor and ceil of a finite double well inside the int64 range, inline (std::floor is a libm
// call without SSE4.1, and a face's box takes six).
int64_t ifloor(double v) noexcept {
  const auto t = static_cast<int64_t>(v);  // truncation
  return static_cast<double>(t) > v ? t - 1 : t;
}
int64_t iceil(double v) noexcept {
  const auto t = static_cast<int64_t>(v);
  return static_cast<double>(t) < v ? t + 1 : t;
}
// How far q lies outside [lo, hi] (0 inside).
inline double box_gap(double lo, double hi, double q) noexcept {
  const double below = lo - q, above = q - hi;
  return below > 0 ? below : (above > 0 ? above : 0.0);
}
int64_t floor_div8(int64_t v) noexcept { return v >= 0 ? v / 8 : -((-v + 7) / 8); }

struct Pair {
  uint64_t key;
  uint32_t face;
};

// A face in index coordinates with its voxel box (centres that can be within the band).
struct IndexFace {
  P3 a, b, c;
  P3 lo, hi;          // bounding box of the face
  int64_t vlo[3], vhi[3];  // voxel box
  P3 n;               // unit normal (zero when degenerate)
  double nd = 0;      // n . a
  double inv_nz = 0;  // 1 / n.z, 0 when the face is nearly vertical
  bool ok = false;
};

// Corner k of face f in index coordinates.
P3 index_corner(const MeshView& m, uint32_t f, int k, const std::array<double, 3>& o, double inv) {
  const uint32_t v = m.tri[3 * f + static_cast<uint32_t>(k)];
  return {(m.x[v] - o[0]) * inv, (m.y[v] - o[1]) * inv, (m.z[v] - o[2]) * inv};
}

IndexFace index_face(const MeshView& m, uint32_t f, const std::array<double, 3>& o, double inv, double hw) {
  IndexFace F;
  F.a = index_corner(m, f, 0, o, inv), F.b = index_corner(m, f, 1, o, inv), F.c = index_corner(m, f, 2, o, inv);
  for (int k = 0; k < 3; ++k) {
    F.lo[k] = std::min({F.a[k], F.b[k], F.c[k]});
    F.hi[k] = std::max({F.a[k], F.b[k], F.c[k]});
    if (!std::isfinite(F.lo[k]) || !std::isfinite(F.hi[k])) return F;
    if (!(std::fabs(F.lo[k]) < 1e15 && std::fabs(F.hi[k]) < 1e15)) return F;
    F.vlo[k] = iceil(F.lo[k] - hw);
    F.vhi[k] = ifloor(F.hi[k] + hw);
    if (F.vlo[k] > F.vhi[k]) return F;
  }
  const P3 u{F.b[0] - F.a[0], F.b[1] - F.a[1], F.b[2] - F.a[2]};
  const P3 w{F.c[0] - F.a[0], F.c[1] - F.a[1], F.c[2] - F.a[2]};
  const P3 n{u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
  const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  if (len > 0 && std::isfinite(len)) {
    F.n = {n[0] / len, n[1] / len, n[2] / len};
    F.nd = F.n[0] * F.a[0] + F.n[1] * F.a[1] + F.n[2] * F.a[2];
    if (std::fabs(F.n[2]) > 1e-6) F.inv_nz = 1.0 / F.n[2];
  } else {
    F.n = {0, 0, 0};
  }
  F.ok = true;
  return F;
}

// f(lx, ly, lz) for each leaf that the face's grown voxel box meets and that comes within the
// band of the face's plane (a large oblique face would otherwise list the whole volume of its box).
template <class F>
void for_each_leaf(const IndexFace& face, double hw, F&& f) {
  const double reach = 3.5 * (std::fabs(face.n[0]) + std::fabs(face.n[1]) + std::fabs(face.n[2])) + hw;
  for (int64_t lx = floor_div8(face.vlo[0]); lx <= floor_div8(face.vhi[0]); ++lx)
    for (int64_t ly = floor_div8(face.vlo[1]); ly <= floor_div8(face.vhi[1]); ++ly) {
      const double hxy = face.n[0] * (8.0 * static_cast<double>(lx) + 3.5) + face.n[1] * (8.0 * static_cast<double>(ly) + 3.5) - face.nd;
      for (int64_t lz = floor_div8(face.vlo[2]); lz <= floor_div8(face.vhi[2]); ++lz)
        if (std::fabs(hxy + face.n[2] * (8.0 * static_cast<double>(lz) + 3.5)) <= reach) f(lx, ly, lz);
    }
}

// Squared distance from the voxel centres of a row (x, y fixed, z varying) to one face: Ericson's
// Voronoi-region closest point (kernels/geometry/closest_point.hpp) with the face's dot products
// taken once and the query's two dot products updated along the row (kept over calling
// closest_point_on_triangle per voxel: BM_BandDistance 1M 1.04-1.08 -> 0.90-0.94 s).
class FaceDistance {
 public:
  explicit FaceDistance(const IndexFace& F) : F_(F) {
    for (int k = 0; k < 3; ++k) ab_[k] = F.b[k] - F.a[k], ac_[k] = F.c[k] - F.a[k];
    aa_ = dot(ab_, ab_), cc_ = dot(ac_, ac_), abac_ = dot(ab_, ac_);
    degenerate_ = !(aa_ * cc_ - abac_ * abac_ > 1e-12 * aa_ * cc_);
  }
  void row(double qx, double qy) const noexcept {
    apx_ = qx - F_.a[0], apy_ = qy - F_.a[1];
    e1_ = ab_[0] * apx_ + ab_[1] * apy_;
    e2_ = ac_[0] * apx_ + ac_[1] * apy_;
    qx_ = qx, qy_ = qy;
  }
  [[nodiscard]] double dist2(double qz) const noexcept {
    if (degenerate_) return closest_point_on_triangle({qx_, qy_, qz}, F_.a, F_.b, F_.c).dist2;
    const double apz = qz - F_.a[2];
    const double d1 = e1_ + ab_[2] * apz, d2 = e2_ + ac_[2] * apz;
    // The closest point is a + v ab + w ac.
    double v, w;
    const double d3 = d1 - aa_, d4 = d2 - abac_;  // against b
    const double d5 = d1 - abac_, d6 = d2 - cc_;  // against c
    const double vc = d1 * d4 - d3 * d2, vb = d5 * d2 - d1 * d6, va = d3 * d6 - d5 * d4;
    if (d1 <= 0 && d2 <= 0) {
      v = 0, w = 0;
    } else if (d3 >= 0 && d4 <= d3) {
      v = 1, w = 0;
    } else if (vc <= 0 && d1 >= 0 && d3 <= 0) {
      v = d1 / (d1 - d3), w = 0;
    } else if (d6 >= 0 && d5 <= d6) {
      v = 0, w = 1;
    } else if (vb <= 0 && d2 >= 0 && d6 <= 0) {
      v = 0, w = d2 / (d2 - d6);
    } else if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
      w = (d4 - d3) / ((d4 - d3) + (d5 - d6)), v = 1 - w;
    } else {
      const double inv = 1.0 / (va + vb + vc);
      v = vb * inv, w = vc * inv;
    }
    const double dx = apx_ - v * ab_[0] - w * ac_[0], dy = apy_ - v * ab_[1] - w * ac_[1], dz = apz - v * ab_[2] - w * ac_[2];
    return dx * dx + dy * dy + dz * dz;
  }

 private:
  static double dot(const P3& a, const P3& b) noexcept { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
  const IndexFace& F_;
  P3 ab_{}, ac_{};
  double aa_ = 0, cc_ = 0, abac_ = 0;
  bool degenerate_ = false;
  mutable double apx_ = 0, apy_ = 0, e1_ = 0, e2_ = 0, qx_ = 0, qy_ = 0;
};

// The side of q (index coordinates) from the pseudo-normal of the feature its closest point
// on face f lies on: true inside. Ericson's regions give exact zero weights on edges and
// vertices, so the feature is read off the barycentric coordinates.
bool inside_of(const MeshView& m, const PseudoNormals& pn, uint32_t f, const P3& q, const TrianglePoint& tp) {
  if (tp.dist2 == 0) return true;  // on the surface: inside, as a winding number of 1/2 is
  const double b[3] = {tp.b0, tp.b1, tp.b2};
  int zeros = 0, zero = 0, one = -1;
  for (int k = 0; k < 3; ++k) {
    if (b[k] == 0) ++zeros, zero = k;
    if (b[k] == 1) one = k;
  }
  // A weight of 1: that vertex; one weight of 0: the edge opposite that corner, which runs
  // from corner zero+1 to zero+2.
  const Location where = one >= 0 ? Location::vertex : (zeros == 1 ? Location::edge : Location::face);
  const auto index = static_cast<uint8_t>(one >= 0 ? one : (zero + 1) % 3);
  const Vec3d normal = pseudo_normal(m, pn, f, where, index);
  const double d = (q[0] - tp.px) * normal.x + (q[1] - tp.py) * normal.y + (q[2] - tp.pz) * normal.z;
  return d <= 0;
}

}  // namespace

DistanceBand band_distance(const MeshView& m, const std::array<double, 3>& o, double voxel, double half_width,
                           const PseudoNormals* normals, const Checkpoint* checkpoint) {
  assert(voxel > 0 && half_width >= 1);  // level_set_surface asks for 1.75 at least
  DistanceBand band;
  const std::size_t nf = m.num_faces();
  const double inv = 1.0 / voxel, hw = half_width, hw2 = hw * hw;

  // 1. (leaf, face) pairs: counted, then written in face order.
  // Large, short-lived and written whole: on huge pages (4 KiB first-touch faults cost several
  // microseconds each on this VM).
  std::vector<std::size_t, HugePageAllocator<std::size_t>> count(nf + 1, 0);
  parallel_blocks(nf, 16384, [&](std::size_t lo, std::size_t hi) {
    if (checkpoint) checkpoint->poll("distance band");
    for (std::size_t f = lo; f < hi; ++f) {
      const IndexFace F = index_face(m, static_cast<uint32_t>(f), o, inv, hw);
      if (!F.ok) continue;
      std::size_t n = 0;
      for_each_leaf(F, hw, [&](int64_t, int64_t, int64_t) { ++n; });
      count[f + 1] = n;
    }
  });
  for (std::size_t f = 0; f < nf; ++f) count[f + 1] += count[f];
  std::vector<Pair, HugePageNoInitAllocator<Pair>> pairs(count[nf]);  // every entry written below
  parallel_blocks(nf, 16384, [&](std::size_t lo, std::size_t hi) {
    if (checkpoint) checkpoint->poll("distance band");
    for (std::size_t f = lo; f < hi; ++f) {
      if (count[f + 1] == count[f]) continue;
      const IndexFace F = index_face(m, static_cast<uint32_t>(f), o, inv, hw);
      std::size_t at = count[f];
      for_each_leaf(F, hw, [&](int64_t lx, int64_t ly, int64_t lz) {
        pairs[at++] = {leaf_key(lx, ly, lz), static_cast<uint32_t>(f)};
      });
    }
  });
  count = {};
  // Into (leaf, face) order: the pairs are written in face order, so a stable sort on the leaf
  // alone gives it. The leaves' keys, renumbered densely over the range the pairs use, take a
  // few radix passes (2 of 11 bits on the 1M lens: 0.12 s -> ~0.04 s against a comparison sort
  // of the pairs).
  {
    constexpr uint64_t mask = (uint64_t{1} << 21) - 1;
    uint64_t lo[3] = {mask, mask, mask}, hi[3] = {0, 0, 0};
    for (const Pair& p : pairs)
      for (int k = 0; k < 3; ++k) {
        const uint64_t c = (p.key >> (42 - 21 * k)) & mask;
        lo[k] = std::min(lo[k], c), hi[k] = std::max(hi[k], c);
      }
    const uint64_t ny = hi[1] - lo[1] + 1, nz = hi[2] - lo[2] + 1, nx = pairs.empty() ? 1 : hi[0] - lo[0] + 1;
    auto dense = [&](const Pair& p) {
      return (((p.key >> 42) & mask) - lo[0]) * ny * nz + (((p.key >> 21) & mask) - lo[1]) * nz + ((p.key & mask) - lo[2]);
    };
    std::vector<Pair, HugePageNoInitAllocator<Pair>> tmp;
    stable_radix_sort(pairs, tmp, dense, radix_key_bits(nx * ny * nz));
  }
  band.leaf_face_pairs = pairs.size();
  std::vector<std::size_t> run;  // start of each leaf's pairs
  for (std::size_t i = 0; i < pairs.size(); ++i)
    if (i == 0 || pairs[i].key != pairs[i - 1].key) run.push_back(i);
  const std::size_t nleaves = run.size();
  run.push_back(pairs.size());
  band.leaf.resize(nleaves);
  band.value.resize(nleaves * kBandLeafVoxels);  // written below, leaf by leaf, in parallel
  std::vector<std::size_t> active(nleaves, 0), inside(nleaves, 0), evaluations(nleaves, 0);

  // 2. Per leaf: the least distance of each voxel over the leaf's faces, then its sign.
  WorkMeter meter(checkpoint, nleaves, "distance band");
  parallel_blocks(nleaves, 1, [&](std::size_t l0, std::size_t l1) {
    meter.add(l1 - l0);
    std::array<double, kBandLeafVoxels> best;
    std::array<uint32_t, kBandLeafVoxels> best_face;
    for (std::size_t l = l0; l < l1; ++l) {
      const std::array<int32_t, 3> org = key_origin(pairs[run[l]].key);
      band.leaf[l] = org;
      best.fill(hw2);
      best_face.fill(kNoCorner);
      std::size_t evals = 0;
      for (std::size_t i = run[l]; i < run[l + 1]; ++i) {
        const uint32_t f = pairs[i].face;
        // Recomputed for each of the ~3 leaves a face meets: gathering every face's corners
        // once into a face-ordered array was slower (72 MB more to fault in at 1M faces).
        const IndexFace F = index_face(m, f, o, inv, hw);
        int64_t lo[3], hi[3];
        for (int k = 0; k < 3; ++k) {
          lo[k] = std::max<int64_t>(F.vlo[k], org[k]);
          hi[k] = std::min<int64_t>(F.vhi[k], org[k] + 7);
        }
        const FaceDistance D(F);
        for (int64_t x = lo[0]; x <= hi[0]; ++x) {
          const double qx = static_cast<double>(x);
          const double ex = box_gap(F.lo[0], F.hi[0], qx);
          for (int64_t y = lo[1]; y <= hi[1]; ++y) {
            const double qy = static_cast<double>(y);
            const double ey = box_gap(F.lo[1], F.hi[1], qy);
            const double exy = ex * ex + ey * ey;
            const std::size_t row = static_cast<std::size_t>(x - org[0]) * 64 + static_cast<std::size_t>(y - org[1]) * 8;
            if (exy >= hw2) continue;
            // The row's voxels near the face's plane (the box's rows and the voxels' own box
            // and plane tests below do the rest); widened by a voxel so rounding cannot cut it.
            const double hxy = F.n[0] * qx + F.n[1] * qy - F.nd;
            int64_t z0 = lo[2], z1 = hi[2];
            if (F.inv_nz != 0) {
              const double za = (-hw - hxy) * F.inv_nz, zb = (hw - hxy) * F.inv_nz;
              z0 = std::max<int64_t>(z0, static_cast<int64_t>(std::min(za, zb)) - 1);
              z1 = std::min<int64_t>(z1, static_cast<int64_t>(std::max(za, zb)) + 1);
            } else if (std::fabs(hxy) >= hw) {
              continue;
            }
            D.row(qx, qy);
            for (int64_t z = z0; z <= z1; ++z) {
              const double qz = static_cast<double>(z);
              const std::size_t at = row + static_cast<std::size_t>(z - org[2]);
              // Lower bounds: the distance to the face's box, and to its plane.
              const double ez = box_gap(F.lo[2], F.hi[2], qz);
              if (exy + ez * ez >= best[at]) continue;
              const double h = hxy + F.n[2] * qz;
              if (h * h >= best[at]) continue;
              ++evals;
              const double d2 = D.dist2(qz);
              if (d2 < best[at]) best[at] = d2, best_face[at] = f;
            }
          }
        }
      }
      evaluations[l] = evals;
      float* out = band.value.data() + l * kBandLeafVoxels;
      for (std::size_t at = 0; at < kBandLeafVoxels; ++at) {
        if (best_face[at] == kNoCorner) {
          out[at] = std::numeric_limits<float>::infinity();  // outside the band
          continue;
        }
        ++active[l];
        float v = static_cast<float>(std::sqrt(best[at]) * voxel);
        if (normals) {
          const P3 q{static_cast<double>(org[0] + static_cast<int32_t>(at >> 6)),
                     static_cast<double>(org[1] + static_cast<int32_t>((at >> 3) & 7)),
                     static_cast<double>(org[2] + static_cast<int32_t>(at & 7))};
          const uint32_t f = best_face[at];
          // Only the face's corners (the rest of index_face is not needed).
          const TrianglePoint tp = closest_point_on_triangle(q, index_corner(m, f, 0, o, inv), index_corner(m, f, 1, o, inv),
                                                             index_corner(m, f, 2, o, inv));
          if (inside_of(m, *normals, f, q, tp)) v = -v, ++inside[l];
        }
        out[at] = v;
      }
    }
  });
  // A face's grown box may reach a leaf none of whose voxels is within the band: such a leaf
  // is dropped (left to the grid's tiles), since a leaf's inactive voxels take their sign from
  // its active ones.
  std::size_t kept = 0;
  for (std::size_t l = 0; l < nleaves; ++l) {
    band.active_voxels += active[l];
    band.inside_voxels += inside[l];
    band.distance_evaluations += evaluations[l];
    if (active[l] == 0) continue;
    if (kept != l) {
      band.leaf[kept] = band.leaf[l];
      std::copy_n(band.value.begin() + static_cast<std::ptrdiff_t>(l * kBandLeafVoxels), kBandLeafVoxels,
                  band.value.begin() + static_cast<std::ptrdiff_t>(kept * kBandLeafVoxels));
    }
    ++kept;
  }
  band.leaf.resize(kept);
  band.value.resize(kept * kBandLeafVoxels);
  return band;
}

}  // namespace lode::kernels
