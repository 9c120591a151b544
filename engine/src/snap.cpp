// Snapping (points, lines, boundaries) on the resident-model machinery, and boundary clipping;
// see lode/snap.hpp.
#include "lode/snap.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <numbers>
#include <unordered_map>
#include <unordered_set>

#include "engine/src/mesh_view.hpp"
#include "engine/src/model_access.hpp"
#include "engine/src/stage_clock.hpp"
#include "kernels/geometry/measures.hpp"
#include "kernels/polyline/crossings.hpp"
#include "kernels/polyline/preprocess.hpp"
#include "kernels/spatial/scene.hpp"
#include "kernels/topology/corner_table.hpp"
#include "kernels/topology/neighbourhood.hpp"
#include "lode/check.hpp"
#include "lode/error.hpp"
#include "lode/update.hpp"

namespace lode {

using namespace kernels;

namespace {

ControlPolylines drop_polylines(const ControlPolylines& cl, const std::vector<uint8_t>& drop) {
  ControlPolylines out;
  out.start.assign(1, 0);
  for (uint32_t l = 0; l < cl.num_polylines(); ++l) {
    if (drop[l]) continue;
    for (uint32_t i = cl.start[l]; i < cl.start[l + 1]; ++i) {
      out.x.push_back(cl.x[i]), out.y.push_back(cl.y[i]), out.z.push_back(cl.z[i]);
      out.key.push_back(cl.key[i]), out.key_kind.push_back(cl.key_kind[i]);
    }
    out.start.push_back(static_cast<uint32_t>(out.x.size()));
    out.closed.push_back(cl.closed[l]);
    out.source.push_back(cl.source[l]);
  }
  number_nodes(out);
  return out;
}

void append_polylines(Polylines& to, const Polylines& from) {
  for (std::size_t l = 0; l < from.num_polylines(); ++l) {
    to.begin_polyline(from.closed[l] != 0);
    for (uint32_t i = from.start[l]; i < from.start[l + 1]; ++i) to.add_point(from.x[i], from.y[i], from.z[i]);
  }
}

double min_angle_deg(const Mesh& m, std::size_t f) {
  double best = 180;
  for (int k = 0; k < 3; ++k) {
    const uint32_t a = m.tri[3 * f + k], b = m.tri[3 * f + (k + 1) % 3], c = m.tri[3 * f + (k + 2) % 3];
    const double ux = m.x[b] - m.x[a], uy = m.y[b] - m.y[a], uz = m.z[b] - m.z[a];
    const double vx = m.x[c] - m.x[a], vy = m.y[c] - m.y[a], vz = m.z[c] - m.z[a];
    const double d = ux * vx + uy * vy + uz * vz;
    const double cx = uy * vz - uz * vy, cy = uz * vx - ux * vz, cz = ux * vy - uy * vx;
    best = std::min(best, std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), d) * 180 / std::numbers::pi);
  }
  return best;
}

struct KeyHash {
  std::size_t operator()(const std::array<uint64_t, 3>& k) const noexcept {
    return std::hash<uint64_t>()(k[0] * 0x9E3779B97F4A7C15ull ^ k[1] * 0xC2B2AE3D27D4EB4Full ^ k[2]);
  }
};

std::array<uint64_t, 3> point_key(double x, double y, double z) {
  return {std::bit_cast<uint64_t>(x), std::bit_cast<uint64_t>(y), std::bit_cast<uint64_t>(z)};
}

}  // namespace

