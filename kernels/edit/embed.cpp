// Projective polylines traced on the input mesh and imprinted by per-face constrained
// triangulation; see embed.hpp.
#include "kernels/edit/embed.hpp"

#include <algorithm>
#include <cstdio>
#include <string>
#include <array>
#include <bit>
#include <cmath>
#include <map>
#include <queue>
#include <set>
#include <unordered_map>
#include <unordered_set>

#include "kernels/geometry/closest_point.hpp"
#include "kernels/geometry/predicates.hpp"
#include "kernels/topology/neighbourhood.hpp"

namespace lode::kernels {
namespace {

using P3 = std::array<double, 3>;

P3 sub(const P3& a, const P3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
P3 add(const P3& a, const P3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
P3 mul(const P3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
P3 lerp(const P3& a, const P3& b, double t) { return {a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2])}; }
double dot(const P3& a, const P3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
P3 cross(const P3& a, const P3& b) { return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; }
double norm(const P3& a) { return std::sqrt(dot(a, a)); }
uint64_t edge_key(uint32_t a, uint32_t b) { return (uint64_t{std::min(a, b)} << 32) | std::max(a, b); }

constexpr uint32_t kNone = 0xFFFFFFFFu;

// Closest points of segments [p0, p1] and [q0, q1] (Ericson 2005, 5.1.9).
void closest_on_segments(const P3& p0, const P3& p1, const P3& q0, const P3& q1, P3& cp, P3& cq) {
  const P3 d1 = sub(p1, p0), d2 = sub(q1, q0), r = sub(p0, q0);
  const double a = dot(d1, d1), e = dot(d2, d2), f = dot(d2, r);
  double s = 0, t = 0;
  if (a <= 0 && e <= 0) {
    cp = p0, cq = q0;
    return;
  }
  if (a <= 0) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = dot(d1, r);
    if (e <= 0) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = dot(d1, d2), den = a * e - b * b;
      s = den > 0 ? std::clamp((b * f - c * e) / den, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) t = 0, s = std::clamp(-c / a, 0.0, 1.0);
      else if (t > 1) t = 1, s = std::clamp((b - c) / a, 0.0, 1.0);
    }
  }
  cp = lerp(p0, p1, s), cq = lerp(q0, q1, t);
}

double min_angle3(const P3& a, const P3& b, const P3& c) {
  auto ang = [](const P3& u, const P3& v) { return std::atan2(norm(cross(u, v)), dot(u, v)); };
  const double A = ang(sub(b, a), sub(c, a)), B = ang(sub(a, b), sub(c, b));
  return std::min({A, B, 3.14159265358979323846 - A - B});
}

// ---- a point of the projective polylines, located on the input mesh ----
enum class Kind : uint8_t { vertex, edge, face };
struct IPoint {
  Kind kind = Kind::face;
  uint32_t a = kNone, b = kNone;  // vertex: a; edge: a < b
  uint32_t face = kNone;          // face points: the input face holding it
  double t = 0;                   // edge points: parameter from a
  P3 p{};
  uint32_t vertex = kNone;        // its mesh vertex once imprinted
  uint32_t node = kNone;          // the control node placed here
};

// A piece of a projective polyline between two consecutive points: through input face `face`,
// or along an input edge (face == kNone).
struct Piece {
  uint32_t from, to, face;
  uint64_t edge = 0;  // along an input edge: its key (found on the input mesh)
};

// ---- constrained triangulation of one input face, in its plane ----
// Small and brute force (a face holds a few points; adjacency is found by scanning), exact in
// its decisions (orient2d on the points' projections onto the face's dominant plane, which
// keeps their orientation).
class FaceCdt {
 public:
  struct Pt {
    double u, v;
    P3 p;
    uint32_t ip;
  };
  std::vector<Pt> pt;
  std::vector<std::array<uint32_t, 3>> tri;
  // Edges that are never flipped: the face's boundary (owner kBoundary) and recovered
  // constraints (owner: the constraint's index).
  std::unordered_map<uint64_t, uint32_t> fixed;
  std::vector<std::vector<uint32_t>> on_constraint;  // per constraint: its local points
  static constexpr uint32_t kBoundary = 0xFFFFFFFEu;
  int axis_u = 0, axis_v = 1;

  uint32_t add_point(const P3& p, uint32_t ip) {
    pt.push_back({p[static_cast<std::size_t>(axis_u)], p[static_cast<std::size_t>(axis_v)], p, ip});
    return static_cast<uint32_t>(pt.size() - 1);
  }
  int orient(uint32_t a, uint32_t b, uint32_t c) const {
    return orient2d(pt[a].u, pt[a].v, pt[b].u, pt[b].v, pt[c].u, pt[c].v);
  }
  static uint64_t key(uint32_t a, uint32_t b) { return (uint64_t{std::min(a, b)} << 32) | std::max(a, b); }
  // The triangle holding half-edge a -> b and the corner of it at a; kNone when none.
  std::pair<uint32_t, int> half(uint32_t a, uint32_t b) const {
    for (uint32_t t = 0; t < tri.size(); ++t)
      for (int k = 0; k < 3; ++k)
        if (tri[t][static_cast<std::size_t>(k)] == a && tri[t][static_cast<std::size_t>((k + 1) % 3)] == b) return {t, k};
    return {kNone, 0};
  }
  uint32_t apex(uint32_t t, int k) const { return tri[t][static_cast<std::size_t>((k + 2) % 3)]; }
  bool has_edge(uint32_t a, uint32_t b) const { return half(a, b).first != kNone || half(b, a).first != kNone; }

  // Splits edge a-b (both triangles on it) at new point x.
  void split_edge(uint32_t a, uint32_t b, uint32_t x) {
    for (auto [s, e] : {std::pair{a, b}, std::pair{b, a}}) {
      const auto [t, k] = half(s, e);
      if (t == kNone) continue;
      const uint32_t o = apex(t, k);
      tri[t] = {s, x, o};
      tri.push_back({x, e, o});
    }
    auto it = fixed.find(key(a, b));
    if (it != fixed.end()) {
      const uint32_t owner = it->second;
      fixed.erase(it);
      fixed[key(a, x)] = owner;
      fixed[key(x, b)] = owner;
      if (owner != kBoundary) on_constraint[owner].push_back(x);
    }
  }
  void split_triangle(uint32_t t, uint32_t x) {
    const auto [a, b, c] = tri[t];
    tri[t] = {a, b, x};
    tri.push_back({b, c, x});
    tri.push_back({c, a, x});
  }
  // Flips a-b when its quad is strictly convex; false otherwise.
  bool flip(uint32_t a, uint32_t b) {
    const auto [t1, k1] = half(a, b);
    const auto [t2, k2] = half(b, a);
    if (t1 == kNone || t2 == kNone) return false;
    const uint32_t x1 = apex(t1, k1), x2 = apex(t2, k2);
    if (orient(x1, x2, a) * orient(x1, x2, b) >= 0 || orient(a, b, x1) * orient(a, b, x2) >= 0) return false;
    tri[t1] = {a, x2, x1};
    tri[t2] = {x2, b, x1};
    return true;
  }
  bool crosses(uint32_t a, uint32_t b, uint32_t r, uint32_t s) const {
    return orient(a, b, r) * orient(a, b, s) < 0 && orient(r, s, a) * orient(r, s, b) < 0;
  }

  // Makes segment a-b (constraint ci) a chain of edges: points exactly on it are taken in,
  // a constraint it crosses is cut at a new shared point, other edges it crosses are flipped
  // away (Sloan 1993), or, should the flips stall, cut at a new point too. Work items are
  // (a, b, constraint): a cut constraint's two halves are laid again the same way.
  template <class NewPoint>
  bool recover(uint32_t a0, uint32_t b0, uint32_t ci0, NewPoint&& new_point, std::size_t& merges) {
    struct Item {
      uint32_t a, b, ci;
    };
    std::vector<Item> todo{{a0, b0, ci0}};
    std::size_t guard = 0;
    while (!todo.empty()) {
      if (++guard > 100000) return false;
      const auto [a, b, ci] = todo.back();
      todo.pop_back();
      if (a == b) continue;
      if (has_edge(a, b)) {
        if (!fixed.count(key(a, b))) fixed[key(a, b)] = ci;
        continue;
      }
      auto split_at = [&](uint32_t x) {
        on_constraint[ci].push_back(x);
        todo.push_back({x, b, ci});
        todo.push_back({a, x, ci});
      };
      // The triangle at a that the segment leaves a through, and the edges it then crosses.
      std::vector<std::pair<uint32_t, uint32_t>> crossed;  // (right of a->b, left of a->b)
      uint32_t on_segment = kNone;
      for (uint32_t t = 0; t < tri.size() && crossed.empty() && on_segment == kNone; ++t)
        for (int k = 0; k < 3; ++k) {
          if (tri[t][static_cast<std::size_t>(k)] != a) continue;
          const uint32_t r = tri[t][static_cast<std::size_t>((k + 1) % 3)], s = tri[t][static_cast<std::size_t>((k + 2) % 3)];
          const int orb = orient(a, r, b), osb = orient(a, s, b);
          if (orb == 0 && between(a, r, b)) on_segment = r;
          else if (osb == 0 && between(a, s, b)) on_segment = s;
          else if (orb > 0 && osb < 0) crossed.push_back({r, s});
          break;
        }
      if (on_segment != kNone) {
        split_at(on_segment);
        continue;
      }
      if (crossed.empty()) return false;
      bool reached = false;
      for (std::size_t steps = 0; steps < 4 * tri.size() + 8; ++steps) {
        const auto [r, s] = crossed.back();
        const auto [t, k] = half(s, r);
        if (t == kNone) return false;
        const uint32_t u = apex(t, k);
        if (u == b) {
          reached = true;
          break;
        }
        const int o = orient(a, b, u);
        if (o == 0) {
          on_segment = u;
          break;
        }
        if (o < 0) crossed.push_back({u, s});
        else crossed.push_back({r, u});
      }
      if (on_segment != kNone) {
        split_at(on_segment);
        continue;
      }
      if (!reached) return false;
      // A constraint in the way: the two meet at a new point on both.
      std::pair<uint32_t, uint32_t> wall{kNone, kNone};
      for (const auto& e : crossed)
        if (fixed.count(key(e.first, e.second))) {
          wall = e;
          break;
        }
      if (wall.first != kNone) {
        const uint32_t owner = fixed.at(key(wall.first, wall.second));
        if (owner == kBoundary) return false;
        const uint32_t x = cut(a, b, wall.first, wall.second, new_point);
        if (x == kNone) return false;
        ++merges;
        if (has_edge(wall.first, wall.second)) {
          // The new point fell just beside the wall (rounding): lay the wall again through it.
          fixed.erase(key(wall.first, wall.second));
          on_constraint[owner].push_back(x);
          todo.push_back({wall.first, x, owner});
          todo.push_back({x, wall.second, owner});
        }
        split_at(x);
        continue;
      }
      // Sloan's flips.
      std::vector<std::pair<uint32_t, uint32_t>> queue(crossed.begin(), crossed.end());
      std::size_t tries = 0;
      const std::size_t limit = 64 + 16 * queue.size() * queue.size();
      while (!queue.empty() && tries < limit) {
        ++tries;
        const auto e = queue.front();
        queue.erase(queue.begin());
        const auto [t1, k1] = half(e.first, e.second);
        const auto [t2, k2] = half(e.second, e.first);
        if (t1 == kNone || t2 == kNone) continue;
        const uint32_t x1 = apex(t1, k1), x2 = apex(t2, k2);
        if (!flip(e.first, e.second)) {
          queue.push_back(e);
          continue;
        }
        if (crosses(a, b, x1, x2)) queue.push_back({x1, x2});
      }
      if (!queue.empty()) {
        // Stalled: a new point where the segment crosses the first edge still in the way.
        const auto e = queue.front();
        const uint32_t x = cut(a, b, e.first, e.second, new_point);
        if (x == kNone) return false;
        split_at(x);
        continue;
      }
      todo.push_back({a, b, ci});
    }
    return true;
  }

