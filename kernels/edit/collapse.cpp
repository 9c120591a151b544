// Half-edge collapse and vertex compaction on the corner table (the collapse operator of Hoppe
// et al. 1993, "Mesh optimization", restricted to interior manifold neighbourhoods), patching
// opp, vcorner and edge_status locally through the journal, so a failed update still rolls back
// bit for bit. The removed faces' slots are filled by the last faces (face ids are not stable
// across an edit). Vertex ids of the input are: the caller chooses which vertices may go (an
// update only those it made, and in a resident model those earlier updates made), and the
// vertices moved into their slots are the last ones.
#include <algorithm>
#include <array>

#include "kernels/edit/edit_mesh.hpp"
#include "kernels/edit/journal_writes.hpp"
#include "kernels/topology/neighbourhood.hpp"

namespace lode::kernels {
using namespace journaled;

namespace {

// Every edge around v is manifold (v is interior and its fan closes).
bool interior(const EditMesh& m, uint32_t v) {
  bool ok = m.ct.vcorner[v] != kNoCorner;
  const uint32_t n = for_each_fan_corner(m.ct, v, [&](uint32_t c) {
    if (m.ct.edge_status[next_corner(c)] != EdgeStatus::manifold || m.ct.edge_status[prev_corner(c)] != EdgeStatus::manifold)
      ok = false;
  });
  return ok && n >= 3;
}

// The corner of face f at vertex v (kNoCorner when v is not on f).
uint32_t corner_at(const EditMesh& m, uint32_t f, uint32_t v) {
  for (uint32_t k = 0; k < 3; ++k)
    if (m.tri[3 * f + k] == v) return 3 * f + k;
  return kNoCorner;
}

void link_across(EditMesh& m, uint32_t a, uint32_t b) {
  set_opp(m, a, b);
  set_opp(m, b, a);
}

// Removes face f (nothing links to it any more): the last face moves into its slot.
void remove_face(EditMesh& m, uint32_t f) {
  const auto last = static_cast<uint32_t>(m.num_faces() - 1);
  if (f != last) {
    for (uint32_t k = 0; k < 3; ++k) {
      const uint32_t c = 3 * f + k, from = 3 * last + k;
      const uint32_t v = m.tri[from], o = m.ct.opp[from];
      set_tri(m, c, v);
      set_opp(m, c, o);
      set_status(m, c, m.ct.edge_status[from]);
      if (o != kNoCorner) set_opp(m, o, c);
      if (m.ct.vcorner[v] == from) set_vcorner(m, v, c);
    }
  }
  // A face of the input popped off the end: its entries are journaled so roll_back can
  // restore it after growing the arrays back.
  for (uint32_t k = 0; k < 3; ++k) {
    const uint32_t c = 3 * last + k;
    if (m.journal && c < 3 * m.journal->faces) {
      m.journal->tri.emplace_back(c, m.tri[c]);
      m.journal->opp.emplace_back(c, m.ct.opp[c]);
      m.journal->status.emplace_back(c, m.ct.edge_status[c]);
    }
  }
  m.tri.resize(3 * static_cast<std::size_t>(last));
  m.ct.opp.resize(m.tri.size());
  m.ct.edge_status.resize(m.tri.size());
}

}  // namespace

bool collapse_edge(EditMesh& m, uint32_t u, uint32_t w) {
  if (u == w) return false;
  const uint32_t h = find_halfedge(m, u, w);  // corner at u in f1 = (u, w, x)
  if (h == kNoCorner) return false;
  const uint32_t hn = next_corner(h), hp = prev_corner(h);
  if (m.ct.edge_status[hp] != EdgeStatus::manifold) return false;
  const uint32_t o = m.ct.opp[hp];  // corner at y in f2 = (y, w, u)
  const uint32_t on = next_corner(o), op = prev_corner(o);
  const uint32_t x = m.tri[hp], y = m.tri[o];
  if (x == y || m.tri[on] != w || m.tri[op] != u) return false;
  if (!interior(m, u) || !interior(m, w) || !interior(m, x) || !interior(m, y)) return false;
  // Link condition: u and w share exactly the neighbours x and y, so the collapse makes no
  // duplicate edge or face and keeps the surface a manifold.
  std::vector<uint32_t> ru, rw;
  one_ring(m.ct, m.tri, u, ru);
  one_ring(m.ct, m.tri, w, rw);
  std::sort(ru.begin(), ru.end());
  std::sort(rw.begin(), rw.end());
  std::vector<uint32_t> common;
  std::set_intersection(ru.begin(), ru.end(), rw.begin(), rw.end(), std::back_inserter(common));
  if (common.size() != 2) return false;
  // x and y each lose an edge: at valence 3 the two faces u-x-y and w-x-y exist and would be
  // folded onto each other (the edge part of the link condition).
  if (for_each_fan_corner(m.ct, x, [](uint32_t) {}) <= 3 || for_each_fan_corner(m.ct, y, [](uint32_t) {}) <= 3) return false;
  const uint32_t f1 = face_of(h), f2 = face_of(o);
  // The outer edges of the two faces meet across them once they are gone.
  const uint32_t a1 = m.ct.opp[h], b1 = m.ct.opp[hn];   // across w-x and x-u
  const uint32_t a2 = m.ct.opp[on], b2 = m.ct.opp[op];  // across u-y and y-w
  if (a1 == kNoCorner || b1 == kNoCorner || a2 == kNoCorner || b2 == kNoCorner) return false;
  // u's other corners go to w.
  std::vector<uint32_t> corners;
  for_each_fan_corner(m.ct, u, [&](uint32_t c) {
    if (face_of(c) != f1 && face_of(c) != f2) corners.push_back(c);
  });
  for (uint32_t c : corners) set_tri(m, c, w);
  link_across(m, a1, b1);
  link_across(m, a2, b2);
  // Fan starts that sat on the removed faces move to a corner that stays.
  auto restart = [&](uint32_t v, uint32_t across) {
    if (face_of(m.ct.vcorner[v]) == f1 || face_of(m.ct.vcorner[v]) == f2) set_vcorner(m, v, corner_at(m, face_of(across), v));
  };
  restart(w, a1);
  restart(x, a1);
  restart(y, a2);
  set_vcorner(m, u, kNoCorner);
  remove_face(m, std::max(f1, f2));
  remove_face(m, std::min(f1, f2));
  return true;
}

std::vector<uint32_t> compact_vertices(EditMesh& m, std::vector<uint32_t> dead, uint32_t first) {
  std::sort(dead.begin(), dead.end());
  dead.erase(std::unique(dead.begin(), dead.end()), dead.end());
  const auto n = static_cast<uint32_t>(m.num_vertices());
  first = std::min(first, n);
  // origin[s - first]: the vertex (by its id before the call) now in slot s.
  std::vector<uint32_t> origin(n - first);
  for (uint32_t s = first; s < n; ++s) origin[s - first] = s;
  // From the highest: the last vertex is then never one still to be removed.
  for (auto it = dead.rbegin(); it != dead.rend(); ++it) {
    const uint32_t d = *it;
    if (d < first || d >= n) continue;
    const auto last = static_cast<uint32_t>(m.num_vertices() - 1);
    if (d != last) {
      for_each_fan_corner(m.ct, last, [&](uint32_t c) { set_tri(m, c, d); });
      // A slot of the input's (a vertex an earlier edit made, removed by this one) takes the
      // last vertex: its old position and corner are journaled so roll_back restores them.
      move_vertex(m, d, m.x[last], m.y[last], m.z[last]);
      set_vcorner(m, d, m.ct.vcorner[last]);
      origin[d - first] = origin[last - first];
    }
    // A vertex of the input popped off the end: journaled like a moved one (roll_back grows
    // the arrays back first).
    if (m.journal && last < m.journal->vertices) {
      m.journal->position.push_back({last, {m.x[last], m.y[last], m.z[last]}});
      m.journal->vcorner.emplace_back(last, m.ct.vcorner[last]);
    }
    m.x.pop_back(), m.y.pop_back(), m.z.pop_back();
    m.ct.vcorner.pop_back();
  }
  std::vector<uint32_t> remap(n - first, kNoVertex);
  for (uint32_t s = first; s < m.num_vertices(); ++s) remap[origin[s - first] - first] = s;
  return remap;
}

}  // namespace lode::kernels