SnapResult snap(const Mesh& mesh, const SnapInput& in, const SnapParams& params) {
  validate_mesh(mesh);
  SnapResult res;
  SnapReport& rep = res.report;
  StageClock clock(rep.timings_s, params.control, "snap");
  const std::size_t np = in.points.size(), nl = in.lines.num_polylines(), nb = in.boundaries.num_polylines();
  for (std::size_t i = 0; i < np; ++i)
    if (!std::isfinite(in.points.x[i]) || !std::isfinite(in.points.y[i]) || !std::isfinite(in.points.z[i]))
      throw InvalidInput("constraint point " + std::to_string(i) + ": coordinate is not a finite number");
  if (np + nl + nb == 0) throw InvalidInput("snap: no constraint points, lines or boundaries");
  rep.input_faces = mesh.num_faces();
  rep.points = np, rep.lines = nl, rep.boundaries = nb;

  Model model = ModelAccess::one_shot(mesh);
  const double edge = ModelAccess::mean_edge(model);
  rep.tolerance = params.tolerance < 0 ? 0.5 * edge : params.tolerance;
  const std::size_t faces_before = ModelAccess::mesh(model).num_faces();
  const std::size_t vertices_before = ModelAccess::mesh(model).num_vertices();

  // Lines and boundaries as drawn (no simplification, no resampling: their own vertices must be
  // the mesh's), crossings made shared nodes; points as one-point polylines after them.
  Polylines all;
  append_polylines(all, in.lines);
  append_polylines(all, in.boundaries);
  ControlPolylines cl;
  if (all.num_polylines() > 0) {
    PreprocessParams pp;
    pp.simplify_tolerance = 0;
    pp.sample_interval = 0;
    pp.crossing_tolerance = 0.02 * edge;
    try {
      cl = preprocess_polylines(view(all), pp).lines;
    } catch (const TooManyCrossings& e) {
      throw InvalidInput("snap: " + std::to_string(e.segments) +
                         " line segments lie so close together that finding their crossings would test more than " +
                         std::to_string(e.candidate_pairs) + " pairs: a tangle, not an interpretation line");
    }
  }
  for (std::size_t i = 0; i < np; ++i) {
    cl.x.push_back(in.points.x[i]), cl.y.push_back(in.points.y[i]), cl.z.push_back(in.points.z[i]);
    cl.key.push_back(1);
    cl.key_kind.push_back(kKeyEnd);
    cl.start.push_back(static_cast<uint32_t>(cl.x.size()));
    cl.closed.push_back(0);
    cl.source.push_back(static_cast<uint32_t>(nl + nb + i));
  }
  number_nodes(cl);
  clock.stage("prepare", 0.1);

  UpdateParams up;
  // A one-shot snap writes what it made and reports what is wrong (lines left, crossings),
  // as the one-shot update does: its callers (the command, reconstruct) decide, so a result
  // that is not valid is kept, not rolled back and thrown.
  up.keep_invalid = true;
  up.rings = params.rings;
  up.max_distance = rep.tolerance;
  up.snap_fraction = params.snap_fraction;
  up.remesh_grade_floor = params.grade_floor;
  up.control = params.control;
  ApplyOptions opts;
  opts.skip_far = true;
  std::vector<uint32_t> left;
  opts.left_out = &left;
  UpdateReport ur;
  std::vector<uint32_t> conflicting;
  if (params.drop_conflicting) opts.conflicting = &conflicting;
  for (int attempt = 0;; ++attempt) {
    ur = UpdateReport{};
    StageClock inner(ur.timings_s, params.control, "snap");
    try {
      ModelAccess::apply(model, cl, up, opts, ur, inner, ModelAccess::closed(model));
      break;
    } catch (const ConstraintError&) {
      // Best effort (reconstruction's features): drop the lines that could not be laid, retry.
      if (!params.drop_conflicting || conflicting.empty() || attempt >= 8) throw;
      std::sort(conflicting.begin(), conflicting.end());
      conflicting.erase(std::unique(conflicting.begin(), conflicting.end()), conflicting.end());
      std::vector<uint8_t> drop(cl.num_polylines(), 0);
      for (uint32_t l = 0; l < cl.num_polylines(); ++l)
        if (std::binary_search(conflicting.begin(), conflicting.end(), cl.source[l])) drop[l] = 1;
      for (uint32_t src : conflicting) left.push_back(src);
      conflicting.clear();
      cl = drop_polylines(cl, drop);
    }
  }
  clock.stage("constraints", 0.7);
  for (const auto& t : ur.timings_s)
    if (t.first != "total") rep.timings_s.push_back({"constraints." + t.first, t.second});
  std::sort(left.begin(), left.end());
  left.erase(std::unique(left.begin(), left.end()), left.end());
  // Lines crossing a left-out line lose their shared node with it but stay snapped.
  for (uint32_t s : left) {
    if (s < nl) rep.lines_left.push_back(s);
    else if (s < nl + nb) rep.boundaries_left.push_back(static_cast<uint32_t>(s - nl));
    else rep.points_left.push_back(static_cast<uint32_t>(s - nl - nb));
  }
  rep.points_snapped = np - rep.points_left.size();
  rep.lines_snapped = nl - rep.lines_left.size();
  rep.boundaries_snapped = nb - rep.boundaries_left.size();
  rep.point_snap_ratio = np ? static_cast<double>(rep.points_snapped) / static_cast<double>(np) : 1.0;
  rep.line_snap_ratio = nl + nb ? static_cast<double>(rep.lines_snapped + rep.boundaries_snapped) / static_cast<double>(nl + nb) : 1.0;
  rep.max_gap = ur.max_snap_gap;
  Mesh out = model.release();
  rep.faces_after_snap = out.num_faces();
  for (std::size_t f = 0; f < out.num_faces(); ++f) {
    bool fresh = f >= faces_before;
    for (int k = 0; k < 3 && !fresh; ++k) fresh = out.tri[3 * f + k] >= vertices_before;
    if (fresh) rep.min_angle_new_deg = std::min(rep.min_angle_new_deg, min_angle_deg(out, f));
  }
  // The gap that stays: left constraints' distance to the output.
  if (!left.empty()) {
    const Scene scene(view(out));
    std::vector<double> qx, qy, qz;
    for (uint32_t s : left) {
      if (s < nl + nb) {
        const Polylines& src = s < nl ? in.lines : in.boundaries;
        const uint32_t l = s < nl ? s : s - static_cast<uint32_t>(nl);
        for (uint32_t i = src.start[l]; i < src.start[l + 1]; ++i) qx.push_back(src.x[i]), qy.push_back(src.y[i]), qz.push_back(src.z[i]);
      } else {
        const std::size_t i = s - nl - nb;
        qx.push_back(in.points.x[i]), qy.push_back(in.points.y[i]), qz.push_back(in.points.z[i]);
      }
    }
    std::vector<SurfacePoint> sp(qx.size());
    scene.closest_points(view(out), qx, qy, qz, sp);
    for (const SurfacePoint& p : sp) rep.max_gap_left = std::max(rep.max_gap_left, p.distance);
  }
  rep.output_closed = ur.output_closed;
  rep.output_manifold = ur.output_manifold;
  rep.self_intersecting_pairs = ur.self_intersecting_pairs;
  clock.stage("measure", 0.8);

  // Clip at the boundaries that were snapped.
  if (params.clip && rep.boundaries_snapped > 0) {
    Polylines snapped;
    for (uint32_t b = 0; b < nb; ++b) {
      if (std::binary_search(rep.boundaries_left.begin(), rep.boundaries_left.end(), b)) continue;
      snapped.begin_polyline(in.boundaries.closed[b] != 0);
      for (uint32_t i = in.boundaries.start[b]; i < in.boundaries.start[b + 1]; ++i)
        snapped.add_point(in.boundaries.x[i], in.boundaries.y[i], in.boundaries.z[i]);
    }
    ClipParams cp;
    cp.keep_left = params.keep_left;
    ClipReport cr;
    out = clip(out, snapped, cp, cr);
    rep.faces_clipped = cr.faces_removed;
    clock.stage("clip", 0.95);
    CheckParams light;
    light.self_intersections = false;
    const CheckReport c = check(out, light);
    rep.output_closed = c.closed;
    rep.output_manifold = c.manifold;
  }
  rep.faces_after_clip = out.num_faces();
  rep.output_vertices = out.num_vertices();
  clock.finish();
  res.mesh = std::move(out);
  return res;
}