  // Inserts point x: splits the triangle holding it, or the edge it lies on exactly. False
  // when it lies on a point, on the face's boundary, or (rounding) outside every triangle.
  bool insert_point(uint32_t x) {
    for (uint32_t t = 0; t < tri.size(); ++t) {
      const auto [a, b, c] = tri[t];
      const int o0 = orient(a, b, x), o1 = orient(b, c, x), o2 = orient(c, a, x);
      if (o0 < 0 || o1 < 0 || o2 < 0) continue;
      const int zeros = (o0 == 0) + (o1 == 0) + (o2 == 0);
      if (zeros >= 2) return false;
      if (zeros == 0) {
        split_triangle(t, x);
        return true;
      }
      const uint32_t e0 = o0 == 0 ? a : o1 == 0 ? b : c, e1 = o0 == 0 ? b : o1 == 0 ? c : a;
      auto it = fixed.find(key(e0, e1));
      if (it != fixed.end() && it->second == kBoundary) return false;
      split_edge(e0, e1, x);
      return true;
    }
    return false;
  }
  bool insert_interior(uint32_t x) { return insert_point(x); }

  // Min-angle improving flips of the free inner edges (a few passes).
  void improve() {
    for (int pass = 0; pass < 8; ++pass) {
      bool any = false;
      for (uint32_t t = 0; t < tri.size(); ++t)
        for (int k = 0; k < 3; ++k) {
          const uint32_t a = tri[t][static_cast<std::size_t>(k)], b = tri[t][static_cast<std::size_t>((k + 1) % 3)];
          if (a > b || fixed.count(key(a, b))) continue;
          const auto [t2, k2] = half(b, a);
          if (t2 == kNone) continue;
          const uint32_t x1 = apex(t, k), x2 = apex(t2, k2);
          const double before = std::min(min_angle3(pt[a].p, pt[b].p, pt[x1].p), min_angle3(pt[b].p, pt[a].p, pt[x2].p));
          const double after = std::min(min_angle3(pt[a].p, pt[x2].p, pt[x1].p), min_angle3(pt[x2].p, pt[b].p, pt[x1].p));
          if (after > before + 1e-12 && flip(a, b)) any = true;
        }
      if (!any) break;
    }
  }

 private:
  // Strictly between a and b on their line (r collinear with them).
  bool between(uint32_t a, uint32_t r, uint32_t b) const {
    const double du = pt[b].u - pt[a].u, dv = pt[b].v - pt[a].v;
    const double s = (pt[r].u - pt[a].u) * du + (pt[r].v - pt[a].v) * dv;
    return s > 0 && s < du * du + dv * dv;
  }
  // The point where a-b crosses edge r-s, made and split into that edge.
  template <class NewPoint>
  uint32_t cut(uint32_t a, uint32_t b, uint32_t r, uint32_t s, NewPoint&& new_point) {
    // Parameter along r-s in the plane of projection, the 3D point on r-s.
    const double dxu = pt[b].u - pt[a].u, dxv = pt[b].v - pt[a].v;
    const double rsu = pt[s].u - pt[r].u, rsv = pt[s].v - pt[r].v;
    const double den = dxu * rsv - dxv * rsu;
    double t = den != 0 ? ((pt[a].u - pt[r].u) * dxv - (pt[a].v - pt[r].v) * dxu) / -den : 0.5;
    t = std::clamp(t, 1e-6, 1 - 1e-6);
    const P3 p = lerp(pt[r].p, pt[s].p, t);
    const uint32_t x = add_point(p, new_point(p));
    if (!insert_point(x)) return kNone;
    return x;
  }
};

class Embedder {
 public:
  Embedder(EditMesh& m, const PolylinesView& lines, std::span<const uint8_t> key, std::span<const SurfacePoint> proj,
           const EmbedParams& p)
      : m_(m), lines_(lines), proj_(proj), p_(p), key_(key) {}

  EmbedResult run() {
    const std::size_t np = lines_.num_points();
    res_.control_vertex.assign(np, kNoVertex);
    number_nodes();
    choose_anchors();
    for (uint32_t n = 0; n < node_point_.size(); ++n)
      if (anchor_[n]) place_node(n);
    for (uint32_t l = 0; l < lines_.num_polylines(); ++l) drop_backward_anchors(l);
    line_pieces_.resize(lines_.num_polylines());
    for (uint32_t l = 0; l < lines_.num_polylines(); ++l) lay_polyline(l);
    if (!res_.conflicts.empty()) return std::move(res_);
    if (!imprint()) return std::move(res_);
    assemble_chains();
    if (!res_.conflicts.empty()) return std::move(res_);
    separate_chain_faces();
    for (std::size_t i = 0; i < np; ++i) res_.control_vertex[i] = pts_[node_ip_[node_of_[i]]].vertex;
    res_.chain_edges.assign(chain_edges_.begin(), chain_edges_.end());
    std::sort(res_.chain_edges.begin(), res_.chain_edges.end());
    return std::move(res_);
  }

 private:
  EditMesh& m_;
  const PolylinesView& lines_;
  std::span<const SurfacePoint> proj_;
  const EmbedParams& p_;
  std::span<const uint8_t> key_;
  EmbedResult res_;

  std::vector<uint32_t> node_of_;     // control point -> node
  std::vector<uint32_t> node_point_;  // node -> its first control point
  std::vector<uint32_t> node_ip_;     // node -> its point (kNone while deferred)
  std::vector<uint8_t> anchor_;       // node -> placed by its own projection
  std::vector<uint8_t> forced_;       // node -> an anchor whatever its projection (end, key, shared)
  std::vector<uint8_t> on_path_;      // node -> placed on the traced path (not by its projection)
  std::vector<uint32_t> uses_;        // node -> how many control points share it
  std::vector<uint32_t> piece_seg_;   // piece -> the control point (within its polyline) its segment starts at

  std::vector<IPoint> pts_;
  std::vector<std::pair<uint32_t, uint32_t>> alias_;  // a point of the polylines -> the one at its place it is
  std::unordered_map<uint32_t, uint32_t> vertex_point_;
  std::map<std::pair<uint64_t, uint64_t>, uint32_t> edge_point_;
  std::map<uint64_t, std::vector<uint32_t>> edge_list_;       // input edge -> points inside it
  std::map<uint32_t, std::vector<uint32_t>> face_list_;       // input face -> points inside it
  std::vector<Piece> pieces_;
  std::map<uint32_t, std::vector<uint32_t>> face_pieces_;     // input face -> pieces through it
  std::vector<std::vector<uint32_t>> line_pieces_;            // polyline -> its pieces in order
  std::vector<std::vector<uint32_t>> piece_points_;           // piece -> its points in order, after imprint

  std::unordered_map<uint32_t, uint32_t> chain_slot_;
  std::unordered_set<uint64_t> chain_edges_;

  P3 control(uint32_t i) const { return {lines_.x[i], lines_.y[i], lines_.z[i]}; }
  P3 vpos(uint32_t v) const { return {m_.x[v], m_.y[v], m_.z[v]}; }

