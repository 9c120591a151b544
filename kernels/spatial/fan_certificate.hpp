// An exact certificate that the faces around one vertex meet each other properly (only at the
// vertex or along a shared edge), so that the self-intersection checks can skip the pairs of
// mesh neighbours through it, which are most of their candidates. A test of this project, not
// from the papers; the predicates are Shewchuk-style filtered orientations (predicates.hpp).
//
// The faces at s certify when: they form one closed cycle of distinct neighbours (each neighbour
// follows s in exactly one face and precedes it in exactly one); dropping the coordinate axis
// nearest to their summed normal, every face (s, a, b) projects with one and the same nonzero
// orientation (orient2d, exact); and the projected sectors from s cover the ray from s along
// the first kept axis exactly once (raw coordinate comparisons, half-open sectors). The sectors
// then tile the plane around s without overlapping, so two faces of the fan can only meet where
// their projections do, at s or along a shared edge, where each projection is one-to-one.
#pragma once

#include <cstdint>

#include "kernels/core/mesh_view.hpp"

namespace lode::kernels {

/// Fans larger than this are not certified (their pairs simply get the exact test).
inline constexpr uint32_t kMaxCertifiedFan = 24;

/// na[i], nb[i]: the two other vertices of the i-th face at s, in that face's cyclic order after
/// s, for every face incident to s (k of them). Degenerate, open, pinched or folded fans fail.
[[nodiscard]] bool fan_certified(const MeshView& m, uint32_t s, const uint32_t* na, const uint32_t* nb,
                                 uint32_t k) noexcept;

}  // namespace lode::kernels