Mesh clip(const Mesh& mesh, const Polylines& boundaries, const ClipParams& params, ClipReport& rep) {
  validate_mesh(mesh);
  rep = ClipReport{};
  StageClock clock(rep.timings_s, params.control, "clip");
  rep.input_faces = mesh.num_faces();
  const std::size_t nv = mesh.num_vertices(), nf = mesh.num_faces();
  const CornerTable ct = build_corner_table(mesh.tri, nv);
  const double diag = face_bounding_box(view(mesh)).diagonal();
  const double eps = 1e-9 * std::max(diag, 1.0);
  std::unordered_map<std::array<uint64_t, 3>, uint32_t, KeyHash> at;
  at.reserve(nv);
  for (uint32_t v = 0; v < nv; ++v) at.try_emplace(point_key(mesh.x[v], mesh.y[v], mesh.z[v]), v);
  auto is_border_vertex = [&](uint32_t v) {
    bool border = false;
    const uint32_t c0 = ct.vcorner[v];
    if (c0 != kNoCorner && swing_prev(ct, c0) == kNoCorner) border = true;
    return border;
  };

  // Directed boundary edges a -> b along each boundary.
  std::vector<std::pair<uint32_t, uint32_t>> directed;
  for (uint32_t l = 0; l < boundaries.num_polylines(); ++l) {
    const uint32_t s = boundaries.start[l], e = boundaries.start[l + 1];
    const std::string who = "boundary " + std::to_string(l);
    if (e - s < 2) throw InvalidInput(who + ": needs at least two points");
    {
      const PolylinesView one{std::span(boundaries.x).subspan(s, e - s), std::span(boundaries.y).subspan(s, e - s),
                              std::span(boundaries.z).subspan(s, e - s), {}, {}};
      const std::vector<uint32_t> st{0, e - s};
      const std::vector<uint8_t> cl{boundaries.closed[l]};
      const PolylinesView v{one.x, one.y, one.z, st, cl};
      std::vector<Crossing> found;
      try {
        found = find_crossings(v, 0.0);
      } catch (const TooManyCrossings& tangle) {
        throw InvalidInput(who + ": its " + std::to_string(tangle.segments) + " segments lie so close together that " +
                           "finding where it crosses itself would test more than " + std::to_string(tangle.candidate_pairs) +
                           " pairs");
      }
      for (const Crossing& c : found)
        if (c.a == c.b) throw InvalidInput(who + ": crosses itself near (" + std::to_string(c.x) + ", " + std::to_string(c.y) + ", " + std::to_string(c.z) + ")");
    }
    std::vector<uint32_t> verts;
    for (uint32_t i = s; i < e; ++i) {
      const auto it = at.find(point_key(boundaries.x[i], boundaries.y[i], boundaries.z[i]));
      if (it == at.end())
        throw InvalidInput(who + ", point " + std::to_string(i - s) + ": not a vertex of the mesh (snap the boundary first)");
      verts.push_back(it->second);
    }
    const bool closed = boundaries.closed[l] != 0;
    if (closed) verts.push_back(verts.front());
    else if (!is_border_vertex(verts.front()) || !is_border_vertex(verts.back()))
      throw InvalidInput(who + ": open, and does not run from the mesh border to the mesh border (it must cut the mesh in two)");
    std::vector<uint32_t> ring;
    for (std::size_t i = 0; i + 1 < verts.size(); ++i) {
      const uint32_t a = verts[i], b = verts[i + 1];
      const double ax = mesh.x[a], ay = mesh.y[a], az = mesh.z[a];
      const double dx = mesh.x[b] - ax, dy = mesh.y[b] - ay, dz = mesh.z[b] - az;
      const double len2 = dx * dx + dy * dy + dz * dz;
      uint32_t v = a;
      double tv = 0;
      for (std::size_t guard = 0; v != b; ++guard) {
        if (guard > nv) throw InvalidInput(who + ", segment " + std::to_string(i) + ": not a chain of mesh edges");
        ring.clear();
        one_ring(ct, mesh.tri, v, ring);
        uint32_t best = kNoVertex;
        double best_t = tv;
        for (uint32_t w : ring) {
          if (w == b) {
            best = b, best_t = 2;
            break;
          }
          const double px = mesh.x[w] - ax, py = mesh.y[w] - ay, pz = mesh.z[w] - az;
          const double t = len2 > 0 ? (px * dx + py * dy + pz * dz) / len2 : 0;
          if (t <= tv || t >= 1) continue;
          const double ex = px - t * dx, ey = py - t * dy, ez = pz - t * dz;
          if (ex * ex + ey * ey + ez * ez > eps * eps) continue;
          if (t > best_t) best_t = t, best = w;
        }
        if (best == kNoVertex)
          throw InvalidInput(who + ", segment " + std::to_string(i) + ": not a chain of mesh edges (snap the boundary first)");
        directed.emplace_back(v, best);
        tv = best_t, v = best;
      }
    }
  }
  rep.boundary_edges = directed.size();

  // Label the faces beside each boundary edge, then spread the labels across the other edges.
  std::unordered_set<uint64_t> cut;
  for (const auto& [a, b] : directed) cut.insert((uint64_t{std::min(a, b)} << 32) | std::max(a, b));
  std::vector<int8_t> label(nf, -1);  // 1 keep, 0 drop
  std::vector<uint32_t> queue;
  auto set_label = [&](uint32_t f, int8_t value, const char* why) {
    if (label[f] == -1) {
      label[f] = value;
      queue.push_back(f);
    } else if (label[f] != value) {
      throw InvalidInput(std::string("clip: the boundaries do not separate the mesh consistently (") + why + ")");
    }
  };
  const int8_t right = params.keep_left ? 0 : 1, left_side = params.keep_left ? 1 : 0;
  for (const auto& [a, b] : directed) {
    const uint32_t c_ab = [&] {  // corner at a whose next vertex is b: its face holds a -> b
      uint32_t found = kNoCorner;
      for_each_fan_corner(ct, a, [&](uint32_t c) {
        if (found == kNoCorner && mesh.tri[next_corner(c)] == b) found = c;
      });
      return found;
    }();
    const uint32_t c_ba = [&] {
      uint32_t found = kNoCorner;
      for_each_fan_corner(ct, b, [&](uint32_t c) {
        if (found == kNoCorner && mesh.tri[next_corner(c)] == a) found = c;
      });
      return found;
    }();
    if (c_ab != kNoCorner) set_label(face_of(c_ab), left_side, "a face lies on both sides of a boundary");
    if (c_ba != kNoCorner) set_label(face_of(c_ba), right, "a face lies on both sides of a boundary");
  }
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const uint32_t f = queue[head];
    for (uint32_t k = 0; k < 3; ++k) {
      const uint32_t c = 3 * f + k;
      const uint32_t a = mesh.tri[next_corner(c)], b = mesh.tri[prev_corner(c)];
      if (cut.count((uint64_t{std::min(a, b)} << 32) | std::max(a, b))) continue;
      const uint32_t o = ct.opp[c];
      if (o == kNoCorner) continue;
      set_label(face_of(o), label[f], "the kept and the removed sides meet without a boundary between them");
    }
  }
  // Faces no boundary reaches (other components) are kept.
  // Kept faces and the vertices they use, both in their original order.
  Mesh out;
  std::vector<uint32_t> map(nv, kNoVertex);
  for (std::size_t f = 0; f < nf; ++f)
    if (label[f] != 0)
      for (int k = 0; k < 3; ++k) map[mesh.tri[3 * f + k]] = 0;
  for (uint32_t v = 0; v < nv; ++v)
    if (map[v] != kNoVertex) {
      map[v] = static_cast<uint32_t>(out.num_vertices());
      out.add_vertex(mesh.x[v], mesh.y[v], mesh.z[v]);
    }
  for (std::size_t f = 0; f < nf; ++f) {
    if (label[f] == 0) {
      ++rep.faces_removed;
      continue;
    }
    for (int k = 0; k < 3; ++k) out.tri.push_back(map[mesh.tri[3 * f + k]]);
  }
  rep.output_faces = out.num_faces();
  clock.finish();
  return out;
}

}  // namespace lode
