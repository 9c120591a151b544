// `lode view`: a self-contained HTML page that shows an update in 3D: the new mesh coloured by
// its signed displacement from the old one (a diverging scale in model units), the old mesh as a
// translucent ghost, the control polylines and points, and the outline of the region that moved.
// The page carries its meshes as base64 binary buffers (float32 positions relative to a float64
// origin, so mine coordinates keep their digits; uint32 indices; delta-coded and deflated, see
// engine/src/view.cpp) and three.js, which was embedded into Lode at build time from
// viewer/node_modules (pinned by viewer/package-lock.json): it opens from disk in a browser with
// no server and no network. viewer/view.js documents the URL hash (fixed camera, hidden layers)
// and the window.lode object that scripts and tests drive.
//
// Displacement (signed_displacement) is the signed distance of each new vertex to the old
// surface, positive on the side the old faces face (outward on a closed orebody). A new vertex
// at the bits of an old vertex gets exactly 0 without a query; the others get the closest point
// of the Embree index and the sign of the angle-weighted pseudo-normal there.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "lode/control.hpp"
#include "lode/mesh.hpp"
#include "lode/points.hpp"

namespace lode {

/// One set of polylines drawn in the view, with the name its toggle shows.
struct ViewLines {
  std::string name;
  const Polylines* lines = nullptr;
};

struct ViewInput {
  const Mesh* after = nullptr;   ///< required: the mesh drawn, coloured by displacement
  const Mesh* before = nullptr;  ///< optional: the mesh before the operation (the ghost)
  std::vector<ViewLines> lines;  ///< control polylines, boundaries, ...
  const PointSet* points = nullptr;
  /// The operation's report as a JSON object (what --report writes), shown in the panel;
  /// empty for none. Refused with InvalidInput unless it parses as a JSON object.
  std::string report_json;
  std::string title;  ///< page title (e.g. the file names)
  /// The model's length unit, "m" or "ft": the legend, the scale and the report's lengths say it.
  std::string units = "m";
};

struct ViewParams {
  /// The ghost keeps at most this many faces of the old mesh that the new mesh does not share
  /// (shared faces cost one bit each); beyond it they are vertex-clustered down to about this
  /// number. The coloured mesh is never decimated.
  std::size_t ghost_max_faces = 400000;
  /// A vertex counts as moved (ROI outline, counts) when |displacement| exceeds this fraction of
  /// the bounding-box diagonal: rounding of the closest-point distance at mine coordinates is
  /// ~1e-9 m, far below it.
  double moved_fraction = 1e-7;
  RunControl control;
};

struct ViewReport {
  std::size_t vertices = 0, faces = 0;  ///< of the new mesh
  std::size_t vertices_moved = 0;       ///< |displacement| above the moved threshold
  std::size_t vertices_queried = 0;     ///< vertices not bit-identical to an old vertex
  double min_displacement = 0, max_displacement = 0;
  double moved_threshold = 0;
  std::size_t ghost_shared_faces = 0;   ///< old faces also present (same bits) in the new mesh
  std::size_t ghost_faces = 0;          ///< the other old faces, as drawn (after any decimation)
  std::size_t ghost_faces_changed = 0;  ///< the other old faces before decimation
  bool ghost_decimated = false;
  std::size_t outline_segments = 0;     ///< ROI outline edges
  std::size_t bytes = 0;                ///< size of the page
  Timings timings_s;
};

struct ViewResult {
  std::string html;
  ViewReport report;
};

/// Signed displacement of every vertex of `after` from the surface of `before` (see the top of
/// this file); NaN for every vertex when `before` has no faces. Faces of `before` in mixed order
/// are oriented consistently first (closed components outward) so the sign means something.
std::vector<double> signed_displacement(const Mesh& before, const Mesh& after);

/// True when three.js was embedded into this build (viewer/node_modules was present when Lode
/// was built); make_view throws InvalidInput otherwise.
bool view_available() noexcept;

/// The page. Throws InvalidInput for a missing `after`, a mesh with ids out of range, a report
/// that is not a JSON object, or when !view_available().
ViewResult make_view(const ViewInput& input, const ViewParams& params = {});

}  // namespace lode
