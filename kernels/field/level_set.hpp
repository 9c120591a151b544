// Surfaces through OpenVDB sparse grids (Museth 2013, "VDB: high-resolution sparse volumes with
// dynamic topology"). The only place Lode includes OpenVDB: its headers are heavy, so every grid
// stays behind this interface.
//
//   level_set_surface: a mesh resampled through a signed distance band: exact distances from
//   band_distance.hpp (valid for any triangle soup; about 3x faster than OpenVDB's meshToVolume
//   on a million faces), signs from generalized winding numbers (robust to holes, non-manifold
//   edges and self-intersections, where OpenVDB's own inside/outside flood fill needs a
//   watertight mesh) or, for a valid closed surface, from the pseudo-normal at each voxel's
//   closest point, the zero level extracted by volumeToMesh and its quads split along the
//   shorter diagonal.
//
//   implicit_surface: the zero level of a field given as a function, evaluated only in a narrow
//   band grown from seed points (the band follows the surface as the zero crossing moves), then
//   extracted the same way.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "kernels/core/checkpoint.hpp"
#include "kernels/core/mesh_view.hpp"
#include "kernels/spatial/signed_distance.hpp"

namespace lode::kernels {

struct FieldSurface {
  std::vector<double> x, y, z;  ///< world coordinates
  std::vector<uint32_t> tri;
  std::size_t active_voxels = 0, inside_voxels = 0;
  std::size_t winding_evaluations = 0;  ///< level_set_surface: voxels whose sign took a winding number
  std::size_t sign_tests = 0;           ///< level_set_surface: voxels whose sign was asked (by either test)
  bool complete = true;  ///< implicit_surface: false when max_voxels stopped the band before it closed
  double distance_s = 0, sign_s = 0, extract_s = 0;
};

/// `origin`: the local frame's origin (the float grid works relative to it); `voxel`: grid
/// spacing (model units); `half_width`: band half width in voxels (1.75 at least: smaller is
/// taken as 1.75). `normals`: the mesh's
/// pseudo-normals where it is a closed, manifold, consistently oriented mesh free of
/// self-intersections (exact sign at no extra query); null: generalized winding numbers, right
/// for any triangle soup.
/// `checkpoint`: polled by the distance band (the bulk of the time), told its progress.
FieldSurface level_set_surface(const MeshView& mesh, const std::array<double, 3>& origin, double voxel, double half_width = 3,
                               const PseudoNormals* normals = nullptr, const Checkpoint* checkpoint = nullptr);

/// Zero level of `field` (local coordinates relative to `origin`; negative inside), evaluated in
/// a band of `half_width` voxels grown from `seeds` (local coordinates) until it encloses the zero
/// crossing or `max_voxels` voxels are active. `field` is called in parallel from several threads
/// on batches of points: field(xs, ys, zs, out) fills out[i].
using FieldBatch = std::function<void(std::span<const double>, std::span<const double>, std::span<const double>,
                                      std::span<double>)>;
FieldSurface implicit_surface(const FieldBatch& field, std::span<const std::array<double, 3>> seeds,
                              const std::array<double, 3>& origin, double voxel, int half_width = 2,
                              std::size_t max_voxels = 50'000'000);

}  // namespace lode::kernels
