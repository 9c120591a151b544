// The reconstruction pipeline; see lode/reconstruct.hpp.
#include "lode/reconstruct.hpp"

#include <algorithm>
#include <chrono>
#include <map>
#include <memory>
#include <cmath>
#include <numbers>

#include "engine/src/mesh_view.hpp"
#include "engine/src/reconstruct_cleanup.hpp"
#include "engine/src/stage_clock.hpp"
#include "kernels/core/huge_page_allocator.hpp"
#include "kernels/core/parallel.hpp"
#include "kernels/core/union_find.hpp"
#include "kernels/edit/edit_mesh.hpp"
#include "kernels/field/level_set.hpp"
#include "kernels/geometry/closest_point.hpp"
#include "kernels/geometry/measures.hpp"
#include "kernels/geometry/segment_grid.hpp"
#include "kernels/spatial/scene.hpp"
#include "kernels/spatial/self_intersection.hpp"
#include "kernels/spatial/signed_distance.hpp"
#include "kernels/topology/corner_table.hpp"
#include "kernels/topology/features.hpp"
#include "kernels/topology/manifold.hpp"
#include "kernels/topology/neighbourhood.hpp"
#include "kernels/topology/orientation.hpp"
#include "kernels/polyline/simplify.hpp"
#include "lode/check.hpp"  // validate_mesh
#include "lode/error.hpp"
#include "lode/snap.hpp"

namespace lode {

using namespace kernels;

namespace {

std::array<double, 3> vertex_normal(const Mesh& m, const CornerTable& ct, uint32_t v) {
  std::array<double, 3> n{0, 0, 0};
  for_each_fan_corner(ct, v, [&](uint32_t c) {
    const uint32_t a = m.tri[c], b = m.tri[next_corner(c)], d = m.tri[prev_corner(c)];
    const double ux = m.x[b] - m.x[a], uy = m.y[b] - m.y[a], uz = m.z[b] - m.z[a];
    const double vx = m.x[d] - m.x[a], vy = m.y[d] - m.y[a], vz = m.z[d] - m.z[a];
    n[0] += uy * vz - uz * vy, n[1] += uz * vx - ux * vz, n[2] += ux * vy - uy * vx;
  });
  const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  if (l > 0) n = {n[0] / l, n[1] / l, n[2] / l};
  return n;
}

// Normal of the triangle (a, b, c), |n| twice its area (zero for a degenerate one).
std::array<double, 3> area_normal(const std::array<double, 3>& a, const std::array<double, 3>& b, const std::array<double, 3>& c) {
  const double ux = b[0] - a[0], uy = b[1] - a[1], uz = b[2] - a[2];
  const double vx = c[0] - a[0], vy = c[1] - a[1], vz = c[2] - a[2];
  return {uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx};
}

// Unit normal of the triangle (a, b, c); zero for a degenerate one.
std::array<double, 3> unit_normal(const std::array<double, 3>& a, const std::array<double, 3>& b, const std::array<double, 3>& c) {
  const auto n = area_normal(a, b, c);
  const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  return l > 0 ? std::array<double, 3>{n[0] / l, n[1] / l, n[2] / l} : n;
}

std::array<double, 3> face_unit_normal(const Mesh& m, uint32_t a, uint32_t b, uint32_t c) {
  return unit_normal({m.x[a], m.y[a], m.z[a]}, {m.x[b], m.y[b], m.z[b]}, {m.x[c], m.y[c], m.z[c]});
}

// Smallest angle (degrees) of the triangle of vertices p[0], p[1], p[2].
double min_angle(const Mesh& m, const std::array<uint32_t, 3>& p) {
  double best = 180;
  for (int k = 0; k < 3; ++k) {
    const uint32_t a = p[k], b = p[(k + 1) % 3], c = p[(k + 2) % 3];
    const double ux = m.x[b] - m.x[a], uy = m.y[b] - m.y[a], uz = m.z[b] - m.z[a];
    const double vx = m.x[c] - m.x[a], vy = m.y[c] - m.y[a], vz = m.z[c] - m.z[a];
    const double cx = uy * vz - uz * vy, cy = uz * vx - ux * vz, cz = ux * vy - uy * vx;
    best = std::min(best, std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), ux * vx + uy * vy + uz * vz) * 180 / std::numbers::pi);
  }
  return best;
}
double min_angle(const Mesh& m, std::size_t f) { return min_angle(m, {m.tri[3 * f], m.tri[3 * f + 1], m.tri[3 * f + 2]}); }

// Large arrays written whole and soon dropped (samples, distances, smoothed positions): on huge
// pages (first-touch faults of 4 KiB pages are dear on the project's VM), and not zeroed first
// (every one is filled by a parallel loop: its pages are touched by the threads that fill it).
using HugeDoubles = std::vector<double, kernels::HugePageNoInitAllocator<double>>;

// Sample points of a mesh: its vertices and face centroids.
void samples(const Mesh& m, HugeDoubles& x, HugeDoubles& y, HugeDoubles& z) {
  const std::size_t nv = m.num_vertices(), nf = m.num_faces();
  x.resize(nv + nf), y.resize(nv + nf), z.resize(nv + nf);
  parallel_blocks(nv, 16384, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t v = lo; v < hi; ++v) x[v] = m.x[v], y[v] = m.y[v], z[v] = m.z[v];
  });
  parallel_blocks(nf, 16384, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t f = lo; f < hi; ++f) {
      const uint32_t a = m.tri[3 * f], b = m.tri[3 * f + 1], c = m.tri[3 * f + 2];
      x[nv + f] = (m.x[a] + m.x[b] + m.x[c]) / 3, y[nv + f] = (m.y[a] + m.y[b] + m.y[c]) / 3;
      z[nv + f] = (m.z[a] + m.z[b] + m.z[c]) / 3;
    }
  });
}

}  // namespace

