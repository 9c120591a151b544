// Exact narrow-band distance of a triangle soup on a sparse grid of 8^3 leaves, the first step of
// Li et al. 2021 section 2.2 (the input resampled through a distance field) done without
// OpenVDB's meshToVolume: that one flood-fills a polygon-index grid per thread and merges them,
// 2.6-3.2 s for a million small faces here, while their band has only 1.4 million voxels.
//
// Method: every face lists the leaves its box grown by the band meets; the (leaf, face) pairs are
// sorted by leaf; each leaf then computes, on its own dense 8^3 block, the exact squared
// distance of every voxel centre of a face's grown box to that face (Ericson's closest point on
// a triangle, in double), keeping the least (ties: the lowest face id, faces being visited in id
// order). Leaves are independent, so the values are the same bits with any thread count.
//
// Sign (optional): where the caller passes the surface's angle-weighted pseudo-normals (a closed,
// manifold, consistently oriented surface free of self-intersections; Baerentzen & Aanaes 2005),
// the feature (face, edge or vertex) of each voxel's closest point decides its side, at no further
// query: the closest face is already known. Otherwise the band stays unsigned (a winding number
// decides, see level_set.cpp).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "kernels/core/checkpoint.hpp"
#include "kernels/core/huge_page_allocator.hpp"
#include "kernels/core/mesh_view.hpp"
#include "kernels/spatial/signed_distance.hpp"

namespace lode::kernels {

/// Voxels of one leaf: OpenVDB's leaf layout, offset = x * 64 + y * 8 + z of the voxel's
/// coordinates inside the leaf.
constexpr std::size_t kBandLeafDim = 8, kBandLeafVoxels = 512;

struct DistanceBand {
  /// Index coordinates of each leaf's first voxel (multiples of 8), in increasing (x, y, z);
  /// only leaves with at least one voxel in the band.
  std::vector<std::array<int32_t, 3>> leaf;
  /// kBandLeafVoxels per leaf: distance in model units (negative inside when signed) for a voxel
  /// within the band, +infinity for one outside it.
  /// (Huge pages, and not zeroed first: every entry is written by the leaf's own pass.)
  std::vector<float, HugePageNoInitAllocator<float>> value;
  std::size_t active_voxels = 0, inside_voxels = 0;
  std::size_t leaf_face_pairs = 0;        ///< (leaf, face) pairs visited
  std::size_t distance_evaluations = 0;   ///< point-triangle distances computed
};

/// Voxel centres at index coordinates (i, j, k) sit at origin + voxel * (i, j, k) (world). The band
/// holds the voxels closer than `half_width` voxels to some face. `normals`: null for an unsigned
/// band, else pseudo-normals of `mesh` (build_pseudo_normals). Preconditions: voxel > 0,
/// half_width >= 1, the mesh within 2^23 voxels of the origin, face ids in range. `checkpoint`:
/// polled per block of faces and per leaf, told the fraction of the leaves done.
DistanceBand band_distance(const MeshView& mesh, const std::array<double, 3>& origin, double voxel, double half_width,
                           const PseudoNormals* normals = nullptr, const Checkpoint* checkpoint = nullptr);

}  // namespace lode::kernels