  // ---- points ----
  uint32_t vertex_point(uint32_t v) {
    auto [it, inserted] = vertex_point_.try_emplace(v, static_cast<uint32_t>(pts_.size()));
    if (inserted) {
      IPoint q;
      q.kind = Kind::vertex;
      q.a = v;
      q.vertex = v;  // an input vertex is its own mesh vertex, imprinted or not
      q.p = vpos(v);
      pts_.push_back(q);
    }
    return it->second;
  }
  // A point on edge u-w at parameter t from u; computed from the lower id so both faces of the
  // edge get the same bits; t at or beyond an end is that end's vertex.
  uint32_t edge_point(uint32_t u, uint32_t w, double t_from_u) {
    const uint32_t lo = std::min(u, w), hi = std::max(u, w);
    const double t = u == lo ? t_from_u : 1 - t_from_u;
    return edge_point_lo(lo, hi, t);
  }
  uint32_t edge_point_lo(uint32_t lo, uint32_t hi, double t) {
    // Within 1e-9 of an end it is that end (a point a rounding away from a corner would make a
    // triangle of no area, or turned over, in the face's triangulation).
    if (!(t > 1e-9)) return vertex_point(lo);
    if (!(t < 1 - 1e-9)) return vertex_point(hi);
    const auto k = std::make_pair(edge_key(lo, hi), std::bit_cast<uint64_t>(t));
    auto [it, inserted] = edge_point_.try_emplace(k, static_cast<uint32_t>(pts_.size()));
    if (inserted) {
      IPoint q;
      q.kind = Kind::edge;
      q.a = lo, q.b = hi, q.t = t;
      q.p = lerp(vpos(lo), vpos(hi), t);
      if (q.p == vpos(lo)) {
        edge_point_.erase(it);
        return vertex_point(lo);
      }
      if (q.p == vpos(hi)) {
        edge_point_.erase(it);
        return vertex_point(hi);
      }
      pts_.push_back(q);
      edge_list_[edge_key(lo, hi)].push_back(it->second);
    }
    return it->second;
  }
  uint32_t face_point(uint32_t f, const P3& p) {
    IPoint q;
    q.kind = Kind::face;
    q.face = f;
    q.p = p;
    pts_.push_back(q);
    const auto id = static_cast<uint32_t>(pts_.size() - 1);
    face_list_[f].push_back(id);
    return id;
  }
  uint32_t point_from_surface(const SurfacePoint& s) {
    const uint32_t f = s.face;
    if (s.where == Location::vertex) return vertex_point(m_.tri[3 * f + s.index]);
    if (s.where == Location::edge) {
      const uint32_t k = s.index;
      const uint32_t u = m_.tri[3 * f + k], w = m_.tri[3 * f + (k + 1) % 3];
      return edge_point(u, w, s.bary[(k + 1) % 3]);
    }
    return face_point(f, s.point);
  }

  // Faces of the input mesh holding point q in their closure.
  void closure(uint32_t q, std::vector<uint32_t>& out) const {
    out.clear();
    const IPoint& p = pts_[q];
    if (p.kind == Kind::face) out.push_back(p.face);
    else if (p.kind == Kind::vertex) for_each_fan_corner(m_.ct, p.a, [&](uint32_t c) { out.push_back(face_of(c)); });
    else {
      for (auto [u, w] : {std::pair{p.a, p.b}, std::pair{p.b, p.a}}) {
        const uint32_t c = find_halfedge(m_, u, w);
        if (c != kNoCorner) out.push_back(face_of(c));
      }
    }
  }
  bool face_has(uint32_t f, uint32_t v) const { return m_.tri[3 * f] == v || m_.tri[3 * f + 1] == v || m_.tri[3 * f + 2] == v; }
  bool in_closure(uint32_t q, uint32_t f) const {
    const IPoint& p = pts_[q];
    if (p.kind == Kind::face) return p.face == f;
    if (p.kind == Kind::vertex) return face_has(f, p.a);
    return face_has(f, p.a) && face_has(f, p.b);
  }
  // The input edge both points lie on (as inner points or ends), or 0.
  uint64_t common_edge(uint32_t q, uint32_t r) const {
    auto edges_of = [&](uint32_t id, std::vector<uint64_t>& out) {
      const IPoint& p = pts_[id];
      if (p.kind == Kind::edge) out.push_back(edge_key(p.a, p.b));
      else if (p.kind == Kind::vertex)
        for_each_fan_corner(m_.ct, p.a, [&](uint32_t c) {
          out.push_back(edge_key(p.a, m_.tri[next_corner(c)]));
          out.push_back(edge_key(p.a, m_.tri[prev_corner(c)]));
        });
    };
    std::vector<uint64_t> eq, er;
    edges_of(q, eq);
    edges_of(r, er);
    for (uint64_t e : eq)
      if (std::find(er.begin(), er.end(), e) != er.end()) return e;
    return 0;
  }

  void add_piece(uint32_t from, uint32_t to, uint32_t face, std::vector<uint32_t>& out) {
    if (from == to) return;
    const uint64_t e = common_edge(from, to);
    if (e != 0) face = kNone;
    if (face == kNone && e == 0) {
      res_.conflicts.push_back({0, 0, 0, "internal error: a piece of a projective polyline has no face"});
      return;
    }
    pieces_.push_back({from, to, face, face == kNone ? e : 0});
    out.push_back(static_cast<uint32_t>(pieces_.size() - 1));
  }

  // ---- nodes ----
  void number_nodes() {
    const std::size_t np = lines_.num_points();
    node_of_.resize(np);
    std::map<std::array<uint64_t, 3>, uint32_t> seen;
    for (uint32_t i = 0; i < np; ++i) {
      const std::array<uint64_t, 3> k{std::bit_cast<uint64_t>(lines_.x[i]), std::bit_cast<uint64_t>(lines_.y[i]),
                                      std::bit_cast<uint64_t>(lines_.z[i])};
      auto [it, inserted] = seen.try_emplace(k, static_cast<uint32_t>(node_point_.size()));
      if (inserted) node_point_.push_back(i);
      node_of_[i] = it->second;
    }
    node_ip_.assign(node_point_.size(), kNone);
    on_path_.assign(node_point_.size(), 0);
  }

  // Anchors are placed by their own projection; the other control points on the traced path
  // between the anchors around them, at their share of the control arc. A point is an anchor
  // when it is a key node (end, corner, crossing), is shared by several polylines or places, or
  // lies at least anchor_spacing * (the size of the face it projects to) along its polyline from
  // the previous anchor. Control points sampled finer than the mesh would otherwise be matched
  // each on its own, and where a line runs off the surface (a section pushed within its plane
  // onto a slanted wall) consecutive projections step back and forth: the path would double
  // back on itself and fold when straightened.
  void choose_anchors() {
    const std::size_t nn = node_point_.size();
    anchor_.assign(nn, 0);
    std::vector<uint32_t>& uses = uses_;
    uses.assign(nn, 0);
    for (uint32_t n : node_of_) ++uses[n];
    forced_.assign(nn, 0);
    for (uint32_t n = 0; n < nn; ++n)
      if (uses[n] > 1 || p_.anchor_spacing <= 0) anchor_[n] = 1, forced_[n] = uses[n] > 1;
    for (uint32_t l = 0; l < lines_.num_polylines(); ++l) {
      const uint32_t s = lines_.start[l], e = lines_.start[l + 1];
      if (e <= s) continue;
      anchor_[node_of_[s]] = 1;
      forced_[node_of_[s]] = 1;
      if (!lines_.closed[l]) anchor_[node_of_[e - 1]] = 1, forced_[node_of_[e - 1]] = 1;
      double run = 0;
      for (uint32_t i = s + 1; i < e; ++i) {
        run += norm(sub(control(i), control(i - 1)));
        const uint32_t n = node_of_[i];
        if (!key_.empty() && key_[i]) anchor_[n] = 1, forced_[n] = 1;
        if (!anchor_[n] && run >= p_.anchor_spacing * longest_edge(proj_[node_point_[n]].face)) anchor_[n] = 1;
        if (anchor_[n]) run = 0;
      }
      if (p_.anchor_deviation > 0) refine_anchors(l);
    }
  }

  // Douglas-Peucker between consecutive anchors of polyline l: the point farthest from their
  // chord becomes an anchor while it lies more than anchor_deviation face sizes off it.
  void refine_anchors(uint32_t l) {
    const uint32_t s = lines_.start[l], e = lines_.start[l + 1];
    const bool closed = lines_.closed[l] != 0;
    std::vector<uint32_t> an;
    for (uint32_t i = s; i < e; ++i)
      if (anchor_[node_of_[i]]) an.push_back(i);
    if (an.empty()) return;
    std::vector<std::pair<uint32_t, uint32_t>> todo;  // (from, to) as offsets from s; to may pass e-s (closed)
    const uint32_t np = e - s;
    for (std::size_t k = 0; k + 1 < an.size(); ++k) todo.emplace_back(an[k] - s, an[k + 1] - s);
    if (closed) todo.emplace_back(an.back() - s, an.front() - s + np);
    else if (an.back() != e - 1) todo.emplace_back(an.back() - s, np - 1);
    while (!todo.empty()) {
      const auto [a, b] = todo.back();
      todo.pop_back();
      // (Only where the line is sampled finer than its anchors: a chord over a few points is
      // the line's own shape already, and anchors closer than the mesh cost more than they keep.)
      if (b <= a + 4) continue;
      const P3 ca = control(s + a % np), cb = control(s + b % np), d = sub(cb, ca);
      const double dd = dot(d, d);
      double worst = 0;
      uint32_t at = 0;
      for (uint32_t k = a + 1; k < b; ++k) {
        const P3 c = control(s + k % np);
        const double t = dd > 0 ? std::clamp(dot(sub(c, ca), d) / dd, 0.0, 1.0) : 0.0;
        const double off = norm(sub(c, add(ca, mul(d, t))));
        if (off > worst) worst = off, at = k;
      }
      if (worst == 0) continue;
      const uint32_t n = node_of_[s + at % np];
      if (worst <= p_.anchor_deviation * longest_edge(proj_[node_point_[n]].face)) continue;
      anchor_[n] = 1;
      todo.emplace_back(a, at);
      todo.emplace_back(at, b);
    }
  }

