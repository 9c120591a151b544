// Needle and cap removal; see reconstruct_cleanup.hpp.
#include "engine/src/reconstruct_cleanup.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "kernels/core/parallel.hpp"
#include "kernels/geometry/tri_tri_intersect.hpp"
#include "kernels/topology/neighbourhood.hpp"

namespace lode::rec {

using namespace kernels;

namespace {

using P3 = std::array<double, 3>;

P3 pos(const EditMesh& m, uint32_t v) { return {m.x[v], m.y[v], m.z[v]}; }

P3 cross(const P3& u, const P3& v) { return {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]}; }
P3 sub(const P3& a, const P3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot(const P3& a, const P3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double norm(const P3& a) { return std::sqrt(dot(a, a)); }

P3 area_normal(const P3& a, const P3& b, const P3& c) { return cross(sub(b, a), sub(c, a)); }

// Smallest angle (degrees) of triangle a, b, c; 0 for a degenerate one.
double min_angle(const P3& a, const P3& b, const P3& c) {
  const P3* q[3] = {&a, &b, &c};
  double best = 180;
  for (int k = 0; k < 3; ++k) {
    const P3 u = sub(*q[(k + 1) % 3], *q[k]), v = sub(*q[(k + 2) % 3], *q[k]);
    best = std::min(best, std::atan2(norm(cross(u, v)), dot(u, v)) * 180 / std::numbers::pi);
  }
  return best;
}

// A face with an angle under this many degrees (or none: degenerate) says little about which
// way the surface faces there: the needle and cap repairs hold the faces replacing it to their
// fan's summed normal instead of to its own. (The fandisk-like part's top rim kept five caps of
// 1-4 degrees beside its chain when any nonzero normal counted: a move or collapse of their
// apex turned the cap's noisy normal by more than the bound.)
constexpr double kSliverDeg = 5;
bool sliver_face(const P3& a, const P3& b, const P3& c) { return min_angle(a, b, c) < kSliverDeg; }

// n (any length) within max_turn of the unit direction r: n.r >= |n| cos(max_turn); a zero n fails.
bool within(const P3& n, const P3& r, double cos_turn) {
  const double l = norm(n);
  return l > 0 && dot(n, r) >= l * cos_turn;
}

P3 unit(const P3& n) {
  const double l = norm(n);
  return l > 0 ? P3{n[0] / l, n[1] / l, n[2] / l} : P3{0, 0, 0};
}

bool on_segments(const SegmentGrid& s, const P3& a, const P3& b, double on_line) {
  // Both ends on the segments and three inner points too: a straight edge between two points
  // of one segment (or of two collinear ones) passes; one that cuts a kink of the line does not.
  for (double t : {0.0, 0.25, 0.5, 0.75, 1.0}) {
    const P3 q{a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2])};
    if (!(s.distance(q, on_line) <= on_line)) return false;
  }
  return true;
}

bool is_chain_edge(const EditMesh& m, const std::vector<uint8_t>& kind, const SegmentGrid& seg, double on_line, uint32_t c) {
  const uint32_t a = m.tri[next_corner(c)], b = m.tri[prev_corner(c)];
  if (kind[a] == kFree || kind[b] == kFree) return false;
  const P3 pa = pos(m, a), pb = pos(m, b);
  if (!on_segments(seg, pa, pb, on_line)) return false;
  auto through = [&](uint32_t x) {
    if (kind[x] == kFree) return false;
    const P3 px = pos(m, x);
    const P3 ab = sub(pb, pa);
    const double t = dot(sub(px, pa), ab);
    return t > 0 && t < dot(ab, ab) && on_segments(seg, pa, px, on_line) && on_segments(seg, px, pb, on_line);
  };
  if (through(m.tri[c])) return false;
  const uint32_t o = m.ct.opp[c];
  if (o != kNoCorner && m.ct.edge_status[c] == EdgeStatus::manifold && through(m.tri[o])) return false;
  return true;
}

// Exact local self-intersection test for a repair: the faces a repair would make are tested
// (faces_intersect_improperly, exact) against every face near them and against each other, so
// no repair ever makes the surface cross itself. Near faces are found through their vertices:
// a sorted grid of vertex cells (any face meeting a box has a vertex within the longest edge of
// it), with the vertices a repair moved kept on a side list.
class LocalIntersections {
 public:
  LocalIntersections(const EditMesh& m, double cell) : m_(m), cell_(cell) {
    const std::size_t nv = m.num_vertices();
    lo_ = {INFINITY, INFINITY, INFINITY};
    for (std::size_t v = 0; v < nv; ++v) {
      lo_[0] = std::min(lo_[0], m.x[v]), lo_[1] = std::min(lo_[1], m.y[v]), lo_[2] = std::min(lo_[2], m.z[v]);
    }
    lo_ = {lo_[0] - 4 * cell, lo_[1] - 4 * cell, lo_[2] - 4 * cell};
    keys_.resize(nv);
    for (uint32_t v = 0; v < nv; ++v) keys_[v] = {key(pos(m, v)), v};
    std::sort(keys_.begin(), keys_.end());
    for (uint32_t c = 0; c < m.tri.size(); ++c) {
      const uint32_t a = m.tri[c], b = m.tri[next_corner(c)];
      longest_ = std::max(longest_, norm(sub(pos(m, a), pos(m, b))));
    }
  }
  void moved(uint32_t v) { moved_.push_back(v); }
  void edge(double len) { longest_ = std::max(longest_, len); }
  /// True when one of `tris` (3 ids each, positions from `at`) meets a face of the mesh other
  /// than those in `replaced`, or another of `tris`, improperly.
  template <class At>
  bool crosses(const std::vector<std::array<uint32_t, 3>>& tris, const std::vector<uint32_t>& replaced, At at) {
    P3 bl{INFINITY, INFINITY, INFINITY}, bh{-INFINITY, -INFINITY, -INFINITY};
    for (const auto& t : tris)
      for (uint32_t v : t) {
        const P3 q = at(v);
        for (int k = 0; k < 3; ++k) bl[k] = std::min(bl[k], q[k]), bh[k] = std::max(bh[k], q[k]);
      }
    const double r = longest_ * (1 + 1e-9);
    for (int k = 0; k < 3; ++k) bl[k] -= r, bh[k] += r;
    faces_.clear();
    auto gather = [&](uint32_t v) {
      const P3 q = pos(m_, v);
      for (int k = 0; k < 3; ++k)
        if (q[k] < bl[k] || q[k] > bh[k]) return;
      for_each_fan_corner(m_.ct, v, [&](uint32_t c) { faces_.push_back(face_of(c)); });
    };
    const auto c0 = cell_of(bl), c1 = cell_of(bh);
    for (int64_t i = c0[0]; i <= c1[0]; ++i)
      for (int64_t j = c0[1]; j <= c1[1]; ++j) {
        const uint64_t k0 = pack(i, j, c0[2]), k1 = pack(i, j, c1[2]);
        auto it = std::lower_bound(keys_.begin(), keys_.end(), std::pair<uint64_t, uint32_t>{k0, 0});
        for (; it != keys_.end() && it->first <= k1; ++it) gather(it->second);
      }
    for (uint32_t v : moved_) gather(v);
    std::sort(faces_.begin(), faces_.end());
    faces_.erase(std::unique(faces_.begin(), faces_.end()), faces_.end());
    auto vec = [&](uint32_t v) {
      const P3 q = at(v);
      return Vec3d{q[0], q[1], q[2]};
    };
    for (std::size_t i = 0; i < tris.size(); ++i) {
      const Vec3d t1[3] = {vec(tris[i][0]), vec(tris[i][1]), vec(tris[i][2])};
      for (std::size_t j = i + 1; j < tris.size(); ++j) {
        const Vec3d t2[3] = {vec(tris[j][0]), vec(tris[j][1]), vec(tris[j][2])};
        if (faces_intersect_improperly(t1, tris[i].data(), t2, tris[j].data())) return true;
      }
      for (uint32_t g : faces_) {
        if (std::find(replaced.begin(), replaced.end(), g) != replaced.end()) continue;
        const uint32_t v2[3] = {m_.tri[3 * g], m_.tri[3 * g + 1], m_.tri[3 * g + 2]};
        const Vec3d t2[3] = {vec(v2[0]), vec(v2[1]), vec(v2[2])};
        if (faces_intersect_improperly(t1, tris[i].data(), t2, v2)) return true;
      }
    }
    return false;
  }

