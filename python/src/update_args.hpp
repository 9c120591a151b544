// The keyword arguments of lode.update and lode.Model.update: the long options of `lode update`
// with underscores, with its defaults (parsed in one place for both calls).
#pragma once

#include "binding.hpp"

namespace lode::python {

struct UpdateArgs {
  UpdateParams params;
  double reconstruct = 0;  ///< lode.update only: rebuild at this facet side first (0: no)
  CallOptions call;
};

/// Throws InvalidInput naming an unknown keyword or a value of the wrong type. `one_shot`:
/// lode.update, which also takes simplify, simplify_lock_distance and reconstruct.
UpdateArgs update_args(const py::kwargs& kwargs, bool one_shot);

inline constexpr const char* kUpdateKeywords = R"(Keyword arguments (the options of `lode update`, same defaults; model units are metres for
mine coordinates):
  sample=0.0                  sample interval d_sam of the control polylines (0: mean edge length)
  simplify_tolerance=0.001    Douglas-Peucker tolerance of the control polylines, model units
  corner_angle=30.0           turning angle (degrees) that makes a kept corner
  crossing_tolerance=-1.0     lines closer than this (model units) are joined at a shared node, and
                              image crossings on the mesh with larger gaps are refused (negative:
                              join within 2% of the mean edge length, merge every crossing)
  priority=False              a merged node goes onto the line given first
  direction=None              project along (dx, dy, dz) (both senses) instead of closest point
  max_distance=inf            fail when a control point is farther than this (model units)
  rings=8                     ring radius r_def of the deformation neighbourhood
  adaptive_rings=False        grow the rings with the line-to-mesh distance
  adaptive_factor=1.0         extra rings per mean edge length of distance
  energy='laplacian'          or 'bilaplacian'
  weights='cotangent'         or 'uniform'
  snap_fraction=0.15          fraction of the local edge within which points snap to vertices
  self_intersections=True     check (and repair) the ROI for self-intersections
  remesh=True                 remesh the ROI locally before and after the solve
  collapse=True               collapse the needles the embedding makes (the CLI's --no-collapse: False)
  repair_rounds=6             relaxation rounds against self-intersections (0: only report)
  units="m"                   the model's length unit ("m" or "ft"), in the report's keys (max_gap_m)
  threads=0                   TBB threads for this call (0: all cores)
  cancel=None                 a lode.CancelFlag)";

inline constexpr const char* kUpdateDoc = R"(update(mesh, lines, **params) -> (Mesh, dict)

Updates an orebody mesh locally so it passes exactly through new control polylines (`lode update`,
Li et al. 2021): lines is a list of (k, 3) arrays (closed loops end on their first point). Every
control point becomes an output vertex; vertices outside the ROI keep their bits. Returns the new
mesh and the dict `lode update --report` writes. Raises InvalidInput for unusable input and
ConstraintError for control points that cannot be matched.

Also: simplify=1.0 (simplify to this fraction of the faces after updating, lines locked),
simplify_lock_distance=-1.0 (model units; negative: 2 mean edges), reconstruct=0.0 (rebuild at
facet side l_rec first, model units; 0: no).
)";

}  // namespace lode::python