  // An anchor whose projection lies back from the way its neighbours' projections go, where the
  // control line itself runs on (a line off the surface whose closest points step back), is
  // placed on the path between them instead: the path would double back on itself there.
  void drop_backward_anchors(uint32_t l) {
    const uint32_t s = lines_.start[l], e = lines_.start[l + 1];
    if (e - s < 3) return;
    const bool closed = lines_.closed[l] != 0;
    for (int pass = 0; pass < 8; ++pass) {
      std::vector<uint32_t> an;  // control points whose node is placed, in order
      for (uint32_t i = s; i < e; ++i)
        if (node_ip_[node_of_[i]] != kNone) an.push_back(i);
      if (an.size() < 3) return;
      bool any = false;
      const std::size_t na = an.size();
      for (std::size_t k = 0; k < na; ++k) {
        if (!closed && (k == 0 || k + 1 == na)) continue;
        const uint32_t ia = an[(k + na - 1) % na], ib = an[k], ic = an[(k + 1) % na];
        const uint32_t nb = node_of_[ib];
        if (forced_[nb] || node_ip_[node_of_[ia]] == kNone || node_ip_[node_of_[ic]] == kNone) continue;
        const P3 pa = pts_[node_ip_[node_of_[ia]]].p, pb = pts_[node_ip_[nb]].p, pc = pts_[node_ip_[node_of_[ic]]].p;
        const P3 ca = control(ia), cb = control(ib), cc = control(ic);
        const double along = dot(sub(cb, ca), sub(cc, cb));
        const P3 u = sub(pb, pa), w = sub(pc, pb);
        if (along > 0 && dot(u, w) < 0 && na > 3) {
          pts_[node_ip_[nb]].node = kNone;
          node_ip_[nb] = kNone;
          ++res_.deferred_points;
          any = true;
          ++k;  // its neighbour keeps its place this pass
        }
      }
      if (!any) return;
    }
  }

  // The distance from control point i to the nearest of its neighbours along its polyline.
  double nearest_neighbour_spacing(uint32_t i) const {
    const uint32_t l = static_cast<uint32_t>(std::upper_bound(lines_.start.begin(), lines_.start.end(), i) - lines_.start.begin() - 1);
    const uint32_t s = lines_.start[l], e = lines_.start[l + 1];
    const bool closed = lines_.closed[l] != 0;
    double best = std::numeric_limits<double>::infinity();
    if (i > s || closed) best = std::min(best, norm(sub(control(i), control(i > s ? i - 1 : e - 1))));
    if (i + 1 < e || closed) best = std::min(best, norm(sub(control(i), control(i + 1 < e ? i + 1 : s))));
    return best;
  }

  // Places node n at its projection: snapped within snap_fraction, else exact; deferred (kNone)
  // when even its exact place is another node's.
  void place_node(uint32_t n) {
    const SurfacePoint& sp = proj_[node_point_[n]];
    const uint32_t f = sp.face;
    const P3 A = vpos(m_.tri[3 * f]), B = vpos(m_.tri[3 * f + 1]), C = vpos(m_.tri[3 * f + 2]);
    const TrianglePoint tp = closest_point_on_triangle(sp.point, A, B, C);
    const MeshView mv = m_.view();
    // The snap reach is a fraction of the face, but never more than a third of the way to the
    // neighbouring control points: on a sliver face far longer than the control spacing, a
    // snap would jump ahead of the next control point and the path would come back.
    double snap = p_.snap_fraction;
    {
      const double longest = std::max({norm(sub(A, B)), norm(sub(B, C)), norm(sub(C, A))});
      const double near = nearest_neighbour_spacing(node_point_[n]);
      if (longest > 0 && near < std::numeric_limits<double>::infinity()) snap = std::min(snap, near / (3 * longest));
    }
    for (double tol : {snap, 1e-12}) {
      SurfacePoint s;
      s.face = f;
      s.bary = {tp.b0, tp.b1, tp.b2};
      s.point = {tp.px, tp.py, tp.pz};
      classify_surface_point(mv, f, tol, s);
      const uint32_t q = point_from_surface(s);
      if (pts_[q].node == kNone) {
        pts_[q].node = n;
        node_ip_[n] = q;
        if (s.where == Location::vertex) ++res_.snapped_to_vertex;
        return;
      }
    }
    ++res_.deferred_points;
  }

  // ---- tracing ----
  P3 closure_normal(uint32_t q) const {
    std::vector<uint32_t> fs;
    closure(q, fs);
    P3 n{0, 0, 0};
    for (uint32_t f : fs) {
      const P3 A = vpos(m_.tri[3 * f]), B = vpos(m_.tri[3 * f + 1]), C = vpos(m_.tri[3 * f + 2]);
      const P3 fn = cross(sub(B, A), sub(C, A));
      const double l = norm(fn);
      if (l > 0) n = add(n, mul(fn, 1 / l));
    }
    return n;
  }

  double longest_edge(uint32_t f) const {
    const P3 A = vpos(m_.tri[3 * f]), B = vpos(m_.tri[3 * f + 1]), C = vpos(m_.tri[3 * f + 2]);
    return std::max({norm(sub(A, B)), norm(sub(B, C)), norm(sub(C, A))});
  }

  // The surface from point A to point B along its normal section, as pieces appended to out.
  // Nothing is created unless the trace arrives.
  bool trace(uint32_t A, uint32_t B, const P3& mid_control, std::vector<uint32_t>& out) {
    const P3 PA = pts_[A].p, PB = pts_[B].p;
    const P3 d = sub(PB, PA);
    const double L = norm(d);
    std::vector<uint32_t> fa;
    closure(A, fa);
    for (uint32_t f : fa)
      if (in_closure(B, f)) {
        add_piece(A, B, f, out);
        return true;
      }
    if (!(L > 0) || fa.empty()) return false;
    const P3 nsum = add(closure_normal(A), closure_normal(B));
    P3 n = cross(d, nsum);
    if (!(norm(n) > 1e-9 * L * norm(nsum))) n = cross(d, sub(mid_control, PA));
    if (!(norm(n) > 0)) return false;
    std::unordered_map<uint32_t, double> side_cache;
    auto side = [&](uint32_t v) {
      auto [it, inserted] = side_cache.try_emplace(v, 0.0);
      if (inserted) it->second = dot(n, sub(vpos(v), PA));
      return it->second;
    };
    auto above = [&](uint32_t v) { return !(side(v) < 0); };
    struct Cross {
      uint32_t lo = kNone, hi = kNone;
      double t = 0;
      P3 p{};
      uint32_t face = kNone;  // the face the piece ending here runs through
    };
    // Where the plane cuts edge x-y (from the lower id, as edge_point_lo makes it), if it does.
    // A crossing this close to an end of its edge is taken at the end: the path goes through
    // the vertex instead of leaving a needle beside it (a twentieth of the edge, at most a fifth
    // of the distance traced).
    auto crossing = [&](uint32_t x, uint32_t y, Cross& c) {
      if (above(x) == above(y)) return false;
      c.lo = std::min(x, y), c.hi = std::max(x, y);
      const double slo = side(c.lo), shi = side(c.hi);
      c.t = slo / (slo - shi);
      const double elen = norm(sub(vpos(c.hi), vpos(c.lo)));
      const double snap_t = elen > 0 ? std::min(p_.cut_snap_fraction, 0.2 * L / elen) : 0.0;
      if (c.t < snap_t) c.t = 0;
      else if (c.t > 1 - snap_t) c.t = 1;
      c.p = !(c.t > 0) ? vpos(c.lo) : !(c.t < 1) ? vpos(c.hi) : lerp(vpos(c.lo), vpos(c.hi), c.t);
      return true;
    };
    double reach = 4 * L;
    for (uint32_t f : fa) reach = std::max(reach, 4 * L + 4 * longest_edge(f));
    // Start: the crossing on the boundary of A's faces with the most progress toward B.
    const P3 dh = mul(d, 1 / L);
    double best = 0;
    Cross first;
    const IPoint pa = pts_[A];
    for (uint32_t f : fa)
      for (uint32_t k = 0; k < 3; ++k) {
        const uint32_t x = m_.tri[3 * f + k], y = m_.tri[3 * f + (k + 1) % 3];
        if (pa.kind == Kind::edge && edge_key(x, y) == edge_key(pa.a, pa.b)) continue;
        Cross c;
        if (!crossing(x, y, c) || c.p == PA) continue;
        const double pr = dot(sub(c.p, PA), dh);
        if (pr > best) best = pr, first = c, first.face = f;
      }
    if (first.lo == kNone) return false;
    std::vector<Cross> path{first};
    double walked = norm(sub(first.p, PA));
    uint32_t last_face = kNone;
    for (std::size_t step = 0;; ++step) {
      if (step >= p_.max_trace_steps || walked > reach) return false;
      const Cross& x = path.back();
      if (!(x.t > 1e-9) || !(x.t < 1 - 1e-9)) {
        // Through a vertex (a crossing at, or snapped to, an end of its edge): on from there
        // into whichever face of its fan the plane leaves forward, across the edge opposite
        // the vertex; arrived when B lies in a face of the fan.
        const uint32_t v = !(x.t > 1e-9) ? x.lo : x.hi;
        const P3 pv = vpos(v);
        bool arrived = false;
        for_each_fan_corner(m_.ct, v, [&](uint32_t c) {
          if (!arrived && in_closure(B, face_of(c))) arrived = true, last_face = face_of(c);
        });
        if (arrived) break;
        const double from = dot(sub(pv, PA), dh);
        double most = from;
        Cross nx;
        for_each_fan_corner(m_.ct, v, [&](uint32_t c) {
          const uint32_t a = m_.tri[next_corner(c)], b = m_.tri[prev_corner(c)];
          // Not onto the far side of a thin plate or a sharp ridge through v.
          if (!(dot(cross(sub(vpos(a), pv), sub(vpos(b), pv)), nsum) > 0)) return;
          Cross q;
          if (!crossing(a, b, q) || q.p == pv) return;
          const double pr = dot(sub(q.p, PA), dh);
          if (pr > most) most = pr, nx = q, nx.face = face_of(c);
        });
        if (nx.lo == kNone) return false;
        walked += norm(sub(nx.p, x.p));
        path.push_back(nx);
        continue;
      }
      const uint32_t cur = x.face;
      // Across edge lo-hi from face cur.
      uint32_t c = find_halfedge(m_, x.lo, x.hi);
      if (c == kNoCorner || face_of(c) != cur) c = find_halfedge(m_, x.hi, x.lo);
      if (c == kNoCorner || face_of(c) != cur) return false;
      const uint32_t edge_corner = prev_corner(c);
      if (m_.ct.edge_status[edge_corner] != EdgeStatus::manifold) return false;
      const uint32_t g = face_of(m_.ct.opp[edge_corner]);
      if (in_closure(B, g)) {
        last_face = g;
        break;
      }
      Cross nx;
      for (uint32_t k = 0; k < 3 && nx.lo == kNone; ++k) {
        const uint32_t u = m_.tri[3 * g + k], w = m_.tri[3 * g + (k + 1) % 3];
        if (edge_key(u, w) == edge_key(x.lo, x.hi)) continue;
        Cross q;
        if (crossing(u, w, q)) nx = q;
      }
      if (nx.lo == kNone) return false;
      nx.face = g;
      walked += norm(sub(nx.p, x.p));
      path.push_back(nx);
    }
    // Arrived: make the points and pieces.
    std::vector<uint32_t> local;
    uint32_t prev = A;
    for (const Cross& x : path) {
      const uint32_t q = edge_point_lo(x.lo, x.hi, x.t);
      add_piece(prev, q, x.face, local);
      prev = q;
    }
    add_piece(prev, B, last_face, local);
    out.insert(out.end(), local.begin(), local.end());
    return true;
  }

