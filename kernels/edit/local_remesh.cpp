// Local remeshing of a region (split, flip, tangential relaxation with projection); see
// local_remesh.hpp.
#include "kernels/edit/local_remesh.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <queue>
#include <unordered_map>
#include <unordered_set>

#include "kernels/spatial/scene.hpp"
#include "kernels/topology/neighbourhood.hpp"

namespace lode::kernels {

namespace {

using P3 = std::array<double, 3>;

P3 sub(const P3& a, const P3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
P3 add(const P3& a, const P3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
P3 mul(const P3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
double dot(const P3& a, const P3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
P3 cross(const P3& a, const P3& b) { return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; }
double norm(const P3& a) { return std::sqrt(dot(a, a)); }
uint64_t edge_key(uint32_t a, uint32_t b) { return (uint64_t{std::min(a, b)} << 32) | std::max(a, b); }

double angle_between(const P3& u, const P3& v) {
  const double nu = norm(u), nv = norm(v);
  if (!(nu > 0 && nv > 0)) return 0;
  return std::atan2(norm(cross(u, v)), dot(u, v));
}

double min_angle(const P3& a, const P3& b, const P3& c) {
  const double A = angle_between(sub(b, a), sub(c, a)), B = angle_between(sub(a, b), sub(c, b));
  const double C = std::numbers::pi - A - B;
  return std::min({A, B, C});
}

double max_angle(const P3& a, const P3& b, const P3& c) {
  const double A = angle_between(sub(b, a), sub(c, a)), B = angle_between(sub(a, b), sub(c, b));
  const double C = std::numbers::pi - A - B;
  return std::max({A, B, C});
}

class Remesher {
 public:
  Remesher(EditMesh& m, std::vector<uint32_t>& region, std::span<const uint32_t> locked, std::span<const uint64_t> edges,
           const LocalRemeshParams& p)
      : m_(m), region_(region), locked_edges_(edges), p_(p) {
    for (uint32_t v : region_) local_.try_emplace(v, static_cast<uint32_t>(local_.size()));
    // `region` may hold repeats: keep the first of each.
    std::vector<uint32_t> unique;
    for (uint32_t v : region_)
      if (local_.at(v) == unique.size()) unique.push_back(v);
    region_ = std::move(unique);
    locked_.assign(region_.size(), 0);
    for (uint32_t v : locked) {
      auto it = local_.find(v);
      if (it != local_.end()) locked_[it->second] = 1;
    }
    distances();
  }

  LocalRemeshStats run() {
    st_.min_angle_before_deg = region_min_angle();
    if (p_.relax && p_.project) build_reference();
    for (int it = 0; it < p_.iterations; ++it) {
      const std::size_t before = st_.splits + st_.flips + st_.moves;
      if (p_.split && p_.target_edge > 0) split_pass();
      if (p_.flip) flip_passes();
      if (p_.relax)
        for (int s = 0; s < p_.relax_sweeps; ++s) relax_sweep();
      if (p_.flip) flip_passes();
      if (st_.splits + st_.flips + st_.moves == before) break;
    }
    st_.min_angle_after_deg = region_min_angle();
    return st_;
  }

 private:
  EditMesh& m_;
  std::vector<uint32_t>& region_;
  std::span<const uint64_t> locked_edges_;
  const LocalRemeshParams& p_;
  LocalRemeshStats st_;
  std::unordered_map<uint32_t, uint32_t> local_;  // vertex -> index in region_
  std::vector<uint8_t> locked_;
  std::vector<double> dist_;
  // The surface at the start, for projection.
  std::vector<double> rx_, ry_, rz_;
  std::vector<uint32_t> rtri_;
  std::unique_ptr<Scene> ref_;

  P3 pos(uint32_t v) const { return {m_.x[v], m_.y[v], m_.z[v]}; }
  bool in(uint32_t v) const { return local_.count(v) != 0; }
  bool is_locked(uint32_t v) const {
    auto it = local_.find(v);
    return it == local_.end() || locked_[it->second];
  }
  bool edge_locked(uint32_t a, uint32_t b) const {
    return std::binary_search(locked_edges_.begin(), locked_edges_.end(), edge_key(a, b));
  }
  double dist(uint32_t v) const { return dist_[local_.at(v)]; }
  double target(double d) const { return std::min(p_.max_edge, p_.target_edge + p_.gradation * d); }

  uint32_t add_region(uint32_t v, double d) {
    const auto i = static_cast<uint32_t>(region_.size());
    local_.emplace(v, i);
    region_.push_back(v);
    locked_.push_back(0);
    dist_.push_back(d);
    return i;
  }

  // Geodesic distance along edges from the locked vertices, within the region.
  void distances() {
    dist_.assign(region_.size(), std::numeric_limits<double>::infinity());
    using Item = std::pair<double, uint32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
    for (uint32_t i = 0; i < region_.size(); ++i)
      if (locked_[i]) dist_[i] = 0, q.push({0.0, i});
    if (q.empty()) {
      std::fill(dist_.begin(), dist_.end(), 0.0);
      return;
    }
    std::vector<uint32_t> ring;
    while (!q.empty()) {
      const auto [d, i] = q.top();
      q.pop();
      if (d > dist_[i]) continue;
      ring.clear();
      one_ring(m_.ct, m_.tri, region_[i], ring);
      for (uint32_t u : ring) {
        auto it = local_.find(u);
        if (it == local_.end()) continue;
        const double nd = d + norm(sub(pos(u), pos(region_[i])));
        if (nd < dist_[it->second]) dist_[it->second] = nd, q.push({nd, it->second});
      }
    }
    for (double& d : dist_)
      if (!std::isfinite(d)) d = 0;
  }

  // Faces with a region vertex, each once, sorted.
  std::vector<uint32_t> region_faces() const {
    std::vector<uint32_t> f;
    for (uint32_t v : region_) for_each_fan_corner(m_.ct, v, [&](uint32_t c) { f.push_back(face_of(c)); });
    std::sort(f.begin(), f.end());
    f.erase(std::unique(f.begin(), f.end()), f.end());
    return f;
  }

  double region_min_angle() {
    double worst = 180;
    const std::vector<uint32_t> faces = region_faces();
    st_.region_faces = faces.size();
    for (uint32_t f : faces)
      worst = std::min(worst, min_angle(pos(m_.tri[3 * f]), pos(m_.tri[3 * f + 1]), pos(m_.tri[3 * f + 2])) * 180 / std::numbers::pi);
    return worst;
  }

  void build_reference() {
    const std::vector<uint32_t> faces = region_faces();
    std::unordered_map<uint32_t, uint32_t> id;
    for (uint32_t f : faces)
      for (int k = 0; k < 3; ++k) {
        const uint32_t v = m_.tri[3 * f + k];
        auto [it, inserted] = id.try_emplace(v, static_cast<uint32_t>(rx_.size()));
        if (inserted) rx_.push_back(m_.x[v]), ry_.push_back(m_.y[v]), rz_.push_back(m_.z[v]);
        rtri_.push_back(it->second);
      }
    if (!rtri_.empty()) ref_ = std::make_unique<Scene>(MeshView{rx_, ry_, rz_, rtri_}, SceneBuild::fast_build);
  }

  // The edges with both ends in the region, each once (from its lower end), in region order.
  template <class F>
  void for_each_region_edge(F&& f) {
    for (std::size_t i = 0; i < region_.size(); ++i) {
      const uint32_t b = region_[i];
      for_each_fan_corner(m_.ct, b, [&](uint32_t c) {
        const uint32_t d = m_.tri[next_corner(c)];
        if (b < d && in(d)) f(b, d, prev_corner(c));
        // A border fan's last edge (b -> the vertex before c) is seen from no corner of b with b
        // first: it is reached from d's side, where d < b fails, so take it here.
        const uint32_t e = m_.tri[prev_corner(c)];
        if (m_.ct.edge_status[next_corner(c)] == EdgeStatus::border && b < e && in(e)) f(b, e, next_corner(c));
      });
    }
  }

  void split_pass() {
    struct Cand {
      double len;
      uint32_t b, d;
    };
    std::vector<Cand> cand;
    for_each_region_edge([&](uint32_t b, uint32_t d, uint32_t c) {
      const EdgeStatus s = m_.ct.edge_status[c];
      if (s != EdgeStatus::manifold && s != EdgeStatus::border) return;
      if (edge_locked(b, d)) return;
      const double len = norm(sub(pos(b), pos(d)));
      if (len > 4.0 / 3.0 * target(0.5 * (dist(b) + dist(d)))) cand.push_back({len, b, d});
    });
    std::sort(cand.begin(), cand.end(), [](const Cand& x, const Cand& y) {
      return x.len != y.len ? x.len > y.len : std::tie(x.b, x.d) < std::tie(y.b, y.d);
    });
    for (const Cand& e : cand) {
      uint32_t c = find_halfedge(m_, e.b, e.d);
      c = c != kNoCorner ? prev_corner(c) : kNoCorner;
      if (c == kNoCorner) {
        const uint32_t c2 = find_halfedge(m_, e.d, e.b);
        c = c2 != kNoCorner ? prev_corner(c2) : kNoCorner;
      }
      if (c == kNoCorner) continue;
      const EdgeStatus s = m_.ct.edge_status[c];
      if (s != EdgeStatus::manifold && s != EdgeStatus::border) continue;
      const P3 mid = mul(add(pos(e.b), pos(e.d)), 0.5);
      const uint32_t w = split_edge(m_, c, mid[0], mid[1], mid[2]);
      add_region(w, 0.5 * (dist(e.b) + dist(e.d)));
      ++st_.splits;
    }
  }

  uint32_t valence(uint32_t v) const { return for_each_fan_corner(m_.ct, v, [](uint32_t) {}); }

  // Flips b-d (the edge opposite corner c, whose face is (a, b, d)) when that raises the smaller
  // of the two faces' minimum angles, the two faces are nearly coplanar and the new faces keep
  // their orientation.
  bool try_flip(uint32_t c) {
    if (m_.ct.edge_status[c] != EdgeStatus::manifold) return false;
    const uint32_t o = m_.ct.opp[c];
    const uint32_t a = m_.tri[c], b = m_.tri[next_corner(c)], d = m_.tri[prev_corner(c)], e = m_.tri[o];
    if (!in(b) || !in(d) || edge_locked(b, d) || a == e) return false;
    if (valence(b) <= 3 || valence(d) <= 3) return false;
    const P3 A = pos(a), B = pos(b), D = pos(d), E = pos(e);
    const P3 n1 = cross(sub(B, A), sub(D, A)), n2 = cross(sub(D, E), sub(B, E));
    const double crease = p_.flip_crease_deg * std::numbers::pi / 180;
    if (angle_between(n1, n2) > crease) return false;
    const P3 n3 = cross(sub(B, A), sub(E, A)), n4 = cross(sub(D, E), sub(A, E));
    const P3 navg = add(n1, n2);
    if (!(dot(n3, navg) > 0 && dot(n4, navg) > 0) || angle_between(n3, n4) > crease) return false;
    const double before = std::min(min_angle(A, B, D), min_angle(E, D, B));
    const double after = std::min(min_angle(A, B, E), min_angle(E, D, A));
    if (!(after > before + 1e-9)) return false;
    return flip_edge(m_, c);
  }

  void flip_passes() {
    for (int pass = 0; pass < 4; ++pass) {
      std::vector<std::pair<uint32_t, uint32_t>> edges;
      for_each_region_edge([&](uint32_t b, uint32_t d, uint32_t) { edges.emplace_back(b, d); });
      std::size_t flipped = 0;
      for (const auto& [b, d] : edges) {
        const uint32_t h = find_halfedge(m_, b, d);
        if (h == kNoCorner) continue;
        if (try_flip(prev_corner(h))) ++flipped;
      }
      st_.flips += flipped;
      if (flipped == 0) break;
    }
  }

  // One Gauss-Seidel sweep of tangential relaxation over the free region vertices, in region
  // order; a move is kept only when no face around the vertex turns over and the fan's worst
  // angle does not get worse (or stays above 30 degrees).
  void relax_sweep() {
    std::vector<uint32_t> ring;
    for (std::size_t i = 0; i < region_.size(); ++i) {
      if (locked_[i]) continue;
      const uint32_t v = region_[i];
      const P3 V = pos(v);
      // Border vertices stay: their fan is open and the centroid would pull them inward.
      bool border = false;
      P3 normal{0, 0, 0};
      double worst = std::numbers::pi, worst_max = 0;
      std::vector<std::pair<uint32_t, uint32_t>> fan;  // the opposite edge of each face around v
      for_each_fan_corner(m_.ct, v, [&](uint32_t c) {
        const uint32_t p1 = m_.tri[next_corner(c)], p2 = m_.tri[prev_corner(c)];
        if (m_.ct.edge_status[next_corner(c)] == EdgeStatus::border || m_.ct.edge_status[prev_corner(c)] == EdgeStatus::border)
          border = true;
        if (m_.ct.edge_status[next_corner(c)] != EdgeStatus::manifold && m_.ct.edge_status[next_corner(c)] != EdgeStatus::border)
          border = true;
        fan.emplace_back(p1, p2);
        const P3 n = cross(sub(pos(p1), V), sub(pos(p2), V));
        normal = add(normal, n);
        worst = std::min(worst, min_angle(V, pos(p1), pos(p2)));
        worst_max = std::max(worst_max, max_angle(V, pos(p1), pos(p2)));
      });
      if (border || fan.size() < 3) continue;
      const double nl = norm(normal);
      if (!(nl > 0)) continue;
      normal = mul(normal, 1 / nl);
      // Area-weighted centroid of the fan's triangles (a smoother target than the ring mean on
      // irregular fans).
      P3 centroid{0, 0, 0};
      double area = 0;
      for (const auto& [p1, p2] : fan) {
        const P3 P1 = pos(p1), P2 = pos(p2);
        const double w = 0.5 * norm(cross(sub(P1, V), sub(P2, V))) + 1e-300;
        centroid = add(centroid, mul(add(add(V, P1), P2), w / 3));
        area += w;
      }
      centroid = mul(centroid, 1 / area);
      P3 delta = sub(centroid, V);
      delta = sub(delta, mul(normal, dot(delta, normal)));
      P3 now = add(V, mul(delta, p_.relax_lambda));
      if (ref_) {
        SurfacePoint sp;
        const double q[3] = {now[0], now[1], now[2]};
        ref_->closest_points(MeshView{rx_, ry_, rz_, rtri_}, std::span<const double>(q, 1), std::span<const double>(q + 1, 1),
                             std::span<const double>(q + 2, 1), std::span<SurfacePoint>(&sp, 1));
        if (sp.where != Location::none) now = sp.point;
      }
      if (now == V) continue;
      double worst_now = std::numbers::pi, worst_max_now = 0;
      bool ok = true;
      for (const auto& [p1, p2] : fan) {
        const P3 P1 = pos(p1), P2 = pos(p2);
        const P3 before = cross(sub(P1, V), sub(P2, V)), after = cross(sub(P1, now), sub(P2, now));
        if (!(dot(before, after) > 0) || angle_between(after, normal) > std::numbers::pi / 3) {
          ok = false;
          break;
        }
        worst_now = std::min(worst_now, min_angle(now, P1, P2));
        worst_max_now = std::max(worst_max_now, max_angle(now, P1, P2));
      }
      const double good = 30 * std::numbers::pi / 180;
      if (!ok || !(worst_now >= worst - 1e-12 || worst_now >= good)) {
        ++st_.rejected_moves;
        continue;
      }
      (void)worst_max;
      (void)worst_max_now;
      move_vertex(m_, v, now[0], now[1], now[2]);
      ++st_.moves;
    }
  }
};

}  // namespace

double triangle_min_angle_deg(const double* a, const double* b, const double* c) {
  return min_angle({a[0], a[1], a[2]}, {b[0], b[1], b[2]}, {c[0], c[1], c[2]}) * 180 / std::numbers::pi;
}

LocalRemeshStats remesh_region(EditMesh& m, std::vector<uint32_t>& region, std::span<const uint32_t> locked,
                               std::span<const uint64_t> locked_edges, const LocalRemeshParams& params) {
  Remesher r(m, region, locked, locked_edges, params);
  return r.run();
}

}  // namespace lode::kernels
