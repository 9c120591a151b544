// OpenVDB-backed surfaces; see level_set.hpp.
#include "kernels/field/level_set.hpp"

#include <openvdb/openvdb.h>
#include <openvdb/tools/SignedFloodFill.h>
#include <openvdb/tools/VolumeToMesh.h>
#include <openvdb/tree/LeafManager.h>
#include <tbb/parallel_for.h>

#include <chrono>
#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>

#include "kernels/core/parallel.hpp"
#include "kernels/field/band_distance.hpp"
#include "kernels/field/winding.hpp"

namespace lode::kernels {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

void init_openvdb() {
  static std::once_flag once;
  std::call_once(once, [] { openvdb::initialize(); });
}

// Values within a twentieth of a voxel of zero are pushed out to that distance (keeping their
// sign): the iso-surface then crosses cell edges away from grid nodes, and volumeToMesh does not
// emit the needle triangles it makes where the surface grazes a node. The surface moves by at
// most voxel / 20.
void keep_off_nodes(openvdb::FloatGrid& grid) {
  const float eps = static_cast<float>(grid.voxelSize()[0] / 20.0);
  openvdb::tree::LeafManager<openvdb::FloatTree> leaves(grid.tree());
  leaves.foreach([eps](openvdb::FloatTree::LeafNodeType& leaf, std::size_t) {
    for (auto it = leaf.beginValueOn(); it; ++it) {
      const float v = it.getValue();
      if (std::fabs(v) < eps) it.setValue(v < 0 ? -eps : eps);
    }
  });
}

// Extracts the zero level of a signed grid; quads split along their shorter diagonal.
void extract(openvdb::FloatGrid& grid, const std::array<double, 3>& o, FieldSurface& out) {
  keep_off_nodes(grid);
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> tris;
  std::vector<openvdb::Vec4I> quads;
  openvdb::tools::volumeToMesh(grid, points, tris, quads, 0.0, 0.0, true);
  // Copied and split in parallel, each element at its own place (the same arrays as a loop).
  out.x.resize(points.size()), out.y.resize(points.size()), out.z.resize(points.size());
  parallel_blocks(points.size(), 16384, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t i = lo; i < hi; ++i) {
      out.x[i] = o[0] + static_cast<double>(points[i].x());
      out.y[i] = o[1] + static_cast<double>(points[i].y());
      out.z[i] = o[2] + static_cast<double>(points[i].z());
    }
  });
  auto d2 = [&](uint32_t a, uint32_t b) {
    const double dx = out.x[a] - out.x[b], dy = out.y[a] - out.y[b], dz = out.z[a] - out.z[b];
    return dx * dx + dy * dy + dz * dz;
  };
  // volumeToMesh orients faces with the normal toward increasing values (outward for a level set
  // negative inside) but in clockwise order; Lode's faces are counter-clockwise from outside.
  // Quads are split along their shorter diagonal.
  const std::size_t nt = tris.size();
  out.tri.resize(3 * (nt + 2 * quads.size()));
  parallel_blocks(nt, 16384, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t i = lo; i < hi; ++i) {
      const auto& t = tris[i];
      uint32_t* w = &out.tri[3 * i];
      w[0] = t[0], w[1] = t[2], w[2] = t[1];
    }
  });
  parallel_blocks(quads.size(), 16384, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t i = lo; i < hi; ++i) {
      const auto& q = quads[i];
      uint32_t* w = &out.tri[3 * nt + 6 * i];
      if (d2(q[0], q[2]) <= d2(q[1], q[3])) {
        w[0] = q[0], w[1] = q[2], w[2] = q[1], w[3] = q[0], w[4] = q[3], w[5] = q[2];
      } else {
        w[0] = q[0], w[1] = q[3], w[2] = q[1], w[3] = q[1], w[4] = q[3], w[5] = q[2];
      }
    }
  });
}

