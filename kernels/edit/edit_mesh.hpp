// A mesh being edited in place: positions, faces and the corner table kept in step by every
// edit kernel (face split, edge split), so a resident model never rebuilds its connectivity
// after a local change. New vertices and faces are appended: ids of untouched elements stay
// stable, which is what lets an update promise bit-identical vertices outside its region.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "kernels/core/mesh_view.hpp"
#include "kernels/topology/corner_table.hpp"

namespace lode::kernels {

/// Borrows the caller's buffers (a lode::Mesh's vectors and its corner table) for the edit.
/// When `journal` is set, every edit records what it overwrote so the caller can roll the
/// whole edit back (a failed update leaves a resident model untouched).
struct EditJournal {
  std::size_t vertices = 0, faces = 0;  ///< sizes when the journal started
  std::vector<std::pair<uint32_t, uint32_t>> tri, opp, vcorner;
  std::vector<std::pair<uint32_t, EdgeStatus>> status;
  std::vector<std::pair<uint32_t, std::array<double, 3>>> position;  ///< moves made with move_vertex
};

struct EditMesh {
  std::vector<double>& x;
  std::vector<double>& y;
  std::vector<double>& z;
  std::vector<uint32_t>& tri;
  CornerTable& ct;
  EditJournal* journal = nullptr;

  [[nodiscard]] std::size_t num_vertices() const noexcept { return x.size(); }
  [[nodiscard]] std::size_t num_faces() const noexcept { return tri.size() / 3; }
  [[nodiscard]] MeshView view() const noexcept { return {x, y, z, tri}; }
  uint32_t add_vertex(double px, double py, double pz) {
    x.push_back(px);
    y.push_back(py);
    z.push_back(pz);
    ct.vcorner.push_back(kNoCorner);
    return static_cast<uint32_t>(x.size() - 1);
  }
};

/// Starts journaling edits of m into j (replacing what j held).
void begin_journal(EditMesh& m, EditJournal& j);
/// Undoes every edit recorded since begin_journal, restoring m bit for bit.
void roll_back(EditMesh& m, EditJournal& j);

/// Splits face f at a new vertex placed at p (inside the face): f keeps its id as the triangle
/// on its first edge and two faces are appended. Returns the new vertex id. Faces created, in
/// order: f, num_faces-2, num_faces-1 (after the call).
uint32_t split_face(EditMesh& m, uint32_t f, double px, double py, double pz);

/// Splits the edge opposite corner c at a new vertex placed at p (on the edge). Each of the
/// (one or two) faces on the edge keeps its id and one face is appended per side. Only
/// manifold and border edges can be split. Returns the new vertex id.
uint32_t split_edge(EditMesh& m, uint32_t c, double px, double py, double pz);

/// Flips the edge opposite corner c: faces (a, b, d) and (e, d, b) across b-d become (a, b, e)
/// and (e, d, a), keeping their ids and orientation. Refused (false, nothing changed) when the
/// edge is not manifold, a == e, or a-e is already an edge.
bool flip_edge(EditMesh& m, uint32_t c);

/// Replaces the faces `faces` (distinct ids) by the triangles `tri` (3 vertex ids each, at least
/// as many as `faces`, oriented like them): the first ones take the old ids, the rest are
/// appended. The new triangles must tile the same region: every edge of theirs is shared with
/// exactly one other new triangle, or is an edge (unsplit) of a replaced face, which keeps its
/// link across to the face beyond (and its status). opp, edge_status and vcorner are relinked
/// for every corner and vertex involved. Returns false, changing nothing, when that does not
/// hold (an edge of the new triangles matched by neither).
bool replace_faces(EditMesh& m, std::span<const uint32_t> faces, std::span<const uint32_t> tri);

/// Collapses the edge u-w into w: u's faces are given to w, the two faces on the edge are removed
/// (the last faces move into their slots, so face ids change) and u is left without faces (its
/// vcorner kNoCorner) until compact_vertices. w keeps its position (move it first if it should
/// go elsewhere). Refused (false, nothing changed) unless u, w and the two vertices across the
/// edge are interior (every edge around them manifold) and u and w share exactly those two
/// neighbours (the link condition: no duplicate edge or face, the surface stays manifold).
/// Geometry is the caller's: nothing here checks that faces keep their orientation.
bool collapse_edge(EditMesh& m, uint32_t u, uint32_t w);

/// Removes the vertices `dead` (left without faces by collapse_edge; only ids >= `first`, the
/// vertices appended since the edit began, are removed, so the input's ids stay stable) by
/// moving the last vertices into their slots. Returns, per vertex id v >= first before the
/// call, its id after it (remap[v - first]; kNoVertex for a removed one).
std::vector<uint32_t> compact_vertices(EditMesh& m, std::vector<uint32_t> dead, uint32_t first);

/// Moves vertex v to p, recording its old position in the journal (roll_back restores it).
void move_vertex(EditMesh& m, uint32_t v, double px, double py, double pz);

/// The corner c at vertex a whose next vertex is b (the half-edge a -> b is opposite
/// prev(c)), found by walking a's fan; kNoCorner when a and b share no face in that fan.
uint32_t find_halfedge(const EditMesh& m, uint32_t a, uint32_t b);

}  // namespace lode::kernels
