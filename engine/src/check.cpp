// `lode check`: topology from the corner table, measures, exact duplicate and degenerate tests,
// and the exact self-intersection search. Each defect list names the elements at fault.
#include "lode/check.hpp"

#include <tbb/parallel_sort.h>

#include <algorithm>
#include <sstream>
#include <span>
#include <unordered_map>
#include <cmath>
#include <numeric>
#include <string>

#include "engine/src/mesh_view.hpp"
#include "engine/src/stage_clock.hpp"
#include "kernels/core/parallel.hpp"
#include "kernels/geometry/measures.hpp"
#include "kernels/geometry/predicates.hpp"
#include "kernels/spatial/self_intersection.hpp"
#include "kernels/topology/boundary_loops.hpp"
#include "kernels/topology/components.hpp"
#include "kernels/topology/corner_table.hpp"
#include "kernels/topology/manifold.hpp"
#include "kernels/topology/orientation.hpp"

namespace lode {

using namespace kernels;

void validate_mesh(const Mesh& mesh, const std::string& what) {
  const std::size_t nv = mesh.num_vertices();
  if (mesh.y.size() != nv || mesh.z.size() != nv)
    throw InvalidInput(what + ": x, y and z have different lengths (" + std::to_string(mesh.x.size()) + ", " +
                       std::to_string(mesh.y.size()) + ", " + std::to_string(mesh.z.size()) + ")");
  if (mesh.tri.size() % 3 != 0)
    throw InvalidInput(what + ": the face array holds " + std::to_string(mesh.tri.size()) +
                       " ids, not a multiple of 3 (not a triangle mesh)");
  if (nv >= kNoVertex) throw InvalidInput(what + ": too many vertices");
  // Beyond this magnitude the computation overflows: Embree's float frames (3.4e38) hold the
  // extents, the volume sums cubes of coordinates, and the predicates' error bounds assume
  // products well inside double. No real model comes near (mine coordinates are ~1e7 m).
  constexpr double kMaxCoordinate = 1e15;
  for (std::size_t v = 0; v < nv; ++v) {
    if (!std::isfinite(mesh.x[v]) || !std::isfinite(mesh.y[v]) || !std::isfinite(mesh.z[v]))
      throw InvalidInput(what + ": vertex " + std::to_string(v) + " has a coordinate that is not a finite number");
    if (!(std::max({std::fabs(mesh.x[v]), std::fabs(mesh.y[v]), std::fabs(mesh.z[v])}) <= kMaxCoordinate)) {
      std::ostringstream m;
      m.precision(12);
      m << what << ": vertex " << v << " at (" << mesh.x[v] << ", " << mesh.y[v] << ", " << mesh.z[v]
        << ") has a coordinate larger than " << kMaxCoordinate
        << " model units, beyond what the computation can hold (another unit or coordinate system?)";
      throw InvalidInput(m.str());
    }
  }
  for (std::size_t i = 0; i < mesh.tri.size(); ++i)
    if (mesh.tri[i] >= nv)
      throw InvalidInput(what + ": face " + std::to_string(i / 3) + " refers to vertex " + std::to_string(mesh.tri[i]) +
                         " but the mesh has " + std::to_string(nv) + " vertices");
}

namespace {

// Undirected edge keys of the corners with a given status, one per edge, sorted.
std::vector<std::pair<uint32_t, uint32_t>> edges_with_status(const CornerTable& ct, std::span<const uint32_t> tri,
                                                             EdgeStatus status) {
  std::vector<std::pair<uint32_t, uint32_t>> e;
  for (std::size_t c = 0; c < ct.edge_status.size(); ++c) {
    if (ct.edge_status[c] != status) continue;
    const uint32_t a = tri[next_corner(static_cast<uint32_t>(c))], b = tri[prev_corner(static_cast<uint32_t>(c))];
    e.emplace_back(std::min(a, b), std::max(a, b));
  }
  std::sort(e.begin(), e.end());
  e.erase(std::unique(e.begin(), e.end()), e.end());
  return e;
}

template <class T>
std::vector<T> first_n(const std::vector<T>& v, std::size_t n) {
  return {v.begin(), v.begin() + static_cast<std::ptrdiff_t>(std::min(n, v.size()))};
}

bool collinear(const Mesh& m, uint32_t a, uint32_t b, uint32_t c) {
  // Exactly collinear in 3D iff every axis-aligned projection is collinear.
  return orient2d(m.x[a], m.y[a], m.x[b], m.y[b], m.x[c], m.y[c]) == 0 &&
         orient2d(m.y[a], m.z[a], m.y[b], m.z[b], m.y[c], m.z[c]) == 0 &&
         orient2d(m.z[a], m.x[a], m.z[b], m.x[b], m.z[c], m.x[c]) == 0;
}

}  // namespace

CheckReport check(const Mesh& mesh, const CheckParams& params) {
  validate_mesh(mesh);
  CheckReport r;
  StageClock clock(r.timings_s, params.control, "check");
  const MeshView mv = view(mesh);
  const std::size_t nv = mesh.num_vertices(), nf = mesh.num_faces();
  r.vertices = nv;
  r.faces = nf;

  // Topology.
  const VertexCorners vc = build_vertex_corners(mesh.tri, nv);
  const CornerTable ct = build_corner_table(mesh.tri, vc);
  clock.within("topology", 0.15);  // each step here is ~0.1 s at 1M faces, 1 s at 10M
  for (std::size_t v = 0; v < nv; ++v) r.unreferenced_vertices += vc.offset[v] == vc.offset[v + 1] ? 1 : 0;
  const auto border = edges_with_status(ct, mesh.tri, EdgeStatus::border);
  const auto nm_edges = edges_with_status(ct, mesh.tri, EdgeStatus::non_manifold);
  const auto flipped = edges_with_status(ct, mesh.tri, EdgeStatus::flipped);
  const auto nm_vertices = non_manifold_vertices(mesh.tri, vc);
  clock.within("topology", 0.2);
  r.border_edges = border.size();
  r.non_manifold_edges = nm_edges.size();
  r.flipped_edges = flipped.size();
  r.non_manifold_vertices = nm_vertices.size();
  r.border_edge_list = first_n(border, params.max_listed);
  r.non_manifold_edge_list = first_n(nm_edges, params.max_listed);
  r.flipped_edge_list = first_n(flipped, params.max_listed);
  r.non_manifold_vertex_list = first_n(nm_vertices, params.max_listed);
  r.components = connected_components(mesh.tri, nv).count;
  clock.within("topology", 0.25);
  r.boundary_loops = boundary_loops(ct, mesh.tri).num_loops();
  clock.stage("topology", 0.3);

  // Degenerate and duplicate faces, duplicate vertices.
  std::vector<uint8_t> degenerate(nf, 0);
  parallel_blocks(nf, 16384, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t f = lo; f < hi; ++f) {
      const uint32_t a = mesh.tri[3 * f], b = mesh.tri[3 * f + 1], c = mesh.tri[3 * f + 2];
      degenerate[f] = (a == b || b == c || a == c || collinear(mesh, a, b, c)) ? 1 : 0;
    }
  });
  std::vector<uint32_t> degenerate_list;
  for (std::size_t f = 0; f < nf; ++f)
    if (degenerate[f]) degenerate_list.push_back(static_cast<uint32_t>(f));
  r.degenerate_faces = degenerate_list.size();
  r.degenerate_face_list = first_n(degenerate_list, params.max_listed);
  clock.within("faces_and_vertices", 0.35);
  std::vector<uint8_t> unpaired(degenerate);  // faces the self-intersection search leaves out
  std::unordered_map<uint32_t, std::vector<uint32_t>> repeats;  // a face's first copy -> its repeats
  {
    std::vector<uint32_t> order;
    order.reserve(nv);
    for (std::size_t v = 0; v < nv; ++v)
      if (vc.offset[v] != vc.offset[v + 1]) order.push_back(static_cast<uint32_t>(v));
    tbb::parallel_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
      if (mesh.x[a] != mesh.x[b]) return mesh.x[a] < mesh.x[b];
      if (mesh.y[a] != mesh.y[b]) return mesh.y[a] < mesh.y[b];
      if (mesh.z[a] != mesh.z[b]) return mesh.z[a] < mesh.z[b];
      return a < b;
    });
    std::vector<uint32_t> dup;
    for (std::size_t i = 1; i < order.size(); ++i) {
      const uint32_t a = order[i - 1], b = order[i];
      if (mesh.x[a] == mesh.x[b] && mesh.y[a] == mesh.y[b] && mesh.z[a] == mesh.z[b]) dup.push_back(b);
    }
    std::sort(dup.begin(), dup.end());
    r.duplicate_vertices = dup.size();
    r.duplicate_vertex_list = first_n(dup, params.max_listed);
  }
  clock.within("faces_and_vertices", 0.4);
  {
    // The repeats of a face (on the same vertex ids) after the first are not paired in the
    // self-intersection search either: one triangle repeated 300,000 times would otherwise
    // enumerate 4.5e10 pairs. (Faces on distinct vertices at the same places are paired: they
    // are the self-intersections of a soup.)
    std::vector<std::array<uint32_t, 4>> keys(nf);
    parallel_blocks(nf, 16384, [&](std::size_t lo, std::size_t hi) {
      for (std::size_t f = lo; f < hi; ++f) {
        std::array<uint32_t, 4> k{mesh.tri[3 * f], mesh.tri[3 * f + 1], mesh.tri[3 * f + 2], static_cast<uint32_t>(f)};
        std::sort(k.begin(), k.begin() + 3);
        keys[f] = k;
      }
    });
    tbb::parallel_sort(keys.begin(), keys.end());
    std::vector<uint32_t> dup;
    for (std::size_t i = 1; i < keys.size(); ++i)
      if (std::equal(keys[i].begin(), keys[i].begin() + 3, keys[i - 1].begin())) dup.push_back(keys[i][3]);
    std::sort(dup.begin(), dup.end());
    r.duplicate_faces = dup.size();
    r.duplicate_face_list = first_n(dup, params.max_listed);
    for (uint32_t f : dup) unpaired[f] = 1;
    for (std::size_t i = 0, j = 0; i < keys.size(); i = j) {
      for (j = i + 1; j < keys.size() && std::equal(keys[j].begin(), keys[j].begin() + 3, keys[i].begin()); ++j) {
      }
      if (j - i > 1 && !degenerate[keys[i][3]]) {
        auto& rep = repeats[keys[i][3]];
        for (std::size_t k = i + 1; k < j; ++k) rep.push_back(keys[k][3]);
      }
    }
  }
  clock.stage("faces_and_vertices", 0.45);

  // Measures.
  const Box3 box = face_bounding_box(mv);
  r.bbox_min = box.lo;
  r.bbox_max = box.hi;
  r.area = surface_area(mv);
  r.signed_volume = signed_volume(mv);
  const Orientation orient = orient_consistently(mv, ct, vc);
  r.volume = orient.volume;
  r.faces_to_flip = orient.flipped_faces;
  r.orientable = orient.conflicts == 0;
  clock.stage("measures", 0.5);

  // Self-intersections (degenerate faces and the repeats of a face are reported as such and
  // not paired).
  if (params.self_intersections) {
    SelfIntersectionOptions so;
    so.skip_face = unpaired;
    so.cancel = params.control.cancel;  // a long search stops when asked, not at its end
    const kernels::Checkpoint searched = clock.checkpoint("self_intersections", 1.0);
    so.checkpoint = &searched;
    const auto pairs = self_intersections(mv, so);
    // The repeats of a face meet what it meets and each other: counted, not enumerated (the
    // list gets a sample of them).
    auto copies = [&](uint32_t f) -> std::span<const uint32_t> {
      const auto it = repeats.find(f);
      return it == repeats.end() ? std::span<const uint32_t>{} : std::span<const uint32_t>(it->second);
    };
    std::size_t count = 0;
    std::vector<std::pair<uint32_t, uint32_t>> listed;
    const std::size_t cap = params.max_listed;
    auto list = [&](uint32_t a, uint32_t b) {
      if (listed.size() < cap) listed.emplace_back(std::min(a, b), std::max(a, b));
    };
    for (const auto& [f, g] : pairs) {
      const std::size_t mf = 1 + copies(f).size(), mg = 1 + copies(g).size();
      count += mf * mg;
      list(f, g);
      for (uint32_t x : copies(f)) list(x, g);
      for (uint32_t y : copies(g)) list(f, y);
    }
    for (const auto& [f, rep] : repeats) {
      const std::size_t m = 1 + rep.size();
      count += m * (m - 1) / 2;
    }
    {
      std::vector<uint32_t> firsts;
      for (const auto& [f, rep] : repeats) firsts.push_back(f);
      std::sort(firsts.begin(), firsts.end());
      for (uint32_t f : firsts)
        for (uint32_t x : repeats.at(f)) list(f, x);
    }
    std::sort(listed.begin(), listed.end());
    r.self_intersecting_pairs = count;
    r.self_intersecting_pair_list = listed;
    r.self_intersections_checked = true;
    clock.stage("self_intersections", 1.0);
  }

  r.closed = r.border_edges == 0 && nf > 0;
  r.manifold = r.non_manifold_edges == 0 && r.non_manifold_vertices == 0;
  r.oriented = r.flipped_edges == 0;
  r.outward = r.closed && r.oriented && r.signed_volume > 0;
  r.valid = r.closed && r.manifold && r.orientable && r.degenerate_faces == 0 && r.duplicate_faces == 0 &&
            r.self_intersecting_pairs == 0;
  clock.finish();
  return r;
}

}  // namespace lode
