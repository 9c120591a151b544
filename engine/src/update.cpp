// The update pipeline (Li et al. 2021 section 2) on a resident model; see lode/update.hpp.
// Every stage is a kernel; this file validates input, wires the stages, keeps the model
// transactional (an exception rolls every edit back) and measures the result.
#include "lode/update.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <sstream>
#include <unordered_map>

#include "engine/src/mesh_view.hpp"
#include "engine/src/model_access.hpp"
#include "engine/src/stage_clock.hpp"
#include "kernels/core/parallel.hpp"
#include "kernels/deform/laplacian_deform.hpp"
#include "kernels/deform/relax.hpp"
#include "kernels/edit/edit_mesh.hpp"
#include "kernels/edit/embed.hpp"
#include "kernels/edit/local_remesh.hpp"
#include "kernels/geometry/measures.hpp"
#include "kernels/geometry/predicates.hpp"
#include "kernels/geometry/tri_tri_intersect.hpp"
#include "kernels/polyline/preprocess.hpp"
#include "kernels/spatial/fan_certificate.hpp"
#include "kernels/spatial/scene.hpp"
#include "kernels/spatial/self_intersection.hpp"
#include "kernels/topology/corner_table.hpp"
#include "kernels/topology/manifold.hpp"
#include "kernels/topology/neighbourhood.hpp"
#include "kernels/topology/orientation.hpp"
#include "lode/check.hpp"
#include "lode/error.hpp"
#include "lode/simplify.hpp"