ReconstructResult reconstruct(const Mesh& input, const ReconstructParams& p) {
  validate_mesh(input);
  if (input.num_faces() == 0) throw InvalidInput("reconstruct: the mesh has no triangles");
  if (!(p.edge > 0) || !std::isfinite(p.edge)) throw InvalidInput("reconstruct: --edge (l_rec) must be a positive length");
  ReconstructResult res;
  ReconstructReport& rep = res.report;
  StageClock clock(rep.timings_s, p.control, "reconstruct");
  rep.input_vertices = input.num_vertices();
  rep.input_faces = input.num_faces();
  const MeshView in = view(input);
  const Box3 box = face_bounding_box(in);
  const double diag = box.diagonal();
  if (p.edge > diag) throw InvalidInput("reconstruct: --edge is larger than the model (" + std::to_string(diag) + ")");
  const double cells = diag / p.edge;
  if (cells > 20000) throw InvalidInput("reconstruct: --edge is too small for the model: more than 20000 cells across");
  const auto origin = box.centre();
  using Clock = std::chrono::steady_clock;
  auto since = [](Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  auto t_in = Clock::now();
  const VertexCorners ivc = build_vertex_corners(input.tri, input.num_vertices());
  const CornerTable ict = build_corner_table(input.tri, ivc);
  const Orientation iorient = orient_consistently(in, ict, ivc);
  // A closed manifold whose faces are written in mixed order (as wireframes often are: the
  // blastsight caseron has 6 of 20 reversed): its winding numbers count the reversed faces
  // against the others, and the level set lost 78% of the caseron's volume. Its consistent
  // outward orientation is unique, so it is reconstructed from that (the faces reversed, the
  // positions untouched) with the exact pseudo-normal sign. Open or non-manifold inputs keep
  // their faces (an open component's "outward" is only a guess).
  // (Every edge has two faces: in opposite directions, or in the same one where the order is mixed.)
  if (iorient.flipped_faces > 0 && iorient.conflicts == 0 &&
      std::all_of(ict.edge_status.begin(), ict.edge_status.end(),
                  [](EdgeStatus e) { return e == EdgeStatus::manifold || e == EdgeStatus::flipped; }) &&
      non_manifold_vertices(input.tri, ivc).empty()) {
    Mesh oriented = input;
    for (std::size_t f = 0; f < oriented.num_faces(); ++f)
      if (iorient.flip[f]) std::swap(oriented.tri[3 * f + 1], oriented.tri[3 * f + 2]);
    const double reorient_s = since(t_in);
    ReconstructResult r = reconstruct(oriented, p);
    r.report.input_faces_reoriented = iorient.flipped_faces;
    r.report.timings_s.insert(r.report.timings_s.begin(), {"input.reorient", reorient_s});
    return r;
  }
  rep.volume_before = iorient.volume;
  rep.timings_s.emplace_back("input.topology", since(t_in)), t_in = Clock::now();
  clock.within("input", 0.03);
  // The input's closest-point index: the sign test below (for a valid input), the remesh and
  // the report all use it, so it is built once.
  // Embree's Morton builder: 0.10 s instead of 0.20-0.21 s for the SAH tree at 1M faces, for
  // projections ~0.02 s slower in all (measured interleaved); every build answers the same.
  const Scene target(in, SceneBuild::fast_build);
  rep.timings_s.emplace_back("input.scene", since(t_in)), t_in = Clock::now();
  clock.within("input", 0.05);

  // 1. Signed distance band and its zero level. Quads of side h split into two triangles have
  // edges h and sqrt(2) h: h = l_rec / 1.1 makes their mean about l_rec.
  rep.voxel = p.edge / 1.1;
  // Inside/outside: on a valid closed surface (every edge shared by two faces in opposite
  // directions, no pinched vertex, no zero-area face, every component outward, no
  // self-intersection) the angle-weighted pseudo-normal at the closest point decides exactly
  // (Baerentzen & Aanaes 2005) and costs one closest-point query; anything else (the real
  // wireframes with holes, non-manifold edges and crossings) takes the generalized winding
  // number, right for any triangle soup. Both give the same signs where both apply.
  bool valid_closed = iorient.flipped_faces == 0 && iorient.conflicts == 0 &&
                      std::all_of(ict.edge_status.begin(), ict.edge_status.end(),
                                  [](EdgeStatus e) { return e == EdgeStatus::manifold; }) &&
                      non_manifold_vertices(input.tri, ivc).empty();
  for (std::size_t f = 0; f < input.num_faces() && valid_closed; ++f) {
    const auto n = face_unit_normal(input, input.tri[3 * f], input.tri[3 * f + 1], input.tri[3 * f + 2]);
    valid_closed = n[0] != 0 || n[1] != 0 || n[2] != 0;
  }
  rep.timings_s.emplace_back("input.validity", since(t_in)), t_in = Clock::now();
  clock.within("input", 0.06);
  // Every long step of the pipeline stops within one block of its work when cancelled (the
  // checkpoints without progress: their steps repeat, or are too short to draw).
  auto stop_only_in = [&clock](const char* stage) {
    kernels::Checkpoint cp = clock.checkpoint(stage, 0);
    cp.progress = nullptr;
    return cp;
  };
  const kernels::Checkpoint stop_input = stop_only_in("input"), stop_remesh = stop_only_in("remesh"),
                            stop_report = stop_only_in("report");
  if (valid_closed)
    valid_closed =
        self_intersections(in, {.max_pairs = 1, .vertex_corners = &ivc, .checkpoint = &stop_input}).empty();
  rep.timings_s.emplace_back("input.self_intersections", since(t_in)), t_in = Clock::now();
  clock.within("input", 0.08);
  PseudoNormals normals;
  if (valid_closed) {
    normals = build_pseudo_normals(in, ict, ivc);
    rep.timings_s.emplace_back("input.pseudo_normals", since(t_in));
    rep.sign_method =
        "angle-weighted pseudo-normal at each voxel's closest point (the input is a closed, manifold, outward, "
        "self-intersection-free surface)";
  } else {
    rep.sign_method =
        "generalized winding number (fast dipole tree), threshold 1/2; evaluated per voxel within one voxel of the input, "
        "once per connected region of farther voxels in each 8^3 leaf";
  }
  clock.stage("input", 0.1);
  // A band of 1.75 voxels each side: every cell the surface crosses has its corners within
  // sqrt(3) voxels of it, so exact, and the voxels beyond one voxel still share their signs in
  // each leaf (see level_set_surface). 2 and 3 gave the same surface with more voxels to fill
  // (2: the same bytes on the 1M lens and on Babbitt, 0.09 s more at 1M).
  const kernels::Checkpoint level_set_checkpoint = clock.checkpoint("level_set", 0.4);
  FieldSurface fs = level_set_surface(in, origin, rep.voxel, 1.75, valid_closed ? &normals : nullptr, &level_set_checkpoint);
  rep.active_voxels = fs.active_voxels;
  rep.inside_voxels = fs.inside_voxels;
  rep.winding_evaluations = fs.winding_evaluations;
  rep.sign_tests = fs.sign_tests;
  rep.timings_s.emplace_back("level_set.distance", fs.distance_s);
  rep.timings_s.emplace_back("level_set.sign", fs.sign_s);
  rep.timings_s.emplace_back("level_set.extract", fs.extract_s);
  Mesh m;
  m.x = std::move(fs.x), m.y = std::move(fs.y), m.z = std::move(fs.z), m.tri = std::move(fs.tri);
  if (m.num_faces() == 0) throw InvalidInput("reconstruct: no surface found at this --edge (the model is thinner than a cell?)");
  clock.stage("level_set", 0.4);

  // 2. Features of the input: creases, borders and user lines, snapped into the new mesh.
  const FeatureLines fl = feature_lines(in, ict, p.feature_angle_deg, true);
  rep.feature_edges = fl.feature_edges;
  rep.feature_corners = fl.corners.size();
  SnapInput si;
  {
    Polylines detected;
    for (std::size_t l = 0; l + 1 < fl.start.size(); ++l) {
      detected.begin_polyline(fl.closed[l] != 0);
      for (uint32_t i = fl.start[l]; i < fl.start[l + 1]; ++i) {
        const uint32_t v = fl.vertices[i];
        detected.add_point(input.x[v], input.y[v], input.z[v]);
      }
    }
    // The detected lines thinned by Douglas-Peucker (kernels/polyline/simplify) within
    // feature_tolerance l_rec, their ends (the corners) always kept: every vertex left is an
    // input vertex, bit for bit, and every input line vertex lies within that tolerance of the
    // chain. Kept whole, a curved crease sampled far finer than l_rec (the fan-pole lens's arcs
    // at the apexes' feet: 0.05 l_rec apart) becomes a chain of edges that short, with the
    // triangles beside it thin: 0.9% of that lens's faces under 20 degrees.
    const ControlPolylines thin =
        p.feature_tolerance > 0 ? simplify_keep_keys(make_control_polylines(view(detected)), p.feature_tolerance * p.edge).lines
                                : make_control_polylines(view(detected));
    rep.feature_points_dropped = detected.num_points() - thin.num_points();
    for (std::size_t l = 0; l < thin.num_polylines(); ++l) {
      si.lines.begin_polyline(thin.closed[l] != 0);
      for (uint32_t i = thin.start[l]; i < thin.start[l + 1]; ++i) si.lines.add_point(thin.x[i], thin.y[i], thin.z[i]);
    }
  }
  for (std::size_t l = 0; l < p.features.num_polylines(); ++l) {
    si.lines.begin_polyline(p.features.closed[l] != 0);
    for (uint32_t i = p.features.start[l]; i < p.features.start[l + 1]; ++i)
      si.lines.add_point(p.features.x[i], p.features.y[i], p.features.z[i]);
  }
  rep.feature_lines = si.lines.num_polylines();
  // 0-dimensional features: vertices off the feature lines whose angle deficit marks a cone
  // apex (the tip of a fan, a raised pole), which the level set rounds off and no crease
  // detection flags. Deficit 2 pi - (sum of the fan's angles) >= apex_deficit: a cone of half
  // angle a has 2 pi (1 - sin a), so 0.5 rad keeps cones sharper than ~67 degrees, and a smooth
  // surface sampled at its own mean edge stays far below. Snapped as constraint points.
  if (p.apex_deficit_rad > 0) {
    std::vector<uint8_t> on_feature(input.num_vertices(), 0);
    for (uint32_t v : fl.vertices) on_feature[v] = 1;
    std::vector<double> angle_sum(input.num_vertices(), 0);
    std::vector<uint8_t> interior(input.num_vertices(), 1);
    for (uint32_t c = 0; c < input.tri.size(); ++c) {
      const uint32_t a = input.tri[c], b = input.tri[next_corner(c)], d = input.tri[prev_corner(c)];
      const double ux = input.x[b] - input.x[a], uy = input.y[b] - input.y[a], uz = input.z[b] - input.z[a];
      const double vx = input.x[d] - input.x[a], vy = input.y[d] - input.y[a], vz = input.z[d] - input.z[a];
      const double cx = uy * vz - uz * vy, cy = uz * vx - ux * vz, cz = ux * vy - uy * vx;
      angle_sum[a] += std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), ux * vx + uy * vy + uz * vz);
      if (ict.edge_status[c] != EdgeStatus::manifold) interior[b] = interior[d] = 0;
    }
    for (const uint32_t v : non_manifold_vertices(input.tri, ivc)) interior[v] = 0;
    for (uint32_t v = 0; v < input.num_vertices(); ++v)
      if (interior[v] && !on_feature[v] && ivc.offset[v + 1] > ivc.offset[v] &&
          std::fabs(2 * std::numbers::pi - angle_sum[v]) >= p.apex_deficit_rad) {
        si.points.x.push_back(input.x[v]), si.points.y.push_back(input.y[v]), si.points.z.push_back(input.z[v]);
      }
    rep.apexes = si.points.size();
  }
  std::vector<uint8_t> locked;
  // Open features shorter than half a facet are dropped: their two ends, both kept, would make an
  // edge that short. (Two facets, as before, dropped 103 of the repaired Babbitt's 591 lines at
  // 20 ft: 468 were snapped, 558 with half a facet, the count of faces under 5 degrees the same
  // within noise; the bunny at 40 m comes within 0.24 l_rec of its input instead of 0.33.)
  {
    Polylines kept;
    for (std::size_t l = 0; l < si.lines.num_polylines(); ++l) {
      double len = 0;
      const uint32_t s0 = si.lines.start[l], e0 = si.lines.start[l + 1];
      for (uint32_t i = s0; i + 1 < e0; ++i)
        len += std::hypot(si.lines.x[i + 1] - si.lines.x[i], si.lines.y[i + 1] - si.lines.y[i], si.lines.z[i + 1] - si.lines.z[i]);
      if (len < 0.5 * p.edge && !si.lines.closed[l]) {
        ++rep.features_left;
        continue;
      }
      kept.begin_polyline(si.lines.closed[l] != 0);
      for (uint32_t i = s0; i < e0; ++i) kept.add_point(si.lines.x[i], si.lines.y[i], si.lines.z[i]);
    }
    si.lines = std::move(kept);
  }
  // Snap, and where the snapped lines make faces cross (features the level set could not follow,
  // snapped from too far), leave out the lines near the crossing and snap again.
  for (int attempt = 0; attempt < 4 && si.lines.num_polylines() + si.points.size() > 0; ++attempt) {
    SnapParams sp;
    // Two l_rec: the level set cuts an acute crease short (the 52-degree wedge of
    // test::make_cad_part's corner lies 1.15 l_rec from it at l_rec = 4), and a line with a
    // point beyond the tolerance is left whole, its corner rounded off (Hausdorff 1.15 l_rec
    // there with 1 l_rec; 0.14 with 1.5 or 2). On the repaired Babbitt at 20 ft, 2 leaves 1
    // line as too far where 1 left 21; lines whose snap makes faces cross are dropped below.
    sp.tolerance = 2 * p.edge;
    sp.rings = 1;
    sp.clip = false;
    sp.drop_conflicting = true;
    // The feature lines keep every input vertex (0.03 l_rec apart at the fan-pole lens' apex
    // feet): graded down to that spacing, the band beside them would fill with edges far
    // shorter than l_rec. Measured there: a floor of 1/16 leaves 94.7% of the free edges in
    // [0.5, 1.6] l_rec, 0.5 94.9%, 0.8 more than 96% with no face under 5 degrees (1, no
    // grading, leaves one).
    sp.grade_floor = 0.8;
    SnapResult sr;
    try {
      sr = snap(m, si, sp);
    } catch (const ConstraintError& e) {
      // The snap could not lay a line and could not name it as conflicting (the bunny at
      // 80 m: "a projective polyline cannot be laid in face ..."): the level set's surface is
      // kept without features rather than the run refused; every line is reported left.
      rep.features_left += si.lines.num_polylines();
      rep.apexes_snapped = 0;
      rep.features_error = e.what();
      si.lines = Polylines{}, si.points = {};
      break;
    }
    const auto pairs = self_intersections(view(sr.mesh));
    if (pairs.empty() || attempt == 3) {
      rep.features_snapped = sr.report.lines_snapped;
      rep.features_left += sr.report.lines_left.size();
      rep.apexes_snapped = sr.report.points_snapped;
      if (pairs.empty()) m = sr.mesh;
      else rep.features_left += rep.features_snapped, rep.features_snapped = 0, rep.apexes_snapped = 0;  // give up on features
      // The apexes kept: only those the snap placed (the others are not in the mesh).
      if (pairs.empty() && !sr.report.points_left.empty()) {
        PointSet kept;
        std::size_t k = 0;
        for (std::size_t i = 0; i < si.points.size(); ++i) {
          if (k < sr.report.points_left.size() && sr.report.points_left[k] == i) {
            ++k;
            continue;
          }
          kept.x.push_back(si.points.x[i]), kept.y.push_back(si.points.y[i]), kept.z.push_back(si.points.z[i]);
        }
        si.points = std::move(kept);
      } else if (!pairs.empty()) {
        si.points = {};
      }
      break;
    }
    std::vector<std::array<double, 3>> bad;
    for (const auto& [f, g] : pairs)
      for (uint32_t face : {f, g}) {
        const uint32_t a = sr.mesh.tri[3 * face];
        bad.push_back({sr.mesh.x[a], sr.mesh.y[a], sr.mesh.z[a]});
      }
    Polylines kept;
    for (std::size_t l = 0; l < si.lines.num_polylines(); ++l) {
      bool near = false;
      for (uint32_t i = si.lines.start[l]; i < si.lines.start[l + 1] && !near; ++i)
        for (const auto& q : bad)
          if (std::hypot(si.lines.x[i] - q[0], si.lines.y[i] - q[1], si.lines.z[i] - q[2]) < 3 * p.edge) {
            near = true;
            break;
          }
      if (near) {
        ++rep.features_left;
        continue;
      }
      kept.begin_polyline(si.lines.closed[l] != 0);
      for (uint32_t i = si.lines.start[l]; i < si.lines.start[l + 1]; ++i) kept.add_point(si.lines.x[i], si.lines.y[i], si.lines.z[i]);
    }
    si.lines = std::move(kept);
  }
  locked.assign(m.num_vertices(), 0);
  clock.stage("features", 0.6);

  // The feature segments' grid: the remesh locks vertices on it and the report measures against
  // it, so it is built once.
  std::vector<std::array<double, 3>> seg_a, seg_b;
  for (std::size_t l = 0; l < si.lines.num_polylines(); ++l) {
    const uint32_t s0 = si.lines.start[l], e0 = si.lines.start[l + 1];
    const uint32_t segs = si.lines.closed[l] ? e0 - s0 : e0 - s0 - 1;
    for (uint32_t k = 0; k < segs; ++k) {
      const uint32_t a = s0 + k, b = s0 + (k + 1) % (e0 - s0);
      seg_a.push_back({si.lines.x[a], si.lines.y[a], si.lines.z[a]});
      seg_b.push_back({si.lines.x[b], si.lines.y[b], si.lines.z[b]});
    }
  }
  const SegmentGrid segments(seg_a, seg_b, 2 * p.edge);
  const double on_line = 1e-7 * diag;  // a vertex this close to a feature segment is on it (the snap placed it)
  // The feature lines' own points and the apexes, as segments of length zero: the vertices kept exactly.
  std::vector<std::array<double, 3>> pts;
  for (std::size_t i = 0; i < si.lines.x.size(); ++i) pts.push_back({si.lines.x[i], si.lines.y[i], si.lines.z[i]});
  for (std::size_t i = 0; i < si.points.size(); ++i) pts.push_back({si.points.x[i], si.points.y[i], si.points.z[i]});
  // Vertices at those points: never moved or removed by the repairs and the relaxation.
  auto at_points = [&](const Mesh& mm, const SegmentGrid& g) {
    std::vector<uint8_t> at(mm.num_vertices(), 0);
    if (g.size() > 0)
      parallel_blocks(mm.num_vertices(), 8192, [&](std::size_t lo, std::size_t hi) {
        for (std::size_t v = lo; v < hi; ++v) at[v] = g.distance({mm.x[v], mm.y[v], mm.z[v]}, on_line) <= on_line ? 1 : 0;
      });
    return at;
  };
  const SegmentGrid points(pts, pts, 2 * p.edge);
  rec::CleanupParams cleanup;
  cleanup.l_rec = p.edge;
  cleanup.on_line = on_line;

  // 2b. The snap leaves needles and caps along the chains (vertices split onto a line a hair
  // from where the level set had them): repaired before relaxation, so the relaxation evens
  // out what the collapses leave.
  {
    const auto t_clean = Clock::now();
    CornerTable ct = build_corner_table(m.tri, m.num_vertices());
    EditMesh em{m.x, m.y, m.z, m.tri, ct};
    std::vector<uint8_t> kind, dead, moved_here;
    const rec::CleanupStats cs = rec::remove_needles(em, kind, dead, moved_here, segments, at_points(m, points), cleanup);
    rep.needle_flips += cs.flips, rep.needle_collapses += cs.collapses, rep.needle_moves += cs.moves;
    std::vector<uint32_t> gone;
    for (uint32_t v = 0; v < dead.size(); ++v)
      if (dead[v]) gone.push_back(v);
    if (!gone.empty()) (void)compact_vertices(em, gone, 0);
    locked.assign(m.num_vertices(), 0);
    rep.timings_s.emplace_back("cleanup.snapped", since(t_clean));
  }

  // 3. Remesh: tangential relaxation with projection back onto the input, and flips toward
  // valence 6, features locked.
  const auto clock_start_remesh = Clock::now();
  bool found_self_intersection_free = false;  // the last check below found no pairs, nothing moved since
  // Per output vertex: the input face it sits on, where the last move put it at its projection
  // onto that face (kNoFace otherwise); the report measures those vertices against that face.
  std::vector<uint32_t> on_face;
  // The output's vertex-corner incidence, once its faces are final (after the flips): the
  // self-intersection rounds and the report's topology share it.
  VertexCorners ovc;
  {
    CornerTable ct = build_corner_table(m.tri, m.num_vertices());
    // Lock feature vertices: every vertex within 1e-9 of a snapped feature segment, found as
    // those the snap placed exactly (their distance to the input's feature edges is ~0).
    if (segments.size() > 0)
      for (std::size_t v = 0; v < m.num_vertices(); ++v)
        if (segments.distance({m.x[v], m.y[v], m.z[v]}, on_line) <= on_line) locked[v] = 1;
    // Apexes stay (the lines' own points are on the segments already).
    {
      const std::vector<uint8_t> at = at_points(m, points);
      for (std::size_t v = 0; v < at.size(); ++v) locked[v] |= at[v];
    }
    // Border vertices stay too.
    for (uint32_t c = 0; c < ct.edge_status.size(); ++c)
      if (ct.edge_status[c] != EdgeStatus::manifold) locked[m.tri[next_corner(c)]] = locked[m.tri[prev_corner(c)]] = 1;
    std::vector<uint32_t> free;
    for (uint32_t v = 0; v < m.num_vertices(); ++v)
      if (!locked[v]) free.push_back(v);
    // Smooth regions of the input (faces joined across non-crease edges) and the patches of the
    // output between its snapped feature chains: each output patch projects only onto its own
    // input region, so a vertex beside a crease can never be pulled onto the face across it
    // (which would make triangles cut the corner and round the crease off).
    std::vector<uint32_t> vertex_region(m.num_vertices(), 0);
    std::vector<std::unique_ptr<Scene>> region_scene;
    std::vector<Mesh> region_mesh;
    std::vector<std::vector<uint32_t>> region_faces;  // per region: its faces' ids in the input
    {
      const double cos_limit = std::cos(p.feature_angle_deg * std::numbers::pi / 180);
      auto fnormal = [](const Mesh& mm, uint32_t f) { return face_unit_normal(mm, mm.tri[3 * f], mm.tri[3 * f + 1], mm.tri[3 * f + 2]); };
      // Regions matter only where feature lines part them (no segments: one region). Joined
      // in parallel (the union-find's roots are each set's smallest face whatever the order),
      // numbered in face order.
      std::vector<uint32_t> region_id, root_region;
      uint32_t nregions = 1;
      if (segments.size() > 0) {
        std::vector<uint32_t> ipar(input.num_faces());
        for (uint32_t f = 0; f < ipar.size(); ++f) ipar[f] = f;
        parallel_blocks(ict.opp.size(), 16384, [&](std::size_t lo, std::size_t hi) {
          for (std::size_t c = lo; c < hi; ++c) {
            if (ict.edge_status[c] != EdgeStatus::manifold || c > ict.opp[c]) continue;
            const uint32_t f = face_of(static_cast<uint32_t>(c)), g = face_of(ict.opp[c]);
            const auto n1 = fnormal(input, f), n2 = fnormal(input, g);
            if (n1[0] * n2[0] + n1[1] * n2[1] + n1[2] * n2[2] >= cos_limit) unite(ipar, f, g);
          }
        });
        region_id.assign(input.num_faces(), 0), root_region.assign(input.num_faces(), kNoVertex);
        nregions = 0;
        for (uint32_t f = 0; f < input.num_faces(); ++f) {
          const uint32_t r = find_root(ipar, f);
          if (root_region[r] == kNoVertex) root_region[r] = nregions++;
          region_id[f] = root_region[r];
        }
      }
      if (nregions > 1) {
        // Output patches: faces joined across edges that are not on a feature segment.
        std::vector<uint32_t> opar(m.num_faces());
        for (uint32_t f = 0; f < opar.size(); ++f) opar[f] = f;
        std::vector<uint32_t> cand;
        for (uint32_t c = 0; c < ct.opp.size(); ++c)
          if (ct.edge_status[c] == EdgeStatus::manifold && c < ct.opp[c]) cand.push_back(c);
        for (std::size_t i = 0; i < cand.size(); ++i) {
          const uint32_t c = cand[i];
          const uint32_t a = m.tri[next_corner(c)], b = m.tri[prev_corner(c)];
          const std::array<double, 3> mid{0.5 * (m.x[a] + m.x[b]), 0.5 * (m.y[a] + m.y[b]), 0.5 * (m.z[a] + m.z[b])};
          if (locked[a] && locked[b] && segments.distance(mid, on_line) <= on_line) continue;  // a chain edge
          unite(opar, face_of(c), face_of(ct.opp[c]));
        }
        // Each patch takes the region most of its faces' centroids are closest to.
        std::vector<double> cx(m.num_faces()), cy(m.num_faces()), cz(m.num_faces());
        for (uint32_t f = 0; f < m.num_faces(); ++f) {
          const uint32_t a = m.tri[3 * f], b = m.tri[3 * f + 1], c = m.tri[3 * f + 2];
          cx[f] = (m.x[a] + m.x[b] + m.x[c]) / 3, cy[f] = (m.y[a] + m.y[b] + m.y[c]) / 3, cz[f] = (m.z[a] + m.z[b] + m.z[c]) / 3;
        }
        std::vector<SurfacePoint> near(m.num_faces());
        target.closest_points(in, cx, cy, cz, near);
        std::map<std::pair<uint32_t, uint32_t>, uint32_t> votes;  // (patch root, region) -> count
        for (uint32_t f = 0; f < m.num_faces(); ++f)
          if (near[f].face != kNoFace) ++votes[{find_root(opar, f), region_id[near[f].face]}];
        std::map<uint32_t, std::pair<uint32_t, uint32_t>> best;  // patch root -> (count, region)
        for (const auto& [key, n] : votes) {
          auto& b = best[key.first];
          if (n > b.first) b = {n, key.second};
        }
        std::vector<uint32_t> face_region(m.num_faces(), 0);
        for (uint32_t f = 0; f < m.num_faces(); ++f) face_region[f] = best[find_root(opar, f)].second;
        for (uint32_t v : free) {
          const uint32_t c0 = ct.vcorner[v];
          if (c0 != kNoCorner) vertex_region[v] = face_region[face_of(c0)];
        }
        region_mesh.resize(nregions);
        region_faces.resize(nregions);
        for (uint32_t r = 0; r < nregions; ++r) {
          region_mesh[r].x = input.x, region_mesh[r].y = input.y, region_mesh[r].z = input.z;
        }
        for (uint32_t f = 0; f < input.num_faces(); ++f)
          region_mesh[region_id[f]].add_face(input.tri[3 * f], input.tri[3 * f + 1], input.tri[3 * f + 2]),
              region_faces[region_id[f]].push_back(f);
        region_scene.resize(nregions);
        for (uint32_t r = 0; r < nregions; ++r) region_scene[r] = std::make_unique<Scene>(view(region_mesh[r]));
      }
    }
    EditMesh em{m.x, m.y, m.z, m.tri, ct};
    std::vector<double> x0 = m.x, y0 = m.y, z0 = m.z;  // the level set's own positions
    std::vector<uint8_t> has_x0(x0.size(), 1);            // (0 for a vertex the remesh made)
    // Each pass's smoothed positions and projections, kept across passes and on huge pages
    // (~90 MB at 1M faces, whose first touch in 4 KiB pages took ~0.1 s).
    HugeDoubles nx(free.size()), ny(free.size()), nz(free.size());
    on_face.assign(m.num_vertices(), kNoFace);
    std::vector<std::array<double, 3>, kernels::HugePageNoInitAllocator<std::array<double, 3>>> start_normal;
    HugeDoubles start_x, start_y, start_z;
    std::vector<uint8_t> moved;
    std::vector<SurfacePoint, kernels::HugePageAllocator<SurfacePoint>> proj(free.size());
    // Where the remesh's time goes, summed over the passes (reported as remesh.* stages).
    double flips_s = 0, smooth_s = 0, project_s = 0, accept_s = 0, repair_s = 0;
    Clock::time_point t0;
    rep.timings_s.emplace_back("remesh.setup", since(clock_start_remesh));
    // Faces per vertex, counted once: the flips keep it up to date.
    std::vector<uint32_t> valence(m.num_vertices(), 0);
    for (uint32_t v : m.tri) ++valence[v];
    for (int it = 0; it < p.relax_iterations; ++it) {
      clock.within("remesh", 0.6 + 0.2 * it / std::max(1, p.relax_iterations));
      t0 = Clock::now();
      // Flips toward valence 6 between nearly coplanar faces (never across a crease).
      // Whether the edge of corner c should flip, with the valences and topology as they are.
      auto flip_wanted = [&](uint32_t c) {
        if (ct.edge_status[c] != EdgeStatus::manifold) return false;
        const uint32_t o = ct.opp[c];
        if (c > o) return false;
        const uint32_t a = m.tri[c], b = m.tri[next_corner(c)], d = m.tri[prev_corner(c)], e = m.tri[o];
        if (locked[b] && locked[d]) return false;  // a feature edge stays
        auto dev = [](int val) { return std::abs(val - 6); };
        const int before = dev(valence[a]) + dev(valence[b]) + dev(valence[d]) + dev(valence[e]);
        const int after = dev(valence[a] + 1) + dev(valence[b] - 1) + dev(valence[d] - 1) + dev(valence[e] + 1);
        if (after >= before) return false;
        // Nearly coplanar and the new diagonal keeps both faces facing the same way.
        auto nrm = [&](uint32_t p0, uint32_t p1, uint32_t p2) { return face_unit_normal(m, p0, p1, p2); };
        const auto n1 = nrm(a, b, d), n2 = nrm(e, d, b), m1 = nrm(a, b, e), m2 = nrm(e, d, a);
        auto dotn = [](const std::array<double, 3>& u, const std::array<double, 3>& w) { return u[0] * w[0] + u[1] * w[1] + u[2] * w[2]; };
        if (dotn(n1, n2) < 0.985 || dotn(m1, m2) < 0.985 || dotn(m1, n1) < 0.985) return false;
        // Never worse triangles: the smallest angle of the pair may not shrink.
        auto tri_min_angle = [&](uint32_t p0, uint32_t p1, uint32_t p2) { return min_angle(m, {p0, p1, p2}); };
        return std::min(tri_min_angle(a, b, e), tri_min_angle(e, d, a)) >= std::min(tri_min_angle(a, b, d), tri_min_angle(e, d, b));
      };
      // The edges worth flipping at the pass's start are found in parallel (a few thousand of
      // 1.4M at 1M faces); each is decided again, in corner order, with the topology and
      // valences the flips before it left. An edge only the earlier flips made worth flipping
      // waits for the next pass (the same result whatever the thread count).
      std::vector<std::vector<uint32_t>> wanted((ct.opp.size() + 65535) / 65536);
      parallel_blocks(wanted.size(), 1, [&](std::size_t b0, std::size_t b1) {
        for (std::size_t b = b0; b < b1; ++b)
          for (std::size_t c = 65536 * b; c < std::min(ct.opp.size(), 65536 * (b + 1)); ++c)
            if (flip_wanted(static_cast<uint32_t>(c))) wanted[b].push_back(static_cast<uint32_t>(c));
      });
      for (const auto& wb : wanted)
        for (uint32_t c : wb) {
          if (!flip_wanted(c)) continue;
          const uint32_t a = m.tri[c], b = m.tri[next_corner(c)], d = m.tri[prev_corner(c)], e = m.tri[ct.opp[c]];
          if (flip_edge(em, c)) {
            ++valence[a], ++valence[e], --valence[b], --valence[d];
            ++rep.edges_flipped;
          }
        }
      flips_s += since(t0), t0 = Clock::now();
      // Tangential smoothing, then projection onto the input.
      // (Each vertex reads only the current positions: in parallel, the same numbers.)
      parallel_blocks(free.size(), 4096, [&](std::size_t lo, std::size_t hi) {
        std::vector<uint32_t> ring;
        for (std::size_t i = lo; i < hi; ++i) {
          const uint32_t v = free[i];
          ring.clear();
          one_ring(ct, m.tri, v, ring);
          double sx = 0, sy = 0, sz = 0;
          for (uint32_t w : ring) sx += m.x[w] - m.x[v], sy += m.y[w] - m.y[v], sz += m.z[w] - m.z[v];
          const double inv = ring.empty() ? 0 : 1.0 / static_cast<double>(ring.size());
          sx *= inv, sy *= inv, sz *= inv;
          const auto n = vertex_normal(m, ct, v);
          const double dn = sx * n[0] + sy * n[1] + sz * n[2];
          nx[i] = m.x[v] + 0.5 * (sx - dn * n[0]);
          ny[i] = m.y[v] + 0.5 * (sy - dn * n[1]);
          nz[i] = m.z[v] + 0.5 * (sz - dn * n[2]);
        }
      });
      // A move farther than max_move from the vertex is refused below, so the projection needs
      // no answer farther than max_move plus the largest smoothing step from a smoothed
      // position: a bounded search (several times faster) that refuses the same moves.
      smooth_s += since(t0), t0 = Clock::now();
      const double max_move = 0.5 * rep.voxel;
      const double step = deterministic_reduce(
          free.size(), 16384, 0.0,
          [&](std::size_t lo, std::size_t hi) {
            double s2 = 0;
            for (std::size_t i = lo; i < hi; ++i) {
              const uint32_t v = free[i];
              const double dx = nx[i] - m.x[v], dy = ny[i] - m.y[v], dz = nz[i] - m.z[v];
              s2 = std::max(s2, dx * dx + dy * dy + dz * dz);
            }
            return std::sqrt(s2);
          },
          [](double a, double b) { return std::max(a, b); });
      QueryOptions reach;
      reach.checkpoint = &stop_remesh;
      reach.max_distance = (step + max_move) * (1 + 1e-9) + 1e-12 * diag;
      reach.coherent = true;  // the free vertices in id order: the level set's leaf by leaf order
      // Most smoothed positions lie within a fraction of a voxel of the input: searched that
      // close first (the same answers; the search stops early: remesh 1.62-1.77 -> 1.54-1.58 s
      // at 1M when it came in).
      const double near_reach = 0.1 * rep.voxel;
      if (region_scene.empty()) {
        closest_points_reach_first(target, in, nx, ny, nz, proj, near_reach, reach);
      } else {
        for (uint32_t r = 0; r < region_scene.size(); ++r) {
          std::vector<std::size_t> idx;
          std::vector<double> qx, qy, qz;
          for (std::size_t i = 0; i < free.size(); ++i)
            if (vertex_region[free[i]] == r) idx.push_back(i), qx.push_back(nx[i]), qy.push_back(ny[i]), qz.push_back(nz[i]);
          std::vector<SurfacePoint> rp(idx.size());
          closest_points_reach_first(*region_scene[r], view(region_mesh[r]), qx, qy, qz, rp, near_reach, reach);
          for (std::size_t k = 0; k < idx.size(); ++k) {
            proj[idx[k]] = rp[k];
            if (rp[k].face != kNoFace) proj[idx[k]].face = region_faces[r][rp[k].face];
          }
        }
      }
      project_s += since(t0), t0 = Clock::now();
      // A move is kept only when it is short (a vertex must not jump onto a part of the input
      // the reconstruction does not follow, a thin fin or the far side of a thin sheet) and
      // leaves every face it touches within 60 degrees of the way the face faced at the start of
      // the pass. Decided in parallel (the same answer whatever the thread count): each vertex
      // first alone, against its neighbours' start positions; then the faces two or more kept
      // moves share, at their new corners, with the moves of a face that turns too far undone,
      // until no such face is left (was one vertex after another: 0.22-0.36 s of serial work
      // over 4 passes at 1M faces).
      const std::size_t nf = m.num_faces();
      start_normal.resize(nf);
      parallel_blocks(nf, 16384, [&](std::size_t lo, std::size_t hi) {
        for (std::size_t f = lo; f < hi; ++f) start_normal[f] = face_unit_normal(m, m.tri[3 * f], m.tri[3 * f + 1], m.tri[3 * f + 2]);
      });
      auto position = [&](uint32_t w) { return std::array<double, 3>{m.x[w], m.y[w], m.z[w]}; };
      // n (any length) more than 60 degrees from face f's unit start normal b: n.b < |n| / 2,
      // tested without a root; a degenerate n (zero) counts as turned.
      auto turns_too_far = [&](std::size_t f, const std::array<double, 3>& n) {
        const auto& b = start_normal[f];
        const double d = n[0] * b[0] + n[1] * b[1] + n[2] * b[2];
        return d <= 0 || d * d < 0.25 * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      };
      moved.assign(m.num_vertices(), 0);
      parallel_blocks(free.size(), 4096, [&](std::size_t lo, std::size_t hi) {
        for (std::size_t i = lo; i < hi; ++i) {
          const uint32_t v = free[i];
          if (proj[i].where == Location::none) continue;
          const auto& q = proj[i].point;
          const double dx = q[0] - m.x[v], dy = q[1] - m.y[v], dz = q[2] - m.z[v];
          if (dx * dx + dy * dy + dz * dz > max_move * max_move) continue;
          bool ok = true;
          for_each_fan_corner(ct, v, [&](uint32_t c) {
            if (ok && turns_too_far(face_of(c), area_normal(q, position(m.tri[next_corner(c)]), position(m.tri[prev_corner(c)]))))
              ok = false;
          });
          moved[v] = ok ? 1 : 0;
        }
      });
      // Every test above read start positions only: the kept moves are applied after.
      start_x.resize(free.size()), start_y.resize(free.size()), start_z.resize(free.size());
      parallel_blocks(free.size(), 16384, [&](std::size_t lo, std::size_t hi) {
        for (std::size_t i = lo; i < hi; ++i) {
          const uint32_t v = free[i];
          start_x[i] = m.x[v], start_y[i] = m.y[v], start_z[i] = m.z[v];
          if (moved[v]) m.x[v] = proj[i].point[0], m.y[v] = proj[i].point[1], m.z[v] = proj[i].point[2];
        }
      });
      for (;;) {
        std::vector<uint32_t> undo;  // faces turned too far by two or three kept moves
        std::vector<std::vector<uint32_t>> found((nf + 16383) / 16384);
        parallel_blocks(found.size(), 1, [&](std::size_t b0, std::size_t b1) {
          for (std::size_t b = b0; b < b1; ++b)
            for (std::size_t f = 16384 * b; f < std::min(nf, 16384 * (b + 1)); ++f) {
              const uint32_t a = m.tri[3 * f], c = m.tri[3 * f + 1], d = m.tri[3 * f + 2];
              if (moved[a] + moved[c] + moved[d] < 2) continue;
              if (turns_too_far(f, area_normal(position(a), position(c), position(d)))) found[b].push_back(static_cast<uint32_t>(f));
            }
        });
        for (const auto& fb : found) undo.insert(undo.end(), fb.begin(), fb.end());
        if (undo.empty()) break;
        std::vector<uint32_t> back;
        for (uint32_t f : undo)
          for (int k = 0; k < 3; ++k)
            if (moved[m.tri[3 * f + k]]) back.push_back(m.tri[3 * f + k]);
        for (uint32_t v : back) moved[v] = 0;
        // free is increasing: a vertex's start position is found by search.
        for (uint32_t v : back) {
          const std::size_t i = static_cast<std::size_t>(std::lower_bound(free.begin(), free.end(), v) - free.begin());
          m.x[v] = start_x[i], m.y[v] = start_y[i], m.z[v] = start_z[i];
        }
      }
      parallel_blocks(free.size(), 16384, [&](std::size_t lo, std::size_t hi) {
        for (std::size_t i = lo; i < hi; ++i)
          if (moved[free[i]]) on_face[free[i]] = proj[i].face;
      });
      accept_s += since(t0);
    }
    t0 = Clock::now();
    ovc = build_vertex_corners(m.tri, m.num_vertices());
    // Where relaxation pushed one sheet through another (thin parts, thinner than a cell, whose
    // sides the projection pulls together), the level set's positions come back around the
    // faces involved, widening until nothing intersects; the level set itself had no crossings.
    for (int round = 0; round < 6; ++round) {
      clock.within("remesh", 0.8);
      const auto pairs = self_intersections(view(m), {.vertex_corners = &ovc, .checkpoint = &stop_remesh});
      if (pairs.empty()) {
        found_self_intersection_free = true;
        break;
      }
      std::vector<uint32_t> seeds;
      for (const auto& [f, g] : pairs)
        for (uint32_t face : {f, g})
          for (int k = 0; k < 3; ++k) seeds.push_back(m.tri[3 * face + k]);
      std::sort(seeds.begin(), seeds.end());
      seeds.erase(std::unique(seeds.begin(), seeds.end()), seeds.end());
      const KRing around = k_ring(ct, m.tri, seeds, static_cast<uint32_t>(round));
      for (uint32_t v : around.vertices)
        if (v < x0.size() && has_x0[v] && !locked[v])
          m.x[v] = x0[v], m.y[v] = y0[v], m.z[v] = z0[v], on_face[v] = kNoFace, ++rep.vertices_restored;
    }
    repair_s = since(t0);
    // Relaxation cannot move chain vertices: the needles and caps left beside the chains (and
    // any the passes made) are repaired again, then the collapsed vertices compacted away (the
    // per-vertex arrays follow). Every repair is tested exactly for crossings first, so this
    // keeps a surface the rounds above left free of them free.
    t0 = Clock::now();
    {
      std::vector<uint8_t> kind, dead, moved_here;
      // The input's feature vertices (and the user lines' points) stay where they are; other
      // line vertices a hundredth of l_rec from another may merge (the regions are no longer
      // needed, so chain edges that leave a line by that hair harm nothing here).
      const std::vector<uint8_t> input_point = at_points(m, points);
      rec::CleanupParams last = cleanup;
      last.tiny_chain = 0.01 * p.edge;
      const rec::CleanupStats cs = rec::remove_needles(em, kind, dead, moved_here, segments, input_point, last);
      rep.needle_flips += cs.flips, rep.needle_collapses += cs.collapses, rep.needle_moves += cs.moves;
      // A vertex moved in its fan's plane is off the face it was projected onto.
      for (uint32_t v = 0; v < moved_here.size(); ++v)
        if (moved_here[v]) on_face[v] = kNoFace;
      std::vector<uint32_t> gone;
      for (uint32_t v = 0; v < dead.size(); ++v)
        if (dead[v]) gone.push_back(v);
      if (!gone.empty()) {
        const std::size_t n_before = m.num_vertices();
        const std::vector<uint32_t> remap = compact_vertices(em, gone, 0);
        std::vector<uint32_t> of(m.num_vertices());
        std::vector<uint8_t> lk(m.num_vertices());
        std::vector<double> ax(m.num_vertices()), ay(m.num_vertices()), az(m.num_vertices());
        std::vector<uint8_t> has(m.num_vertices(), 0);
        for (std::size_t v = 0; v < n_before; ++v) {
          const uint32_t nvid = remap[v];
          if (nvid == kNoVertex) continue;
          of[nvid] = on_face[v], lk[nvid] = locked[v];
          if (v < x0.size()) ax[nvid] = x0[v], ay[nvid] = y0[v], az[nvid] = z0[v], has[nvid] = 1;
        }
        on_face = std::move(of), locked = std::move(lk);
        x0 = std::move(ax), y0 = std::move(ay), z0 = std::move(az), has_x0 = std::move(has);
      }
    }
    ovc = build_vertex_corners(m.tri, m.num_vertices());
    rep.timings_s.emplace_back("remesh.cleanup", since(t0));
    rep.timings_s.emplace_back("remesh.flips", flips_s);
    rep.timings_s.emplace_back("remesh.smooth", smooth_s);
    rep.timings_s.emplace_back("remesh.project", project_s);
    rep.timings_s.emplace_back("remesh.accept", accept_s);
    rep.timings_s.emplace_back("remesh.self_intersections", repair_s);
  }
  clock.stage("remesh", 0.8);

  // 4. Report.
  {
    auto t_rep = Clock::now();
    // The sampled distances both ways (the Hausdorff figures): a fifth of the time at 1M faces,
    // so a caller that needs only the mesh and its validity may leave them out.
    if (p.report_distances) {
      // Asked 1.5M queries at 1M faces, once: Embree's Morton builder (0.05-0.09 s instead of
      // 0.15-0.18 s for the SAH tree; the queries took no longer, measured interleaved).
      const Scene out_scene(view(m), SceneBuild::fast_build);
      rep.timings_s.emplace_back("report.scene", since(t_rep)), t_rep = Clock::now();
      clock.within("report", 0.85);
      QueryOptions stop_between;
      stop_between.checkpoint = &stop_report;
      HugeDoubles x, y, z;
      samples(input, x, y, z);
      // Vertices no face uses are not on the input's surface (the OMF bunny's OBJ lists 34,817 of
      // its 69,634 so, up to 732 m from it): not sampled.
      {
        std::vector<uint8_t> used(input.num_vertices(), 0);
        for (const uint32_t v : input.tri) used[v] = 1;
        if (std::find(used.begin(), used.end(), 0) != used.end()) {
          std::size_t k = 0;
          for (std::size_t i = 0; i < x.size(); ++i)
            if (i >= used.size() || used[i]) x[k] = x[i], y[k] = y[i], z[k] = z[i], ++k;
          x.resize(k), y.resize(k), z.resize(k);
        }
      }
      // Distances only (no point to classify): a double per sample.
      HugeDoubles a(x.size());
      closest_distances_reach_first(out_scene, view(m), x, y, z, a, 0.1 * p.edge, stop_between);
      clock.within("report", 0.9);
      // Distance of each sample to the nearest feature line, to report the error away from them.
      auto far_from_features = [&](const HugeDoubles& qx, const HugeDoubles& qy, const HugeDoubles& qz) {
        std::vector<uint8_t> far(qx.size(), 1);
        if (segments.size() == 0) return far;
        parallel_blocks(qx.size(), 8192, [&](std::size_t lo, std::size_t hi) {
          for (std::size_t i = lo; i < hi; ++i)
            far[i] = std::isinf(segments.distance({qx[i], qy[i], qz[i]}, 2 * p.edge)) ? 1 : 0;
        });
        return far;
      };
      const auto far_a = far_from_features(x, y, z);
      double sum = 0;
      rep.samples_input = a.size();
      for (std::size_t i = 0; i < a.size(); ++i) {
        rep.far_samples_input_to_output += a[i] > 0.5 * p.edge ? 1 : 0;
        rep.hausdorff_input_to_output = std::max(rep.hausdorff_input_to_output, a[i]);
        if (far_a[i]) rep.hausdorff_away_from_features = std::max(rep.hausdorff_away_from_features, a[i]);
        sum += a[i];
      }
      samples(m, x, y, z);
      HugeDoubles b(x.size());
      // A vertex the remesh left at its projection onto an input face lies on that face: its
      // distance to it (zero up to rounding) bounds its distance to the input from above, and is
      // taken without a search (~460k of the 1.4M output samples at 1M faces). The rest are
      // searched, in the output's own order, which is the level set's leaf by leaf order: coherent
      // already (the input's order, above, may be anything).
      std::vector<uint32_t> searched;
      searched.reserve(x.size());
      for (uint32_t i = 0; i < x.size(); ++i) {
        if (i < on_face.size() && on_face[i] != kNoFace) {
          const uint32_t f = on_face[i];
          auto corner = [&](int k) {
            const uint32_t w = input.tri[3 * f + k];
            return std::array<double, 3>{input.x[w], input.y[w], input.z[w]};
          };
          b[i] = std::sqrt(closest_point_on_triangle({x[i], y[i], z[i]}, corner(0), corner(1), corner(2)).dist2);
        } else {
          searched.push_back(i);
        }
      }
      {
        HugeDoubles sx(searched.size()), sy(searched.size()), sz(searched.size()), sd(searched.size());
        for (std::size_t k = 0; k < searched.size(); ++k) sx[k] = x[searched[k]], sy[k] = y[searched[k]], sz[k] = z[searched[k]];
        QueryOptions in_mesh_order;
        in_mesh_order.coherent = true;
        in_mesh_order.checkpoint = &stop_report;
        closest_distances_reach_first(target, in, sx, sy, sz, sd, 0.1 * p.edge, in_mesh_order);
        for (std::size_t k = 0; k < searched.size(); ++k) b[searched[k]] = sd[k];
      }
      const auto far_b = far_from_features(x, y, z);
      rep.samples_output = b.size();
      for (std::size_t i = 0; i < b.size(); ++i) {
        rep.far_samples_output_to_input += b[i] > 0.5 * p.edge ? 1 : 0;
        rep.hausdorff_output_to_input = std::max(rep.hausdorff_output_to_input, b[i]);
        if (far_b[i]) rep.hausdorff_away_from_features = std::max(rep.hausdorff_away_from_features, b[i]);
        sum += b[i];
      }
      rep.timings_s.emplace_back("report.distances", since(t_rep)), t_rep = Clock::now();
      clock.within("report", 0.95);
      rep.hausdorff = std::max(rep.hausdorff_input_to_output, rep.hausdorff_output_to_input);
      rep.mean_distance = sum / static_cast<double>(a.size() + b.size());
    }
    // Minimum angle and edge statistics over fixed blocks combined in order: the same bits
    // whatever the thread count.
    struct EdgeStats {
      double min_angle = 180, lmin = INFINITY, lmax = 0, lsum = 0, l2sum = 0;
    };
    const EdgeStats es = deterministic_reduce(
        m.num_faces(), 16384, EdgeStats{},
        [&](std::size_t lo, std::size_t hi) {
          EdgeStats e;
          for (std::size_t f = lo; f < hi; ++f) {
            e.min_angle = std::min(e.min_angle, min_angle(m, f));
            for (std::size_t c = 3 * f; c < 3 * f + 3; ++c) {
              const uint32_t u = m.tri[c], w = m.tri[c % 3 == 2 ? c - 2 : c + 1];
              const double l = std::hypot(m.x[u] - m.x[w], m.y[u] - m.y[w], m.z[u] - m.z[w]);
              e.lmin = std::min(e.lmin, l), e.lmax = std::max(e.lmax, l);
              e.lsum += l, e.l2sum += l * l;
            }
          }
          return e;
        },
        [](EdgeStats acc, const EdgeStats& e) {
          acc.min_angle = std::min(acc.min_angle, e.min_angle);
          acc.lmin = std::min(acc.lmin, e.lmin), acc.lmax = std::max(acc.lmax, e.lmax);
          acc.lsum += e.lsum, acc.l2sum += e.l2sum;
          return acc;
        });
    rep.min_angle_deg = es.min_angle;
    rep.edge_min = es.lmin;
    rep.edge_max = es.lmax;
    const double n = static_cast<double>(m.tri.size());
    rep.edge_mean = es.lsum / n;
    rep.edge_stddev = std::sqrt(std::max(0.0, es.l2sum / n - rep.edge_mean * rep.edge_mean));
    // Closed, manifold and the volume from a corner table built afresh from the output's faces
    // (not the one the flips kept up to date), with `lode check`'s definitions; the rest of a
    // full check (components, loops, duplicates, area: ~0.1 s at 1M faces) is not reported
    // here. The remesh's last pass already searched the whole output for intersecting pairs
    // and found none, and nothing moved since: that search is not repeated (~0.2 s at 1M).
    CornerTable oct = build_corner_table(m.tri, ovc);
    rep.closed = m.num_faces() > 0 && std::none_of(oct.edge_status.begin(), oct.edge_status.end(),
                                                   [](EdgeStatus e) { return e == EdgeStatus::border; });
    rep.manifold = std::none_of(oct.edge_status.begin(), oct.edge_status.end(),
                                [](EdgeStatus e) { return e == EdgeStatus::non_manifold; }) &&
                   non_manifold_vertices(m.tri, ovc).empty();
    const Orientation oo = orient_consistently(view(m), oct, ovc);
    rep.volume_after = oo.volume;
    rep.self_intersecting_pairs = found_self_intersection_free ? 0 : self_intersections(view(m), {.vertex_corners = &ovc, .checkpoint = &stop_report}).size();
    rep.timings_s.emplace_back("report.topology", since(t_rep)), t_rep = Clock::now();
    // Angle histogram, needles and the edge-length spread away from features. Serial, in face
    // order (the same counts whatever the thread count); a cosine per corner, one acos per face.
    {
      EditMesh om{m.x, m.y, m.z, m.tri, oct};
      const std::vector<uint8_t> kind = rec::vertex_kinds(om, segments, on_line, {});
      std::size_t under20 = 0, free_edges = 0, in_range = 0;
      rep.edge_free_min = INFINITY, rep.edge_free_max = 0;
      for (std::size_t f = 0; f < m.num_faces(); ++f) {
        double best_cos = -2;
        int at = 0;
        bool collinear = false;
        for (int k = 0; k < 3; ++k) {
          const uint32_t va = m.tri[3 * f + k], vb = m.tri[3 * f + (k + 1) % 3], vc = m.tri[3 * f + (k + 2) % 3];
          const double ux = m.x[vb] - m.x[va], uy = m.y[vb] - m.y[va], uz = m.z[vb] - m.z[va];
          const double vx = m.x[vc] - m.x[va], vy = m.y[vc] - m.y[va], vz = m.z[vc] - m.z[va];
          const double lu = std::sqrt(ux * ux + uy * uy + uz * uz), lv = std::sqrt(vx * vx + vy * vy + vz * vz);
          if (lu == 0 || lv == 0) collinear = true;
          const double cs = lu > 0 && lv > 0 ? (ux * vx + uy * vy + uz * vz) / (lu * lv) : 1;
          if (cs > best_cos) best_cos = cs, at = k;
          // Edge a-b, counted once per face side; free when neither end lies on a feature.
          if (kind[va] == rec::kFree && kind[vb] == rec::kFree) {
            ++free_edges;
            rep.edge_free_min = std::min(rep.edge_free_min, lu), rep.edge_free_max = std::max(rep.edge_free_max, lu);
            if (lu >= 0.5 * p.edge && lu <= 1.6 * p.edge) ++in_range;
          }
        }
        const double ang = std::acos(std::clamp(best_cos, -1.0, 1.0)) * 180 / std::numbers::pi;
        std::size_t bin = 0;
        while (bin + 1 < rep.angle_histogram.size() && ang >= ReconstructReport::kAngleBins[bin + 1]) ++bin;
        ++rep.angle_histogram[bin];
        if (ang < 20) ++under20;
        if (ang < 5) {
          ++rep.faces_under_5;
          if (kind[m.tri[3 * f + at]] == rec::kFixed) ++rep.faces_under_5_at_fixed;
          if (kind[m.tri[3 * f]] != rec::kFree && kind[m.tri[3 * f + 1]] != rec::kFree && kind[m.tri[3 * f + 2]] != rec::kFree)
            ++rep.faces_under_5_on_features;
        }
        if (collinear || ang < 1e-3) ++rep.degenerate_faces;
      }
      if (free_edges == 0) rep.edge_free_min = 0;
      rep.share_min_angle_20 = m.num_faces() ? 1.0 - static_cast<double>(under20) / static_cast<double>(m.num_faces()) : 0;
      rep.share_edges_in_range = free_edges ? static_cast<double>(in_range) / static_cast<double>(free_edges) : 1;
    }
    rep.timings_s.emplace_back("report.quality", since(t_rep));
    // What is left, named: the CLI exits 1 on any of it.
    std::string d;
    auto add = [&](const std::string& what) { d += (d.empty() ? "" : ", ") + what; };
    if (!rep.closed) add("open (border edges)");
    if (!rep.manifold) add("non-manifold");
    if (oo.flipped_faces != 0 || oo.conflicts != 0 || !(rep.volume_after > 0)) add("not oriented outward");
    if (rep.self_intersecting_pairs) add(std::to_string(rep.self_intersecting_pairs) + " self-intersecting face pairs");
    if (rep.degenerate_faces) add(std::to_string(rep.degenerate_faces) + " degenerate faces");
    rep.defects = d;
    rep.valid = d.empty();
  }
  for (std::size_t v = 0; v < m.num_vertices(); ++v)  // what a caller writes must be numbers
    if (!std::isfinite(m.x[v]) || !std::isfinite(m.y[v]) || !std::isfinite(m.z[v]))
      throw InvalidInput("reconstruct: output vertex " + std::to_string(v) + " has a coordinate that is not a finite number");
  rep.output_vertices = m.num_vertices();
  rep.output_faces = m.num_faces();
  clock.stage("report", 1.0);
  clock.finish();
  res.mesh = std::move(m);
  return res;
}

}  // namespace lode