// Signs of the inactive voxels of a distance band's leaves (all at least half_width voxels from
// the input). Two 6-neighbours both farther than half a voxel from the surface are on the same
// side of it (a surface crossing the segment between them passes within half a voxel of one),
// so every inactive voxel shares the sign of its inactive neighbours and of its active ones
// (at least half_width - 1 > 0.5 voxel away): each connected set of inactive voxels in a leaf
// takes the sign of an active voxel it touches, and it touches one (it is not the whole leaf,
// which has active voxels). OpenVDB's signedFloodFill guesses these signs from the scan order
// inside the leaf, which is wrong where a leaf holds inactive voxels on both sides of a thin
// band; it is left the tiles between leaves only.
void sign_inactive_voxels(openvdb::FloatGrid& grid, float background) {
  openvdb::tree::LeafManager<openvdb::FloatTree> leaves(grid.tree());
  leaves.foreach([background](openvdb::FloatTree::LeafNodeType& leaf, std::size_t) {
    using Leaf = openvdb::FloatTree::LeafNodeType;
    const auto& mask = leaf.getValueMask();
    if (mask.isOn()) return;
    std::array<int8_t, Leaf::SIZE> side{};  // 0 unknown, 1 outside, -1 inside
    std::array<openvdb::Index, Leaf::SIZE> queue{};
    std::size_t head = 0, tail = 0;
    const auto neighbours = [](openvdb::Index i, auto&& f) {
      const openvdb::Index x = i >> 6, y = (i >> 3) & 7, z = i & 7;
      if (x > 0) f(i - 64);
      if (x < 7) f(i + 64);
      if (y > 0) f(i - 8);
      if (y < 7) f(i + 8);
      if (z > 0) f(i - 1);
      if (z < 7) f(i + 1);
    };
    for (openvdb::Index i = 0; i < Leaf::SIZE; ++i) {
      if (mask.isOn(i)) continue;
      neighbours(i, [&](openvdb::Index j) {
        if (side[i] == 0 && mask.isOn(j)) side[i] = leaf.getValue(j) < 0 ? -1 : 1;
      });
      if (side[i] != 0) queue[tail++] = i;
    }
    while (head < tail) {
      const openvdb::Index i = queue[head++];
      neighbours(i, [&](openvdb::Index j) {
        if (!mask.isOn(j) && side[j] == 0) side[j] = side[i], queue[tail++] = j;
      });
    }
    for (openvdb::Index i = 0; i < Leaf::SIZE; ++i)
      if (!mask.isOn(i)) leaf.setValueOnly(i, side[i] < 0 ? -background : background);
  });
  // Tiles between leaves: from the leaves' corner values (minLevel 1 leaves the leaves alone).
  openvdb::tools::signedFloodFill(grid.tree(), true, 1, 1);
}

