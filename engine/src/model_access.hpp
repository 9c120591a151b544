// Internal: lets the engine's pipelines that constrain a mesh (update, snap) share the resident
// model's machinery (projection, embedding, ROI, deformation, validation) on control data they
// prepared themselves. Not part of the public API.
#pragma once

#include <vector>

#include "engine/src/stage_clock.hpp"
#include "kernels/polyline/control_polylines.hpp"
#include "lode/update.hpp"

namespace lode {

struct ApplyOptions {
  /// Leave out (and list in left_out, by input polyline index) constraints with a point beyond
  /// params.max_distance instead of failing.
  bool skip_far = false;
  std::vector<uint32_t>* left_out = nullptr;
  /// When set, the input polyline indices involved in embedding conflicts are appended here
  /// before the ConstraintError is thrown (the caller may drop them and try again).
  std::vector<uint32_t>* conflicting = nullptr;
};

struct ModelAccess {
  /// Projects, embeds and deforms `cl` into the model, filling `rep` (timings through `clock`).
  /// Transactional: on any exception the model is unchanged.
  static void apply(Model& model, const kernels::ControlPolylines& cl, const UpdateParams& params,
                    const ApplyOptions& opts, UpdateReport& rep, StageClock& clock, bool input_closed);
  /// A model for one job (snap): its spatial index is built for speed of building rather than
  /// of querying (kernels::SceneBuild::fast_build), as the job asks it few questions.
  static Model one_shot(Mesh mesh);
  static Mesh& mesh(Model& model);
  static double mean_edge(const Model& model);
  static bool closed(const Model& model);
};

}  // namespace lode