 private:
  std::array<int64_t, 3> cell_of(const P3& q) const {
    std::array<int64_t, 3> c;
    for (int k = 0; k < 3; ++k) c[k] = std::clamp<int64_t>(static_cast<int64_t>(std::floor((q[k] - lo_[k]) / cell_)), 0, (1 << 21) - 1);
    return c;
  }
  static uint64_t pack(int64_t i, int64_t j, int64_t k) {
    return (static_cast<uint64_t>(i) << 42) | (static_cast<uint64_t>(j) << 21) | static_cast<uint64_t>(k);
  }
  uint64_t key(const P3& q) const {
    const auto c = cell_of(q);
    return pack(c[0], c[1], c[2]);
  }
  const EditMesh& m_;
  double cell_;
  P3 lo_;
  double longest_ = 0;
  std::vector<std::pair<uint64_t, uint32_t>> keys_;
  std::vector<uint32_t> moved_, faces_;
};

struct Ctx {
  EditMesh& m;
  std::vector<uint8_t>& kind;
  const SegmentGrid& seg;
  const CleanupParams& p;
  double cos_turn;
  // The edge opposite corner c lies on a feature line, and is not a shortcut of it: a face
  // whose apex lies on the same line between the edge's ends (a flat triangle along the line,
  // which the snap can leave) makes the path through the apex the chain, and the edge spurious.
  bool chain_edge(uint32_t c) const { return is_chain_edge(m, kind, seg, p.on_line, c); }
  bool chain_edge(uint32_t a, uint32_t b) const {
    const uint32_t h = find_halfedge(m, a, b);  // corner at a, next b: the edge is opposite prev(h)
    return h != kNoCorner && chain_edge(prev_corner(h));
  }
};

// Score of collapsing u into w (w stays where it is): the smallest angle of the faces left
// around u, or -1 when the collapse is not allowed (feature, turn, edge length).
double collapse_score(const Ctx& x, uint32_t u, uint32_t w, double& before) {
  const EditMesh& m = x.m;
  if (x.kind[u] == kFixed) return -1;
  const P3 pw = pos(m, w);
  // Two line vertices a hair apart (a snapped vertex beside a kept input vertex, or two lines
  // that nearly touch): u merges into w although the merged edges leave the lines by up to
  // that hair (tiny_chain; input feature vertices are kFixed, so they stay exact).
  const bool hair = x.kind[u] == kChain && x.kind[w] != kFree && norm(sub(pos(m, u), pw)) < x.p.tiny_chain;
  if (x.kind[u] == kChain && !hair && !x.chain_edge(u, w)) return -1;
  double worst = 180;
  before = 180;
  bool ok = true;
  const double max_len2 = (x.p.max_edge * x.p.l_rec) * (x.p.max_edge * x.p.l_rec);
  for_each_fan_corner(m.ct, u, [&](uint32_t c) {
    if (!ok) return;
    const uint32_t a = m.tri[next_corner(c)], b = m.tri[prev_corner(c)];
    const P3 pu = pos(m, u), pa = pos(m, a), pb = pos(m, b);
    before = std::min(before, min_angle(pu, pa, pb));
    if (a == w || b == w) return;  // removed with the edge
    // A chain edge u-a of a chain vertex becomes w-a: it must still lie on the feature.
    if (!hair && x.kind[u] == kChain && x.chain_edge(prev_corner(c)) && !on_segments(x.seg, pw, pa, x.p.on_line)) ok = false;
    if (!hair && x.kind[u] == kChain && x.chain_edge(next_corner(c)) && !on_segments(x.seg, pw, pb, x.p.on_line)) ok = false;
    const P3 nold = area_normal(pu, pa, pb), nnew = area_normal(pw, pa, pb);
    // A degenerate old face, or a sliver (an angle under kSliverDeg: a cap along a chain, whose
    // normal is noise), has no direction to keep: the new one is held to the fan's side below
    // (against the summed normal).
    if (!sliver_face(pu, pa, pb) && !within(nnew, unit(nold), x.cos_turn)) ok = false;
    if (norm(nnew) == 0) ok = false;
    const P3 d1 = sub(pa, pw), d2 = sub(pb, pw);
    if (dot(d1, d1) > max_len2 || dot(d2, d2) > max_len2) {
      // A long new edge is tolerated only where the old one was as long already.
      const P3 e1 = sub(pa, pu), e2 = sub(pb, pu);
      if (dot(d1, d1) > std::max(max_len2, dot(e1, e1)) || dot(d2, d2) > std::max(max_len2, dot(e2, e2))) ok = false;
    }
    worst = std::min(worst, min_angle(pw, pa, pb));
  });
  if (!ok) return -1;
  // Held to the fan's overall side: the sum of u's face normals.
  P3 sum{0, 0, 0};
  for_each_fan_corner(m.ct, u, [&](uint32_t c) {
    const auto n = area_normal(pos(m, u), pos(m, m.tri[next_corner(c)]), pos(m, m.tri[prev_corner(c)]));
    sum = {sum[0] + n[0], sum[1] + n[1], sum[2] + n[2]};
  });
  const P3 r = unit(sum);
  bool side = true;
  for_each_fan_corner(m.ct, u, [&](uint32_t c) {
    const uint32_t a = m.tri[next_corner(c)], b = m.tri[prev_corner(c)];
    if (a == w || b == w) return;
    if (dot(area_normal(pw, pos(m, a), pos(m, b)), r) <= 0) side = false;
  });
  return side ? worst : -1;
}

// Tangential move of free vertex u to the mean of its ring, taken in the plane of its fan (the
// surface moves by the fan's curvature times the step squared, well within the band): returns
// the smallest angle of u's faces there, or -1 when a face would turn too far or the vertex is
// not free.
double move_score(const Ctx& x, uint32_t u, P3& to, double& before) {
  const EditMesh& m = x.m;
  if (x.kind[u] != kFree) return -1;
  const P3 pu = pos(m, u);
  P3 mean{0, 0, 0}, nsum{0, 0, 0};
  int k = 0;
  before = 180;
  for_each_fan_corner(m.ct, u, [&](uint32_t c) {
    const P3 pa = pos(m, m.tri[next_corner(c)]), pb = pos(m, m.tri[prev_corner(c)]);
    mean = {mean[0] + pa[0], mean[1] + pa[1], mean[2] + pa[2]};
    const P3 n = area_normal(pu, pa, pb);
    nsum = {nsum[0] + n[0], nsum[1] + n[1], nsum[2] + n[2]};
    before = std::min(before, min_angle(pu, pa, pb));
    ++k;
  });
  if (k < 3) return -1;
  const P3 n = unit(nsum);
  const P3 d{mean[0] / k - pu[0], mean[1] / k - pu[1], mean[2] / k - pu[2]};
  const double dn = dot(d, n);
  to = {pu[0] + d[0] - dn * n[0], pu[1] + d[1] - dn * n[1], pu[2] + d[2] - dn * n[2]};
  double worst = 180;
  bool ok = true;
  for_each_fan_corner(m.ct, u, [&](uint32_t c) {
    const P3 pa = pos(m, m.tri[next_corner(c)]), pb = pos(m, m.tri[prev_corner(c)]);
    const P3 nold = area_normal(pu, pa, pb), nnew = area_normal(to, pa, pb);
    if (!within(nnew, n, x.cos_turn)) ok = false;
    if (!sliver_face(pu, pa, pb) && !within(nnew, unit(nold), x.cos_turn)) ok = false;
    worst = std::min(worst, min_angle(to, pa, pb));
  });
  return ok ? worst : -1;
}

// Score of flipping the edge opposite corner c: the smaller angle of the two new faces, or -1.
double flip_score(const Ctx& x, uint32_t c, double& before) {
  const EditMesh& m = x.m;
  if (m.ct.edge_status[c] != EdgeStatus::manifold) return -1;
  const uint32_t o = m.ct.opp[c];
  const uint32_t a = m.tri[c], b = m.tri[next_corner(c)], d = m.tri[prev_corner(c)], e = m.tri[o];
  if (a == e) return -1;
  if (x.chain_edge(c)) return -1;  // a feature edge stays
  const P3 pa = pos(m, a), pb = pos(m, b), pd = pos(m, d), pe = pos(m, e);
  const P3 n1 = area_normal(pa, pb, pd), n2 = area_normal(pe, pd, pb);
  const P3 r = unit({n1[0] + n2[0], n1[1] + n2[1], n1[2] + n2[2]});
  // The two old faces nearly coplanar (else the flip cuts or fills a crease) ...
  // (A sliver's own normal says little: the test is left to the new faces then.)
  const double l1 = norm(n1), l2 = norm(n2);
  const bool sliver = std::min(min_angle(pa, pb, pd), min_angle(pe, pd, pb)) < 1;
  if (!sliver && l1 > 0 && l2 > 0 && dot(n1, n2) < l1 * l2 * std::cos(std::min(2 * x.p.max_turn_deg, 30.0) * std::numbers::pi / 180))
    return -1;
  // ... and the new ones facing their way.
  const P3 m1 = area_normal(pa, pb, pe), m2 = area_normal(pe, pd, pa);
  if (!within(m1, r, x.cos_turn) || !within(m2, r, x.cos_turn)) return -1;
  before = std::min(min_angle(pa, pb, pd), min_angle(pe, pd, pb));
  return std::min(min_angle(pa, pb, pe), min_angle(pe, pd, pa));
}

// The corner of v in the face (v, a, b) when that face exists, else kNoCorner.
uint32_t face_corner(const EditMesh& m, uint32_t v, uint32_t a, uint32_t b) {
  const uint32_t c = find_halfedge(m, v, a);
  if (c == kNoCorner || m.tri[prev_corner(c)] != b) return kNoCorner;
  return c;
}

}  // namespace

