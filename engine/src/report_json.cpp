// The operations' JSON reports (see report_json.hpp): moved here from the `lode` command so the
// command, the batch runner and the Python module write one report.
#include "engine/src/report_json.hpp"

#include "lode/report.hpp"

namespace lode::reports {

namespace {

Json edge_list(const std::vector<std::pair<uint32_t, uint32_t>>& e) {
  Json j = Json::array();
  for (const auto& [a, b] : e) j.push_back({a, b});
  return j;
}

}  // namespace

Json timings_json(const Timings& t) {
  Json j = Json::object();
  for (const auto& [name, s] : t) j[name] = s;
  return j;
}

bool simplify_has_defects(const CheckReport& c) {
  return c.non_manifold_edges > 0 || c.non_manifold_vertices > 0 || c.degenerate_faces > 0 || c.duplicate_faces > 0 ||
         c.self_intersecting_pairs > 0 || c.flipped_edges > 0;
}

Json check_report_json(const CheckReport& r, const Units& u) {
  Json j;
  j["vertices"] = r.vertices;
  j["faces"] = r.faces;
  j["valid"] = r.valid;
  j["closed"] = r.closed;
  j["manifold"] = r.manifold;
  j["oriented"] = r.oriented;
  j["orientable"] = r.orientable;
  j["outward"] = r.outward;
  j["faces_to_flip"] = r.faces_to_flip;
  j["components"] = r.components;
  j["boundary_loops"] = r.boundary_loops;
  j["border_edges"] = r.border_edges;
  j["non_manifold_edges"] = r.non_manifold_edges;
  j["non_manifold_vertices"] = r.non_manifold_vertices;
  j["flipped_edges"] = r.flipped_edges;
  j["degenerate_faces"] = r.degenerate_faces;
  j["duplicate_faces"] = r.duplicate_faces;
  j["duplicate_vertices"] = r.duplicate_vertices;
  j["unreferenced_vertices"] = r.unreferenced_vertices;
  j["self_intersections_checked"] = r.self_intersections_checked;
  j["self_intersecting_pairs"] = r.self_intersecting_pairs;
  j[u.volume("volume")] = r.volume;
  j[u.volume("signed_volume")] = r.signed_volume;
  j[u.area("area")] = r.area;
  j[u.len("bbox")] = {{"min", r.bbox_min}, {"max", r.bbox_max}};
  j["where"] = {{"border_edges", edge_list(r.border_edge_list)},
                {"non_manifold_edges", edge_list(r.non_manifold_edge_list)},
                {"flipped_edges", edge_list(r.flipped_edge_list)},
                {"non_manifold_vertices", r.non_manifold_vertex_list},
                {"degenerate_faces", r.degenerate_face_list},
                {"duplicate_faces", r.duplicate_face_list},
                {"duplicate_vertices", r.duplicate_vertex_list},
                {"self_intersecting_pairs", edge_list(r.self_intersecting_pair_list)}};
  j["timings_s"] = timings_json(r.timings_s);
  return j;
}

Json update_report_json(const UpdateReport& r, const Units& u) {
  Json j;
  j["input"] = {{"vertices", r.input_vertices}, {"faces", r.input_faces}};
  j["output"] = {{"vertices", r.output_vertices}, {"faces", r.output_faces}};
  j["faces_reoriented"] = r.faces_reoriented;
  j["polylines"] = r.polylines;
  j["input_polylines"] = r.input_polylines;
  j["duplicate_polylines_removed"] = r.duplicate_polylines_removed;
  j["degenerate_polylines_removed"] = r.degenerate_polylines_removed;
  j["repeated_points_removed"] = r.repeated_points_removed;
  j["crossings"] = r.crossings;
  {
    Json merges = Json::array();
    for (const auto& m : r.crossing_merges)
      merges.push_back({{"polyline", m.polyline}, {"segment", m.segment}, {"other_polyline", m.other_polyline},
                        {"other_segment", m.other_segment}, {u.len("at"), {m.at[0], m.at[1], m.at[2]}}, {u.len("gap"), m.gap}});
    j["crossings_merged"] = {{"count", r.crossing_merges.size()}, {u.len("max_gap"), r.max_crossing_gap}, {"list", merges}};
  }
  j["samples"] = r.samples;
  j[u.len("sample_interval")] = r.sample_interval;
  j[u.len("mean_edge_length")] = r.mean_edge_length;
  j["deformation_points"] = r.deformation_points;
  j["chain_vertices"] = r.chain_vertices;
  j["face_splits"] = r.face_splits;
  j["edge_splits"] = r.edge_splits;
  j["snapped_to_vertex"] = r.snapped_to_vertex;
  j["walk_fallbacks"] = r.walk_fallbacks;
  j["rings"] = r.rings;
  j["roi_vertices"] = r.roi_vertices;
  j["roi_components"] = r.roi_components;
  auto hist = [](const AngleHistogram& h) {
    return Json{{"faces", h.faces},
                {"min_angle_deg", h.min_angle_deg},
                {"share_all_angles_at_least_20_deg", h.share_at_least_20()},
                {"histogram_deg", {{"0-5", h.histogram[0]}, {"5-10", h.histogram[1]}, {"10-20", h.histogram[2]},
                                   {"20-30", h.histogram[3]}, {"30-45", h.histogram[4]}, {"45-60", h.histogram[5]}}}};
  };
  j["quality"] = {{"changed_faces_before", hist(r.quality_before)},
                  {"changed_faces_after", hist(r.quality_after)},
                  {"created_faces", hist(r.quality_created)},
                  {"created_below_20_deg_inherited", r.created_below_20_inherited},
                  {"created_below_5_deg_inherited", r.created_below_5_inherited},
                  {"created_share_all_angles_at_least_20_deg_except_inherited", r.created_share_at_least_20_except_inherited()},
                  {"created_below_5_deg_not_inherited", r.created_below_5_not_inherited()},
                  {"moved_faces_made_below_20_deg", r.moved_faces_made_below_20},
                  {"moved_faces_made_below_5_deg", r.moved_faces_made_below_5}};
  j["remesh"] = {{"splits", r.remesh_splits}, {"flips", r.remesh_flips}, {"moves", r.remesh_moves},
                 {"collapses", r.remesh_collapses}, {"apex_snaps", r.remesh_apex_snaps}, {"slides", r.remesh_slides}, {"min_angle_deg_before", r.roi_min_angle_before_deg}, {"min_angle_deg_after", r.roi_min_angle_after_deg}};
  j["energy"] = r.energy;
  j["weights"] = r.weights;
  j["solver"] = r.solver;
  j["deform_s"] = {{"assemble", r.deform_assemble_s}, {"factor", r.deform_factor_s}, {"solve", r.deform_solve_s}};
  j["deform_solver_bytes"] = r.deform_solver_bytes;
  j["vertices_moved"] = r.vertices_moved;
  j[u.len("max_displacement")] = r.max_displacement;
  j[u.len("max_projection_distance")] = r.max_projection_distance;
  j[u.len("max_snap_gap")] = r.max_snap_gap;
  j["snap_ratio"] = r.snap_ratio;
  j[u.volume("volume_before")] = r.volume_before;
  j[u.volume("volume_after")] = r.volume_after;
  j["output_valid"] = {{"valid", r.output_valid},
                       {"closed", r.output_closed},
                       {"manifold", r.output_manifold},
                       {"segments_covered", r.segments_covered},
                       {"self_intersecting_pairs_in_roi", r.self_intersecting_pairs},
                       {"degenerate_faces_in_roi", r.degenerate_faces},
                       {"self_intersections_found", r.self_intersections_found},
                       {"self_intersections_fixed", r.self_intersections_fixed},
                       {"vertices_relaxed", r.vertices_relaxed},
                       {"edges_flipped", r.edges_flipped}};
  if (r.simplified)
    j["simplify"] = {{"faces_before", r.simplify_faces_before}, {"faces_after", r.output_faces},
                     {"locked_vertices", r.simplify_locked_vertices}, {u.len("max_error"), r.simplify_max_error}};
  j["timings_s"] = timings_json(r.timings_s);
  return j;
}

Json snap_report_json(const SnapReport& r, const Units& u) {
  Json j;
  j["input"] = {{"faces", r.input_faces}};
  j["output"] = {{"vertices", r.output_vertices}, {"faces", r.faces_after_clip}};
  j["faces_after_snap"] = r.faces_after_snap;
  j["faces_after_clip"] = r.faces_after_clip;
  j["delta_faces_snap"] = static_cast<long long>(r.faces_after_snap) - static_cast<long long>(r.input_faces);
  j["delta_faces_clip"] = static_cast<long long>(r.faces_after_clip) - static_cast<long long>(r.faces_after_snap);
  j[u.len("tolerance")] = r.tolerance;
  j["points"] = {{"total", r.points}, {"snapped", r.points_snapped}, {"snap_ratio", r.point_snap_ratio}, {"left", r.points_left}};
  j["lines"] = {{"total", r.lines}, {"snapped", r.lines_snapped}, {"left", r.lines_left}};
  j["boundaries"] = {{"total", r.boundaries}, {"snapped", r.boundaries_snapped}, {"left", r.boundaries_left}};
  j["line_snap_ratio"] = r.line_snap_ratio;
  j[u.len("max_gap")] = r.max_gap;
  j[u.len("max_gap_left")] = r.max_gap_left;
  j["min_angle_new_deg"] = r.min_angle_new_deg;
  j["faces_clipped"] = r.faces_clipped;
  j["output_valid"] = {{"closed", r.output_closed}, {"manifold", r.output_manifold},
                       {"self_intersecting_pairs", r.self_intersecting_pairs}};
  j["timings_s"] = timings_json(r.timings_s);
  return j;
}

Json repair_report_json(const RepairReport& r, const Units& u) {
  Json j;
  j["input"] = {{"vertices", r.input_vertices}, {"faces", r.input_faces}};
  j["output"] = {{"vertices", r.output_vertices}, {"faces", r.output_faces}};
  j["repairs"] = {{"vertices_welded", r.vertices_welded},
                  {"faces_with_repeated_vertex_removed", r.faces_with_repeated_vertex_removed},
                  {"needles_collapsed", r.needles_collapsed},
                  {"duplicate_faces_removed", r.duplicate_faces_removed},
                  {"membranes_removed", r.membranes_removed},
                  {"non_manifold_edges_split", r.non_manifold_edges_split},
                  {"non_manifold_vertices_split", r.non_manifold_vertices_split},
                  {"fins_removed", r.fins_removed},
                  {"faces_reoriented", r.faces_reoriented},
                  {"holes_filled", r.holes_filled},
                  {"hole_faces_added", r.hole_faces_added},
                  {"holes_left", r.holes_left},
                  {"self_intersections_found", r.self_intersections_found},
                  {"self_intersections_fixed", r.self_intersections_fixed},
                  {"self_intersections_left", r.self_intersections_left},
                  {"vertices_relaxed", r.vertices_relaxed},
                  {"faces_remeshed", r.faces_remeshed},
                  {"unreferenced_vertices_removed", r.unreferenced_vertices_removed}};
  j["not_repaired"] = r.not_repaired;
  j["valid"] = r.final_check.valid;
  j["check"] = check_report_json(r.final_check, u);
  j["timings_s"] = timings_json(r.timings_s);
  return j;
}

Json simplify_report_json(const SimplifyReport& r, const CheckReport& out, const Units& u) {
  Json j;
  j["input"] = {{"vertices", r.input_vertices}, {"faces", r.input_faces}};
  j["output"] = {{"vertices", r.output_vertices}, {"faces", r.output_faces}};
  j["target_faces"] = r.target_faces;
  j["target_reached"] = r.target_reached;
  j["faces_reoriented"] = r.faces_reoriented;
  j["locked_vertices"] = {{"total", r.locked_vertices},
                          {"lines", r.locked_by_lines},
                          {"features", r.locked_features},
                          {"borders", r.locked_borders},
                          {"given", r.locked_given}};
  j["frozen_vertices"] = r.frozen_vertices;
  j["collapses"] = r.collapses;
  j["refused"] = {{"link", r.refused_link},
                  {"flip", r.refused_flip},
                  {"quality", r.refused_quality},
                  {"self_intersection", r.refused_self_intersection},
                  {"error", r.refused_error}};
  j["self_intersection_proofs"] = r.self_intersection_proofs;
  j["rounds"] = r.rounds;
  j[u.len("max_error")] = r.max_error;
  j["output_check"] = {{"valid", out.valid},
                       {"closed", out.closed},
                       {"manifold", out.manifold},
                       {"border_edges", out.border_edges},
                       {"non_manifold_edges", out.non_manifold_edges},
                       {"degenerate_faces", out.degenerate_faces},
                       {"duplicate_faces", out.duplicate_faces},
                       {"self_intersecting_pairs", out.self_intersecting_pairs},
                       {"defects", simplify_has_defects(out)}};
  j["timings_s"] = timings_json(r.timings_s);
  return j;
}

Json reconstruct_report_json(const ReconstructReport& r, const Units& u) {
  Json j;
  j["input"] = {{"vertices", r.input_vertices}, {"faces", r.input_faces}};
  j["output"] = {{"vertices", r.output_vertices}, {"faces", r.output_faces}};
  j[u.len("voxel")] = r.voxel;
  j["active_voxels"] = r.active_voxels;
  j["winding_evaluations"] = r.winding_evaluations;
  j["sign_tests"] = r.sign_tests;
  j["sign"] = r.sign_method;
  j["input_faces_reoriented"] = r.input_faces_reoriented;
  j["features"] = {{"edges", r.feature_edges}, {"lines", r.feature_lines}, {"corners", r.feature_corners},
                   {"snapped", r.features_snapped}, {"left", r.features_left},
                   {"points_dropped_by_thinning", r.feature_points_dropped}, {"error", r.features_error},
                   {"apexes", r.apexes}, {"apexes_snapped", r.apexes_snapped}};
  j["edges_flipped"] = r.edges_flipped;
  j[u.len("hausdorff")] = {{"two_sided", r.hausdorff}, {"input_to_output", r.hausdorff_input_to_output},
                    {"output_to_input", r.hausdorff_output_to_input}, {"away_from_features", r.hausdorff_away_from_features},
                    {"mean_distance", r.mean_distance}};
  j["samples_farther_than_half_l_rec"] = {{"input_to_output", r.far_samples_input_to_output},
                                          {"of_input_samples", r.samples_input},
                                          {"output_to_input", r.far_samples_output_to_input},
                                          {"of_output_samples", r.samples_output}};
  j[u.volume("volume_before")] = r.volume_before;
  j[u.volume("volume_after")] = r.volume_after;
  j["min_angle_deg"] = r.min_angle_deg;
  j[u.len("edge_length")] = {{"min", r.edge_min}, {"mean", r.edge_mean}, {"max", r.edge_max}, {"stddev", r.edge_stddev}};
  j["output_valid"] = {{"closed", r.closed}, {"manifold", r.manifold}, {"self_intersecting_pairs", r.self_intersecting_pairs},
                       {"degenerate_faces", r.degenerate_faces}, {"valid", r.valid}, {"defects", r.defects}};
  {
    Json h = Json::array();
    for (std::size_t i = 0; i < r.angle_histogram.size(); ++i)
      h.push_back({{"from_deg", ReconstructReport::kAngleBins[i]},
                   {"to_deg", i + 1 < r.angle_histogram.size() ? ReconstructReport::kAngleBins[i + 1] : 60.0},
                   {"faces", r.angle_histogram[i]}});
    j["quality"] = {{"min_angle_histogram", h},
                    {"share_min_angle_20", r.share_min_angle_20},
                    {"faces_under_5", r.faces_under_5},
                    {"faces_under_5_at_fixed", r.faces_under_5_at_fixed},
                    {"faces_under_5_on_features", r.faces_under_5_on_features},
                    {"needle_flips", r.needle_flips},
                    {"needle_collapses", r.needle_collapses},
                    {"needle_moves", r.needle_moves},
                    {"edges_away_from_features", {{u.len("min"), r.edge_free_min}, {u.len("max"), r.edge_free_max},
                                                  {"share_within_0.5_1.6_l_rec", r.share_edges_in_range}}}};
  }
  j["timings_s"] = timings_json(r.timings_s);
  return j;
}

Json model_report_json(const ImplicitModelReport& r, const Units& u) {
  Json j;
  j["input"] = {{"points", r.points},
                {"points_with_normals", r.points_with_normals},
                {"lines", r.lines},
                {"duplicate_lines_removed", r.duplicate_lines},
                {"repeated_points_removed", r.repeated_points_removed},
                {"loops", r.loops},
                {"hole_loops", r.hole_loops},
                {"open_lines", r.open_lines},
                {"boundaries", r.boundaries}};
  j[u.len("cell")] = r.cell;
  j[u.len("offset")] = r.offset;
  j["constraints"] = {{"on_surface", r.constraints_on_surface}, {"off_surface", r.constraints_off_surface},
                      {"merged", r.constraints_merged}};
  j["partition_of_unity"] = {{"patches", r.patches},          {"octree_leaves", r.octree_leaves},
                             {"grown", r.grown_patches},      {"strided", r.strided_patches},
                             {"largest", r.largest_patch},    {"mean_centres", r.mean_patch},
                             {"lu_fallbacks", r.lu_fallbacks}};
  j["band_voxels"] = r.band_voxels;
  j["band_complete"] = r.band_complete;
  j["isosurface"] = {{"vertices", r.isosurface_vertices}, {"faces", r.isosurface_faces}};
  if (r.snapped)
    j["snap"] = {{u.len("tolerance"), r.snap_tolerance}, {"point_snap_ratio", r.point_snap_ratio},
                 {"line_snap_ratio", r.line_snap_ratio}, {u.len("max_gap"), r.max_gap},
                 {u.len("max_gap_left"), r.max_gap_left}, {"points_left", r.points_left},
                 {"lines_left", r.lines_left}, {"boundaries_left", r.boundaries_left},
                 {"faces_clipped", r.faces_clipped}};
  j["output"] = {{"vertices", r.output_vertices}, {"faces", r.output_faces}, {u.volume("volume"), r.volume}, {u.area("area"), r.area}};
  j["output_valid"] = {{"closed", r.closed}, {"manifold", r.manifold}, {"self_intersecting_pairs", r.self_intersecting_pairs}};
  j["timings_s"] = timings_json(r.timings_s);
  return j;
}

Json section_report_json(const SectionReport& r, const SectionParams& p, const Units& u) {
  Json j;
  j["planes"] = r.planes;
  j["planes_cutting"] = r.planes_cutting;
  j["polylines"] = r.polylines;
  j["loops"] = r.loops;
  j["open_lines"] = r.open_lines;
  j["vanished_loops"] = r.vanished;
  j["points"] = r.points;
  j["faces_cut"] = r.faces_cut;
  j["branching_nodes"] = r.branching_nodes;
  j[u.len("offset")] = p.offset;
  j[u.len("step")] = p.step;
  j["timings_s"] = timings_json(r.timings_s);
  return j;
}

}  // namespace lode::reports