// Signs of the band's voxels from generalized winding numbers (any triangle soup). The
// expensive part is the inside test (a winding number sums exact solid angles of many faces
// near the surface), so it is asked only where the sign can change between
// neighbours. Two 6-neighbour voxels both farther than half a voxel from the input cannot have
// the surface between them (a surface crossing the segment joining their centres passes within
// half a voxel of one of them); the band's distances are exact, and "far" is taken at one voxel,
// twice that, for margin. Each connected region of such "far" voxels inside a leaf shares one
// sign: it is asked once, at the region's voxel farthest from the surface (where the test is
// most clear-cut). Voxels within one voxel of the input are asked one by one. Pass 1 lists the
// points per leaf, one batch answers them all, pass 2 applies the signs; leaves are
// independent, so the grid is the same whatever the threads.
void sign_by_winding(openvdb::FloatGrid& grid, const MeshView& m, const std::array<double, 3>& o, double voxel,
                     FieldSurface& out) {
  using Leaf = openvdb::FloatTree::LeafNodeType;
  const openvdb::math::Transform::Ptr xform = grid.transformPtr();
  openvdb::tree::LeafManager<openvdb::FloatTree> leaves(grid.tree());
  const std::size_t nleaves = leaves.leafCount();
  const float far = static_cast<float>(voxel);
  constexpr openvdb::Index kN = Leaf::SIZE, kDim = Leaf::DIM;
  struct LeafQueries {
    std::vector<openvdb::Index> at;   // voxel offsets asked, in order
    std::vector<uint16_t> answer;     // per active voxel in value-on order: index into `at`
  };
  std::vector<LeafQueries> lq(nleaves);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nleaves, 4), [&](const tbb::blocked_range<std::size_t>& r) {
    std::array<openvdb::Index, kN> parent{};
    std::array<uint16_t, kN> asked{};
    auto find = [&](openvdb::Index i) {
      while (parent[i] != i) i = parent[i] = parent[parent[i]];
      return i;
    };
    for (std::size_t li = r.begin(); li < r.end(); ++li) {
      Leaf& leaf = leaves.leaf(li);
      const auto& mask = leaf.getValueMask();
      auto is_far = [&](openvdb::Index i) { return mask.isOn(i) && leaf.getValue(i) > far; };
      for (openvdb::Index i = 0; i < kN; ++i) parent[i] = i, asked[i] = UINT16_MAX;
      // Union far voxels with their +x, +y, +z neighbours in the leaf (offset = x*64 + y*8 + z).
      for (openvdb::Index i = 0; i < kN; ++i) {
        if (!is_far(i)) continue;
        const openvdb::Index x = i >> 6, y = (i >> 3) & 7, z = i & 7;
        for (const openvdb::Index j : {x + 1 < kDim ? i + 64 : kN, y + 1 < kDim ? i + 8 : kN, z + 1 < kDim ? i + 1 : kN}) {
          if (j == kN || !is_far(j)) continue;
          const openvdb::Index a = find(i), b = find(j);
          if (a == b) continue;
          // Keep as root the voxel farther from the surface (ties: the lower offset) so the root
          // is the region's test point, whatever the union order.
          const float va = leaf.getValue(a), vb = leaf.getValue(b);
          if (va > vb || (va == vb && a < b)) parent[b] = a; else parent[a] = b;
        }
      }
      LeafQueries& q = lq[li];
      for (auto it = leaf.beginValueOn(); it; ++it) {
        const openvdb::Index i = it.pos();
        const openvdb::Index at = is_far(i) ? find(i) : i;
        if (asked[at] == UINT16_MAX) asked[at] = static_cast<uint16_t>(q.at.size()), q.at.push_back(at);
        q.answer.push_back(asked[at]);
      }
    }
  });
  std::vector<std::size_t> first(nleaves + 1, 0);
  for (std::size_t li = 0; li < nleaves; ++li) first[li + 1] = first[li] + lq[li].at.size();
  const std::size_t nq = first[nleaves];
  std::vector<double> qx(nq), qy(nq), qz(nq);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nleaves, 16), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t li = r.begin(); li < r.end(); ++li)
      for (std::size_t k = 0; k < lq[li].at.size(); ++k) {
        const openvdb::Vec3d w = xform->indexToWorld(leaves.leaf(li).offsetToGlobalCoord(lq[li].at[k]));
        qx[first[li] + k] = w.x(), qy[first[li] + k] = w.y(), qz[first[li] + k] = w.z();
      }
  });
  std::vector<uint8_t> inside_at(nq, 0);
  {
    // Generalized winding number >= 1/2. A coarse evaluation first (dipoles from 1.25 cluster
    // radii, against 2 for the exact pass: far fewer faces summed exactly); only a value it
    // leaves near the threshold is evaluated again at full accuracy. On a closed surface w is ~0
    // or ~1, so the second pass is for the truly ambiguous points of a defective input.
    constexpr double kCoarseBeta = 1.25, kCoarseMargin = 0.3;
    const WindingTree tree(m, o);
    parallel_blocks(nq, 256, [&](std::size_t lo, std::size_t hi) {
      for (std::size_t i = lo; i < hi; ++i) {
        const std::array<double, 3> q{qx[i], qy[i], qz[i]};
        double wn = tree.winding(q, kCoarseBeta);
        if (std::abs(wn - 0.5) < kCoarseMargin) wn = tree.winding(q);
        inside_at[i] = wn >= 0.5 ? 1 : 0;
      }
    });
  }
  std::vector<std::size_t> inside_count(nleaves, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nleaves, 16), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t li = r.begin(); li < r.end(); ++li) {
      std::size_t k = 0;
      for (auto it = leaves.leaf(li).beginValueOn(); it; ++it, ++k)
        if (inside_at[first[li] + lq[li].answer[k]]) {
          it.setValue(-it.getValue());
          ++inside_count[li];
        }
    }
  });
  out.winding_evaluations = nq;
  out.sign_tests = nq;
  for (std::size_t i = 0; i < nleaves; ++i) out.inside_voxels += inside_count[i];
}

}  // namespace