namespace {

// Kinds from `on` (the vertices on a feature segment) and `border` (vertices on a border or
// non-manifold edge): only the fans of the vertices on a line are visited.
void kinds_from(const EditMesh& m, const std::vector<uint8_t>& on, const std::vector<uint32_t>& on_list,
                const std::vector<uint8_t>& border, const SegmentGrid& segments, double on_line,
                const std::vector<uint8_t>& fixed_extra, std::vector<uint8_t>& kind) {
  const std::size_t nv = m.num_vertices();
  kind.assign(nv, kFree);
  std::vector<uint8_t> on_kind(nv);
  for (std::size_t v = 0; v < nv; ++v) on_kind[v] = on[v] ? kChain : kFree;
  for (uint32_t v : on_list) {
    uint32_t degree = 0;
    // Each neighbour w once: the edge v-w opposite prev(c) for the corner c at v with next w.
    for_each_fan_corner(m.ct, v, [&](uint32_t c) {
      const uint32_t w = m.tri[next_corner(c)];
      if (on[w] && is_chain_edge(m, on_kind, segments, on_line, prev_corner(c))) ++degree;
    });
    kind[v] = degree == 2 ? kChain : kFixed;  // other than two: a corner of the chains, or a lone point on a line
  }
  for (std::size_t v = 0; v < nv; ++v)
    if (border[v] || (v < fixed_extra.size() && fixed_extra[v])) kind[v] = kFixed;
}

std::vector<uint8_t> border_vertices(const EditMesh& m) {
  std::vector<uint8_t> border(m.num_vertices(), 0);
  for (uint32_t c = 0; c < m.ct.opp.size(); ++c)
    if (m.ct.edge_status[c] != EdgeStatus::manifold) border[m.tri[next_corner(c)]] = border[m.tri[prev_corner(c)]] = 1;
  return border;
}

std::vector<uint8_t> on_lines(const EditMesh& m, const SegmentGrid& segments, double on_line, std::vector<uint32_t>& list) {
  const std::size_t nv = m.num_vertices();
  std::vector<uint8_t> on(nv, 0);
  list.clear();
  if (segments.size() == 0) return on;
  parallel_blocks(nv, 8192, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t v = lo; v < hi; ++v)
      if (m.ct.vcorner[v] != kNoCorner && segments.distance(pos(m, static_cast<uint32_t>(v)), on_line) <= on_line) on[v] = 1;
  });
  for (uint32_t v = 0; v < nv; ++v)
    if (on[v]) list.push_back(v);
  return on;
}

}  // namespace