  // Shortest path along input edges from A to B, near the segment (the fallback of trace).
  bool shortest_path(uint32_t A, uint32_t B, std::vector<uint32_t>& out) {
    const P3 PA = pts_[A].p, PB = pts_[B].p;
    auto ends = [&](uint32_t q, std::vector<uint32_t>& vs) {
      const IPoint& p = pts_[q];
      vs.clear();
      if (p.kind == Kind::vertex) vs.push_back(p.a);
      else if (p.kind == Kind::edge) vs = {p.a, p.b};
      else vs = {m_.tri[3 * p.face], m_.tri[3 * p.face + 1], m_.tri[3 * p.face + 2]};
    };
    std::vector<uint32_t> src, dst;
    ends(A, src);
    ends(B, dst);
    double local = 0;
    std::vector<uint32_t> fa;
    closure(A, fa);
    for (uint32_t f : fa) local = std::max(local, longest_edge(f));
    const double reach = 3 * norm(sub(PB, PA)) + 3 * local + 1e-9;
    std::unordered_map<uint32_t, std::pair<double, uint32_t>> dist;
    using Item = std::pair<double, uint32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
    for (uint32_t s : src) {
      const double d0 = norm(sub(vpos(s), PA));
      if (!dist.count(s) || d0 < dist[s].first) dist[s] = {d0, kNone}, q.push({d0, s});
    }
    std::unordered_set<uint32_t> goal(dst.begin(), dst.end());
    uint32_t reached = kNone;
    double best = std::numeric_limits<double>::infinity();
    std::vector<uint32_t> ring;
    while (!q.empty()) {
      const auto [d, v] = q.top();
      q.pop();
      if (d > dist[v].first || d >= best) continue;
      if (goal.count(v)) {
        const double total = d + norm(sub(PB, vpos(v)));
        if (total < best) best = total, reached = v;
      }
      ring.clear();
      one_ring(m_.ct, m_.tri, v, ring);
      for (uint32_t u : ring) {
        const P3 U = vpos(u);
        if (norm(sub(U, PA)) > reach && norm(sub(U, PB)) > reach) continue;
        const double nd = d + norm(sub(U, vpos(v)));
        auto it = dist.find(u);
        if (it == dist.end() || nd < it->second.first) {
          dist[u] = {nd, v};
          q.push({nd, u});
        }
      }
    }
    if (reached == kNone) return false;
    std::vector<uint32_t> verts;
    for (uint32_t v = reached; v != kNone; v = dist[v].second) verts.push_back(v);
    std::reverse(verts.begin(), verts.end());
    std::vector<uint32_t> local_pieces;
    uint32_t prev = A;
    for (uint32_t v : verts) {
      const uint32_t q2 = vertex_point(v);
      uint32_t face = kNone;
      if (prev != q2 && pts_[prev].kind == Kind::face) face = pts_[prev].face;
      add_piece(prev, q2, face, local_pieces);
      prev = q2;
    }
    add_piece(prev, B, pts_[B].kind == Kind::face ? pts_[B].face : kNone, local_pieces);
    out.insert(out.end(), local_pieces.begin(), local_pieces.end());
    return true;
  }

  double path_length(const std::vector<uint32_t>& out, std::size_t from) const {
    double len = 0;
    for (std::size_t k = from; k < out.size(); ++k) len += norm(sub(pts_[pieces_[out[k]].to].p, pts_[pieces_[out[k]].from].p));
    return len;
  }

  // A to B: the normal-section trace, or the shortest edge path where the trace does not arrive
  // or wanders (longer than 1.5 times the straight distance): whichever is shorter then.
  bool join(uint32_t A, uint32_t B, const P3& mid, std::vector<uint32_t>& out) {
    const std::size_t mark = out.size();
    const double straight = norm(sub(pts_[B].p, pts_[A].p));
    const bool traced = trace(A, B, mid, out);
    const double traced_len = traced ? path_length(out, mark) : std::numeric_limits<double>::infinity();
    if (traced && traced_len <= 1.5 * straight) return true;
    std::vector<uint32_t> alt;
    if (shortest_path(A, B, alt) && path_length(alt, 0) < traced_len) {
      out.resize(mark);
      out.insert(out.end(), alt.begin(), alt.end());
      ++res_.walk_fallbacks;
      return true;
    }
    if (traced) return true;
    out.resize(mark);
    return false;
  }

  // The point at arc fraction phi along pieces [first, out.size()), made and split in.
  void place_on_pieces(std::vector<uint32_t>& out, std::size_t first, const std::vector<double>& phis,
                       const std::vector<uint32_t>& nodes) {
    std::vector<double> cum{0};
    for (std::size_t k = first; k < out.size(); ++k) {
      const Piece& pc = pieces_[out[k]];
      cum.push_back(cum.back() + norm(sub(pts_[pc.to].p, pts_[pc.from].p)));
    }
    const double total = cum.back();
    std::vector<uint32_t> result(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(first));
    std::size_t next = 0;
    for (std::size_t k = first; k < out.size(); ++k) {
      Piece pc = pieces_[out[k]];
      const P3 from0 = pts_[pc.from].p, to0 = pts_[pc.to].p;
      const double c0 = cum[k - first], c1 = cum[k - first + 1];
      // The places along this piece of the points whose arc-length fractions fall in it:
      // strictly increasing and apart (a dense line may put hundreds in one piece; clamping
      // each to the piece's end would stack them on one spot).
      std::size_t m = 0;
      while (next + m < phis.size() && (phis[next + m] * total <= c1 || k + 1 == out.size())) ++m;
      std::vector<double> taus(m);
      const double len = c1 - c0, gap = std::min(0.02, 0.96 / static_cast<double>(m + 1));
      for (std::size_t j = 0; j < m; ++j) {
        const double want = len > 0 ? (phis[next + j] * total - c0) / len : 0.5;
        taus[j] = std::max(std::clamp(want, 0.02, 0.98), j > 0 ? taus[j - 1] + gap : 0.0);
      }
      if (m > 0 && taus[m - 1] > 0.98)
        for (std::size_t j = 0; j < m; ++j) taus[j] = static_cast<double>(j + 1) / static_cast<double>(m + 1);
      // A point that would land a hair from an end of its piece (a crossing of a mesh edge, not
      // yet a node) goes onto that end instead: a vertex there and another a hair away would
      // make needles no flip or relaxation can remove. Within snap_fraction of the face and a
      // third of the way to the neighbouring control points, as for anchors.
      const double size = pc.face != kNone ? longest_edge(pc.face) : len;
      for (std::size_t j = 0; j < m; ++j) {
        const double tau = taus[j];
        const double reach = std::min(p_.snap_fraction * size, nearest_neighbour_spacing(node_point_[nodes[next]]) / 3);
        uint32_t snap_to = kNone;
        if (j == 0 && tau * len <= reach && pts_[pc.from].node == kNone) snap_to = pc.from;
        else if (j + 1 == m && (1 - tau) * len <= reach && pts_[pc.to].node == kNone && k + 1 < out.size()) snap_to = pc.to;
        if (snap_to != kNone) {
          pts_[snap_to].node = nodes[next];
          node_ip_[nodes[next]] = snap_to;
          on_path_[nodes[next]] = 1;
          ++next;
          continue;
        }
        const P3 P = lerp(from0, to0, tau);
        uint32_t q;
        if (pc.face != kNone) {
          q = face_point(pc.face, P);
        } else {
          const uint32_t elo = static_cast<uint32_t>(pc.edge >> 32), ehi = static_cast<uint32_t>(pc.edge & 0xffffffffu);
          const P3 L = vpos(elo), H = vpos(ehi);
          const double t = dot(sub(P, L), sub(H, L)) / dot(sub(H, L), sub(H, L));
          q = edge_point_lo(elo, ehi, std::clamp(t, 1e-9, 1 - 1e-9));
        }
        if (pts_[q].node != kNone) {
          res_.conflicts.push_back({0, 0, 0, "a control point cannot be given a place of its own"});
          return;
        }
        pts_[q].node = nodes[next];
        node_ip_[nodes[next]] = q;
        on_path_[nodes[next]] = 1;
        pieces_.push_back({pc.from, q, pc.face, pc.edge});
        result.push_back(static_cast<uint32_t>(pieces_.size() - 1));
        pc.from = q;
        ++next;
      }
      pieces_.push_back(pc);
      result.push_back(static_cast<uint32_t>(pieces_.size() - 1));
    }
    out = std::move(result);
  }

