// Face and edge splits on the corner table (Rossignac's corner operators), patching opp,
// vcorner and edge_status locally. The corner bookkeeping is derived in comments once, because
// every later edit relies on it being exactly right.
#include <algorithm>
#include <cassert>
#include <unordered_map>

#include "kernels/edit/edit_mesh.hpp"
#include "kernels/edit/journal_writes.hpp"
#include "kernels/topology/neighbourhood.hpp"

namespace lode::kernels {
using namespace journaled;

namespace {

void link(EditMesh& m, uint32_t a, uint32_t b) {
  set_opp(m, a, b);
  set_opp(m, b, a);
  set_status(m, a, EdgeStatus::manifold);
  set_status(m, b, EdgeStatus::manifold);
}

// Corner d takes over the outer edge corner `old` had: the opposite across that edge (if any)
// now points back at d, and d inherits the edge's status.
void inherit(EditMesh& m, uint32_t d, uint32_t old_opp, EdgeStatus old_status) {
  set_opp(m, d, old_opp);
  set_status(m, d, old_status);
  if (old_opp != kNoCorner) set_opp(m, old_opp, d);
}

uint32_t append_face(EditMesh& m, uint32_t a, uint32_t b, uint32_t c) {
  const auto f = static_cast<uint32_t>(m.num_faces());
  m.tri.push_back(a);
  m.tri.push_back(b);
  m.tri.push_back(c);
  m.ct.opp.resize(m.tri.size(), kNoCorner);
  m.ct.edge_status.resize(m.tri.size(), EdgeStatus::border);
  return f;
}

}  // namespace

uint32_t split_face(EditMesh& m, uint32_t f, double px, double py, double pz) {
  // f = (a, b, c) with corners c0, c1, c2 becomes
  //   f  = (a, b, w): c0 a, c1 b, c2 w
  //   f1 = (b, c, w): k0 b, k1 c, k2 w
  //   f2 = (c, a, w): m0 c, m1 a, m2 w
  const uint32_t c0 = 3 * f, c1 = c0 + 1, c2 = c0 + 2;
  const uint32_t a = m.tri[c0], b = m.tri[c1], c = m.tri[c2];
  (void)a;
  const uint32_t opp_bc = m.ct.opp[c0], opp_ca = m.ct.opp[c1];
  const EdgeStatus st_bc = m.ct.edge_status[c0], st_ca = m.ct.edge_status[c1];
  const uint32_t w = m.add_vertex(px, py, pz);
  set_tri(m, c2, w);
  const uint32_t f1 = append_face(m, b, c, w), f2 = append_face(m, c, m.tri[c0], w);
  const uint32_t k0 = 3 * f1, k1 = k0 + 1, k2 = k0 + 2;
  const uint32_t n0 = 3 * f2, n1 = n0 + 1, n2 = n0 + 2;
  link(m, c0, k1);  // edge b-w
  link(m, c1, n0);  // edge w-a
  link(m, k0, n1);  // edge c-w
  inherit(m, k2, opp_bc, st_bc);  // outer edge b-c
  inherit(m, n2, opp_ca, st_ca);  // outer edge c-a
  // c2 keeps its outer edge a-b. Vertex c lost corner c2: its fan start, if that was c2, is
  // now k1 (which sits after the outer edge b-c exactly as c2 did).
  if (m.ct.vcorner[c] == c2) set_vcorner(m, c, k1);
  // a's outer edge c -> a moved to f2: if c0 started a's fan, m1 (after that edge) does now.
  if (m.ct.vcorner[m.tri[c0]] == c0) set_vcorner(m, m.tri[c0], n1);
  set_vcorner(m, w, c2);
  return w;
}

uint32_t split_edge(EditMesh& m, uint32_t c, double px, double py, double pz) {
  // Side A: face of c = (a, b, d), corners c (a), nc (b), pc (d); the edge b -> d is split.
  //   A  = (a, b, w): c a, nc b, pc w
  //   A' = (a, w, d): ra a, rw w, rd d
  // Side B (when the edge is manifold): face of o = opp[c] = (e, d, b), corners o (e), no (d),
  // po (b).
  //   B  = (e, d, w): o e, no d, po w
  //   B' = (e, w, b): se e, sw w, sb b
  assert(m.ct.edge_status[c] == EdgeStatus::manifold || m.ct.edge_status[c] == EdgeStatus::border);
  const uint32_t nc = next_corner(c), pc = prev_corner(c);
  const uint32_t a = m.tri[c], d = m.tri[pc];
  const uint32_t o = m.ct.opp[c];
  const uint32_t opp_da = m.ct.opp[nc];
  const EdgeStatus st_da = m.ct.edge_status[nc];
  const uint32_t w = m.add_vertex(px, py, pz);
  set_tri(m, pc, w);
  const uint32_t fa = append_face(m, a, w, d);
  const uint32_t ra = 3 * fa, rw = ra + 1, rd = ra + 2;
  link(m, nc, rd);                // edge a-w inside side A
  inherit(m, rw, opp_da, st_da);  // outer edge d-a
  if (m.ct.vcorner[d] == pc) set_vcorner(m, d, rd);
  // a's outer edge d -> a moved to A': if c started a's fan, ra does now.
  if (m.ct.vcorner[a] == c) set_vcorner(m, a, ra);
  set_vcorner(m, w, pc);
  if (o == kNoCorner) {
    // Border edge: the two halves b-w and w-d stay border.
    set_opp(m, c, kNoCorner);
    set_status(m, c, EdgeStatus::border);
    set_opp(m, ra, kNoCorner);
    set_status(m, ra, EdgeStatus::border);
    return w;
  }
  const uint32_t no = next_corner(o), po = prev_corner(o);
  const uint32_t e = m.tri[o], b = m.tri[po];
  const uint32_t opp_be = m.ct.opp[no];
  const EdgeStatus st_be = m.ct.edge_status[no];
  set_tri(m, po, w);
  const uint32_t fb = append_face(m, e, w, b);
  const uint32_t se = 3 * fb, sw = se + 1, sb = se + 2;
  link(m, c, se);                 // half b-w: A's corner a against B''s corner e
  link(m, ra, o);                 // half w-d: A''s corner a against B's corner e
  link(m, no, sb);                // edge e-w inside side B
  inherit(m, sw, opp_be, st_be);  // outer edge b-e
  if (m.ct.vcorner[b] == po) set_vcorner(m, b, sb);
  // e's outer edge b -> e moved to B': if o started e's fan, se does now.
  if (m.ct.vcorner[e] == o) set_vcorner(m, e, se);
  return w;
}

bool flip_edge(EditMesh& m, uint32_t c) {
  // A = (c: a, nc: b, pc: d), B = (o: e, no: d, po: b) across b -> d. After:
  //   A = (c: a, nc: b, pc: e), B = (o: e, no: d, po: a); the new edge a-e pairs nc with no.
  if (m.ct.edge_status[c] != EdgeStatus::manifold) return false;
  const uint32_t o = m.ct.opp[c];
  const uint32_t nc = next_corner(c), pc = prev_corner(c), no = next_corner(o), po = prev_corner(o);
  const uint32_t a = m.tri[c], b = m.tri[nc], d = m.tri[pc], e = m.tri[o];
  if (a == e || find_halfedge(m, a, e) != kNoCorner || find_halfedge(m, e, a) != kNoCorner) return false;
  const uint32_t x1 = m.ct.opp[no], x2 = m.ct.opp[nc];  // outer twins of b-e and d-a
  const EdgeStatus s1 = m.ct.edge_status[no], s2 = m.ct.edge_status[nc];
  set_tri(m, pc, e);
  set_tri(m, po, a);
  inherit(m, c, x1, s1);  // A's corner at a now faces b -> e
  inherit(m, o, x2, s2);  // B's corner at e now faces d -> a
  link(m, nc, no);        // the new edge e -> a / a -> e
  if (m.ct.vcorner[b] == po) set_vcorner(m, b, nc);
  if (m.ct.vcorner[d] == pc) set_vcorner(m, d, no);
  // a and e gain a corner after their old fan start: the start moves to it.
  if (m.ct.vcorner[a] == c) set_vcorner(m, a, po);
  if (m.ct.vcorner[e] == o) set_vcorner(m, e, pc);
  return true;
}

void begin_journal(EditMesh& m, EditJournal& j) {
  j = EditJournal{};
  j.vertices = m.x.size();
  j.faces = m.tri.size() / 3;
  m.journal = &j;
}

bool replace_faces(EditMesh& m, std::span<const uint32_t> faces, std::span<const uint32_t> tri) {
  const std::size_t nnew = tri.size() / 3;
  if (nnew < faces.size()) return false;
  auto key = [](uint32_t a, uint32_t b) { return (uint64_t{a} << 32) | b; };
  // The outline: each replaced face's half-edges with what lies across them.
  struct Across {
    uint32_t opp;
    EdgeStatus status;
  };
  std::unordered_map<uint64_t, Across> outline;
  std::unordered_map<uint32_t, uint8_t> replaced;
  for (uint32_t f : faces) replaced.emplace(f, 1);
  std::vector<uint32_t> touched_vertices;
  for (uint32_t f : faces)
    for (uint32_t k = 0; k < 3; ++k) {
      const uint32_t c = 3 * f + k;
      const uint32_t a = m.tri[next_corner(c)], b = m.tri[prev_corner(c)];
      const uint32_t o = m.ct.opp[c];
      // Edges between two replaced faces are inner edges: the new triangles pair them up.
      if (o != kNoCorner && replaced.count(face_of(o))) continue;
      outline.emplace(key(a, b), Across{o, m.ct.edge_status[c]});
      touched_vertices.push_back(m.tri[c]);
    }
  // Half-edges of the new triangles, and the check that each pairs with a twin or the outline.
  std::unordered_map<uint64_t, uint32_t> half;  // (a, b) -> local corner index
  for (std::size_t t = 0; t < nnew; ++t)
    for (uint32_t k = 0; k < 3; ++k) {
      const uint32_t a = tri[3 * t + (k + 1) % 3], b = tri[3 * t + (k + 2) % 3];
      if (!half.emplace(key(a, b), static_cast<uint32_t>(3 * t + k)).second) return false;
    }
  // A border edge of the outline may come back split into pieces (points were put on it):
  // unmatched new half-edges are then border edges. Every other outline edge must come back
  // whole, and every inner edge paired.
  std::size_t unmatched = 0, border_outline_missing = 0;
  for (const auto& [hk, lc] : half) {
    const uint32_t a = static_cast<uint32_t>(hk >> 32), b = static_cast<uint32_t>(hk & 0xffffffffu);
    if (!half.count(key(b, a)) && !outline.count(key(a, b))) ++unmatched;
  }
  for (const auto& [hk, x] : outline)
    if (!half.count(hk)) {
      if (x.opp != kNoCorner || x.status != EdgeStatus::border) return false;  // a gap at the outline
      ++border_outline_missing;
    }
  if (unmatched > 0 && border_outline_missing == 0) return false;
  // Global corner of each local corner.
  std::vector<uint32_t> gcorner(3 * nnew);
  for (std::size_t t = 0; t < nnew; ++t) {
    uint32_t f;
    if (t < faces.size()) {
      f = faces[t];
      for (uint32_t k = 0; k < 3; ++k) set_tri(m, 3 * f + k, tri[3 * t + k]);
    } else {
      f = append_face(m, tri[3 * t], tri[3 * t + 1], tri[3 * t + 2]);
    }
    for (uint32_t k = 0; k < 3; ++k) gcorner[3 * t + k] = 3 * f + k;
  }
  for (const auto& [hk, lc] : half) {
    const uint32_t a = static_cast<uint32_t>(hk >> 32), b = static_cast<uint32_t>(hk & 0xffffffffu);
    const uint32_t c = gcorner[lc];
    auto twin = half.find(key(b, a));
    if (twin != half.end()) {
      set_opp(m, c, gcorner[twin->second]);
      set_status(m, c, EdgeStatus::manifold);
    } else if (auto it = outline.find(key(a, b)); it != outline.end()) {
      const Across& x = it->second;
      set_opp(m, c, x.opp);
      set_status(m, c, x.status);
      if (x.opp != kNoCorner) set_opp(m, x.opp, c);
    } else {
      set_opp(m, c, kNoCorner);  // a piece of a split border edge
      set_status(m, c, EdgeStatus::border);
    }
  }
  // Fan starts: any corner of the vertex among the new triangles, walked back to the border.
  for (std::size_t t = 0; t < nnew; ++t)
    for (uint32_t k = 0; k < 3; ++k) touched_vertices.push_back(tri[3 * t + k]);
  std::sort(touched_vertices.begin(), touched_vertices.end());
  touched_vertices.erase(std::unique(touched_vertices.begin(), touched_vertices.end()), touched_vertices.end());
  std::unordered_map<uint32_t, uint32_t> some_corner;
  for (std::size_t t = 0; t < nnew; ++t)
    for (uint32_t k = 0; k < 3; ++k) some_corner.try_emplace(tri[3 * t + k], gcorner[3 * t + k]);
  for (uint32_t v : touched_vertices) {
    auto it = some_corner.find(v);
    uint32_t c = it != some_corner.end() ? it->second : m.ct.vcorner[v];
    if (c == kNoCorner || m.tri[c] != v) continue;  // an outline vertex whose corners all stay put
    const uint32_t first = c;
    for (uint32_t steps = 0; steps < (1u << 20); ++steps) {
      const uint32_t p = swing_prev(m.ct, c);
      if (p == kNoCorner || p == first) break;
      c = p;
    }
    if (m.ct.vcorner[v] != c) set_vcorner(m, v, c);
  }
  return true;
}

void move_vertex(EditMesh& m, uint32_t v, double px, double py, double pz) {
  if (m.journal && v < m.journal->vertices) m.journal->position.push_back({v, {m.x[v], m.y[v], m.z[v]}});
  m.x[v] = px, m.y[v] = py, m.z[v] = pz;
}

void roll_back(EditMesh& m, EditJournal& j) {
  // A collapse may have removed faces below the journal's starting count (their entries are
  // journaled): the arrays grow back before the entries are restored.
  if (m.tri.size() < 3 * j.faces) {
    m.tri.resize(3 * j.faces);
    m.ct.opp.resize(3 * j.faces);
    m.ct.edge_status.resize(3 * j.faces);
  }
  // A compaction may have popped vertices below the journal's starting count (their entries
  // are journaled): the arrays grow back first. Moves of appended vertices need no undo (they
  // are truncated away), and after a compaction their ids may lie past the end.
  if (m.x.size() < j.vertices) {
    m.x.resize(j.vertices), m.y.resize(j.vertices), m.z.resize(j.vertices);
    m.ct.vcorner.resize(j.vertices, kNoCorner);
  }
  for (auto it = j.position.rbegin(); it != j.position.rend(); ++it)
    if (it->first < j.vertices) m.x[it->first] = it->second[0], m.y[it->first] = it->second[1], m.z[it->first] = it->second[2];
  for (auto it = j.tri.rbegin(); it != j.tri.rend(); ++it) m.tri[it->first] = it->second;
  for (auto it = j.opp.rbegin(); it != j.opp.rend(); ++it) m.ct.opp[it->first] = it->second;
  for (auto it = j.status.rbegin(); it != j.status.rend(); ++it) m.ct.edge_status[it->first] = it->second;
  for (auto it = j.vcorner.rbegin(); it != j.vcorner.rend(); ++it) m.ct.vcorner[it->first] = it->second;
  m.x.resize(j.vertices);
  m.y.resize(j.vertices);
  m.z.resize(j.vertices);
  m.ct.vcorner.resize(j.vertices);
  m.tri.resize(3 * j.faces);
  m.ct.opp.resize(3 * j.faces);
  m.ct.edge_status.resize(3 * j.faces);
  m.journal = nullptr;
  j = EditJournal{};
}

uint32_t find_halfedge(const EditMesh& m, uint32_t a, uint32_t b) {
  uint32_t found = kNoCorner;
  for_each_fan_corner(m.ct, a, [&](uint32_t c) {
    if (found == kNoCorner && m.tri[next_corner(c)] == b) found = c;
  });
  return found;
}

}  // namespace lode::kernels