std::vector<uint8_t> vertex_kinds(const EditMesh& m, const SegmentGrid& segments, double on_line, const std::vector<uint8_t>& fixed_extra) {
  std::vector<uint32_t> list;
  const std::vector<uint8_t> on = on_lines(m, segments, on_line, list);
  std::vector<uint8_t> kind;
  kinds_from(m, on, list, border_vertices(m), segments, on_line, fixed_extra, kind);
  return kind;
}

CleanupStats remove_needles(EditMesh& m, std::vector<uint8_t>& kind, std::vector<uint8_t>& dead, std::vector<uint8_t>& moved,
                            const SegmentGrid& segments, const std::vector<uint8_t>& fixed_extra, const CleanupParams& p) {
  CleanupStats st;
  dead.resize(m.num_vertices(), 0);
  moved.resize(m.num_vertices(), 0);
  const Ctx x{m, kind, segments, p, std::cos(p.max_turn_deg * std::numbers::pi / 180)};
  LocalIntersections grid(m, p.l_rec);
  // Which vertices lie on a line does not change here (chain vertices keep their positions,
  // moves are of free vertices only): found once; the kinds, which flips of spurious edges can
  // change, are recounted each round from it over the line vertices' fans only.
  std::vector<uint32_t> on_list;
  const std::vector<uint8_t> on = on_lines(m, segments, p.on_line, on_list);
  const std::vector<uint8_t> border = border_vertices(m);
  // The vertices of the faces a round changed: the next round looks at their fans only (the
  // first round at every face).
  std::vector<uint32_t> touched;
  const double cos_goal = std::cos(p.goal_deg * std::numbers::pi / 180);
  for (int round = 0; round < p.rounds; ++round) {
    kinds_from(m, on, on_list, border, segments, p.on_line, fixed_extra, kind);
    struct Bad {
      double angle;
      std::array<uint32_t, 3> v;
    };
    // A face is bad when the cosine of one of its angles exceeds cos(goal): tested without a
    // root or an arc cosine, in parallel over fixed blocks joined in order.
    auto bad_face = [&](uint32_t f, std::vector<Bad>& out) {
      const uint32_t a = m.tri[3 * f], b = m.tri[3 * f + 1], c = m.tri[3 * f + 2];
      const P3 pa = pos(m, a), pb = pos(m, b), pc = pos(m, c);
      const P3 ab = sub(pb, pa), bc = sub(pc, pb), ca = sub(pa, pc);
      const double lab = dot(ab, ab), lbc = dot(bc, bc), lca = dot(ca, ca);
      auto small = [&](const P3& u, const P3& v, double lu, double lv) {
        const double d = -dot(u, v);  // the angle between the edges leaving the shared vertex
        return lu == 0 || lv == 0 || (d > 0 && d * d > cos_goal * cos_goal * lu * lv);
      };
      if (small(ca, ab, lca, lab) || small(ab, bc, lab, lbc) || small(bc, ca, lbc, lca))
        out.push_back({min_angle(pa, pb, pc), {a, b, c}});
    };
    std::vector<Bad> bad;
    if (round == 0) {
      const std::size_t nf = m.num_faces();
      std::vector<std::vector<Bad>> found((nf + 16383) / 16384);
      parallel_blocks(found.size(), 1, [&](std::size_t b0, std::size_t b1) {
        for (std::size_t blk = b0; blk < b1; ++blk)
          for (std::size_t f = 16384 * blk; f < std::min(nf, 16384 * (blk + 1)); ++f) bad_face(static_cast<uint32_t>(f), found[blk]);
      });
      for (const auto& fb : found) bad.insert(bad.end(), fb.begin(), fb.end());
    } else {
      std::vector<uint32_t> faces;
      for (uint32_t v : touched)
        if (!dead[v]) for_each_fan_corner(m.ct, v, [&](uint32_t c) { faces.push_back(face_of(c)); });
      std::sort(faces.begin(), faces.end());
      faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
      for (uint32_t f : faces) bad_face(f, bad);
    }
    touched.clear();
    std::sort(bad.begin(), bad.end(), [](const Bad& l, const Bad& r) { return l.angle != r.angle ? l.angle < r.angle : l.v < r.v; });
    std::size_t changed = 0;
    for (const Bad& t : bad) {
      // The face may be gone or changed by an earlier repair of this round.
      const uint32_t c0 = face_corner(m, t.v[0], t.v[1], t.v[2]);
      if (c0 == kNoCorner) continue;
      const uint32_t corners[3] = {c0, next_corner(c0), prev_corner(c0)};
      const double now = min_angle(pos(m, t.v[0]), pos(m, t.v[1]), pos(m, t.v[2]));
      // Candidates: 3 flips, 6 directed collapses. The best score wins; ties go to the first
      // listed (flips first: they keep every vertex).
      struct Cand {
        double score;
        int op;  // 0 flip of corner c, 1 collapse u -> w, 2 move u to `to`
        uint32_t c, u, w;
        P3 to;
      };
      std::vector<Cand> cand;
      for (uint32_t c : corners) {
        double before = 0;
        const double s = flip_score(x, c, before);
        if (s > before && s > now) cand.push_back({s, 0, c, 0, 0, {}});
      }
      const double short_edge = 0.25 * p.l_rec;
      for (int k = 0; k < 3; ++k)
        for (int dir = 0; dir < 2; ++dir) {
          const uint32_t u = dir ? t.v[(k + 1) % 3] : t.v[k], w = dir ? t.v[k] : t.v[(k + 1) % 3];
          double before = 0;
          const double s = collapse_score(x, u, w, before);
          if (s < 0) continue;
          // A short edge goes whenever the collapse is allowed (it removes the vertex that
          // makes the needle; what its fan is left with is worked on after, and every collapse
          // removes a vertex, so this ends): ranked after the improving repairs.
          const bool is_short = norm(sub(pos(m, u), pos(m, w))) < short_edge;
          if (s > before && s > now) cand.push_back({s, 1, 0, u, w, {}});
          else if (is_short) cand.push_back({s - 180, 1, 0, u, w, {}});
        }
      for (uint32_t v : t.v) {
        double before = 0;
        P3 to{};
        const double s = move_score(x, v, to, before);
        if (s > before && s > now) cand.push_back({s, 2, 0, v, 0, to});
      }
      std::stable_sort(cand.begin(), cand.end(), [](const Cand& l, const Cand& r) { return l.score > r.score; });
      for (const Cand& cd : cand) {
        // The faces the repair makes, checked for crossings first (positions as they would be).
        std::vector<std::array<uint32_t, 3>> made;
        std::vector<uint32_t> replaced;
        P3 moved_to{};
        uint32_t moved_v = kNoVertex;
        if (cd.op == 0) {
          const uint32_t o = m.ct.opp[cd.c];
          const uint32_t a = m.tri[cd.c], b = m.tri[next_corner(cd.c)], d = m.tri[prev_corner(cd.c)], e = m.tri[o];
          made = {{a, b, e}, {e, d, a}};
          replaced = {face_of(cd.c), face_of(o)};
        } else {
          const uint32_t u = cd.u, w = cd.op == 1 ? cd.w : cd.u;
          if (cd.op == 2) moved_v = u, moved_to = cd.to;
          for_each_fan_corner(m.ct, u, [&](uint32_t c) {
            replaced.push_back(face_of(c));
            const uint32_t a = m.tri[next_corner(c)], b = m.tri[prev_corner(c)];
            if (cd.op == 1 && (a == w || b == w)) return;
            made.push_back({w, a, b});
          });
        }
        const bool crossing = grid.crosses(made, replaced, [&](uint32_t v) { return v == moved_v ? moved_to : pos(m, v); });
        if (crossing) {
          ++st.refused_crossing;
          continue;
        }
        for (const auto& t3 : made) touched.insert(touched.end(), t3.begin(), t3.end());
        if (cd.op == 0) {
          if (flip_edge(m, cd.c)) {
            grid.edge(norm(sub(pos(m, made[0][0]), pos(m, made[0][2]))));
            ++st.flips, ++changed;
            break;
          }
        } else if (cd.op == 1) {
          if (collapse_edge(m, cd.u, cd.w)) {
            dead[cd.u] = 1;
            for_each_fan_corner(m.ct, cd.w, [&](uint32_t c) { grid.edge(norm(sub(pos(m, cd.w), pos(m, m.tri[next_corner(c)])))); });
            ++st.collapses, ++changed;
            break;
          }
        } else {
          m.x[cd.u] = cd.to[0], m.y[cd.u] = cd.to[1], m.z[cd.u] = cd.to[2];
          if (moved.size() > cd.u) moved[cd.u] = 1;
          grid.moved(cd.u);
          for_each_fan_corner(m.ct, cd.u, [&](uint32_t c) { grid.edge(norm(sub(pos(m, cd.u), pos(m, m.tri[next_corner(c)])))); });
          ++st.moves, ++changed;
          break;
        }
      }
    }
    if (changed == 0) break;
  }
  return st;
}

}  // namespace lode::rec