namespace lode {

namespace {
reports::Units units_of(std::string_view length) { return {std::string(length.empty() ? "m" : length)}; }
}  // namespace

std::string report_json(const CheckReport& r, std::string_view units) {
  return reports::check_report_json(r, units_of(units)).dump();
}
std::string report_json(const UpdateReport& r, std::string_view units) {
  return reports::update_report_json(r, units_of(units)).dump();
}
std::string report_json(const SnapReport& r, std::string_view units) {
  return reports::snap_report_json(r, units_of(units)).dump();
}
std::string report_json(const RepairReport& r, std::string_view units) {
  return reports::repair_report_json(r, units_of(units)).dump();
}
std::string report_json(const SimplifyReport& r, const CheckReport& output_check, std::string_view units) {
  return reports::simplify_report_json(r, output_check, units_of(units)).dump();
}
std::string report_json(const ReconstructReport& r, std::string_view units) {
  return reports::reconstruct_report_json(r, units_of(units)).dump();
}
std::string report_json(const ImplicitModelReport& r, std::string_view units) {
  return reports::model_report_json(r, units_of(units)).dump();
}
std::string report_json(const SectionReport& r, const SectionParams& params, std::string_view units) {
  return reports::section_report_json(r, params, units_of(units)).dump();
}

}  // namespace lode
