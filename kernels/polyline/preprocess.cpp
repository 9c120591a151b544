// The polyline preprocessing stage; see preprocess.hpp.
#include "kernels/polyline/preprocess.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <utility>

#include "kernels/polyline/resample.hpp"
#include "kernels/polyline/simplify.hpp"

namespace lode::kernels {

PreprocessResult preprocess_polylines(const PolylinesView& in, const PreprocessParams& params) {
  assert(well_formed(in));
  assert(params.repeat_tolerance >= 0 && std::isfinite(params.repeat_tolerance));
  assert(std::isfinite(params.crossing_tolerance) && std::isfinite(params.simplify_tolerance));
  assert(params.sample_interval >= 0 && std::isfinite(params.sample_interval));
  PreprocessResult result;
  PreprocessReport& rep = result.report;
  rep.input_polylines = in.num_polylines();
  rep.input_points = in.num_points();

  ControlPolylines lines = make_control_polylines(in);
  {
    RepeatsResult r = remove_repeats(lines, 0.0);
    rep.repeated_points_removed += r.points_removed;
    rep.degenerate = std::move(r.degenerate);
    lines = std::move(r.lines);
  }
  {
    DedupeResult r = remove_duplicate_polylines(lines);
    rep.duplicates = std::move(r.duplicates);
    lines = std::move(r.lines);
  }
  if (params.repeat_tolerance > 0) {
    RepeatsResult r = remove_repeats(lines, params.repeat_tolerance);
    rep.repeated_points_removed += r.points_removed;
    rep.degenerate.insert(rep.degenerate.end(), r.degenerate.begin(), r.degenerate.end());
    lines = std::move(r.lines);
  }
  // A closed line whose every point lies within the crossing tolerance of its first one is a
  // point at the scale where lines are joined (a section through a bump a few centimetres wide):
  // joined with a line beside it, it would pinch that line into a spike doubling back on itself,
  // which the update refuses. It goes, as degenerate. (The soak found a 2 cm loop inside a
  // 1.5 m one at a tolerance of 0.4 m.)
  if (params.crossing_tolerance > 0) {
    std::vector<uint8_t> tiny(lines.num_polylines(), 0);
    bool any = false;
    const double t2 = params.crossing_tolerance * params.crossing_tolerance;
    for (uint32_t l = 0; l < lines.num_polylines(); ++l) {
      if (!lines.closed[l]) continue;
      const uint32_t b = lines.start[l], e = lines.start[l + 1];
      bool within = true;
      for (uint32_t i = b + 1; i < e && within; ++i) {
        const double dx = lines.x[i] - lines.x[b], dy = lines.y[i] - lines.y[b], dz = lines.z[i] - lines.z[b];
        within = dx * dx + dy * dy + dz * dz <= t2;
      }
      if (within) tiny[l] = 1, any = true;
    }
    if (any) {
      for (uint32_t l = 0; l < lines.num_polylines(); ++l)
        if (tiny[l]) rep.degenerate.push_back(lines.source[l]);
      lines = without_polylines(lines, tiny);
    }
  }
  rep.duplicate_polylines_removed = rep.duplicates.size();
  rep.degenerate_polylines_dropped = rep.degenerate.size();
  rep.corners = mark_key_nodes(lines, params.corner_angle_deg);

  if (params.crossing_tolerance >= 0) {
    rep.crossings = find_crossings(lines.view(), params.crossing_tolerance);
    InsertResult r = insert_crossing_nodes(lines, rep.crossings, params.crossing_tolerance);
    rep.crossing_points_inserted = r.points_inserted;
    rep.crossing_points_snapped = r.points_snapped;
    lines = std::move(r.lines);
  }
  if (params.simplify_tolerance > 0) {
    SimplifyResult r = simplify_keep_keys(lines, params.simplify_tolerance);
    rep.simplified_points_removed = r.points_removed;
    lines = std::move(r.lines);
  }
  if (params.sample_interval > 0) {
    ResampleResult r = resample_keep_keys(lines, params.sample_interval);
    rep.resampled_points_added = r.points_added;
    lines = std::move(r.lines);
  }

  assign_crossing_nodes(lines, rep.crossings);
  uint32_t groups = 0;
  for (Crossing& c : rep.crossings) {
    c.source_a = lines.source[c.a];
    c.source_b = lines.source[c.b];
    groups = std::max(groups, c.group + 1);
  }
  rep.crossing_groups = groups;
  rep.output_polylines = lines.num_polylines();
  rep.output_points = lines.num_points();
  for (const uint8_t k : lines.key) rep.key_nodes += k;
  result.lines = std::move(lines);
  return result;
}

}  // namespace lode::kernels