namespace lode {

using namespace kernels;

struct Model::Impl {
  Mesh mesh;
  CornerTable ct;
  std::unique_ptr<Scene> scene;
  double mean_edge = 0;
  double diagonal = 0;
  // Kept current by each update from the faces it touched, so a small update never scans the
  // whole model: the signed volume (about `origin`), and the corners on border edges and on
  // non-manifold, flipped or degenerate edges.
  std::array<double, 3> origin{0, 0, 0};
  double volume = 0;
  std::size_t border_corners = 0, bad_corners = 0;
  std::size_t faces_reoriented = 0;  // by the constructor, reported by the first update
  std::size_t pinched_vertices = 0;  // non-manifold vertices of the input (edits never add any)
  std::vector<uint8_t> mark;   // per vertex scratch, all zero between uses
  std::vector<uint8_t> moved;  // per vertex: backed up by this update (all zero between updates)
  IndexScratch target, ring;  // chain vertex -> its target; ROI ring distances
  IndexScratch certified;     // ROI vertex -> 1 when its fan is certified (the check skips its pairs)
  IndexScratch orig_at, orig_corner;  // the quality report's first positions and corner vertices
  // The vertices the model was built from: ids below this. Those above were made by its updates;
  // a later update may collapse one of them away and move the last vertex into its id, as it
  // does with its own (a model serving thousands of edits of one part would otherwise keep
  // every edit's vertices and wear into slivers). The model's own vertices keep their ids.
  std::size_t original_vertices = 0;
  DeformScratch deform_scratch;
};

namespace {

bool is_bad(EdgeStatus s) {
  return s == EdgeStatus::non_manifold || s == EdgeStatus::flipped || s == EdgeStatus::degenerate;
}

// Six times the signed volume of the tetrahedron (origin, a, b, c), positions relative to o.
double face_volume6(const std::array<double, 3>& o, const std::array<double, 3>& a, const std::array<double, 3>& b,
                    const std::array<double, 3>& c) {
  const double ax = a[0] - o[0], ay = a[1] - o[1], az = a[2] - o[2];
  const double bx = b[0] - o[0], by = b[1] - o[1], bz = b[2] - o[2];
  const double cx = c[0] - o[0], cy = c[1] - o[1], cz = c[2] - o[2];
  return ax * (by * cz - bz * cy) - ay * (bx * cz - bz * cx) + az * (bx * cy - by * cx);
}

// The smallest angle (degrees) of the listed faces.
double min_angle_of(const Mesh& mesh, const std::vector<uint32_t>& faces) {
  double worst = 180;
  for (uint32_t f : faces) {
    const uint32_t a = mesh.tri[3 * f], b = mesh.tri[3 * f + 1], c = mesh.tri[3 * f + 2];
    const double pa[3] = {mesh.x[a], mesh.y[a], mesh.z[a]}, pb[3] = {mesh.x[b], mesh.y[b], mesh.z[b]},
                 pc[3] = {mesh.x[c], mesh.y[c], mesh.z[c]};
    worst = std::min(worst, triangle_min_angle_deg(pa, pb, pc));
  }
  return worst;
}

}  // namespace

namespace {

// A control point this many mesh sizes from the mesh is not an edit of it: wrong units or
// another coordinate system (and far enough out, squared distances overflow).
constexpr double kFarFactor = 1000;

void validate_polylines(const Polylines& p, const std::array<double, 3>& centre, double size) {
  const std::size_t n = p.num_points();
  if (p.y.size() != n || p.z.size() != n) throw InvalidInput("control polylines: x, y and z have different lengths");
  if (p.num_polylines() == 0 || n == 0) throw InvalidInput("control polylines: there are none");
  if (p.start.size() != p.num_polylines() + 1 || p.start.front() != 0 || p.start.back() != n)
    throw InvalidInput("control polylines: start offsets do not match the points");
  for (std::size_t i = 0; i + 1 < p.start.size(); ++i)
    if (p.start[i] > p.start[i + 1]) throw InvalidInput("control polylines: start offsets decrease at polyline " + std::to_string(i));
  const double reach = kFarFactor * std::max(size, 1e-300);
  for (std::size_t l = 0; l + 1 < p.start.size(); ++l)
    for (uint32_t i = p.start[l]; i < p.start[l + 1]; ++i) {
      if (!std::isfinite(p.x[i]) || !std::isfinite(p.y[i]) || !std::isfinite(p.z[i]))
        throw InvalidInput("control polyline " + std::to_string(l) + ", point " + std::to_string(i - p.start[l]) +
                           ": coordinate is not a finite number");
      const double dx = p.x[i] - centre[0], dy = p.y[i] - centre[1], dz = p.z[i] - centre[2];
      const double d = std::max({std::fabs(dx), std::fabs(dy), std::fabs(dz)});
      if (!(d <= reach)) {
        std::ostringstream m;
        m.precision(12);
        m << "control polyline " << l << ", point " << i - p.start[l] << " at (" << p.x[i] << ", " << p.y[i] << ", "
          << p.z[i] << ") lies " << d << " from the mesh's centre (" << centre[0] << ", " << centre[1] << ", " << centre[2]
          << "), more than " << kFarFactor << " times the mesh's size (" << size
          << "): not an edit of this surface (another unit or coordinate system?)";
        throw InvalidInput(m.str());
      }
    }
}

std::string point_text(double x, double y, double z) {
  std::ostringstream s;
  s.precision(12);
  s << "(" << x << ", " << y << ", " << z << ")";
  return s.str();
}

// Index of the input point of a control polyline point, for messages: source polyline and
// the point's position within the processed polyline.
struct Where {
  uint32_t input_polyline, point;
};
uint32_t locate_polyline(const ControlPolylines& cl, uint32_t i) {
  return static_cast<uint32_t>(std::upper_bound(cl.start.begin(), cl.start.end(), i) - cl.start.begin() - 1);
}


// The remesh's target edge length near the control lines: their point spacing (the median
// distance between consecutive control points), which is the resolution the user drew at,
// kept within [0.1, 1] mean edge lengths of the mesh (a line digitised every centimetre must not
// refine a whole ROI to centimetres).
double remesh_target(const ControlPolylines& cl, double mean_edge) {
  std::vector<double> d;
  for (uint32_t l = 0; l < cl.num_polylines(); ++l)
    for (uint32_t i = cl.start[l]; i + 1 < cl.start[l + 1]; ++i)
      d.push_back(std::hypot(cl.x[i + 1] - cl.x[i], cl.y[i + 1] - cl.y[i], cl.z[i + 1] - cl.z[i]));
  if (d.empty()) return mean_edge;
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return std::clamp(d[d.size() / 2], 0.1 * mean_edge, mean_edge);
}

Where locate(const ControlPolylines& cl, uint32_t i) {
  const auto it = std::upper_bound(cl.start.begin(), cl.start.end(), i);
  const auto l = static_cast<uint32_t>(it - cl.start.begin() - 1);
  return {cl.source[l], i - cl.start[l]};
}

}  // namespace

Model::Model(Mesh mesh) : Model(std::move(mesh), false) {}

Model::Model(Mesh mesh, bool one_shot) : impl_(std::make_unique<Impl>()) {
  validate_mesh(mesh);
  if (mesh.num_faces() == 0) throw InvalidInput("mesh: no triangles");
  impl_->mesh = std::move(mesh);
  Impl& m = *impl_;
  // A one-shot model (another pipeline's internal update) removes only what each update makes.
  m.original_vertices = one_shot ? SIZE_MAX : m.mesh.num_vertices();
  // Headroom for the vertices and faces updates insert: growing a million-face mesh's arrays
  // inside an update would copy them all (tens of milliseconds), so it happens here once, and
  // first, while nothing else is allocated (the copy is the construction's memory peak).
  const std::size_t extra_v = m.mesh.num_vertices() / 16 + 4096, extra_f = m.mesh.num_faces() / 16 + 8192;
  for (auto* c : {&m.mesh.x, &m.mesh.y, &m.mesh.z}) c->reserve(c->size() + extra_v);
  m.mesh.tri.reserve(m.mesh.tri.size() + 3 * extra_f);
  m.ct = build_corner_table(m.mesh.tri, m.mesh.num_vertices());
  // Wireframes often come with their triangles in mixed order (the real caseron stope does):
  // unify them, as lode check's faces_to_flip counts, so every edge pairs in the corner table.
  if (std::any_of(m.ct.edge_status.begin(), m.ct.edge_status.end(), [](EdgeStatus st) { return st == EdgeStatus::flipped; })) {
    const VertexCorners vc = build_vertex_corners(m.mesh.tri, m.mesh.num_vertices());
    const Orientation o = orient_consistently(view(m.mesh), m.ct, vc);
    for (std::size_t f = 0; f < o.flip.size(); ++f)
      if (o.flip[f]) std::swap(m.mesh.tri[3 * f + 1], m.mesh.tri[3 * f + 2]);
    m.faces_reoriented = o.flipped_faces;
    m.ct = build_corner_table(m.mesh.tri, m.mesh.num_vertices());
  }
  m.ct.vcorner.reserve(m.ct.vcorner.size() + extra_v);
  m.ct.opp.reserve(m.ct.opp.size() + 3 * extra_f);
  m.ct.edge_status.reserve(m.ct.edge_status.size() + 3 * extra_f);
  m.mark.assign(m.mesh.num_vertices() + extra_v, 0);
  m.scene = std::make_unique<Scene>(view(m.mesh), one_shot ? SceneBuild::fast_build : SceneBuild::compact);
  m.mean_edge = mean_edge_length(view(m.mesh));
  const Box3 box = face_bounding_box(view(m.mesh));
  m.diagonal = box.diagonal();
  m.origin = box.centre();
  m.volume = signed_volume(view(m.mesh));
  for (EdgeStatus st : m.ct.edge_status) {
    m.border_corners += st == EdgeStatus::border ? 1 : 0;
    m.bad_corners += is_bad(st) ? 1 : 0;
  }
  // Pinched vertices: a fan that does not reach every corner of its vertex (with no bad edge
  // around, that is a bow-tie). Counted from the corner table, without a second incidence table.
  {
    std::vector<uint32_t> corners(m.mesh.num_vertices(), 0);
    for (uint32_t v : m.mesh.tri) ++corners[v];
    for (uint32_t v = 0; v < corners.size(); ++v)
      if (corners[v] > 0 && for_each_fan_corner(m.ct, v, [](uint32_t) {}, corners[v] + 1) != corners[v]) ++m.pinched_vertices;
  }
}
Model::~Model() = default;
Model::Model(Model&&) noexcept = default;
Model& Model::operator=(Model&&) noexcept = default;

const Mesh& Model::mesh() const { return impl_->mesh; }
Mesh Model::release() {
  Mesh out = std::move(impl_->mesh);
  impl_ = std::make_unique<Impl>();
  return out;
}

namespace {

// A line that turns straight back on itself (its segments on either side of a point overlap,
// as a spike of zero width does) cannot lie on any surface: both segments would have to be
// edges of the mesh, one on top of the other. Refused before anything is done.
void refuse_doubling_back(const ControlPolylines& cl) {
  for (uint32_t l = 0; l < cl.num_polylines(); ++l) {
    const uint32_t s = cl.start[l], e = cl.start[l + 1], k = e - s;
    if (k < 3) continue;
    const bool closed = cl.closed[l] != 0;
    for (uint32_t j = closed ? 0 : 1; j < (closed ? k : k - 1); ++j) {
      const uint32_t a = s + (j + k - 1) % k, b = s + j, c = s + (j + 1) % k;
      if (!turns_straight_back(cl.x[b] - cl.x[a], cl.y[b] - cl.y[a], cl.z[b] - cl.z[a], cl.x[c] - cl.x[b],
                               cl.y[c] - cl.y[b], cl.z[c] - cl.z[b]))
        continue;
      std::ostringstream m;
      m.precision(15);
      m << "control polylines: polyline " << cl.source[l] << " turns straight back on itself at (" << cl.x[b] << ", "
        << cl.y[b] << ", " << cl.z[b] << "): the segments on either side of that point overlap, and no surface holds both";
      throw InvalidInput(m.str());
    }
  }
}

}  // namespace

UpdateReport Model::update(const Polylines& polylines, const UpdateParams& params) {
  if (!impl_->scene) throw InvalidInput("update: the model is empty");
  Impl& md = *impl_;
  Mesh& mesh = md.mesh;
  UpdateReport rep;
  StageClock clock(rep.timings_s, params.control, "update");
  validate_polylines(polylines, md.origin, md.diagonal);
  if (!params.force_in.empty() && params.force_in.size() != mesh.num_vertices())
    throw InvalidInput("update: force_in mask has " + std::to_string(params.force_in.size()) + " entries for " +
                       std::to_string(mesh.num_vertices()) + " vertices");
  if (!params.force_out.empty() && params.force_out.size() != mesh.num_vertices())
    throw InvalidInput("update: force_out mask has " + std::to_string(params.force_out.size()) + " entries for " +
                       std::to_string(mesh.num_vertices()) + " vertices");
  if (params.direction) {
    const auto& d = *params.direction;
    if (!(std::isfinite(d[0]) && std::isfinite(d[1]) && std::isfinite(d[2])) || (d[0] == 0 && d[1] == 0 && d[2] == 0))
      throw InvalidInput("update: the projection direction must be a finite non-zero vector");
  }
  if (!(params.sample_interval >= 0) || !std::isfinite(params.sample_interval))
    throw InvalidInput("update: the sample interval must be >= 0");
  rep.input_vertices = mesh.num_vertices();
  rep.input_faces = mesh.num_faces();
  rep.mean_edge_length = md.mean_edge;
  rep.volume_before = md.volume;
  rep.faces_reoriented = md.faces_reoriented;
  const bool input_closed = md.border_corners == 0;

  // 1. Preprocess the control polylines.
  PreprocessParams pp;
  pp.sample_interval = params.sample_interval > 0 ? params.sample_interval : md.mean_edge;
  pp.simplify_tolerance = params.simplify_tolerance;
  pp.corner_angle_deg = params.corner_angle_deg;
  pp.crossing_tolerance = params.crossing_tolerance >= 0 ? params.crossing_tolerance : 0.02 * md.mean_edge;
  rep.sample_interval = pp.sample_interval;
  const PreprocessResult pre = [&] {
    try {
      return preprocess_polylines(view(polylines), pp);
    } catch (const TooManyCrossings& e) {
      std::ostringstream m;
      m << "control polylines: " << e.segments << " segments lie so close together (within the crossing tolerance, "
        << pp.crossing_tolerance << ", of each other in small regions) that finding their crossings would test more than "
        << e.candidate_pairs << " pairs: a tangle, not an interpretation line (thin the line out, or pass a smaller "
                                "--crossing-tolerance)";
      throw InvalidInput(m.str());
    }
  }();
  const ControlPolylines& cl = pre.lines;
  rep.input_polylines = pre.report.input_polylines;
  rep.duplicate_polylines_removed = pre.report.duplicate_polylines_removed;
  rep.degenerate_polylines_removed = pre.report.degenerate_polylines_dropped;
  rep.repeated_points_removed = pre.report.repeated_points_removed;
  rep.crossings = pre.report.crossing_groups;
  rep.polylines = cl.num_polylines();
  rep.samples = cl.num_points();
  if (cl.num_points() == 0) throw InvalidInput("control polylines: no usable polyline (each needs two distinct points)");
  refuse_doubling_back(cl);
  clock.stage("preprocess", 0.1);
  ModelAccess::apply(*this, cl, params, ApplyOptions{}, rep, clock, input_closed);
  return rep;
}

void ModelAccess::apply(Model& model, const ControlPolylines& cl_in, const UpdateParams& params, const ApplyOptions& opts,
                        UpdateReport& rep, StageClock& clock, bool input_closed) {
  Model::Impl& md = *model.impl_;
  Mesh& mesh = md.mesh;
  const ControlPolylines* clp = &cl_in;
  ControlPolylines kept;  // cl_in without the constraints left out (skip_far)

  // 2. Projection: deformation point of every control point.
  std::size_t np = clp->num_points();
  std::vector<SurfacePoint> proj(np);
  QueryOptions qo;
  qo.rel_tolerance = 1e-9;
  if (params.direction) {
    md.scene->ray_hits(view(mesh), clp->x, clp->y, clp->z, *params.direction, RaySense::both, proj, qo);
    std::vector<uint32_t> miss;
    for (uint32_t i = 0; i < np; ++i)
      if (proj[i].where == Location::none) miss.push_back(i);
    if (!miss.empty()) {
      std::vector<double> mx, my, mz;
      for (uint32_t i : miss) mx.push_back(clp->x[i]), my.push_back(clp->y[i]), mz.push_back(clp->z[i]);
      std::vector<SurfacePoint> back(miss.size());
      md.scene->closest_points(view(mesh), mx, my, mz, back, qo);
      for (std::size_t k = 0; k < miss.size(); ++k) proj[miss[k]] = back[k];
    }
  } else {
    md.scene->closest_points(view(mesh), clp->x, clp->y, clp->z, proj, qo);
  }
  {
    std::vector<uint32_t> far;
    for (uint32_t i = 0; i < np; ++i) {
      if (proj[i].where == Location::none || proj[i].distance > params.max_distance) far.push_back(i);
      else rep.max_projection_distance = std::max(rep.max_projection_distance, proj[i].distance);
    }
    if (!far.empty() && opts.skip_far) {
      // Snapping: a polyline with any point beyond the tolerance is left out whole, a point
      // alone; what is left out is listed for the report.
      std::vector<uint8_t> drop(clp->num_polylines(), 0);
      for (uint32_t i : far) drop[locate_polyline(*clp, i)] = 1;
      for (uint32_t l = 0; l < clp->num_polylines(); ++l)
        if (drop[l] && opts.left_out) opts.left_out->push_back(clp->source[l]);
      kept = without_polylines(*clp, drop);
      std::vector<SurfacePoint> kept_proj;
      for (uint32_t l = 0; l < clp->num_polylines(); ++l)
        if (!drop[l])
          for (uint32_t i = clp->start[l]; i < clp->start[l + 1]; ++i) kept_proj.push_back(proj[i]);
      proj = std::move(kept_proj);
      clp = &kept;
      np = clp->num_points();
      far.clear();
      rep.max_projection_distance = 0;
      for (const SurfacePoint& sp : proj) rep.max_projection_distance = std::max(rep.max_projection_distance, sp.distance);
    }
    if (!far.empty()) {
      std::ostringstream s;
      s << far.size() << " control point(s) farther than the maximum distance " << params.max_distance << " from the mesh:";
      for (std::size_t k = 0; k < std::min<std::size_t>(far.size(), 10); ++k) {
        const Where w = locate(*clp, far[k]);
        s << " [polyline " << w.input_polyline << " point " << w.point << " at "
          << point_text(clp->x[far[k]], clp->y[far[k]], clp->z[far[k]]) << ", distance " << proj[far[k]].distance << "]";
      }
      if (far.size() > 10) s << " ...";
      throw ConstraintError(s.str());
    }
  }
  clock.stage("projection", 0.2);
  const ControlPolylines& cl = *clp;
  rep.polylines = cl.num_polylines();
  rep.samples = cl.num_points();
  if (np == 0) {
    clock.finish();
    return;
  }

  // 3-5 edit the model: journal every change so any failure leaves it as it was.
  EditMesh em{mesh.x, mesh.y, mesh.z, mesh.tri, md.ct};
  EditJournal journal;
  begin_journal(em, journal);
  std::vector<std::pair<uint32_t, std::array<double, 3>>> moved_backup;
  // Where the deformation's moves end in moved_backup and the first remesh's in the journal's
  // positions: a failure after them is undone in the reverse order of the edits.
  std::size_t moved_backup_deform = SIZE_MAX, journal_positions_pre = SIZE_MAX;
  const double volume_at_start = md.volume;
  const std::size_t border_at_start = md.border_corners, bad_at_start = md.bad_corners;
  bool scene_replaced = false;
  try {
    // 3. Embed the projective polylines.
    EmbedParams ep;
    ep.snap_fraction = params.snap_fraction;
    ep.max_merge_gap = params.crossing_tolerance >= 0 ? std::min(params.crossing_tolerance, params.max_crossing_gap)
                                                      : params.max_crossing_gap;
    ep.priority = params.crossing_priority;
    EmbedResult er = embed_polylines(em, cl.view(), cl.key, proj, ep);
    if (!er.conflicts.empty()) {
      if (opts.conflicting)
        for (const EmbedConflict& c : er.conflicts) {
          opts.conflicting->push_back(cl.source[c.polyline]);
          opts.conflicting->push_back(cl.source[c.other_polyline]);
        }
      std::ostringstream s;
      s << er.conflicts.size() << " control segment(s) cannot be matched one-to-one on the mesh:";
      for (std::size_t k = 0; k < std::min<std::size_t>(er.conflicts.size(), 10); ++k) {
        const EmbedConflict& c = er.conflicts[k];
        s << " [polyline " << cl.source[c.polyline] << " segment " << c.segment;
        if (c.other_polyline != c.polyline) s << " (against polyline " << cl.source[c.other_polyline] << ")";
        s << ": " << c.what << "]";
      }
      throw ConstraintError(s.str());
    }
    for (const EmbedMerge& mg : er.merges) {
      rep.crossing_merges.push_back({cl.source[mg.polyline], mg.segment, cl.source[mg.other_polyline], mg.other_segment, mg.at, mg.gap});
      rep.max_crossing_gap = std::max(rep.max_crossing_gap, mg.gap);
    }
    rep.face_splits = er.face_splits;
    rep.edge_splits = er.edge_splits;
    rep.snapped_to_vertex = er.snapped_to_vertex;
    rep.walk_fallbacks = er.walk_fallbacks;
    rep.chain_vertices = er.chain.size();
    {
      std::vector<uint32_t> cv(er.control_vertex);
      std::sort(cv.begin(), cv.end());
      rep.deformation_points = static_cast<std::size_t>(std::unique(cv.begin(), cv.end()) - cv.begin());
    }
    clock.stage("embed", 0.35);

    // 4. Deformation neighbourhood.
    const std::size_t nv = mesh.num_vertices();
    md.target.ensure(nv);
    struct ResetScratch {
      Model::Impl& md;
      ~ResetScratch() {
        md.target.reset();
        md.ring.reset();
        md.certified.reset();
      }
    } reset_scratch{md};
    std::vector<double> ux(er.chain.size()), uy(er.chain.size()), uz(er.chain.size());
    std::vector<uint32_t> radius;
    if (params.adaptive_rings) radius.resize(er.chain.size());
    for (std::size_t k = 0; k < er.chain.size(); ++k) {
      const uint32_t v = er.chain[k];
      md.target.set(v, static_cast<uint32_t>(k));
      ux[k] = er.target[3 * k] - mesh.x[v];
      uy[k] = er.target[3 * k + 1] - mesh.y[v];
      uz[k] = er.target[3 * k + 2] - mesh.z[v];
      if (params.adaptive_rings) {
        const double d = std::sqrt(ux[k] * ux[k] + uy[k] * uy[k] + uz[k] * uz[k]);
        radius[k] = params.rings + static_cast<uint32_t>(std::ceil(params.adaptive_factor * d / md.mean_edge));
      }
    }
    std::vector<uint8_t> blocked;
    if (!params.force_out.empty()) {
      blocked.assign(nv, 0);
      std::copy(params.force_out.begin(), params.force_out.end(), blocked.begin());
      for (uint32_t v : er.chain) blocked[v] = 0;  // a deformation point always moves
    }
    KRing kr = k_ring(md.ct, mesh.tri, er.chain, params.rings, blocked, radius, &md.ring);
    auto reached = [&](uint32_t v) {
      return kr.ring.empty() ? md.ring.get(v) != IndexScratch::kNone : kr.ring[v] != KRing::kUnreached;
    };
    std::vector<uint32_t> roi = std::move(kr.vertices);
    if (!params.force_in.empty())
      for (uint32_t v = 0; v < params.force_in.size(); ++v)
        if (params.force_in[v] && !reached(v) && (blocked.empty() || !blocked[v])) roi.push_back(v);
    rep.roi_vertices = roi.size();
    rep.rings = params.rings;
    clock.stage("roi", 0.45);

    // The faces around the ROI, each once (listed from its lowest-id ROI vertex); the volume
    // changes only on them. Listed before the remesh (its splits and flips keep every face
    // around the ROI around it) and again after it.
    auto faces_around = [&](const std::vector<uint32_t>& verts) {
      std::vector<uint32_t> out;
      if (8 * verts.size() < mesh.num_faces()) {
        md.mark.resize(mesh.num_vertices(), 0);
        for (uint32_t v : verts) md.mark[v] = 1;
        for (uint32_t v : verts)
          for_each_fan_corner(md.ct, v, [&](uint32_t c) {
            const uint32_t f = face_of(c);
            uint32_t lowest = kNoVertex;
            for (int k = 0; k < 3; ++k) {
              const uint32_t w = mesh.tri[3 * f + k];
              if (md.mark[w]) lowest = std::min(lowest, w);
            }
            if (lowest == v) out.push_back(f);
          });
        for (uint32_t v : verts) md.mark[v] = 0;
        std::sort(out.begin(), out.end());
      } else {
        // A region of a large part of the mesh (snapping makes one of most of it): a face mark and
        // one pass over it list the faces in order in O(faces), where sorting ~100k ids took 8 ms.
        std::vector<uint8_t> in(mesh.num_faces(), 0);
        for (uint32_t v : verts) for_each_fan_corner(md.ct, v, [&](uint32_t c) { in[face_of(c)] = 1; });
        for (std::size_t f = 0; f < in.size(); ++f)
          if (in[f]) out.push_back(static_cast<uint32_t>(f));
      }
      return out;
    };
    std::vector<uint32_t> roi_faces = faces_around(roi);
    auto roi_volume6 = [&] {
      double s6 = 0;
      for (uint32_t f : roi_faces) {
        const uint32_t a = mesh.tri[3 * f], b = mesh.tri[3 * f + 1], c = mesh.tri[3 * f + 2];
        s6 += face_volume6(md.origin, {mesh.x[a], mesh.y[a], mesh.z[a]}, {mesh.x[b], mesh.y[b], mesh.z[b]},
                           {mesh.x[c], mesh.y[c], mesh.z[c]});
      }
      return s6;
    };
    const double roi_volume6_before = roi_volume6();
    rep.roi_min_angle_before_deg = min_angle_of(mesh, roi_faces);

    // 4b. Local remesh of the ROI (Li et al.'s reconstruction step, made local): long edges split
    // toward the control lines' spacing, flips, tangential relaxation back onto the surface, the
    // chains and everything outside the ROI untouched, so the Laplacian below works on
    // well-shaped triangles. The new vertices join the ROI.
    LocalRemeshParams rmp;
    // Where the embedding made its triangles: its chains and the vertices it added (every
    // triangle it made has one).
    std::vector<uint32_t> focus;
    if (params.remesh) {
      focus = er.chain;
      for (uint32_t v = static_cast<uint32_t>(journal.vertices); v < mesh.num_vertices(); ++v) focus.push_back(v);
    }
    // After collapses and apex snaps: the chains replayed (a free vertex that took a chain
    // vertex's place takes its target; one moved onto a chain edge gets the target between its
    // ends'), the vertices removed from them dropped, then the vertices compacted away (only
    // ones this update made) and every list of vertex ids renumbered.
    auto drop_collapsed = [&](const LocalRemeshStats& rs) {
      md.target.ensure(mesh.num_vertices());
      using Kind = LocalRemeshStats::ChainEvent::Kind;
      for (const LocalRemeshStats::ChainEvent& ev : rs.chain_events) {
        if (ev.kind == Kind::slid) {
          const auto [v, w] = ev.moved;
          const uint32_t k = md.target.get(v), kw = md.target.get(w);
          const double t = ev.inserted.t;
          for (int d = 0; d < 3; ++d) er.target[3 * k + d] = (1 - t) * er.target[3 * k + d] + t * er.target[3 * kw + d];
          ux[k] = er.target[3 * k] - mesh.x[v];
          uy[k] = er.target[3 * k + 1] - mesh.y[v];
          uz[k] = er.target[3 * k + 2] - mesh.z[v];
          continue;
        }
        if (ev.kind == Kind::took_place) {
          const auto [u, w] = ev.moved;
          const uint32_t k = md.target.get(u);
          md.target.set(w, k);
          md.target.set(u, IndexScratch::kNone);
          er.chain[k] = w;
          continue;
        }
        const auto& in = ev.inserted;
        const uint32_t ka = md.target.get(in.a), kb = md.target.get(in.b);
        const auto k = static_cast<uint32_t>(er.chain.size());
        er.chain.push_back(in.v);
        er.chain_polyline.push_back(er.chain_polyline[ka]);
        for (int d = 0; d < 3; ++d) er.target.push_back((1 - in.t) * er.target[3 * ka + d] + in.t * er.target[3 * kb + d]);
        ux.push_back(er.target[3 * k] - mesh.x[in.v]);
        uy.push_back(er.target[3 * k + 1] - mesh.y[in.v]);
        uz.push_back(er.target[3 * k + 2] - mesh.z[in.v]);
        md.target.set(in.v, k);
      }
      std::vector<uint8_t> gone(er.chain.size(), 0);
      for (uint32_t u : rs.removed)
        if (const uint32_t k = md.target.get(u); k != IndexScratch::kNone) gone[k] = 1;
      // Ids from the lowest removed one up may change (a vertex an earlier update made, taken
      // away by this one, gets one of this update's in its place); those below keep theirs.
      // (The mesh may hold fewer vertices than at the start by now.)
      auto first = static_cast<uint32_t>(std::min(journal.vertices, mesh.num_vertices()));
      for (uint32_t u : rs.removed) first = std::min(first, u);
      const std::vector<uint32_t> remap = compact_vertices(em, rs.removed, first);
      auto renum = [&](uint32_t v) { return v < first ? v : v - first < remap.size() ? remap[v - first] : kNoVertex; };
      std::size_t n = 0;
      for (std::size_t k = 0; k < er.chain.size(); ++k) {
        if (gone[k]) continue;
        er.chain[n] = renum(er.chain[k]);
        for (int d = 0; d < 3; ++d) er.target[3 * n + d] = er.target[3 * k + d];
        er.chain_polyline[n] = er.chain_polyline[k];
        ux[n] = ux[k], uy[n] = uy[k], uz[n] = uz[k];
        ++n;
      }
      er.chain.resize(n), er.target.resize(3 * n), er.chain_polyline.resize(n);
      ux.resize(n), uy.resize(n), uz.resize(n);
      md.target.reset();
      md.target.ensure(mesh.num_vertices());
      for (std::size_t k = 0; k < n; ++k) md.target.set(er.chain[k], static_cast<uint32_t>(k));
      for (uint32_t& v : er.control_vertex) v = renum(v);
      for (uint64_t& e : er.chain_edges) {
        const uint32_t a = renum(static_cast<uint32_t>(e >> 32)), b = renum(static_cast<uint32_t>(e));
        e = (uint64_t{std::min(a, b)} << 32) | std::max(a, b);
      }
      // An edge of a removed vertex (none should be left: each collapse hands its chain edges
      // on) would hold kNoVertex; two chains along one edge hold it twice. Neither may stay: a
      // stale key renumbered by the next compaction reads past its map.
      std::sort(er.chain_edges.begin(), er.chain_edges.end());
      er.chain_edges.erase(std::unique(er.chain_edges.begin(), er.chain_edges.end()), er.chain_edges.end());
      std::erase_if(er.chain_edges, [](uint64_t e) {
        return static_cast<uint32_t>(e >> 32) == kNoVertex || static_cast<uint32_t>(e) == kNoVertex;
      });
      std::size_t r = 0;
      for (uint32_t v : roi)
        if (const uint32_t nv2 = renum(v); nv2 != kNoVertex) roi[r++] = nv2;
      roi.resize(r);
      rep.chain_vertices = er.chain.size();
    };
    // One remesh pass around `at`: its work reported, the new vertices in the ROI and its faces
    // listed again.
    auto remesh_pass = [&](std::span<const uint32_t> at, const LocalRemeshParams& p) {
      // One key per chain edge: where two chains run along one edge the embedding lists it
      // twice, and a collapse that unlocks the edge once would leave it locked to a removed
      // vertex (the update fuzz harness found it).
      er.chain_edges.erase(std::unique(er.chain_edges.begin(), er.chain_edges.end()), er.chain_edges.end());
      const LocalRemeshStats rs = remesh_region(em, roi, er.chain, er.chain_edges, at, p, er.control_vertex);
      rep.remesh_splits += rs.splits;
      rep.remesh_flips += rs.flips;
      rep.remesh_moves += rs.moves;
      rep.remesh_collapses += rs.collapses;
      rep.remesh_apex_snaps += rs.apex_snaps;
      rep.remesh_slides += rs.slides;
      if (!rs.removed.empty() || !rs.chain_events.empty()) drop_collapsed(rs);
      md.target.ensure(mesh.num_vertices());
      rep.roi_vertices = roi.size();
      roi_faces = faces_around(roi);
    };
    if (params.remesh) {
      rmp.target_edge = remesh_target(cl, md.mean_edge);
      rmp.max_edge = std::max(rmp.target_edge, md.mean_edge);
      rmp.grade_floor = std::clamp(params.remesh_grade_floor, 0.0, 1.0);
      // Before the solve, the needles the imprint made beside its chains are collapsed away
      // (vertices it made only): after it the chains are where the control lines are and a
      // collapse there would have to keep them straight as well.
      rmp.collapse = params.remesh_collapse;
      rmp.first_new = static_cast<uint32_t>(journal.vertices);
      // A resident model's earlier updates' vertices may go too, here only: before the solve
      // every move is in the journal, so a slot reused by the compaction rolls back with it.
      rmp.first_removable = static_cast<uint32_t>(std::min(md.original_vertices, journal.vertices));
      remesh_pass(focus, rmp);
      rmp.collapse = false;
      rmp.first_removable = std::numeric_limits<uint32_t>::max();
    }
    journal_positions_pre = journal.position.size();
    clock.stage("remesh", 0.5);

    // 5. Constrained deformation.
    DeformParams dp;
    dp.energy = params.energy == Energy::bilaplacian ? DeformEnergy::bilaplacian : DeformEnergy::laplacian;
    dp.weights = params.weights == Weights::uniform ? LaplacianWeights::uniform : LaplacianWeights::cotangent;
    std::vector<double> u(3 * roi.size(), 0.0);
    const DeformStats ds = deform_roi(view(mesh), md.ct, roi, md.target, ux, uy, uz, u, dp, &md.deform_scratch);
    if (ds.failed) throw Error("update: the deformation system could not be factored (degenerate ROI)");
    rep.roi_components = ds.components;
    rep.deform_assemble_s = ds.assemble_s;
    rep.deform_factor_s = ds.factor_s;
    rep.deform_solve_s = ds.solve_s;
    rep.deform_solver_bytes = ds.solver_bytes;
    rep.energy = params.energy == Energy::bilaplacian ? "bilaplacian" : "laplacian";
    rep.weights = params.weights == Weights::uniform ? "uniform" : "cotangent";
    rep.solver = std::string(backend_name(SpdSolver(dp.backend).backend()));

    // Apply: deformation points land exactly on their targets; free vertices move by u.
    moved_backup.reserve(roi.size());
    std::vector<uint8_t>& moved_mark = md.moved;
    moved_mark.resize(mesh.num_vertices(), 0);
    struct ClearMoved {
      std::vector<uint8_t>& mark;
      const std::vector<std::pair<uint32_t, std::array<double, 3>>>& list;
      ~ClearMoved() {
        for (const auto& [v, p] : list) mark[v] = 0;
      }
    } clear_moved{moved_mark, moved_backup};
    std::vector<double> before_deform(3 * roi.size());  // where the ROI's vertices were
    for (std::size_t s = 0; s < roi.size(); ++s) {
      const uint32_t v = roi[s];
      const std::array<double, 3> old{mesh.x[v], mesh.y[v], mesh.z[v]};
      before_deform[3 * s] = old[0], before_deform[3 * s + 1] = old[1], before_deform[3 * s + 2] = old[2];
      std::array<double, 3> now;
      if (md.target.get(v) != IndexScratch::kNone) {
        const uint32_t k = md.target.get(v);
        now = {er.target[3 * k], er.target[3 * k + 1], er.target[3 * k + 2]};
      } else {
        now = {old[0] + u[3 * s], old[1] + u[3 * s + 1], old[2] + u[3 * s + 2]};
      }
      // A solve that overflowed (or a singular system) must not reach the model: rolled back.
      if (!std::isfinite(now[0]) || !std::isfinite(now[1]) || !std::isfinite(now[2]))
        throw InvalidInput("update: the deformation solve gave vertex " + std::to_string(v) +
                           " a position that is not a finite number; nothing was changed");
      if (now == old) continue;
      if (v < journal.vertices) moved_backup.emplace_back(v, old), moved_mark[v] = 1;
      mesh.x[v] = now[0], mesh.y[v] = now[1], mesh.z[v] = now[2];
      if (v < journal.vertices) ++rep.vertices_moved;
      const double dx = now[0] - old[0], dy = now[1] - old[1], dz = now[2] - old[2];
      rep.max_displacement = std::max(rep.max_displacement, std::sqrt(dx * dx + dy * dy + dz * dz));
    }
    moved_backup_deform = moved_backup.size();
    clock.stage("deform", 0.7);

    // 5b. Where the deformation stretched or sheared triangles: the same remesh on the deformed
    // surface (projection onto it as it now is), the chains in place.
    // Only there: the faces whose smallest angle the solve took below 20 degrees (or made
    // worse below it); none, no second pass. The needles the first pass could not remove are
    // not tried again.
    std::vector<uint32_t> stretched;
    if (params.remesh) {
      IndexScratch at;
      at.ensure(mesh.num_vertices());
      for (std::size_t s = 0; s < roi.size(); ++s) at.set(roi[s], static_cast<uint32_t>(s));
      auto was = [&](uint32_t v) {
        const uint32_t s = at.get(v);
        return s == IndexScratch::kNone ? std::array<double, 3>{mesh.x[v], mesh.y[v], mesh.z[v]}
                                        : std::array<double, 3>{before_deform[3 * s], before_deform[3 * s + 1], before_deform[3 * s + 2]};
      };
      // By the cosine of each face's smallest angle (no trigonometry over the ROI's faces). 20
      // degrees: 0.9397; a degree worse near there: 0.005 more.
      auto max_cos = [](const std::array<double, 3>& a, const std::array<double, 3>& b, const std::array<double, 3>& c) {
        return triangle_max_cos(a.data(), b.data(), c.data());
      };
      constexpr double kCos20 = 0.9396926207859084;
      for (uint32_t f : roi_faces) {
        const uint32_t t[3] = {mesh.tri[3 * f], mesh.tri[3 * f + 1], mesh.tri[3 * f + 2]};
        const double now = max_cos({mesh.x[t[0]], mesh.y[t[0]], mesh.z[t[0]]}, {mesh.x[t[1]], mesh.y[t[1]], mesh.z[t[1]]},
                                   {mesh.x[t[2]], mesh.y[t[2]], mesh.z[t[2]]});
        if (!(now > kCos20)) continue;
        // A thin face the update made (it has a vertex the update added) gets a second try with
        // the collapses too, on the deformed surface where the first pass's refusals may not hold.
        const bool made = params.remesh_collapse && (t[0] >= journal.vertices || t[1] >= journal.vertices || t[2] >= journal.vertices);
        const double then = max_cos(was(t[0]), was(t[1]), was(t[2]));
        if (made || now > std::max(then, kCos20) + 0.005) stretched.insert(stretched.end(), t, t + 3);
      }
      std::sort(stretched.begin(), stretched.end());
      stretched.erase(std::unique(stretched.begin(), stretched.end()), stretched.end());
    }
    if (params.remesh && !stretched.empty()) {
      LocalRemeshParams post = rmp;
      post.focus_only = true;
      // The chains are on their control segments now: a collapse along a chain, a vertex
      // taking a chain vertex's place and an apex moved onto a chain edge all keep them there.
      post.collapse = params.remesh_collapse;
      // Chain vertices slide along their chains only here, where the chains are straight on
      // their control segments: before the solve a slide moves a target as well, and on the
      // Babbitt sweep that folded one edit (x 0.15, +25 ft) for no gain in quality.
      post.slide = params.remesh_collapse;
      remesh_pass(stretched, post);
    }
    rep.roi_min_angle_after_deg = min_angle_of(mesh, roi_faces);
    std::vector<uint32_t> roi_sorted(roi);
    std::sort(roi_sorted.begin(), roi_sorted.end());
    clock.stage("remesh_after", 0.75);

    // 6. The spatial index follows the edit; then measure the result on it.
    scene_replaced = true;
    {
      // Faces whose ids changed (splits), that were appended, or that have a moved vertex
      // (all of those are ROI faces).
      // Repeats are fine: Scene::update marks each face once (and sorts only the patch it keeps).
      std::vector<uint32_t> changed(roi_faces);
      for (const auto& [corner, old] : journal.tri)
        if (corner / 3 < mesh.num_faces()) changed.push_back(corner / 3);  // (a collapse may have removed the face)
      for (std::size_t f = journal.faces; f < mesh.num_faces(); ++f) changed.push_back(static_cast<uint32_t>(f));
      md.scene->update(view(mesh), changed);
    }
    clock.stage("index", 0.8);

    // Exact snap: every control point is a vertex at its coordinates; every control segment
    // lies on output edges (measured as the distance of points along it to the output).
    std::size_t snapped = 0;
    const double tol = 1e-9 * std::max(md.diagonal, 1.0);
    for (uint32_t i = 0; i < np; ++i) {
      const uint32_t v = er.control_vertex[i];
      const double dx = mesh.x[v] - cl.x[i], dy = mesh.y[v] - cl.y[i], dz = mesh.z[v] - cl.z[i];
      if (std::sqrt(dx * dx + dy * dy + dz * dz) <= tol) ++snapped;
    }
    rep.snap_ratio = static_cast<double>(snapped) / static_cast<double>(np);
    {
      std::vector<double> qx, qy, qz;
      // At the control points the gap is their distance to their own vertex (measured above);
      // along each segment, points a quarter of a mean edge apart (4 to 64 of them: a chain vertex
      // off its segment takes the faces of its edges, a mean edge long, off with it) measured
      // against the output surface: a chain that left its segment anywhere shows.
      for (uint32_t i = 0; i < np; ++i) {
        const uint32_t v = er.control_vertex[i];
        const double dx = mesh.x[v] - cl.x[i], dy = mesh.y[v] - cl.y[i], dz = mesh.z[v] - cl.z[i];
        rep.max_snap_gap = std::max(rep.max_snap_gap, std::sqrt(dx * dx + dy * dy + dz * dz));
      }
      for (uint32_t l = 0; l < cl.num_polylines(); ++l) {
        const uint32_t s = cl.start[l], e = cl.start[l + 1];
        const uint32_t segs = cl.closed[l] ? e - s : e - s - 1;
        for (uint32_t k = 0; k < segs; ++k) {
          const uint32_t a = s + k, b = s + (k + 1) % (e - s);
          const double len = std::hypot(cl.x[b] - cl.x[a], cl.y[b] - cl.y[a], cl.z[b] - cl.z[a]);
          const int n = static_cast<int>(std::clamp(std::ceil(len / (0.25 * md.mean_edge)), 4.0, 64.0));
          for (int j = 1; j <= n; ++j) {
            const double t = static_cast<double>(j) / (n + 1);
            qx.push_back(cl.x[a] + t * (cl.x[b] - cl.x[a]));
            qy.push_back(cl.y[a] + t * (cl.y[b] - cl.y[a]));
            qz.push_back(cl.z[a] + t * (cl.z[b] - cl.z[a]));
          }
        }
      }
      std::vector<double> gap(qx.size());
      // Points along the lines are in order (coherent), and almost all lie on the output: a
      // search within a hair of them answers those, only the others get the full search.
      QueryOptions along;
      along.coherent = true;
      closest_distances_reach_first(*md.scene, view(mesh), qx, qy, qz, gap, 1e-3 * md.mean_edge, along);
      for (double g : gap) rep.max_snap_gap = std::max(rep.max_snap_gap, g);
    }

    clock.stage("snap_metrics", 0.85);

    // Validity of the output: closed, manifold, and no self-intersections involving the ROI.
    // Edge classes change only at the corners the edit touched: the journal has their first
    // (original) status, appended corners had none.
    std::size_t border = md.border_corners, bad = md.bad_corners;
    {
      std::vector<std::pair<uint32_t, EdgeStatus>> first(journal.status);
      std::stable_sort(first.begin(), first.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
      first.erase(std::unique(first.begin(), first.end(), [](const auto& a, const auto& b) { return a.first == b.first; }),
                  first.end());
      for (const auto& [c, old] : first) {
        const EdgeStatus now = md.ct.edge_status[c];
        border = border - (old == EdgeStatus::border ? 1 : 0) + (now == EdgeStatus::border ? 1 : 0);
        bad = bad - (is_bad(old) ? 1 : 0) + (is_bad(now) ? 1 : 0);
      }
      for (std::size_t c = 3 * journal.faces; c < md.ct.edge_status.size(); ++c) {
        border += md.ct.edge_status[c] == EdgeStatus::border ? 1 : 0;
        bad += is_bad(md.ct.edge_status[c]) ? 1 : 0;
      }
    }
    rep.output_closed = border == 0;
    rep.output_manifold = bad == 0 && md.pinched_vertices == 0;
    if (params.check_self_intersections) {
      // A region of a fifth of the mesh or more is checked faster by the whole-mesh collision
      // search (one tree, each pair once) than by one index query per face.
      std::vector<std::pair<uint32_t, uint32_t>> pairs;
      // The longest search of an update (0.65 s for the section loops of a 1M model): it stops
      // within a block when cancelled, and reports its progress.
      const Checkpoint searching = clock.checkpoint("self_intersections", 0.95);
      if (5 * roi_faces.size() >= mesh.num_faces()) {
        for (const auto& pr : self_intersections(view(mesh), {.checkpoint = &searching}))
          if (std::binary_search(roi_faces.begin(), roi_faces.end(), pr.first) ||
              std::binary_search(roi_faces.begin(), roi_faces.end(), pr.second))
            pairs.push_back(pr);
      } else {
        // The fans of the ROI's vertices certified first (exact; a pinched input vertex's
        // corner-table fan is one of several, and a non-manifold edge stops a fan walk, so then
        // none is): pairs through a certified
        // corner need no exact test, and they are most of the candidates.
        const IndexScratch* cert = nullptr;
        if (md.pinched_vertices == 0 && bad == 0) {
          std::vector<uint32_t> verts;
          md.mark.resize(mesh.num_vertices(), 0);
          for (uint32_t f : roi_faces)
            for (int k = 0; k < 3; ++k)
              if (const uint32_t v = mesh.tri[3 * f + k]; !md.mark[v]) md.mark[v] = 1, verts.push_back(v);
          for (uint32_t v : verts) md.mark[v] = 0;
          std::vector<uint8_t> ok(verts.size(), 0);
          const MeshView mv = view(mesh);
          parallel_blocks(verts.size(), 2048, [&](std::size_t lo, std::size_t hi) {
            uint32_t na[kMaxCertifiedFan], nb[kMaxCertifiedFan];
            for (std::size_t i = lo; i < hi; ++i) {
              uint32_t k = 0;
              bool fits = true;
              for_each_fan_corner(md.ct, verts[i], [&](uint32_t c) {
                if (k == kMaxCertifiedFan) {
                  fits = false;
                  return;
                }
                na[k] = mesh.tri[next_corner(c)], nb[k] = mesh.tri[prev_corner(c)], ++k;
              });
              ok[i] = fits && fan_certified(mv, verts[i], na, nb, k) ? 1 : 0;
            }
          });
          md.certified.ensure(mesh.num_vertices());
          for (std::size_t i = 0; i < verts.size(); ++i) md.certified.set(verts[i], ok[i]);
          cert = &md.certified;
        }
        pairs = md.scene->intersecting_pairs(view(mesh), roi_faces, cert, &searching);
      }
      rep.self_intersections_found = pairs.size();
      // Local repair: relax the free ROI vertices around the intersecting faces (deformation
      // points and everything outside the ROI stay put, so exactness and locality hold), widening
      // the relaxed patch each round, until the ROI is clean or the rounds run out.
      for (int round = 0; round < params.repair_rounds && !pairs.empty(); ++round) {
        std::vector<uint32_t> seeds;
        for (const auto& [f, g] : pairs)
          for (uint32_t face : {f, g})
            for (int k = 0; k < 3; ++k) seeds.push_back(mesh.tri[3 * face + k]);
        std::sort(seeds.begin(), seeds.end());
        seeds.erase(std::unique(seeds.begin(), seeds.end()), seeds.end());
        const KRing around = k_ring(md.ct, mesh.tri, seeds, 1 + static_cast<uint32_t>(round));
        std::vector<uint32_t> free;
        for (uint32_t v : around.vertices) {
          const bool in_roi = std::binary_search(roi_sorted.begin(), roi_sorted.end(), v);
          if (in_roi && md.target.get(v) == IndexScratch::kNone) free.push_back(v);
        }
        if (free.empty()) break;
        for (uint32_t v : free)
          if (v < journal.vertices && !moved_mark[v]) moved_mark[v] = 1, moved_backup.emplace_back(v, std::array<double, 3>{mesh.x[v], mesh.y[v], mesh.z[v]});
        relax_vertices(mesh.x, mesh.y, mesh.z, mesh.tri, md.ct, free, 0.5, 3);
        rep.vertices_relaxed += free.size();
        std::vector<uint32_t> touched;
        for (uint32_t v : free) for_each_fan_corner(md.ct, v, [&](uint32_t c) { touched.push_back(face_of(c)); });
        std::sort(touched.begin(), touched.end());
        touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
        md.scene->update(view(mesh), touched);
        // Only faces with a relaxed vertex can have changed: keep the other pairs, re-check those.
        std::vector<std::pair<uint32_t, uint32_t>> still;
        for (const auto& pr : pairs)
          if (!std::binary_search(touched.begin(), touched.end(), pr.first) &&
              !std::binary_search(touched.begin(), touched.end(), pr.second))
            still.push_back(pr);
        for (const auto& pr : md.scene->intersecting_pairs(view(mesh), touched)) still.push_back(pr);
        std::sort(still.begin(), still.end());
        still.erase(std::unique(still.begin(), still.end()), still.end());
        pairs = std::move(still);
      }
      // What relaxation cannot undo (folds between faces whose vertices are mostly deformation
      // points) may untangle by flipping the non-chain edges of the faces involved: a flip is
      // kept when it lowers the number of intersecting pairs among the faces around it.
      if (!pairs.empty() && params.repair_rounds > 0) {
        std::vector<uint32_t> roi_face_set(roi_faces);  // sorted already
        auto in_roi_face = [&](uint32_t f) { return std::binary_search(roi_face_set.begin(), roi_face_set.end(), f); };
        auto local_count = [&](const std::vector<uint32_t>& faces) {
          std::size_t n = 0;
          for (std::size_t i = 0; i < faces.size(); ++i)
            for (std::size_t j = i + 1; j < faces.size(); ++j) {
              Vec3d ta[3], tb[3];
              uint32_t va[3], vb[3];
              for (int k = 0; k < 3; ++k) {
                va[k] = mesh.tri[3 * faces[i] + k], vb[k] = mesh.tri[3 * faces[j] + k];
                ta[k] = {mesh.x[va[k]], mesh.y[va[k]], mesh.z[va[k]]};
                tb[k] = {mesh.x[vb[k]], mesh.y[vb[k]], mesh.z[vb[k]]};
              }
              n += faces_intersect_improperly(ta, va, tb, vb) ? 1 : 0;
            }
          return n;
        };
        // Each flip trial recounts the pairs of its region, so the pass is bounded by a budget of
        // pair tests (a fuzzed update with thousands of intersecting pairs spent seconds here on
        // a 300-triangle mesh); what it leaves is reported as remaining pairs.
        constexpr std::size_t kFlipPairTests = 1'000'000;  // ~180 pairs' regions of 40 faces; ~0.1 s
        std::size_t budget = kFlipPairTests;
        std::vector<uint32_t> flipped_faces;
        for (int attempt = 0; attempt < 3 && !pairs.empty() && budget > 0; ++attempt) {
          bool any = false;
          for (const auto& [f0, g0] : std::vector<std::pair<uint32_t, uint32_t>>(pairs)) {
            std::vector<uint32_t> seeds;
            for (uint32_t face : {f0, g0})
              for (int k = 0; k < 3; ++k) seeds.push_back(mesh.tri[3 * face + k]);
            const KRing around = k_ring(md.ct, mesh.tri, seeds, 1);
            std::vector<uint32_t> region;
            for (uint32_t v : around.vertices) for_each_fan_corner(md.ct, v, [&](uint32_t c) { region.push_back(face_of(c)); });
            std::sort(region.begin(), region.end());
            region.erase(std::unique(region.begin(), region.end()), region.end());
            const std::size_t cost = 7 * (region.size() * (region.size() - 1) / 2);  // one count + up to six trials
            if (cost > budget) {
              budget = 0;
              break;
            }
            budget -= cost;
            std::size_t base = local_count(region);
            for (uint32_t face : {f0, g0})
              for (uint32_t k = 0; k < 3 && base > 0; ++k) {
                const uint32_t c = 3 * face + k;
                const uint32_t a = mesh.tri[next_corner(c)], b = mesh.tri[prev_corner(c)];
                const uint64_t key = (uint64_t{std::min(a, b)} << 32) | std::max(a, b);
                if (std::binary_search(er.chain_edges.begin(), er.chain_edges.end(), key)) continue;
                if (md.ct.edge_status[c] != EdgeStatus::manifold || !in_roi_face(face) || !in_roi_face(face_of(md.ct.opp[c])))
                  continue;
                const uint32_t other = face_of(md.ct.opp[c]);
                if (!flip_edge(em, c)) continue;
                // Kept or flipped back, the two faces are listed: flipped back, their ids may hold
                // each other's corners (a pair listed under them would be stale).
                flipped_faces.push_back(face), flipped_faces.push_back(other);
                const std::size_t now = local_count(region);
                if (now < base) {
                  base = now;
                  any = true;
                  ++rep.edges_flipped;
                } else {
                  flip_edge(em, next_corner(c));  // the new edge is opposite next(c): flip it back
                }
              }
          }
          if (flipped_faces.empty()) break;
          std::sort(flipped_faces.begin(), flipped_faces.end());
          flipped_faces.erase(std::unique(flipped_faces.begin(), flipped_faces.end()), flipped_faces.end());
          md.scene->update(view(mesh), flipped_faces);
          std::vector<std::pair<uint32_t, uint32_t>> still;
          for (const auto& pr : pairs)
            if (!std::binary_search(flipped_faces.begin(), flipped_faces.end(), pr.first) &&
                !std::binary_search(flipped_faces.begin(), flipped_faces.end(), pr.second))
              still.push_back(pr);
          for (const auto& pr : md.scene->intersecting_pairs(view(mesh), flipped_faces)) still.push_back(pr);
          std::sort(still.begin(), still.end());
          still.erase(std::unique(still.begin(), still.end()), still.end());
          pairs = std::move(still);
          if (!any) break;
        }
      }
      rep.self_intersecting_pairs = pairs.size();
      rep.self_intersections_fixed = rep.self_intersections_found - std::min(rep.self_intersections_found, pairs.size());
      clock.stage("self_intersections", 0.95);
    }
    // Every control segment lies on the output, except by up to half the gap a reported merge
    // of two crossing lines closed.
    {
      const double cover_tol = 1e-6 * std::max(md.diagonal, 1.0);
      rep.segments_covered = rep.max_snap_gap <= cover_tol + 0.5 * rep.max_crossing_gap * (1 + 1e-9);
    }
    // Quality of the faces the update created or moved, against those faces as they were.
    {
      // First position of each moved input vertex and first vertex of each rewritten corner,
      // in the model's scratch maps (O(changed) per update, no hash maps: 15 ms at 1M before).
      // Appended vertices have no position to go back to: their faces are created ones.
      struct ResetOrig {
        Model::Impl& md;
        ~ResetOrig() {
          md.orig_at.reset();
          md.orig_corner.reset();
        }
      } reset_orig{md};
      std::vector<std::array<double, 3>> orig_pos;
      md.orig_at.ensure(journal.vertices);
      auto note = [&](uint32_t v, const std::array<double, 3>& p) {
        if (v < journal.vertices && md.orig_at.get(v) == IndexScratch::kNone)
          md.orig_at.set(v, static_cast<uint32_t>(orig_pos.size())), orig_pos.push_back(p);
      };
      for (std::size_t k = 0; k < journal_positions_pre; ++k) note(journal.position[k].first, journal.position[k].second);
      for (std::size_t k = 0; k < moved_backup_deform; ++k) note(moved_backup[k].first, moved_backup[k].second);
      for (std::size_t k = journal_positions_pre; k < journal.position.size(); ++k) note(journal.position[k].first, journal.position[k].second);
      for (std::size_t k = moved_backup_deform; k < moved_backup.size(); ++k) note(moved_backup[k].first, moved_backup[k].second);
      md.orig_corner.ensure(3 * journal.faces);
      for (const auto& [c, v] : journal.tri)
        if (md.orig_corner.get(c) == IndexScratch::kNone) md.orig_corner.set(c, v);
      auto orig_vertex = [&](uint32_t c) { return c < 3 * journal.faces ? md.orig_corner.get(c) : IndexScratch::kNone; };
      auto now_pos = [&](uint32_t v) { return std::array<double, 3>{mesh.x[v], mesh.y[v], mesh.z[v]}; };
      auto old_pos = [&](uint32_t v) {
        const uint32_t i = v < journal.vertices ? md.orig_at.get(v) : IndexScratch::kNone;
        return i != IndexScratch::kNone ? orig_pos[i] : now_pos(v);
      };
      std::vector<uint32_t> changed_faces;
      {
        std::vector<uint32_t> cand(roi_faces);
        for (const auto& [c, v] : journal.tri)
          if (c / 3 < mesh.num_faces()) cand.push_back(c / 3);
        std::sort(cand.begin(), cand.end());
        cand.erase(std::unique(cand.begin(), cand.end()), cand.end());
        for (uint32_t f : cand) {
          bool changed = f >= journal.faces;
          for (int k = 0; k < 3 && !changed; ++k) {
            const uint32_t c = 3 * f + static_cast<uint32_t>(k);
            if (const uint32_t o = orig_vertex(c); o != IndexScratch::kNone && o != mesh.tri[c]) changed = true;
            if (old_pos(mesh.tri[c]) != now_pos(mesh.tri[c])) changed = true;
          }
          if (changed) changed_faces.push_back(f);
        }
        for (std::size_t f = journal.faces; f < mesh.num_faces(); ++f)
          if (!std::binary_search(cand.begin(), cand.end(), static_cast<uint32_t>(f))) changed_faces.push_back(static_cast<uint32_t>(f));
      }
      // By the cosine of each face's smallest angle (its largest cosine): bins and the
      // 20- and 5-degree lines compared without trigonometry, one acos per minimum at the end.
      const double kCos[5] = {0.99619469809174555, 0.98480775301220802, 0.93969262078590832, 0.86602540378443860,
                              0.70710678118654752};  // 5, 10, 20, 30, 45 degrees
      auto bin = [&](double mc, std::array<std::size_t, 6>& h) {
        std::size_t b = 0;
        while (b < 5 && !(mc > kCos[b])) ++b;
        h[b]++;
      };
      auto max_cos_of = [&](const std::array<std::array<double, 3>, 3>& t) {
        return triangle_max_cos(t[0].data(), t[1].data(), t[2].data());
      };
      double worst_before = -1, worst_after = -1, worst_created = -1;
      std::vector<std::pair<uint32_t, double>> created_low;  // created faces under 20 degrees
      for (uint32_t f : changed_faces) {
        const double after = max_cos_of({now_pos(mesh.tri[3 * f]), now_pos(mesh.tri[3 * f + 1]), now_pos(mesh.tri[3 * f + 2])});
        bin(after, rep.quality_after.histogram);
        worst_after = std::max(worst_after, after);
        ++rep.quality_after.faces;
        bool created = f >= journal.faces;
        for (int k = 0; k < 3 && !created; ++k) {
          const uint32_t o = orig_vertex(3 * f + static_cast<uint32_t>(k));
          created = o != IndexScratch::kNone && o != mesh.tri[3 * f + static_cast<uint32_t>(k)];
        }
        if (created) {
          bin(after, rep.quality_created.histogram);
          worst_created = std::max(worst_created, after);
          ++rep.quality_created.faces;
          if (after > kCos[2]) created_low.push_back({f, after});
        }
        if (f >= journal.faces) continue;
        std::array<std::array<double, 3>, 3> t;
        for (int k = 0; k < 3; ++k) {
          const uint32_t c = 3 * f + static_cast<uint32_t>(k);
          const uint32_t o = orig_vertex(c);
          t[static_cast<std::size_t>(k)] = old_pos(o != IndexScratch::kNone ? o : mesh.tri[c]);
        }
        const double before = max_cos_of(t);
        bin(before, rep.quality_before.histogram);
        worst_before = std::max(worst_before, before);
        ++rep.quality_before.faces;
        if (!created) {
          rep.moved_faces_made_below_20 += !(before > kCos[2]) && after > kCos[2] ? 1 : 0;
          rep.moved_faces_made_below_5 += !(before > kCos[0]) && after > kCos[0] ? 1 : 0;
        }
      }
      // Which of the created faces under 20 degrees the input had as bad there: the input's
      // worst face at each of their input vertices, from the faces the update rewrote (their
      // first corners and positions) and the untouched faces around the vertex (first
      // positions). Only when there are such faces: O(rewritten corners).
      if (!created_low.empty()) {
        std::vector<uint32_t> rewritten;
        for (const auto& [c, v] : journal.tri)
          if (c / 3 < journal.faces) rewritten.push_back(c / 3);
        std::sort(rewritten.begin(), rewritten.end());
        rewritten.erase(std::unique(rewritten.begin(), rewritten.end()), rewritten.end());
        std::vector<std::pair<uint32_t, double>> was_at;  // (input vertex, a face's cosine there)
        for (uint32_t f : rewritten) {
          std::array<std::array<double, 3>, 3> t;
          uint32_t o[3];
          for (int k = 0; k < 3; ++k) {
            const uint32_t c = 3 * f + static_cast<uint32_t>(k);
            const uint32_t ov = orig_vertex(c);
            o[k] = ov != IndexScratch::kNone ? ov : mesh.tri[c];
            t[static_cast<std::size_t>(k)] = old_pos(o[k]);
          }
          const double mc = max_cos_of(t);
          for (uint32_t v : o)
            if (v < journal.vertices) was_at.push_back({v, mc});
        }
        std::sort(was_at.begin(), was_at.end());
        auto worst_input_at = [&](uint32_t v) {
          double w = -1;
          for (auto it = std::lower_bound(was_at.begin(), was_at.end(), std::pair<uint32_t, double>{v, -2.0});
               it != was_at.end() && it->first == v; ++it)
            w = std::max(w, it->second);
          for_each_fan_corner(md.ct, v, [&](uint32_t c) {
            const uint32_t g = face_of(c);
            if (g >= journal.faces || std::binary_search(rewritten.begin(), rewritten.end(), g)) return;
            w = std::max(w, max_cos_of({old_pos(mesh.tri[3 * g]), old_pos(mesh.tri[3 * g + 1]), old_pos(mesh.tri[3 * g + 2])}));
          });
          return w;
        };
        for (const auto& [f, mc] : created_low) {
          double input_worst = -1;
          for (int k = 0; k < 3; ++k)
            if (const uint32_t v = mesh.tri[3 * f + k]; v < journal.vertices) input_worst = std::max(input_worst, worst_input_at(v));
          if (!(mc <= input_worst + 1e-12)) continue;
          ++rep.created_below_20_inherited;
          if (mc > kCos[0]) ++rep.created_below_5_inherited;
        }
      }
      auto degrees = [](double mc) { return mc < -0.5 ? 180.0 : std::acos(std::clamp(mc, -1.0, 1.0)) * 180 / std::numbers::pi; };
      rep.quality_before.min_angle_deg = degrees(worst_before);
      rep.quality_after.min_angle_deg = degrees(worst_after);
      rep.quality_created.min_angle_deg = degrees(worst_created);
    }
    // Degenerate faces (exactly collinear corners: no normal, no orientation) among the ROI's,
    // as `lode check` tests them; the self-intersection search above cannot see them.
    for (uint32_t f : roi_faces) {
      const uint32_t a = mesh.tri[3 * f], b = mesh.tri[3 * f + 1], c = mesh.tri[3 * f + 2];
      const bool flat = orient2d(mesh.x[a], mesh.y[a], mesh.x[b], mesh.y[b], mesh.x[c], mesh.y[c]) == 0 &&
                        orient2d(mesh.y[a], mesh.z[a], mesh.y[b], mesh.z[b], mesh.y[c], mesh.z[c]) == 0 &&
                        orient2d(mesh.z[a], mesh.x[a], mesh.z[b], mesh.x[b], mesh.z[c], mesh.x[c]) == 0;
      if (a == b || b == c || a == c || flat) ++rep.degenerate_faces;
    }
    rep.output_valid = rep.output_manifold && rep.self_intersecting_pairs == 0 && rep.degenerate_faces == 0 &&
                       (rep.output_closed || !input_closed) &&
                       rep.segments_covered;
    // Volume: splits keep the surface, so only the ROI faces change it.
    rep.volume_after = md.volume + (roi_volume6() - roi_volume6_before) / 6.0;
    md.volume = rep.volume_after;
    md.border_corners = border;
    md.bad_corners = bad;
    rep.output_vertices = mesh.num_vertices();
    rep.output_faces = mesh.num_faces();
    clock.stage("validate", 1.0);
    if (!rep.output_valid && !params.keep_invalid) {
      std::ostringstream s;
      s << "update: the result would not be valid (";
      const char* sep = "";
      if (rep.self_intersecting_pairs > 0) s << sep << rep.self_intersecting_pairs << " self-intersecting face pairs left in the ROI", sep = "; ";
      if (rep.degenerate_faces > 0) s << sep << rep.degenerate_faces << " degenerate faces (collinear corners) in the ROI", sep = "; ";
      if (!rep.segments_covered) s << sep << "a control segment " << rep.max_snap_gap << " off the surface", sep = "; ";
      if (!rep.output_manifold) s << sep << "not manifold", sep = "; ";
      if (input_closed && !rep.output_closed) s << sep << "not closed";
      s << "): the model is unchanged";
      throw ConstraintError(s.str());
    }
  } catch (...) {
    // Undone in the reverse order of the edits: the repair's moves, the second remesh's, the
    // deformation's, then the journal (the first remesh's moves and every topology change).
    // Restoring the deformation first and the journal after it would put a vertex only the
    // second remesh moved back where the deformation had taken it.
    auto put = [&](uint32_t v, const std::array<double, 3>& p) { mesh.x[v] = p[0], mesh.y[v] = p[1], mesh.z[v] = p[2]; };
    const std::size_t d = std::min(moved_backup_deform, moved_backup.size());
    for (std::size_t k = moved_backup.size(); k-- > d;) put(moved_backup[k].first, moved_backup[k].second);
    const std::size_t jp = std::min(journal_positions_pre, journal.position.size());
    for (std::size_t k = journal.position.size(); k-- > jp;)
      if (journal.position[k].first < journal.vertices) put(journal.position[k].first, journal.position[k].second);
    journal.position.resize(jp);
    for (std::size_t k = d; k-- > 0;) put(moved_backup[k].first, moved_backup[k].second);
    roll_back(em, journal);
    md.volume = volume_at_start;
    md.border_corners = border_at_start;
    md.bad_corners = bad_at_start;
    if (scene_replaced) md.scene = std::make_unique<Scene>(view(mesh));
    throw;
  }
  em.journal = nullptr;
  md.faces_reoriented = 0;
  clock.finish();
}

Model ModelAccess::one_shot(Mesh mesh) { return Model(std::move(mesh), true); }
Mesh& ModelAccess::mesh(Model& model) { return model.impl_->mesh; }
double ModelAccess::mean_edge(const Model& model) { return model.impl_->mean_edge; }
bool ModelAccess::closed(const Model& model) { return model.impl_->border_corners == 0; }

UpdateResult update(const Mesh& mesh, const Polylines& polylines, const UpdateParams& params) {
  return update(Mesh(mesh), polylines, params);
}

UpdateResult update(Mesh&& mesh, const Polylines& polylines, const UpdateParams& params) {
  if (!(params.simplify_ratio > 0 && params.simplify_ratio <= 1))
    throw InvalidInput("update: the simplification ratio must be in (0, 1]");
  Model model(std::move(mesh));
  UpdateResult r;
  UpdateParams keep = params;
  keep.keep_invalid = true;  // written for inspection, exit 1
  r.report = model.update(polylines, keep);
  r.mesh = model.release();
  if (params.simplify_ratio < 1) {
    const auto t0 = std::chrono::steady_clock::now();
    SimplifyParams sp;
    sp.ratio = params.simplify_ratio;
    sp.lock_lines = polylines;
    sp.lock_distance = params.simplify_lock_distance >= 0 ? params.simplify_lock_distance : 2 * r.report.mean_edge_length;
    sp.control = params.control;
    SimplifyResult s = simplify(r.mesh, sp);
    r.report.simplified = true;
    r.report.simplify_faces_before = r.mesh.num_faces();
    r.report.simplify_locked_vertices = s.report.locked_vertices;
    r.report.simplify_max_error = s.report.max_error;
    r.mesh = std::move(s.mesh);
    r.report.output_vertices = r.mesh.num_vertices();
    r.report.output_faces = r.mesh.num_faces();
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    auto total = std::find_if(r.report.timings_s.begin(), r.report.timings_s.end(), [](const auto& t) { return t.first == "total"; });
    if (total != r.report.timings_s.end()) total->second += dt;
    r.report.timings_s.insert(total, {"simplify", dt});
  }
  return r;
}

}  // namespace lode
