// `lode section`: the polylines where planes cut a mesh (closed loops where the mesh is closed,
// open lines at its borders), optionally pushed out or in within their plane and resampled.
// Geologists cut sections, edit them and update the wireframe back from them; the tests make
// their edits of any mesh this way. Kernel: kernels/polyline/plane_section.hpp.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <vector>

#include "lode/control.hpp"
#include "lode/mesh.hpp"

namespace lode {

struct SectionPlane {
  std::array<double, 3> point{0, 0, 0};
  std::array<double, 3> normal{0, 0, 1};  ///< any non-zero length
};

struct SectionParams {
  /// An axis-aligned plane: axis 0, 1 or 2 (x, y, z) at `at`, a fraction of the mesh's extent
  /// along it (0: its minimum, 1: its maximum). Used when `plane` is unset.
  int axis = -1;
  double at = 0.5;
  /// A plane through a point with a normal (model units); overrides axis/at.
  std::optional<SectionPlane> plane;
  /// > 0: a series of parallel planes `spacing` apart (model units) through the first plane,
  /// every one that falls strictly inside the mesh's extent along the normal.
  double spacing = 0;
  /// Pushes each line within its plane along the outward in-plane normal by this distance
  /// (model units; negative: inward).
  double offset = 0;
  /// > 0: resample each line at this arc-length step (model units), after the offset.
  double step = 0;
  RunControl control;
};

struct SectionReport {
  std::size_t planes = 0, planes_cutting = 0;
  std::size_t polylines = 0, loops = 0, open_lines = 0, points = 0;
  std::size_t faces_cut = 0, branching_nodes = 0;
  /// Closed lines the offset took away: pushed in farther than they are wide (they would come
  /// out empty or turned inside out).
  std::size_t vanished = 0;
  std::vector<double> plane_offsets;  ///< each plane's signed position along the normal (model units)
  Timings timings_s;
};

struct SectionResult {
  Polylines lines;
  SectionReport report;
};

/// Throws InvalidInput for an unusable mesh or parameters, or when no plane cuts the mesh.
SectionResult section(const Mesh& mesh, const SectionParams& params);

}  // namespace lode
