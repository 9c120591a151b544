// The repair pipeline; see lode/repair.hpp. Each step is a kernel; this file orders them and
// keeps the books for the report.
#include "lode/repair.hpp"

#include <algorithm>
#include <cmath>
#include <array>
#include <map>
#include <sstream>
#include <unordered_set>

#include "engine/src/mesh_view.hpp"
#include "engine/src/stage_clock.hpp"
#include "kernels/deform/relax.hpp"
#include "kernels/edit/split_nonmanifold.hpp"
#include "kernels/edit/weld.hpp"
#include "kernels/geometry/measures.hpp"
#include "kernels/geometry/predicates.hpp"
#include "kernels/spatial/self_intersection.hpp"
#include "kernels/topology/boundary_loops.hpp"
#include "kernels/topology/components.hpp"
#include "kernels/topology/corner_table.hpp"
#include "kernels/topology/neighbourhood.hpp"
#include "kernels/topology/orientation.hpp"
#include "kernels/triangulate/hole_fill.hpp"
#include "lode/error.hpp"

namespace lode {

using namespace kernels;

namespace {

// Points each face corner at representative[v]; returns how many faces now repeat a vertex
// (they are removed).
std::size_t remap_and_drop_repeats(Mesh& m, const std::vector<uint32_t>& representative) {
  std::vector<uint32_t> out;
  out.reserve(m.tri.size());
  std::size_t dropped = 0;
  for (std::size_t f = 0; f < m.num_faces(); ++f) {
    const uint32_t a = representative[m.tri[3 * f]], b = representative[m.tri[3 * f + 1]],
                   c = representative[m.tri[3 * f + 2]];
    if (a == b || b == c || a == c) {
      ++dropped;
      continue;
    }
    out.insert(out.end(), {a, b, c});
  }
  m.tri = std::move(out);
  return dropped;
}

// A needle: corners exactly collinear, or a corner closer than `tol` to the line of the
// opposite (longest) edge: the same tolerance that welds two vertices welds a vertex to an edge.
bool needle(const Mesh& m, uint32_t a, uint32_t b, uint32_t c, double tol) {
  if (orient2d(m.x[a], m.y[a], m.x[b], m.y[b], m.x[c], m.y[c]) == 0 &&
      orient2d(m.y[a], m.z[a], m.y[b], m.z[b], m.y[c], m.z[c]) == 0 &&
      orient2d(m.z[a], m.x[a], m.z[b], m.x[b], m.z[c], m.x[c]) == 0)
    return true;
  if (!(tol > 0)) return false;
  const double ux = m.x[b] - m.x[a], uy = m.y[b] - m.y[a], uz = m.z[b] - m.z[a];
  const double vx = m.x[c] - m.x[a], vy = m.y[c] - m.y[a], vz = m.z[c] - m.z[a];
  const double nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
  const double twice_area = std::sqrt(nx * nx + ny * ny + nz * nz);
  const double wx = m.x[c] - m.x[b], wy = m.y[c] - m.y[b], wz = m.z[c] - m.z[b];
  const double longest = std::sqrt(std::max({ux * ux + uy * uy + uz * uz, vx * vx + vy * vy + vz * vz, wx * wx + wy * wy + wz * wz}));
  return longest > 0 && twice_area / longest < tol;
}

double dist2(const Mesh& m, uint32_t a, uint32_t b) {
  const double dx = m.x[a] - m.x[b], dy = m.y[a] - m.y[b], dz = m.z[a] - m.z[b];
  return dx * dx + dy * dy + dz * dz;
}

// Drops every face listed (sorted, unique).
void drop_faces(Mesh& m, const std::vector<uint32_t>& faces) {
  std::vector<uint32_t> out;
  out.reserve(m.tri.size());
  std::size_t k = 0;
  for (std::size_t f = 0; f < m.num_faces(); ++f) {
    if (k < faces.size() && faces[k] == f) {
      ++k;
      continue;
    }
    out.insert(out.end(), {m.tri[3 * f], m.tri[3 * f + 1], m.tri[3 * f + 2]});
  }
  m.tri = std::move(out);
}

uint64_t edge_key(uint32_t a, uint32_t b) { return (uint64_t{std::min(a, b)} << 32) | std::max(a, b); }

// Fills the holes of m with at most max_edges edges whose loops do not touch themselves. A fill
// that would reuse an edge the mesh already has (which would make it non-manifold) is undone
// and the hole left. Returns {holes filled, faces added, holes left}.
std::array<std::size_t, 3> fill_holes(Mesh& m, std::size_t max_edges) {
  const CornerTable ct = build_corner_table(m.tri, m.num_vertices());
  const BoundaryLoops loops = boundary_loops(ct, m.tri);
  std::array<std::size_t, 3> r{0, 0, 0};
  std::vector<uint32_t> added;
  std::unordered_set<uint64_t> edges;
  if (loops.num_loops() > 0)
    for (std::size_t f = 0; f < m.num_faces(); ++f)
      for (int k = 0; k < 3; ++k) edges.insert(edge_key(m.tri[3 * f + k], m.tri[3 * f + (k + 1) % 3]));
  for (std::size_t l = 0; l < loops.num_loops(); ++l) {
    const std::span<const uint32_t> loop(loops.vertices.data() + loops.start[l], loops.start[l + 1] - loops.start[l]);
    std::vector<uint32_t> sorted(loop.begin(), loop.end());
    std::sort(sorted.begin(), sorted.end());
    const bool simple = std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end();
    if (!loops.closed[l] || !simple || loop.size() > max_edges || loop.size() < 3) {
      ++r[2];
      continue;
    }
    const std::size_t before = added.size();
    fill_hole(view(m), loop, added);
    // Edges of the fill that are not loop edges must be new.
    std::unordered_set<uint64_t> loop_edges;
    for (std::size_t i = 0; i < loop.size(); ++i) loop_edges.insert(edge_key(loop[i], loop[(i + 1) % loop.size()]));
    bool ok = true;
    std::vector<uint64_t> fresh;
    for (std::size_t t = before; t < added.size() && ok; t += 3)
      for (int k = 0; k < 3; ++k) {
        const uint64_t e = edge_key(added[t + k], added[t + (k + 1) % 3]);
        if (loop_edges.count(e)) continue;
        if (edges.count(e) && std::find(fresh.begin(), fresh.end(), e) == fresh.end()) {
          ok = false;
          break;
        }
        fresh.push_back(e);
      }
    if (!ok) {
      added.resize(before);
      ++r[2];
      continue;
    }
    for (uint64_t e : fresh) edges.insert(e);
    r[1] += (added.size() - before) / 3;
    ++r[0];
  }
  m.tri.insert(m.tri.end(), added.begin(), added.end());
  return r;
}

// Faces that have a vertex in `verts`.
std::vector<uint32_t> faces_around(const Mesh& m, const CornerTable& ct, const std::vector<uint32_t>& verts) {
  std::vector<uint32_t> faces;
  for (uint32_t v : verts) for_each_fan_corner(ct, v, [&](uint32_t c) { faces.push_back(face_of(c)); });
  std::sort(faces.begin(), faces.end());
  faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
  (void)m;
  return faces;
}

std::vector<uint32_t> vertices_of(const Mesh& m, const std::vector<std::pair<uint32_t, uint32_t>>& pairs) {
  std::vector<uint32_t> v;
  for (const auto& [f, g] : pairs)
    for (int k = 0; k < 3; ++k) v.push_back(m.tri[3 * f + k]), v.push_back(m.tri[3 * g + k]);
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

}  // namespace

RepairResult repair(const Mesh& input, const RepairParams& p) {
  validate_mesh(input);
  RepairResult res;
  RepairReport& rep = res.report;
  StageClock clock(rep.timings_s, p.control, "repair");
  Mesh m = input;
  rep.input_vertices = m.num_vertices();
  rep.input_faces = m.num_faces();
  const double diag = face_bounding_box(view(m)).diagonal();

  // 1. Weld.
  const double tol = p.merge_tolerance < 0 ? 1e-7 * diag : p.merge_tolerance;
  {
    const kernels::Checkpoint welding = clock.checkpoint("weld", 0.1);
    const Weld w = weld_vertices(m.x, m.y, m.z, tol, &welding);
    rep.vertices_welded = w.merged;
    rep.faces_with_repeated_vertex_removed = remap_and_drop_repeats(m, w.representative);
  }
  clock.stage("weld", 0.1);

  // 2. Needles: a face with collinear corners is removed by merging its shortest edge (the
  // neighbours across its long edge then share that edge again).
  for (int pass = 0; pass < 8; ++pass) {
    std::vector<uint32_t> rep_of(m.num_vertices());
    for (uint32_t v = 0; v < rep_of.size(); ++v) rep_of[v] = v;
    std::size_t found = 0;
    for (std::size_t f = 0; f < m.num_faces(); ++f) {
      const uint32_t t[3] = {m.tri[3 * f], m.tri[3 * f + 1], m.tri[3 * f + 2]};
      if (!needle(m, t[0], t[1], t[2], tol)) continue;
      int best = 0;
      for (int k = 1; k < 3; ++k)
        if (dist2(m, t[k], t[(k + 1) % 3]) < dist2(m, t[best], t[(best + 1) % 3])) best = k;
      uint32_t a = t[best], b = t[(best + 1) % 3];
      while (rep_of[a] != a) a = rep_of[a];
      while (rep_of[b] != b) b = rep_of[b];
      if (a == b) continue;
      rep_of[std::max(a, b)] = std::min(a, b);
      ++found;
    }
    if (found == 0) break;
    for (uint32_t v = 0; v < rep_of.size(); ++v) {
      uint32_t r = v;
      while (rep_of[r] != r) r = rep_of[r];
      rep_of[v] = r;
    }
    rep.needles_collapsed += found;
    rep.faces_with_repeated_vertex_removed += remap_and_drop_repeats(m, rep_of);
  }
  // 3. Duplicate faces: faces on the same three vertices. Two of them in opposite orders are a
  // zero-thickness membrane (a double-sided wall between two shells) and cancel, both removed;
  // the remaining copies of one order keep their first face.
  {
    std::vector<std::array<uint32_t, 4>> keys(m.num_faces());
    for (std::size_t f = 0; f < m.num_faces(); ++f) {
      std::array<uint32_t, 4> k{m.tri[3 * f], m.tri[3 * f + 1], m.tri[3 * f + 2], static_cast<uint32_t>(f)};
      std::sort(k.begin(), k.begin() + 3);
      keys[f] = k;
    }
    std::sort(keys.begin(), keys.end());
    auto order = [&](uint32_t f) {  // +1 when (a, b, c) is an even rotation of sorted order
      const uint32_t a = m.tri[3 * f], b = m.tri[3 * f + 1], c = m.tri[3 * f + 2];
      return ((a < b) + (b < c) + (c < a)) == 2 ? 1 : -1;
    };
    std::vector<uint32_t> drop;
    for (std::size_t i = 0; i < keys.size();) {
      std::size_t j = i + 1;
      while (j < keys.size() && std::equal(keys[j].begin(), keys[j].begin() + 3, keys[i].begin())) ++j;
      if (j - i > 1) {
        std::vector<uint32_t> pos, neg;
        for (std::size_t k = i; k < j; ++k) (order(keys[k][3]) > 0 ? pos : neg).push_back(keys[k][3]);
        const std::size_t cancel = std::min(pos.size(), neg.size());
        std::vector<uint32_t>& rest = pos.size() > neg.size() ? pos : neg;
        std::vector<uint32_t>& other = pos.size() > neg.size() ? neg : pos;
        for (std::size_t k = 0; k < cancel; ++k) drop.push_back(other[k]), drop.push_back(rest[rest.size() - 1 - k]);
        rest.resize(rest.size() - cancel);
        for (std::size_t k = 1; k < rest.size(); ++k) drop.push_back(rest[k]);
        if (cancel) ++rep.membranes_removed;
      }
      i = j;
    }
    std::sort(drop.begin(), drop.end());
    rep.duplicate_faces_removed = drop.size();
    drop_faces(m, drop);
  }
  clock.stage("faces", 0.2);

  // 4. Non-manifold edges and vertices.
  {
    const ManifoldSplit ms = split_non_manifold(m.tri, m.num_vertices());
    rep.non_manifold_edges_split = ms.split_edges;
    rep.non_manifold_vertices_split = ms.split_vertices;
    m.tri = ms.tri;
    for (uint32_t v : ms.copy_of) m.add_vertex(m.x[v], m.y[v], m.z[v]);
  }
  // Fins and slivers left hanging by the split: components of at most `max_fin_faces` faces that
  // bound no volume (open) are dropped.
  {
    const Components comp = connected_components(m.tri, m.num_vertices());
    if (comp.count > 1) {
      const CornerTable ct = build_corner_table(m.tri, m.num_vertices());
      std::vector<uint8_t> open(comp.count, 0);
      for (std::size_t c = 0; c < ct.edge_status.size(); ++c)
        if (ct.edge_status[c] == EdgeStatus::border) open[comp.face_component[c / 3]] = 1;
      std::vector<uint32_t> drop;
      for (std::size_t f = 0; f < m.num_faces(); ++f) {
        const uint32_t k = comp.face_component[f];
        if (open[k] && comp.faces_per_component[k] <= p.max_fin_faces) drop.push_back(static_cast<uint32_t>(f));
      }
      for (uint32_t k = 0; k < comp.count; ++k)
        if (open[k] && comp.faces_per_component[k] <= p.max_fin_faces) ++rep.fins_removed;
      drop_faces(m, drop);
    }
  }
  clock.stage("non_manifold", 0.3);

  // 5. One face order per component, closed components outward (again after the holes are
  // filled: a component only knows which way is out once it is closed).
  auto orient = [&] {
    const VertexCorners vc = build_vertex_corners(m.tri, m.num_vertices());
    const CornerTable ct = build_corner_table(m.tri, vc);
    const Orientation o = orient_consistently(view(m), ct, vc);
    for (std::size_t f = 0; f < o.flip.size(); ++f)
      if (o.flip[f]) std::swap(m.tri[3 * f + 1], m.tri[3 * f + 2]);
    return o.flipped_faces;
  };
  rep.faces_reoriented = orient();
  clock.stage("orientation", 0.4);

  // 6. Holes.
  if (p.fill_holes) {
    const auto [filled, added, left] = fill_holes(m, p.max_hole_edges);
    rep.holes_filled = filled;
    rep.hole_faces_added = added;
    rep.holes_left = left;
    rep.faces_reoriented += orient();
  }
  clock.stage("holes", 0.5);

  // 7. Self-intersections: relax around them, then re-mesh what relaxation could not undo.
  if (p.resolve_self_intersections) {
    // Cancelled within one block of a search (each search from 0 to 1 again: no progress).
    kernels::Checkpoint stop = clock.checkpoint("self_intersections", 0.8);
    stop.progress = nullptr;
    const SelfIntersectionOptions so{.checkpoint = &stop};
    auto pairs = self_intersections(view(m), so);
    rep.self_intersections_found = pairs.size();
    std::vector<uint8_t> relaxed_mark(m.num_vertices(), 0);
    for (int round = 0; round < p.relax_rounds && !pairs.empty(); ++round) {
      const CornerTable ct = build_corner_table(m.tri, m.num_vertices());
      const std::vector<uint32_t> seeds = vertices_of(m, pairs);
      const KRing kr = k_ring(ct, m.tri, seeds, 1 + static_cast<uint32_t>(round / 2));
      // Border vertices keep their place (relaxing them would open or shrink the border).
      std::vector<uint32_t> free;
      for (uint32_t v : kr.vertices) {
        bool border = false;
        for_each_fan_corner(ct, v, [&](uint32_t c) {
          if (ct.edge_status[next_corner(c)] != EdgeStatus::manifold || ct.edge_status[prev_corner(c)] != EdgeStatus::manifold)
            border = true;
        });
        if (!border) free.push_back(v);
      }
      relax_vertices(m.x, m.y, m.z, m.tri, ct, free, 0.5, 3);
      for (uint32_t v : free) relaxed_mark[v] = 1;
      pairs = self_intersections_of(view(m), faces_around(m, ct, kr.vertices), so);
      if (!pairs.empty()) pairs = self_intersections(view(m), so);
    }
    for (uint8_t r : relaxed_mark) rep.vertices_relaxed += r;
    if (!pairs.empty()) {
      // Re-mesh: remove the intersecting faces and the faces around them, fill the holes.
      const CornerTable ct = build_corner_table(m.tri, m.num_vertices());
      const std::vector<uint32_t> faces = faces_around(m, ct, vertices_of(m, pairs));
      rep.faces_remeshed = faces.size();
      drop_faces(m, faces);
      const auto [filled, added, left] = fill_holes(m, std::max<std::size_t>(p.max_hole_edges, 4 * faces.size()));
      (void)filled, (void)added, (void)left;
      pairs = self_intersections(view(m), so);
    }
    rep.self_intersections_left = pairs.size();
    rep.self_intersections_fixed = rep.self_intersections_found > rep.self_intersections_left
                                       ? rep.self_intersections_found - rep.self_intersections_left
                                       : 0;
  }
  clock.stage("self_intersections", 0.8);

  // 8. Compact unreferenced vertices (ids of the kept ones keep their order).
  {
    std::vector<uint32_t> map(m.num_vertices(), kNoVertex);
    for (uint32_t v : m.tri) map[v] = 0;
    Mesh out;
    for (uint32_t v = 0; v < map.size(); ++v) {
      if (map[v] == kNoVertex) {
        ++rep.unreferenced_vertices_removed;
        continue;
      }
      map[v] = static_cast<uint32_t>(out.num_vertices());
      out.add_vertex(m.x[v], m.y[v], m.z[v]);
    }
    out.tri.reserve(m.tri.size());
    for (uint32_t v : m.tri) out.tri.push_back(map[v]);
    m = std::move(out);
  }
  rep.output_vertices = m.num_vertices();
  rep.output_faces = m.num_faces();
  clock.stage("compact", 0.85);

  CheckParams final_check;
  final_check.control.cancel = p.control.cancel;  // its own stages' fractions are not repair's
  rep.final_check = check(m, final_check);
  const CheckReport& c = rep.final_check;
  auto left = [&](std::size_t n, const std::string& what) {
    if (n) rep.not_repaired.push_back(std::to_string(n) + " " + what);
  };
  left(c.border_edges, "border edges (holes larger than the limit, or open surfaces)");
  left(c.non_manifold_edges, "non-manifold edges");
  left(c.non_manifold_vertices, "non-manifold vertices");
  left(c.degenerate_faces, "degenerate faces");
  left(c.duplicate_faces, "duplicate faces");
  left(c.self_intersecting_pairs, "self-intersecting face pairs");
  if (!c.orientable) rep.not_repaired.push_back("a component that cannot be oriented");
  clock.stage("check", 1.0);
  clock.finish();
  res.mesh = std::move(m);
  return res;
}

}  // namespace lode