  // Traces polyline l; where its path comes back onto itself (a point used twice, or two of
  // its pieces crossing in a face) although the line does not, an anchor between the two is
  // placed on the path instead and the polyline traced again.
  void lay_polyline(uint32_t l) {
    const uint32_t s = lines_.start[l], e = lines_.start[l + 1];
    for (int attempt = 0; attempt < 16; ++attempt) {
      for (uint32_t i = s; i < e; ++i) {
        const uint32_t n = node_of_[i];
        if (on_path_[n] && node_ip_[n] != kNone) pts_[node_ip_[n]].node = kNone, node_ip_[n] = kNone, on_path_[n] = 0;
      }
      line_pieces_[l].clear();
      trace_polyline(l);
      if (!res_.conflicts.empty()) return;
      const auto [c1, c2] = self_overlap(l);
      if (c1 == kNone || attempt == 15) return;  // (the last attempt's path stays, met or not)
      // The placed, unforced anchors strictly after c1 up to c2: demote the middle one.
      // (Key nodes too when there is no other: they stay vertices wherever they are placed.)
      std::vector<uint32_t> cand, keyed;
      const uint32_t n_pts = e - s;
      const bool closed = lines_.closed[l] != 0;
      for (uint32_t k = 1; k <= (c2 + n_pts - c1) % n_pts; ++k) {
        const uint32_t i = s + (c1 + k) % n_pts;
        const uint32_t n = node_of_[i];
        if (node_ip_[n] == kNone || on_path_[n] || uses_[n] > 1) continue;
        if (!closed && (i == s || i + 1 == e)) continue;
        (forced_[n] ? keyed : cand).push_back(n);
      }
      if (cand.empty()) cand = keyed;
      // A closed line keeps at least three anchors, an open one its two ends.
      std::size_t placed = 0;
      for (uint32_t i = s; i < e; ++i) placed += node_ip_[node_of_[i]] != kNone && !on_path_[node_of_[i]] ? 1 : 0;
      if (cand.empty() || (closed && placed <= 3)) return;
      const uint32_t n = cand[cand.size() / 2];
      pts_[node_ip_[n]].node = kNone;
      node_ip_[n] = kNone;
      ++res_.deferred_points;
    }
  }

  // The first place where polyline l's path meets itself: the control point indices (within
  // the polyline) of the two pieces; kNone when it does not.
  std::pair<uint32_t, uint32_t> self_overlap(uint32_t l) {
    const std::vector<uint32_t>& lp = line_pieces_[l];
    const bool closed = lines_.closed[l] != 0;
    std::unordered_map<uint32_t, std::size_t> seen;  // point -> first piece position
    for (std::size_t k = 0; k < lp.size(); ++k) {
      const uint32_t q = pieces_[lp[k]].from;
      if (pts_[q].node != kNone && uses_[pts_[q].node] > 1) continue;  // a crossing node: met twice by design
      auto [it, inserted] = seen.try_emplace(q, k);
      if (!inserted && !(closed && it->second == 0 && k + 1 == lp.size())) return {piece_seg_[lp[it->second]], piece_seg_[lp[k]]};
    }
    std::map<uint32_t, std::vector<std::size_t>> by_face;
    for (std::size_t k = 0; k < lp.size(); ++k)
      if (pieces_[lp[k]].face != kNone) by_face[pieces_[lp[k]].face].push_back(k);
    for (const auto& [f, ks] : by_face) {
      if (ks.size() < 2) continue;
      const P3 P0 = vpos(m_.tri[3 * f]), P1 = vpos(m_.tri[3 * f + 1]), P2 = vpos(m_.tri[3 * f + 2]);
      const P3 N = cross(sub(P1, P0), sub(P2, P0));
      int ax = 0;
      for (int i = 1; i < 3; ++i)
        if (std::fabs(N[static_cast<std::size_t>(i)]) > std::fabs(N[static_cast<std::size_t>(ax)])) ax = i;
      const auto iu = static_cast<std::size_t>((ax + 1) % 3), iv = static_cast<std::size_t>((ax + 2) % 3);
      auto o2 = [&](const P3& a, const P3& b, const P3& c) { return orient2d(a[iu], a[iv], b[iu], b[iv], c[iu], c[iv]); };
      for (std::size_t x = 0; x < ks.size(); ++x)
        for (std::size_t y = x + 1; y < ks.size(); ++y) {
          const Piece& A = pieces_[lp[ks[x]]];
          const Piece& B = pieces_[lp[ks[y]]];
          if (A.to == B.from || B.to == A.from || A.from == B.from || A.to == B.to) continue;
          const P3 a0 = pts_[A.from].p, a1 = pts_[A.to].p, b0 = pts_[B.from].p, b1 = pts_[B.to].p;
          if (o2(a0, a1, b0) * o2(a0, a1, b1) < 0 && o2(b0, b1, a0) * o2(b0, b1, a1) < 0)
            return {piece_seg_[lp[ks[x]]], piece_seg_[lp[ks[y]]]};
        }
    }
    return {kNone, kNone};
  }

  void trace_polyline(uint32_t l) {
    const uint32_t s = lines_.start[l], e = lines_.start[l + 1];
    if (e <= s) return;
    const bool closed = lines_.closed[l] != 0;
    std::vector<uint32_t> seq;  // control points in order, the first again when closed
    if (e - s == 1) return;     // a lone point: its node is its vertex
    // Closed: start at a placed node.
    uint32_t first = s;
    if (closed) {
      while (first < e && node_ip_[node_of_[first]] == kNone) ++first;
      if (first == e) {
        res_.conflicts.push_back({l, 0, l, "every control point of it projects onto places other control points have"});
        return;
      }
      for (uint32_t k = 0; k < e - s; ++k) seq.push_back(s + (first - s + k) % (e - s));
      seq.push_back(first);
    } else {
      for (uint32_t i = s; i < e; ++i) seq.push_back(i);
      for (uint32_t end : {seq.front(), seq.back()})
        if (node_ip_[node_of_[end]] == kNone) {
          res_.conflicts.push_back({l, end == seq.front() ? 0u : e - s - 2, l,
                                    "its end point projects exactly onto another control point's place"});
          return;
        }
    }
    std::vector<uint32_t>& out = line_pieces_[l];
    for (std::size_t i = 0; i + 1 < seq.size();) {
      std::size_t j = i + 1;
      while (node_ip_[node_of_[seq[j]]] == kNone) ++j;
      if (node_of_[seq[i]] == node_of_[seq[j]] && j > i + 1) {
        // Round a closed line back to its only anchor: the middle point between is placed by
        // its projection too.
        const uint32_t mid_node = node_of_[seq[(i + j) / 2]];
        on_path_[mid_node] = 0;
        place_node(mid_node);
        if (node_ip_[mid_node] == kNone) {
          res_.conflicts.push_back({l, seq[i] - s, l, "its control points all project onto places other control points have"});
          return;
        }
        continue;
      }
      const uint32_t A = node_ip_[node_of_[seq[i]]], B = node_ip_[node_of_[seq[j]]];
      const uint32_t seg = (seq[i] - s);
      const P3 mid = mul(add(control(seq[i]), control(seq[j])), 0.5);
      const std::size_t mark = out.size();
      if (A != B && !join(A, B, mid, out)) {
        res_.conflicts.push_back({l, seg, l, "no path on the mesh joins its control points (another component?)"});
        return;
      }
      if (j > i + 1) {
        if (A == B) {
          res_.conflicts.push_back({l, seg, l, "consecutive control points project onto one place"});
          return;
        }
        // Deferred control points: at their share of the control arc along the traced path.
        std::vector<double> cum{0};
        for (std::size_t k = i + 1; k <= j; ++k) cum.push_back(cum.back() + norm(sub(control(seq[k]), control(seq[k - 1]))));
        std::vector<double> phis;
        std::vector<uint32_t> nodes;
        for (std::size_t k = i + 1; k < j; ++k) {
          phis.push_back(cum.back() > 0 ? cum[k - i] / cum.back() : static_cast<double>(k - i) / static_cast<double>(j - i));
          nodes.push_back(node_of_[seq[k]]);
        }
        place_on_pieces(out, mark, phis, nodes);
        if (!res_.conflicts.empty()) return;
      }
      piece_seg_.resize(pieces_.size(), 0);
      for (std::size_t k = mark; k < out.size(); ++k) piece_seg_[out[k]] = seq[i] - s;
      i = j;
    }
  }

  // ---- imprint: every face the pieces touch, triangulated anew ----
  bool imprint() {
    // Only what the final paths use: traces tried and dropped, and anchors moved onto a path,
    // leave points behind that must not be imprinted.
    edge_list_.clear();
    face_list_.clear();
    {
      std::vector<uint8_t> used(pts_.size(), 0);
      for (const auto& lp : line_pieces_)
        for (uint32_t k : lp) {
          used[pieces_[k].from] = used[pieces_[k].to] = 1;
          if (pieces_[k].face != kNone) face_pieces_[pieces_[k].face].push_back(k);
        }
      for (uint32_t l = 0; l < lines_.num_polylines(); ++l)
        if (lines_.start[l + 1] - lines_.start[l] == 1 && node_ip_[node_of_[lines_.start[l]]] != kNone)
          used[node_ip_[node_of_[lines_.start[l]]]] = 1;
      for (uint32_t q = 0; q < pts_.size(); ++q) {
        if (!used[q]) continue;
        if (pts_[q].kind == Kind::edge) edge_list_[edge_key(pts_[q].a, pts_[q].b)].push_back(q);
        else if (pts_[q].kind == Kind::face) face_list_[pts_[q].face].push_back(q);
      }
    }
    std::set<uint32_t> touched;
    for (const auto& [f, v] : face_list_) touched.insert(f);
    for (const auto& [f, v] : face_pieces_) touched.insert(f);
    for (const auto& [ek, v] : edge_list_) {
      if (v.empty()) continue;
      const uint32_t a = static_cast<uint32_t>(ek >> 32), b = static_cast<uint32_t>(ek & 0xffffffffu);
      for (auto [u, w] : {std::pair{a, b}, std::pair{b, a}}) {
        const uint32_t c = find_halfedge(m_, u, w);
        if (c != kNoCorner) touched.insert(face_of(c));
      }
    }
    piece_points_.assign(pieces_.size(), {});
    std::vector<uint32_t> faces(touched.begin(), touched.end());
    std::vector<std::vector<std::array<uint32_t, 3>>> tris(faces.size());  // point ids
    for (std::size_t fi = 0; fi < faces.size(); ++fi)
      if (!triangulate_face(faces[fi], tris[fi])) return false;
    // Vertices for the points, in face order.
    for (const auto& ft : tris)
      for (const auto& t : ft)
        for (uint32_t q : t) {
          IPoint& p = pts_[q];
          if (p.vertex != kNone) continue;
          p.vertex = p.kind == Kind::vertex ? p.a : m_.add_vertex(p.p[0], p.p[1], p.p[2]);
        }
    for (const auto& [q, kept] : alias_) pts_[q].vertex = pts_[kept].vertex;
    for (const auto& [ek, v] : edge_list_) res_.edge_splits += v.size();
    std::vector<uint32_t> flat;
    for (std::size_t fi = 0; fi < faces.size(); ++fi)
      for (uint32_t q : tris[fi][0]) flat.push_back(pts_[q].vertex);
    for (std::size_t fi = 0; fi < faces.size(); ++fi)
      for (std::size_t t = 1; t < tris[fi].size(); ++t)
        for (uint32_t q : tris[fi][t]) flat.push_back(pts_[q].vertex);
    if (!replace_faces(m_, faces, flat)) {
      res_.conflicts.push_back({0, 0, 0, "internal error: the imprinted faces do not close up"});
      return false;
    }
    res_.face_splits = faces.size();
    return true;
  }

