// Control polylines: the owning buffers that the polyline preprocessing kernels (stage 1 of the
// update pipeline, Li et al. 2021, "Local dynamic updating method of orebody model", sections 2.1
// and 2.3 step 1) pass from one step to the next and finally to the engine. Besides the flat
// polyline arrays they carry what later stages need and a plain PolylinesView cannot say: which
// points are key nodes (to be reproduced exactly on the mesh), which points are the same crossing
// node shared by several polylines, and which input polyline each output polyline came from.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "kernels/core/mesh_view.hpp"

namespace lode::kernels {

inline constexpr uint32_t kNoNode = 0xffffffffu;

/// Why a point is a key node: bits of ControlPolylines::key_kind.
enum KeyKind : uint8_t {
  kKeyEnd = 1,       ///< first or last point of an open polyline
  kKeyCorner = 2,    ///< the polyline turns there by more than the corner angle
  kKeyCrossing = 4,  ///< shared with another polyline (or another part of the same one)
};

struct ControlPolylines {
  std::vector<double> x, y, z;          ///< points, world coordinates
  std::vector<uint32_t> start{0};       ///< polyline i is points [start[i], start[i+1]); size num_polylines + 1
  std::vector<uint8_t> closed;          ///< per polyline: 1 = closed loop (last point joins the first; not repeated)
  std::vector<uint8_t> key;             ///< per point: 1 = key node (end point, corner or crossing), 0 = not
  std::vector<uint8_t> key_kind;        ///< per point: KeyKind bits saying why it is a key node (0 = not one)
  std::vector<uint32_t> node;           ///< per point: node id in [0, num_nodes); crossing nodes with bit-identical
                                        ///< coordinates share one id, every other point has its own
  std::vector<uint32_t> source;         ///< per polyline: index of the input polyline it came from
  uint32_t num_nodes = 0;

  [[nodiscard]] std::size_t num_polylines() const noexcept { return closed.size(); }
  [[nodiscard]] std::size_t num_points() const noexcept { return x.size(); }
  [[nodiscard]] PolylinesView view() const noexcept { return {x, y, z, start, closed}; }
};

/// Copies a polyline set into ControlPolylines: source[i] = i, the end points of open polylines
/// flagged kKeyEnd, node ids numbered. Precondition (assert): `in` is well formed (start has
/// num_polylines + 1 non-decreasing entries from 0 to num_points, x/y/z the same size), or is
/// entirely empty (no start entries at all, which reads as no polylines).
ControlPolylines make_control_polylines(const PolylinesView& in);

/// Recomputes `key` from `key_kind` and numbers `node`: points flagged kKeyCrossing with
/// bit-identical coordinates share one id; ids are given in order of first appearance.
/// Every kernel here calls it on its output; call it after editing flags or points by hand.
void number_nodes(ControlPolylines& p);

/// Whether a line turning from segment u (a -> b) into segment w (b -> c) goes straight back:
/// the two point back at each other and the sine of the turn is below 1e-9, so they overlap
/// and no surface holds both. The update refuses such a line; `lode section` removes the point.
inline bool turns_straight_back(double ux, double uy, double uz, double wx, double wy, double wz) {
  if (!(ux * wx + uy * wy + uz * wz < 0)) return false;
  const double cx = uy * wz - uz * wy, cy = uz * wx - ux * wz, cz = ux * wy - uy * wx;
  const double uu = ux * ux + uy * uy + uz * uz, ww = wx * wx + wy * wy + wz * wz;
  return cx * cx + cy * cy + cz * cz <= 1e-18 * uu * ww;
}

/// A copy of p without the polylines flagged non-zero in `drop` (one flag per polyline), node
/// ids renumbered.
ControlPolylines without_polylines(const ControlPolylines& p, const std::vector<uint8_t>& drop);

/// Asserts (debug builds) that the arrays are consistent; true when they are. A view with no
/// start entries and no points is a valid empty set.
bool well_formed(const PolylinesView& in);

}  // namespace lode::kernels