FieldSurface level_set_surface(const MeshView& m, const std::array<double, 3>& o, double voxel, double half_width,
                               const PseudoNormals* normals, const Checkpoint* checkpoint) {
  init_openvdb();
  FieldSurface out;
  const auto t0 = Clock::now();
  // 1.75 voxels at least: the signs of the voxels beyond the band come from band voxels at
  // least half_width - 1 voxels from the input (sign_inactive_voxels), which must exceed half a
  // voxel; and every cell the surface crosses has its corners within sqrt(3) voxels of it, so
  // within the band, where the distances are exact.
  half_width = std::max(half_width, 1.75);
  auto xform = openvdb::math::Transform::createLinearTransform(voxel);
  // The band's exact distances (and, for a valid closed surface, signs), leaf by leaf, become
  // the grid's leaves; voxels outside the band stay inactive at the background.
  const DistanceBand band = band_distance(m, o, voxel, half_width, normals, checkpoint);
  using Leaf = openvdb::FloatTree::LeafNodeType;
  static_assert(Leaf::SIZE == kBandLeafVoxels && Leaf::DIM == kBandLeafDim);
  const auto background = static_cast<float>(voxel * half_width);
  openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(background);
  grid->setTransform(xform);
  {
    std::vector<std::unique_ptr<Leaf>> made(band.leaf.size());
    parallel_blocks(made.size(), 64, [&](std::size_t lo, std::size_t hi) {
      for (std::size_t l = lo; l < hi; ++l) {
        const auto& c = band.leaf[l];
        auto leaf = std::make_unique<Leaf>(openvdb::Coord(c[0], c[1], c[2]), background, false);
        const float* v = band.value.data() + l * kBandLeafVoxels;
        for (openvdb::Index i = 0; i < Leaf::SIZE; ++i)
          if (std::isfinite(v[i])) leaf->setValueOn(i, v[i]);
        made[l] = std::move(leaf);
      }
    });
    for (auto& leaf : made) grid->tree().addLeaf(leaf.release());  // the tree owns it now
  }
  out.distance_s = since(t0);
  const auto t1 = Clock::now();
  out.active_voxels = band.active_voxels;
  if (normals) {
    out.sign_tests = band.active_voxels;
    out.inside_voxels = band.inside_voxels;
  } else {
    sign_by_winding(*grid, m, o, voxel, out);
  }
  grid->setGridClass(openvdb::GRID_LEVEL_SET);
  // The background beyond the band was "outside" everywhere; inside the body it must be inside.
  sign_inactive_voxels(*grid, background);
  out.sign_s = since(t1);

  const auto t2 = Clock::now();
  extract(*grid, o, out);  // volumeToMesh gives the transform's world positions: the local frame
  out.extract_s = since(t2);
  return out;
}