  // A point of the projective polylines at exactly the place of one already in the face's CDT
  // (two lines along one path, such as reconstruct's feature lines where a short line repeats a
  // piece of a longer one, cross an edge at one point): it is that point, and gets its vertex.
  // Two points at one place left apart made the CDT's segment recovery fail ("cannot be laid").
  // Two different control nodes are never merged here.
  bool alias_to_placed(const FaceCdt& cdt, std::unordered_map<uint32_t, uint32_t>& local, uint32_t q) {
    const double u = pts_[q].p[static_cast<std::size_t>(cdt.axis_u)], v = pts_[q].p[static_cast<std::size_t>(cdt.axis_v)];
    for (uint32_t y = 0; y < cdt.pt.size(); ++y) {
      if (cdt.pt[y].u != u || cdt.pt[y].v != v) continue;
      const uint32_t kept = cdt.pt[y].ip;
      if (kept == q) return false;
      if (pts_[q].node != kNone && pts_[kept].node != kNone && pts_[q].node != pts_[kept].node) return false;
      local[q] = y;
      alias_.push_back({q, kept});
      return true;
    }
    return false;
  }

  bool triangulate_face(uint32_t f, std::vector<std::array<uint32_t, 3>>& out) {
    FaceCdt cdt;
    const uint32_t cv[3] = {m_.tri[3 * f], m_.tri[3 * f + 1], m_.tri[3 * f + 2]};
    const P3 P0 = vpos(cv[0]), P1 = vpos(cv[1]), P2 = vpos(cv[2]);
    const P3 N = cross(sub(P1, P0), sub(P2, P0));
    int k = 0;
    for (int i = 1; i < 3; ++i)
      if (std::fabs(N[static_cast<std::size_t>(i)]) > std::fabs(N[static_cast<std::size_t>(k)])) k = i;
    cdt.axis_u = (k + 1) % 3, cdt.axis_v = (k + 2) % 3;
    if (N[static_cast<std::size_t>(k)] < 0) std::swap(cdt.axis_u, cdt.axis_v);
    if (!(N[static_cast<std::size_t>(k)] != 0)) {
      res_.conflicts.push_back({0, 0, 0, "the projective polyline crosses face " + std::to_string(f) + ", which is degenerate"});
      return false;
    }
    std::unordered_map<uint32_t, uint32_t> local;  // point id -> local id
    for (int i = 0; i < 3; ++i) local[vertex_point(cv[i])] = cdt.add_point(vpos(cv[i]), vertex_point(cv[i]));
    if (cdt.orient(0, 1, 2) <= 0) {
      res_.conflicts.push_back({0, 0, 0, "the projective polyline crosses face " + std::to_string(f) + ", which is degenerate"});
      return false;
    }
    cdt.tri.push_back({0, 1, 2});
    cdt.fixed[FaceCdt::key(0, 1)] = FaceCdt::kBoundary;
    cdt.fixed[FaceCdt::key(1, 2)] = FaceCdt::kBoundary;
    cdt.fixed[FaceCdt::key(2, 0)] = FaceCdt::kBoundary;
    // Points on the edges, in order from corner i to corner i+1, each splitting the sub-edge
    // ending at corner i+1.
    for (uint32_t i = 0; i < 3; ++i) {
      const uint32_t u = cv[i], w = cv[(i + 1) % 3];
      auto it = edge_list_.find(edge_key(u, w));
      if (it == edge_list_.end()) continue;
      std::vector<uint32_t> ps = it->second;
      // Ties by id, so both faces beside the edge keep the same one of two points at one place.
      std::sort(ps.begin(), ps.end(), [&](uint32_t x, uint32_t y) { return pts_[x].t != pts_[y].t ? pts_[x].t < pts_[y].t : x < y; });
      if (u > w) std::reverse(ps.begin(), ps.end());
      uint32_t prev = i;
      for (uint32_t q : ps) {
        if (alias_to_placed(cdt, local, q)) continue;
        const uint32_t x = cdt.add_point(pts_[q].p, q);
        local[q] = x;
        cdt.split_edge(prev, (i + 1) % 3, x);
        prev = x;
      }
    }
    auto fit = face_list_.find(f);
    if (fit != face_list_.end()) {
      const std::vector<uint32_t> inner = fit->second;
      for (uint32_t q : inner) {
        if (alias_to_placed(cdt, local, q)) continue;
        const uint32_t x = cdt.add_point(pts_[q].p, q);
        local[q] = x;
        // A point a rounding away from the face's border or from another point (an exact tie in
        // the plane of projection; y 0.20 +25 of the Babbitt sweep has one): moved a hair toward
        // the face's centre and tried again (its vertex goes to its target anyway).
        bool placed = cdt.insert_interior(x);
        const P3 centre = mul(add(add(P0, P1), P2), 1.0 / 3.0);
        for (int attempt = 0; !placed && attempt < 8; ++attempt) {
          const P3 moved = lerp(pts_[q].p, centre, 1e-9 * std::ldexp(1.0, 3 * attempt));
          pts_[q].p = moved;
          cdt.pt[x] = {moved[static_cast<std::size_t>(cdt.axis_u)], moved[static_cast<std::size_t>(cdt.axis_v)], moved, q};
          placed = cdt.insert_interior(x);
        }
        if (!placed) {
          res_.conflicts.push_back({0, 0, 0, "a point of the projective polylines falls on the border of face " + std::to_string(f)});
          return false;
        }
      }
    }
    auto pit = face_pieces_.find(f);
    std::vector<uint32_t> mine;
    if (pit != face_pieces_.end()) mine = pit->second;
    cdt.on_constraint.assign(mine.size(), {});
    std::size_t merges = 0;
    auto new_point = [&](const P3& p) { return face_point(f, p); };
    for (std::size_t ci = 0; ci < mine.size(); ++ci) {
      const Piece& pc = pieces_[mine[ci]];
      const uint32_t a = local.at(pc.from), b = local.at(pc.to);
      cdt.on_constraint[ci].push_back(a);
      cdt.on_constraint[ci].push_back(b);
      if (!cdt.recover(a, b, static_cast<uint32_t>(ci), new_point, merges)) {
        res_.conflicts.push_back({0, 0, 0, "internal error: a projective polyline cannot be laid in face " + std::to_string(f)});
        return false;
      }
    }
    cdt.improve();
    for (std::size_t ci = 0; ci < mine.size(); ++ci) {
      const Piece& pc = pieces_[mine[ci]];
      std::vector<uint32_t> on = cdt.on_constraint[ci];
      const uint32_t a = local.at(pc.from), b = local.at(pc.to);
      const double du = cdt.pt[b].u - cdt.pt[a].u, dv = cdt.pt[b].v - cdt.pt[a].v;
      auto par = [&](uint32_t x) { return (cdt.pt[x].u - cdt.pt[a].u) * du + (cdt.pt[x].v - cdt.pt[a].v) * dv; };
      std::sort(on.begin(), on.end(), [&](uint32_t x, uint32_t y) { return par(x) < par(y); });
      on.erase(std::unique(on.begin(), on.end()), on.end());
      std::vector<uint32_t>& dst = piece_points_[mine[ci]];
      for (uint32_t x : on) dst.push_back(cdt.pt[x].ip);
    }
    for (const auto& t : cdt.tri) out.push_back({cdt.pt[t[0]].ip, cdt.pt[t[1]].ip, cdt.pt[t[2]].ip});
    return true;
  }

  // ---- chains and targets ----
  // The points of piece k in order from its start, after the imprint.
  std::vector<uint32_t> piece_sequence(uint32_t k) {
    const Piece& pc = pieces_[k];
    if (pc.face != kNone) return piece_points_[k];
    const uint64_t e = pc.edge;
    const uint32_t lo = static_cast<uint32_t>(e >> 32);
    auto t_of = [&](uint32_t q) {
      const IPoint& p = pts_[q];
      if (p.kind == Kind::edge) return p.t;
      return p.a == lo ? 0.0 : 1.0;
    };
    const double t0 = t_of(pc.from), t1 = t_of(pc.to);
    std::vector<uint32_t> seq{pc.from, pc.to};
    auto it = edge_list_.find(e);
    if (it != edge_list_.end())
      for (uint32_t q : it->second) {
        const double t = pts_[q].t;
        if ((t > std::min(t0, t1) && t < std::max(t0, t1))) seq.push_back(q);
      }
    std::sort(seq.begin(), seq.end(), [&](uint32_t x, uint32_t y) {
      return t0 < t1 ? t_of(x) < t_of(y) : t_of(x) > t_of(y);
    });
    return seq;
  }

  struct Occ {
    uint32_t polyline, position, segment;  // segment: index within the polyline of the control point it starts at
    P3 c0, c1;                              // that control segment
    uint32_t node;                          // the control point placed at this vertex, or kNone
  };

