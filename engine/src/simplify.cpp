// The simplification pipeline (Li et al. 2021 section 2.5); see lode/simplify.hpp. Validates the
// input, unifies mixed face order, builds the lock mask (polylines, features, borders, given)
// and runs the constrained quadric-error collapse kernel.
#include "lode/simplify.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "engine/src/mesh_view.hpp"
#include "engine/src/stage_clock.hpp"
#include "kernels/simplify/lock_masks.hpp"
#include "kernels/simplify/qem.hpp"
#include "kernels/topology/corner_table.hpp"
#include "kernels/topology/orientation.hpp"
#include "lode/check.hpp"
#include "lode/error.hpp"

namespace lode {

using namespace kernels;

namespace {

void validate_params(const Mesh& mesh, const SimplifyParams& p) {
  if (!(p.ratio >= 0 && p.ratio <= 1))
    throw InvalidInput("simplify: the ratio must be in [0, 1] (got " + std::to_string(p.ratio) + ")");
  if (!(p.max_error >= 0)) throw InvalidInput("simplify: the maximum error must be >= 0");
  if (p.target_faces == 0 && !(p.ratio < 1) && !std::isfinite(p.max_error))
    throw InvalidInput("simplify: give a face target, a ratio below 1 or a maximum error");
  // The collapse kernel's face grid packs face ids in 27 bits (kernels/simplify/qem.hpp).
  if (mesh.num_faces() >= (std::size_t{1} << 27))
    throw InvalidInput("simplify: " + std::to_string(mesh.num_faces()) + " faces; at most 134,217,727 are supported");
  if (!(p.lock_distance >= 0) || !std::isfinite(p.lock_distance))
    throw InvalidInput("simplify: the lock distance must be a finite number >= 0");
  if (!(p.feature_angle_deg >= 0)) throw InvalidInput("simplify: the feature angle must be >= 0 degrees");
  if (!(p.max_normal_turn_deg >= 0)) throw InvalidInput("simplify: the normal turn limit must be >= 0 degrees");
  if (!(p.min_quality >= 0 && p.min_quality <= 1)) throw InvalidInput("simplify: the minimum quality must be in [0, 1]");
  if (!p.lock_vertices.empty() && p.lock_vertices.size() != mesh.num_vertices())
    throw InvalidInput("simplify: the lock mask has " + std::to_string(p.lock_vertices.size()) + " entries for " +
                       std::to_string(mesh.num_vertices()) + " vertices");
  const Polylines& l = p.lock_lines;
  const std::size_t n = l.num_points();
  if (l.y.size() != n || l.z.size() != n) throw InvalidInput("lock polylines: x, y and z have different lengths");
  if (l.num_polylines() == 0) {
    if (n != 0) throw InvalidInput("lock polylines: points without polylines");
    return;
  }
  if (l.start.size() != l.num_polylines() + 1 || l.start.front() != 0 || l.start.back() != n)
    throw InvalidInput("lock polylines: start offsets do not match the points");
  for (std::size_t i = 0; i + 1 < l.start.size(); ++i) {
    if (l.start[i] > l.start[i + 1]) throw InvalidInput("lock polylines: start offsets decrease at polyline " + std::to_string(i));
    for (uint32_t k = l.start[i]; k < l.start[i + 1]; ++k)
      if (!std::isfinite(l.x[k]) || !std::isfinite(l.y[k]) || !std::isfinite(l.z[k]))
        throw InvalidInput("lock polyline " + std::to_string(i) + ", point " + std::to_string(k - l.start[i]) +
                           ": coordinate is not a finite number");
  }
}

std::size_t count(const std::vector<uint8_t>& m) {
  return static_cast<std::size_t>(std::count_if(m.begin(), m.end(), [](uint8_t v) { return v != 0; }));
}

}  // namespace

SimplifyResult simplify(const Mesh& input, const SimplifyParams& params) {
  validate_mesh(input);
  validate_params(input, params);
  SimplifyResult res;
  SimplifyReport& rep = res.report;
  StageClock clock(rep.timings_s, params.control, "simplify");
  const std::size_t nv = input.num_vertices();
  rep.input_vertices = nv;
  rep.input_faces = input.num_faces();

  // Mixed face order (common in wireframes) would leave every edge between disagreeing faces
  // unpaired; unify it first, as lode check's faces_to_flip counts.
  const Mesh* mesh = &input;
  Mesh unified;
  VertexCorners vc = build_vertex_corners(input.tri, nv);
  CornerTable ct = build_corner_table(input.tri, vc);
  if (std::any_of(ct.edge_status.begin(), ct.edge_status.end(), [](EdgeStatus s) { return s == EdgeStatus::flipped; })) {
    const Orientation o = orient_consistently(view(input), ct, vc);
    unified = input;
    for (std::size_t f = 0; f < o.flip.size(); ++f)
      if (o.flip[f]) std::swap(unified.tri[3 * f + 1], unified.tri[3 * f + 2]);
    rep.faces_reoriented = o.flipped_faces;
    mesh = &unified;
    vc = build_vertex_corners(unified.tri, nv);
    ct = build_corner_table(unified.tri, vc);
  }
  clock.stage("topology", 0.05);

  // Locks.
  std::vector<uint8_t> locked(nv, 0);
  const auto merge = [&](const std::vector<uint8_t>& m) {
    for (std::size_t v = 0; v < nv; ++v)
      if (m[v]) locked[v] = 1;
  };
  if (!params.lock_vertices.empty()) {
    rep.locked_given = count(params.lock_vertices);
    merge(params.lock_vertices);
  }
  if (params.lock_lines.num_points() > 0) {
    std::vector<uint8_t> m(nv, 0);
    mark_near_polylines(mesh->x, mesh->y, mesh->z, view(params.lock_lines), params.lock_distance, m);
    rep.locked_by_lines = count(m);
    merge(m);
  }
  if (params.feature_angle_deg < 180) {
    std::vector<uint8_t> m(nv, 0);
    mark_feature_vertices(view(*mesh), ct, params.feature_angle_deg, m);
    rep.locked_features = count(m);
    merge(m);
  }
  if (params.lock_borders) {
    std::vector<uint8_t> m(nv, 0);
    mark_border_vertices(view(*mesh), ct, m);
    rep.locked_borders = count(m);
    merge(m);
  }
  rep.locked_vertices = count(locked);
  clock.stage("locks", 0.1);

  QemParams qp;
  qp.target_faces = params.target_faces;
  qp.target_ratio = params.target_faces == 0 ? params.ratio : 1.0;
  qp.max_error = params.max_error;
  qp.max_normal_turn_deg = params.max_normal_turn_deg;
  qp.min_quality = params.min_quality;
  qp.feature_angle_deg = std::min(params.feature_angle_deg, 180.0);
  qp.check_self_intersections = params.check_self_intersections;
  qp.cancel = params.control.cancel;
  const kernels::Checkpoint collapsing = clock.checkpoint("collapse", 0.95);
  qp.checkpoint = &collapsing;
  const QemTopology topology{&ct, &vc, &ct};  // ct is not used after
  QemResult q = simplify_qem(view(*mesh), locked, qp, &topology);
  if (q.stats.cancelled) throw Cancelled("simplify: cancelled during the collapses");
  clock.stage("collapse", 0.95);
  const QemStats& ks = q.stats;
  for (const auto& [name, secs] : {std::pair<const char*, double>{"collapse.setup", ks.seconds_setup},
                                   {"collapse.select", ks.seconds_select},
                                   {"collapse.check", ks.seconds_check},
                                   {"collapse.grid", ks.seconds_grid},
                                   {"collapse.self_intersection", ks.seconds_self_intersection},
                                   {"collapse.apply", ks.seconds_apply},
                                   {"collapse.output", ks.seconds_output}})
    rep.timings_s.emplace_back(name, secs);

  res.mesh.x = std::move(q.x);
  res.mesh.y = std::move(q.y);
  res.mesh.z = std::move(q.z);
  res.mesh.tri = std::move(q.tri);
  res.vertex_map = std::move(q.vertex_map);
  const QemStats& s = q.stats;
  rep.output_vertices = s.output_vertices;
  rep.output_faces = s.output_faces;
  rep.target_faces = s.target_faces;
  rep.target_reached = s.target_faces == 0 || s.output_faces <= s.target_faces;
  rep.frozen_vertices = s.frozen_vertices;
  rep.collapses = s.collapses;
  rep.refused_link = s.refused_link;
  rep.refused_flip = s.refused_flip;
  rep.refused_quality = s.refused_quality;
  rep.refused_self_intersection = s.refused_self_intersection;
  rep.refused_error = s.refused_error;
  rep.self_intersection_proofs = s.one_sheet_proofs;
  rep.rounds = s.rounds;
  rep.max_error = s.max_error;
  clock.stage("output", 1.0);
  clock.finish();
  return res;
}

}  // namespace lode