FieldSurface implicit_surface(const FieldBatch& field, std::span<const std::array<double, 3>> seeds,
                              const std::array<double, 3>& o, double voxel, int half_width, std::size_t max_voxels) {
  init_openvdb();
  FieldSurface out;
  const auto t0 = Clock::now();
  auto xform = openvdb::math::Transform::createLinearTransform(voxel);
  const float background = static_cast<float>(voxel * (half_width + 1));
  openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(background);
  grid->setTransform(xform);
  auto acc = grid->getAccessor();
  // Front: voxels to evaluate. Start around the seeds; every evaluated voxel whose value is
  // within the band adds its unevaluated 6-neighbours, so the band follows the zero crossing.
  // The field need not be a distance: where it is steep, the sign can flip between two
  // neighbours both outside the band. Both ends of every such crossing then add their whole
  // 26-neighbourhood, so each cell the extraction builds around a sign change has all eight
  // corners evaluated (never a flood-filled guess, which would open holes in the surface).
  std::vector<openvdb::Coord> front;
  openvdb::BoolGrid::Ptr seen = openvdb::BoolGrid::create(false);
  auto seen_acc = seen->getAccessor();
  auto queue = [&](const openvdb::Coord& n, std::vector<openvdb::Coord>& to) {
    if (!seen_acc.getValue(n)) seen_acc.setValue(n, true), to.push_back(n);
  };
  for (const auto& s : seeds) {
    const openvdb::Coord c = xform->worldToIndexCellCentered(openvdb::Vec3d(s[0], s[1], s[2]));
    for (int dx = -half_width; dx <= half_width; ++dx)
      for (int dy = -half_width; dy <= half_width; ++dy)
        for (int dz = -half_width; dz <= half_width; ++dz) queue(c.offsetBy(dx, dy, dz), front);
  }
  const double band = voxel * (half_width + 0.5);
  std::size_t evaluated = 0;
  std::vector<double> xs, ys, zs, vals;
  std::vector<float> stored;
  std::vector<openvdb::Coord> next;
  while (!front.empty()) {
    if (evaluated >= max_voxels) {
      out.complete = false;
      break;
    }
    const std::size_t n = front.size();
    xs.resize(n), ys.resize(n), zs.resize(n), vals.resize(n), stored.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const openvdb::Vec3d w = xform->indexToWorld(front[i]);
      xs[i] = w.x(), ys[i] = w.y(), zs[i] = w.z();
    }
    constexpr std::size_t kBatch = 256;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kBatch), [&](const tbb::blocked_range<std::size_t>& r) {
      const std::size_t b = r.begin(), len = r.end() - r.begin();
      field(std::span(xs).subspan(b, len), std::span(ys).subspan(b, len), std::span(zs).subspan(b, len),
            std::span(vals).subspan(b, len));
    });
    evaluated += n;
    for (std::size_t i = 0; i < n; ++i) {
      stored[i] = std::isfinite(vals[i]) ? static_cast<float>(std::clamp(vals[i], -static_cast<double>(background),
                                                                         static_cast<double>(background)))
                                         : background;
      acc.setValue(front[i], stored[i]);
    }
    next.clear();
    auto add26 = [&](const openvdb::Coord& c) {
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz)
            if (dx != 0 || dy != 0 || dz != 0) queue(c.offsetBy(dx, dy, dz), next);
    };
    for (std::size_t i = 0; i < n; ++i) {
      const bool inside = stored[i] < 0;
      bool crossing = false;
      for (int axis = 0; axis < 3; ++axis)
        for (int sgn : {-1, 1}) {
          openvdb::Coord nb = front[i];
          nb[axis] += sgn;
          float v;
          if (acc.probeValue(nb, v) && (v < 0) != inside) {
            crossing = true;
            if (std::fabs(v) > band) add26(nb);  // the far end of a steep crossing
          }
        }
      if (crossing) {
        add26(front[i]);
      } else if (std::fabs(vals[i]) <= band) {
        for (int axis = 0; axis < 3; ++axis)
          for (int sgn : {-1, 1}) {
            openvdb::Coord nb = front[i];
            nb[axis] += sgn;
            queue(nb, next);
          }
      }
    }
    front.swap(next);
  }
  // Inactive voxels take the sign of the band they border (a signed flood fill of the tree), so
  // the inside beyond the band does not read as outside.
  grid->setGridClass(openvdb::GRID_LEVEL_SET);
  openvdb::tools::signedFloodFill(grid->tree());
  out.active_voxels = grid->activeVoxelCount();
  out.distance_s = since(t0);
  const auto t2 = Clock::now();
  extract(*grid, o, out);
  out.extract_s = since(t2);
  return out;
}

}  // namespace lode::kernels