  void assemble_chains() {
    const std::size_t nl = lines_.num_polylines();
    std::vector<std::vector<uint32_t>> verts(nl);        // each chain's mesh vertices in order
    std::vector<std::vector<uint32_t>> fixed_at(nl);     // positions in it of its control points ...
    std::vector<std::vector<uint32_t>> fixed_point(nl);  // ... and those control points
    std::unordered_map<uint32_t, uint32_t> node_at;      // vertex -> the control point placed there
    for (uint32_t n = 0; n < node_ip_.size(); ++n)
      if (node_ip_[n] != kNone) node_at[pts_[node_ip_[n]].vertex] = node_point_[n];
    for (uint32_t l = 0; l < nl; ++l) {
      const uint32_t s = lines_.start[l], e = lines_.start[l + 1];
      if (e <= s) continue;
      std::vector<uint32_t>& V = verts[l];
      if (e - s == 1) {
        V.push_back(pts_[node_ip_[node_of_[s]]].vertex);
        fixed_at[l].push_back(0);
        fixed_point[l].push_back(s);
        continue;
      }
      for (uint32_t k : line_pieces_[l])
        for (uint32_t q : piece_sequence(k)) {
          const uint32_t v = pts_[q].vertex;
          if (V.empty() || V.back() != v) V.push_back(v);
        }
      // The control points in chain order (closed: from the first placed one, round to it).
      const bool closed = lines_.closed[l] != 0;
      uint32_t first = s;
      if (closed)
        while (first < e && node_ip_[node_of_[first]] == kNone) ++first;
      std::vector<uint32_t> order;
      for (uint32_t k = 0; k < e - s; ++k) order.push_back(closed ? s + (first - s + k) % (e - s) : s + k);
      if (closed) order.push_back(first);
      std::size_t pos = 0;
      for (std::size_t oi = 0; oi < order.size(); ++oi) {
        const uint32_t i = order[oi];
        if (node_ip_[node_of_[i]] == kNone) {
          res_.conflicts.push_back({l, i - s, l, "internal error: a control point was given no place"});
          return;
        }
        const uint32_t v = pts_[node_ip_[node_of_[i]]].vertex;
        if (closed && oi + 1 == order.size()) pos = V.size() - 1;
        while (pos < V.size() && V[pos] != v) ++pos;
        if (pos == V.size() || V[pos] != v) {
          res_.conflicts.push_back({l, i - s, l, "internal error: its chain misses one of its control points"});
          return;
        }
        fixed_at[l].push_back(static_cast<uint32_t>(pos));
        fixed_point[l].push_back(i);
      }
    }
    // Where each vertex lies on the chains, with its control segment there (a closed chain's
    // last vertex is its first again and is not counted twice).
    std::map<uint32_t, std::vector<Occ>> occ;
    for (uint32_t l = 0; l < nl; ++l) {
      const auto& V = verts[l];
      const auto& F = fixed_at[l];
      if (F.empty()) continue;
      if (F.size() == 1) {
        occ[V[0]].push_back({l, 0, 0, control(fixed_point[l][0]), control(fixed_point[l][0]), fixed_point[l][0]});
        continue;
      }
      const bool closed = lines_.closed[l] != 0;
      const std::size_t count = closed ? V.size() - 1 : V.size();
      std::size_t k = 0;
      for (std::size_t q = 0; q < count; ++q) {
        while (k + 2 < F.size() && q >= F[k + 1]) ++k;
        auto nit = node_at.find(V[q]);
        const bool is_node = (q == F[k] || q == F[k + 1]) && nit != node_at.end();
        occ[V[q]].push_back({l, static_cast<uint32_t>(q), fixed_point[l][k] - lines_.start[l], control(fixed_point[l][k]),
                             control(fixed_point[l][k + 1]), is_node ? nit->second : kNone});
      }
    }
    // A vertex on two places of the chains (two polylines crossing on the mesh, or one
    // polyline coming back to it) is one node: at its control point when it is one, else at the
    // middle of the closest points of the two control segments (priority: on the first).
    std::map<uint32_t, P3> merged;
    for (const auto& [v, list] : occ) {
      if (list.size() < 2) continue;
      const Occ* node = nullptr;
      for (const Occ& o : list)
        if (o.node != kNone && !node) node = &o;
      const Occ& a = node ? *node : list[0];
      P3 at{};
      bool any = false;
      for (const Occ& b : list) {
        if (&b == &a || (b.node != kNone && b.node == a.node)) continue;
        P3 ca, cb;
        double gap;
        if (node) {
          const P3 c = control(a.node);
          closest_on_segments(c, c, b.c0, b.c1, ca, cb);
          ca = c;
          gap = norm(sub(ca, cb));
          at = c;
        } else {
          closest_on_segments(a.c0, a.c1, b.c0, b.c1, ca, cb);
          gap = norm(sub(ca, cb));
          at = p_.priority ? ca : mul(add(ca, cb), 0.5);
        }
        if (gap > p_.max_merge_gap) {
          res_.conflicts.push_back({a.polyline, a.segment, b.polyline,
                                    "its projective polyline meets polyline " + std::to_string(b.polyline) +
                                        "'s on the mesh where the two lines are " + fmt(gap) +
                                        " apart, more than the crossing tolerance " + fmt(p_.max_merge_gap) + ", near (" +
                                        fmt(at[0]) + ", " + fmt(at[1]) + ", " + fmt(at[2]) + ")"});
          continue;
        }
        res_.merges.push_back({a.polyline, a.segment, b.polyline, b.segment, at, gap});
        any = true;
      }
      if (any) merged[v] = at;
    }
    if (!res_.conflicts.empty()) return;
    // Targets: control points exactly, merged nodes at their place, the vertices between by arc
    // length.
    for (uint32_t l = 0; l < nl; ++l) {
      const auto& V = verts[l];
      const auto& F = fixed_at[l];
      if (F.empty()) continue;
      if (F.size() == 1) {
        set_target(V[0], control(fixed_point[l][0]), l);
        continue;
      }
      for (std::size_t k = 0; k + 1 < F.size(); ++k) {
        std::vector<std::pair<uint32_t, P3>> anchors{{F[k], control(fixed_point[l][k])}};
        for (uint32_t q = F[k] + 1; q < F[k + 1]; ++q) {
          auto it = merged.find(V[q]);
          if (it != merged.end()) anchors.push_back({q, it->second});
        }
        anchors.push_back({F[k + 1], control(fixed_point[l][k + 1])});
        for (std::size_t a = 0; a + 1 < anchors.size(); ++a) {
          const uint32_t q0 = anchors[a].first, q1 = anchors[a + 1].first;
          double total = 0;
          for (uint32_t q = q0 + 1; q <= q1; ++q) total += norm(sub(vpos(V[q]), vpos(V[q - 1])));
          double run = 0;
          set_target(V[q0], anchors[a].second, l);
          for (uint32_t q = q0 + 1; q < q1; ++q) {
            run += norm(sub(vpos(V[q]), vpos(V[q - 1])));
            set_target(V[q], lerp(anchors[a].second, anchors[a + 1].second, total > 0 ? run / total : 0.5), l);
          }
          set_target(V[q1], anchors[a + 1].second, l);
        }
      }
      for (std::size_t q = 1; q < V.size(); ++q) chain_edges_.insert(edge_key(V[q - 1], V[q]));
    }
  }

  static std::string fmt(double x) {
    char b[32];
    std::snprintf(b, sizeof b, "%.6g", x);
    return b;
  }

  void set_target(uint32_t v, const P3& t, uint32_t polyline) {
    auto [it, inserted] = chain_slot_.try_emplace(v, static_cast<uint32_t>(res_.chain.size()));
    if (inserted) {
      res_.chain.push_back(v);
      res_.target.insert(res_.target.end(), t.begin(), t.end());
      res_.chain_polyline.push_back(polyline);
      return;
    }
    const uint32_t s = it->second;
    const P3 old{res_.target[3 * s], res_.target[3 * s + 1], res_.target[3 * s + 2]};
    if (old == t) {
      ++res_.shared_vertices;
      return;
    }
    // Two arc-length targets for one vertex that is not a merged node: keep the first (the
    // vertex is then a merged node of its own; only rounding separates the two).
    ++res_.shared_vertices;
  }

  // A face whose three vertices all lie on chains would be flattened onto the control lines
  // (zero area, or folded where a chain turns). Splitting its one edge that is not a chain edge
  // with a free vertex leaves two faces with two chain vertices each.
  void separate_chain_faces() {
    std::vector<uint32_t> work;
    for (uint32_t v : res_.chain)
      for_each_fan_corner(m_.ct, v, [&](uint32_t c) { work.push_back(face_of(c)); });
    std::sort(work.begin(), work.end());
    work.erase(std::unique(work.begin(), work.end()), work.end());
    for (std::size_t wi = 0; wi < work.size(); ++wi) {
      const uint32_t f = work[wi];
      const uint32_t t[3] = {m_.tri[3 * f], m_.tri[3 * f + 1], m_.tri[3 * f + 2]};
      if (!chain_slot_.count(t[0]) || !chain_slot_.count(t[1]) || !chain_slot_.count(t[2])) continue;
      uint32_t corner = kNoCorner;
      double longest = -1;
      for (uint32_t k = 0; k < 3; ++k) {
        const uint32_t a = t[(k + 1) % 3], b = t[(k + 2) % 3];
        if (chain_edges_.count(edge_key(a, b))) continue;
        const EdgeStatus st = m_.ct.edge_status[3 * f + k];
        if (st != EdgeStatus::manifold && st != EdgeStatus::border) continue;
        const double len = norm(sub(vpos(a), vpos(b)));
        if (len > longest) longest = len, corner = 3 * f + k;
      }
      if (corner == kNoCorner) continue;
      const P3 A = vpos(m_.tri[next_corner(corner)]), B = vpos(m_.tri[prev_corner(corner)]);
      const P3 M = mul(add(A, B), 0.5);
      const uint32_t w = split_edge(m_, corner, M[0], M[1], M[2]);
      ++res_.edge_splits;
      ++res_.separated_faces;
      for_each_fan_corner(m_.ct, w, [&](uint32_t c) { work.push_back(face_of(c)); });
    }
  }
};

}  // namespace

EmbedResult embed_polylines(EditMesh& m, const PolylinesView& lines, std::span<const uint8_t> key,
                            std::span<const SurfacePoint> proj, const EmbedParams& params) {
  Embedder e(m, lines, key, proj, params);
  return e.run();
}

}  // namespace lode::kernels
