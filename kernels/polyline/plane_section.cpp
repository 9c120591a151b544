// Plane sections by marching triangles with symbolic perturbation; see plane_section.hpp.
#include "kernels/polyline/plane_section.hpp"

#include <algorithm>
#include <cmath>

#include "kernels/core/parallel.hpp"
#include "kernels/geometry/vec3.hpp"
#include "kernels/polyline/control_polylines.hpp"

namespace lode::kernels {
namespace {

Vec3d at(const MeshView& m, uint32_t v) { return {m.x[v], m.y[v], m.z[v]}; }
Vec3d at(const SectionLines& l, std::size_t i) { return {l.x[i], l.y[i], l.z[i]}; }

// One end of a face's segment: the cut edge (its vertex ids, lower first) and the face.
struct End {
  uint64_t edge;
  uint32_t face;
  uint8_t role;  // 0: the segment starts here (the edge goes from above to below), 1: it ends here
  bool operator<(const End& o) const {
    return edge != o.edge ? edge < o.edge : face != o.face ? face < o.face : role < o.role;
  }
};

uint64_t edge_key(uint32_t a, uint32_t b) { return (uint64_t{std::min(a, b)} << 32) | std::max(a, b); }

Vec3d unit(const Vec3d& v) {
  const double n = norm(v);
  return n > 0 ? v / n : Vec3d{0, 0, 0};
}

}  // namespace

SectionStats plane_section(const MeshView& m, const Plane& plane, SectionLines& out) {
  SectionStats st;
  const std::size_t nv = m.num_vertices(), nf = m.num_faces();
  const Vec3d p0{plane.point[0], plane.point[1], plane.point[2]};
  const Vec3d n{plane.normal[0], plane.normal[1], plane.normal[2]};
  // Signed distance (unscaled), evaluated once per vertex: every face sees the same side.
  std::vector<double> s(nv);
  parallel_blocks(nv, 1 << 15, [&](std::size_t b, std::size_t e) {
    for (std::size_t v = b; v < e; ++v) {
      if (plane.axis >= 0) {
        const double c = plane.axis == 0 ? m.x[v] : plane.axis == 1 ? m.y[v] : m.z[v];
        const double sign = plane.normal[static_cast<std::size_t>(plane.axis)] < 0 ? -1.0 : 1.0;
        s[v] = sign * (c - plane.point[static_cast<std::size_t>(plane.axis)]);
      } else {
        s[v] = dot(n, at(m, static_cast<uint32_t>(v)) - p0);
      }
    }
  });
  auto above = [&](uint32_t v) { return !(s[v] < 0); };  // on the plane counts as above

  // Each cut face: its segment from the edge it leaves the upper side by to the edge it comes
  // back by, walking its corners counter-clockwise.
  std::vector<End> ends;
  for (uint32_t f = 0; f < nf; ++f) {
    const uint32_t t[3] = {m.tri[3 * f], m.tri[3 * f + 1], m.tri[3 * f + 2]};
    const bool up[3] = {above(t[0]), above(t[1]), above(t[2])};
    if (up[0] == up[1] && up[1] == up[2]) continue;
    ++st.faces_cut;
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = t[k], b = t[(k + 1) % 3];
      if (up[k] == up[(k + 1) % 3]) continue;
      ends.push_back({edge_key(a, b), f, static_cast<uint8_t>(up[k] ? 0 : 1)});
    }
  }
  std::sort(ends.begin(), ends.end());
  // Nodes: one per cut edge.
  std::vector<uint32_t> node_of_end(ends.size());
  std::vector<uint64_t> node_edge;
  std::vector<uint32_t> node_first;  // first index into ends of the node's group
  for (std::size_t i = 0; i < ends.size(); ++i) {
    if (i == 0 || ends[i].edge != ends[i - 1].edge) node_edge.push_back(ends[i].edge), node_first.push_back(static_cast<uint32_t>(i));
    node_of_end[i] = static_cast<uint32_t>(node_edge.size() - 1);
  }
  node_first.push_back(static_cast<uint32_t>(ends.size()));
  const std::size_t nn = node_edge.size();
  for (std::size_t k = 0; k < nn; ++k)
    if (node_first[k + 1] - node_first[k] > 2) ++st.branching_nodes;
  // Per face (segment): its start and end nodes. Faces are listed in increasing order through
  // `seg_face`; segment ids follow that order.
  std::vector<uint32_t> seg_face;
  for (const End& e : ends) seg_face.push_back(e.face);
  std::sort(seg_face.begin(), seg_face.end());
  seg_face.erase(std::unique(seg_face.begin(), seg_face.end()), seg_face.end());
  const std::size_t ns = seg_face.size();
  std::vector<uint32_t> seg_node(2 * ns);
  for (std::size_t i = 0; i < ends.size(); ++i) {
    const std::size_t sid = static_cast<std::size_t>(std::lower_bound(seg_face.begin(), seg_face.end(), ends[i].face) - seg_face.begin());
    seg_node[2 * sid + ends[i].role] = node_of_end[i];
  }
  auto segs_at = [&](uint32_t node, auto&& fn) {
    for (uint32_t i = node_first[node]; i < node_first[node + 1]; ++i) {
      const std::size_t sid = static_cast<std::size_t>(std::lower_bound(seg_face.begin(), seg_face.end(), ends[i].face) - seg_face.begin());
      fn(static_cast<uint32_t>(sid));
    }
  };
  auto node_point = [&](uint32_t node) {
    const uint32_t a = static_cast<uint32_t>(node_edge[node] >> 32), b = static_cast<uint32_t>(node_edge[node] & 0xffffffffu);
    Vec3d p;
    if (s[a] == 0) p = at(m, a);
    else if (s[b] == 0) p = at(m, b);
    else {
      const double t = s[a] / (s[a] - s[b]);
      const Vec3d A = at(m, a), B = at(m, b);
      p = A + t * (B - A);
    }
    if (plane.axis == 0) p.x = plane.point[0];
    if (plane.axis == 1) p.y = plane.point[1];
    if (plane.axis == 2) p.z = plane.point[2];
    return p;
  };

  // Chains: from the lowest unused segment, forward through its end node, then (if the chain
  // does not close) backward through its start node.
  std::vector<uint8_t> used(ns, 0);
  for (uint32_t s0 = 0; s0 < ns; ++s0) {
    if (used[s0]) continue;
    used[s0] = 1;
    std::vector<uint32_t> nodes{seg_node[2 * s0], seg_node[2 * s0 + 1]};
    long along = 1;  // segments walked in their own direction minus those walked against it
    auto extend = [&](std::vector<uint32_t>& chain, bool forward) {
      for (;;) {
        const uint32_t here = chain.back();
        uint32_t next = UINT32_MAX;
        segs_at(here, [&](uint32_t sid) {
          if (!used[sid] && next == UINT32_MAX) next = sid;
        });
        if (next == UINT32_MAX) return;
        used[next] = 1;
        const bool starts_here = seg_node[2 * next] == here;
        chain.push_back(starts_here ? seg_node[2 * next + 1] : seg_node[2 * next]);
        along += (starts_here == forward) ? 1 : -1;
        if (chain.back() == chain.front()) return;
      }
    };
    extend(nodes, true);
    bool closed = nodes.size() > 2 && nodes.back() == nodes.front();
    if (closed) nodes.pop_back();
    else {
      std::vector<uint32_t> back{nodes.front()};
      extend(back, false);
      std::reverse(back.begin(), back.end());
      back.pop_back();
      nodes.insert(nodes.begin(), back.begin(), back.end());
      if (nodes.size() > 2 && nodes.front() == nodes.back()) nodes.pop_back(), closed = true;
    }
    if (along < 0) std::reverse(nodes.begin(), nodes.end());
    // Points, consecutive copies merged (several cut edges meet at a vertex on the plane).
    std::vector<Vec3d> pts;
    for (uint32_t k : nodes) {
      const Vec3d p = node_point(k);
      if (pts.empty() || !(p == pts.back())) pts.push_back(p);
    }
    while (closed && pts.size() > 1 && pts.front() == pts.back()) pts.pop_back();
    if (pts.size() < 2 || (closed && pts.size() < 3)) {
      ++st.dropped;
      continue;
    }
    for (const Vec3d& p : pts) out.x.push_back(p.x), out.y.push_back(p.y), out.z.push_back(p.z);
    out.start.push_back(static_cast<uint32_t>(out.x.size()));
    out.closed.push_back(closed ? 1 : 0);
    ++(closed ? st.loops : st.open_lines);
  }
  return st;
}

namespace {

// Removes the small loops an offset makes where it folds over itself (the swallowtails of
// concave corners pushed out, convex ones pushed in): wherever two segments at most `window`
// apart along the line cross, the points between are replaced by the crossing. In the plane's
// 2D frame (e1, e2).
void remove_offset_loops(std::vector<Vec3d>& p, bool closed, const Vec3d& e1, const Vec3d& e2) {
  const std::size_t window = 64;
  auto uv = [&](const Vec3d& v) { return std::array<double, 2>{dot(v, e1), dot(v, e2)}; };
  for (int pass = 0; pass < 4; ++pass) {
    bool any = false;
    const std::size_t k = p.size();
    if (k < 4) return;
    const std::size_t segs = closed ? k : k - 1;
    std::vector<uint8_t> drop(k, 0);
    std::vector<std::pair<std::size_t, Vec3d>> insert;  // after point i, this point
    for (std::size_t i = 0; i < segs; ++i) {
      if (drop[i] || drop[(i + 1) % k]) continue;
      const auto a0 = uv(p[i]), a1 = uv(p[(i + 1) % k]);
      for (std::size_t d = 2; d <= window && d < segs - 1; ++d) {
        const std::size_t j = closed ? (i + d) % k : i + d;
        if (!closed && j >= segs) break;
        const auto b0 = uv(p[j]), b1 = uv(p[(j + 1) % k]);
        const double rx = a1[0] - a0[0], ry = a1[1] - a0[1], sx = b1[0] - b0[0], sy = b1[1] - b0[1];
        const double den = rx * sy - ry * sx;
        if (den == 0) continue;
        const double qx = b0[0] - a0[0], qy = b0[1] - a0[1];
        const double t = (qx * sy - qy * sx) / den, u = (qx * ry - qy * rx) / den;
        if (!(t > 0 && t < 1 && u > 0 && u < 1)) continue;
        const Vec3d x = p[i] + t * (p[(i + 1) % k] - p[i]);
        for (std::size_t m = 1; m <= d; ++m) drop[(i + m) % k] = 1;
        insert.push_back({i, x});
        any = true;
        break;
      }
    }
    if (!any) return;
    std::vector<Vec3d> out;
    std::size_t ins = 0;
    std::sort(insert.begin(), insert.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (std::size_t i = 0; i < k; ++i) {
      if (!drop[i]) out.push_back(p[i]);
      while (ins < insert.size() && insert[ins].first == i) out.push_back(insert[ins++].second);
    }
    p = std::move(out);
  }
}

}  // namespace

namespace {

// Polylines [0, first) of l, copied: the lines before the ones a pass rewrites.
SectionLines head_of(const SectionLines& l, std::size_t first) {
  SectionLines out;
  out.x.assign(l.x.begin(), l.x.begin() + l.start[first]);
  out.y.assign(l.y.begin(), l.y.begin() + l.start[first]);
  out.z.assign(l.z.begin(), l.z.begin() + l.start[first]);
  out.start.assign(l.start.begin(), l.start.begin() + static_cast<std::ptrdiff_t>(first) + 1);
  out.closed.assign(l.closed.begin(), l.closed.begin() + static_cast<std::ptrdiff_t>(first));
  return out;
}

// One line pushed within its plane (normal n) by d along its outward normal. Each segment is
// moved along its own normal and consecutive moved segments are joined where their lines cross
// (a mitre) or, at a sharp corner turning away from the push, by a bevel (each segment's end
// moved along its own normal). A segment whose moved copy comes out reversed (a short segment
// at a corner pushed toward its inside: the mitres at its two ends pass each other) is removed
// and its neighbours joined directly, until none is: left in, it would be a zero-width spike
// doubling back on itself, which no surface passes through. Empty when a closed line vanishes
// (a loop pushed in farther than it is wide).
std::vector<Vec3d> offset_line(const std::vector<Vec3d>& p, bool closed, const Vec3d& n, double d) {
  struct Seg {
    Vec3d a, b, dir, o;
  };
  const std::size_t k = p.size(), segs = closed ? k : k - 1;
  std::vector<Seg> s;
  for (std::size_t i = 0; i < segs; ++i) {
    const Vec3d v = p[(i + 1) % k] - p[i];
    if (!(squared_norm(v) > 0)) continue;
    s.push_back({p[i], p[(i + 1) % k], unit(v), unit(cross(v, n))});
  }
  if (s.empty()) return p;
  const std::size_t ns = s.size();
  std::vector<Vec3d> S(ns), E(ns);  // the moved segments' starts and ends
  auto join = [&](std::size_t a, std::size_t b) {
    const Seg &A = s[a], &B = s[b];
    const Vec3d bis = unit(A.o + B.o);
    const double c = dot(bis, B.o);  // cosine of half the turn
    const bool away = d * dot(cross(A.o, B.o), n) > 0;
    const Vec3d ea = A.b + d * A.o, sb = B.a + d * B.o;
    if (c < 0.5 && away) {
      E[a] = ea, S[b] = sb;
      return;
    }
    if (b == (a + 1) % ns && squared_norm(A.b - B.a) == 0) {
      E[a] = S[b] = A.b + (d / std::max(c, 0.05)) * bis;
      return;
    }
    // Not neighbours on the line (segments between them removed): where their moved lines
    // cross, unless that is far off (nearly parallel), then a bevel.
    const double den = dot(cross(A.dir, B.dir), n);
    if (std::fabs(den) > 1e-9) {
      const double t = dot(cross(sb - ea, B.dir), n) / den;
      const Vec3d x = ea + t * A.dir;
      if (norm(x - 0.5 * (ea + sb)) <= 4 * std::fabs(d) + norm(A.b - B.a)) {
        E[a] = S[b] = x;
        return;
      }
    }
    E[a] = ea, S[b] = sb;
  };
  std::vector<std::size_t> live(ns);
  for (std::size_t i = 0; i < ns; ++i) live[i] = i;
  for (;;) {
    const std::size_t m = live.size();
    for (std::size_t j = closed ? 0 : 1; j < m; ++j) join(live[(j + m - 1) % m], live[j]);
    if (!closed) S[live.front()] = s[live.front()].a + d * s[live.front()].o, E[live.back()] = s[live.back()].b + d * s[live.back()].o;
    if (m == 1 && closed) break;
    std::vector<std::size_t> keep;
    for (std::size_t a : live)
      if (dot(E[a] - S[a], s[a].dir) >= 0) keep.push_back(a);
    if (keep.size() == m) break;
    if (closed && keep.size() < 3) return {};
    if (keep.empty()) break;
    live = std::move(keep);
  }
  std::vector<Vec3d> out;
  const std::size_t m = live.size();
  if (!closed) out.push_back(S[live.front()]);
  for (std::size_t j = closed ? 0 : 1; j < m; ++j) {
    const std::size_t a = live[(j + m - 1) % m], b = live[j];
    out.push_back(E[a]);
    if (squared_norm(S[b] - E[a]) > 0) out.push_back(S[b]);
  }
  if (!closed) out.push_back(E[live.back()]);
  return out;
}

}  // namespace

std::size_t offset_section_lines(SectionLines& l, std::size_t first, const Plane& plane, double distance) {
  std::size_t vanished = 0;
  const Vec3d n = unit({plane.normal[0], plane.normal[1], plane.normal[2]});
  // An in-plane frame for the loop cleanup.
  const Vec3d helper = std::fabs(n.x) < 0.9 ? Vec3d{1, 0, 0} : Vec3d{0, 1, 0};
  const Vec3d e1 = unit(cross(n, helper)), e2 = cross(n, e1);
  SectionLines out = head_of(l, first);
  for (std::size_t q = first; q < l.num_polylines(); ++q) {
    const std::size_t b = l.start[q], e = l.start[q + 1], k = e - b;
    const bool closed = l.closed[q] != 0;
    std::vector<Vec3d> moved;
    for (std::size_t i = b; i < e; ++i) moved.push_back(at(l, i));
    if (k >= 2) {
      // Twice the signed area in the plane's frame: a loop pushed in farther than it is wide
      // can come out turned inside out (its moved segments all keep their directions, but the
      // loop winds the other way, wider than it was); it is gone as well.
      auto area2 = [&](const std::vector<Vec3d>& line) {
        double a = 0;
        for (std::size_t i = 0; i < line.size(); ++i) {
          const Vec3d& u = line[i];
          const Vec3d& w = line[(i + 1) % line.size()];
          a += dot(u, e1) * dot(w, e2) - dot(w, e1) * dot(u, e2);
        }
        return a;
      };
      const double before = closed ? area2(moved) : 0;
      moved = offset_line(moved, closed, n, distance);
      if (!moved.empty()) remove_offset_loops(moved, closed, e1, e2);
      const bool inside_out = closed && !moved.empty() && !(area2(moved) * before > 0);
      if (moved.empty() || inside_out) {  // a loop pushed in farther than it is wide: gone
        ++vanished;
        continue;
      }
    }
    for (const Vec3d& v : moved) out.x.push_back(v.x), out.y.push_back(v.y), out.z.push_back(v.z);
    out.start.push_back(static_cast<uint32_t>(out.x.size()));
    out.closed.push_back(l.closed[q]);
  }
  l = std::move(out);
  return vanished;
}

void resample_section_lines(SectionLines& l, std::size_t first, double step) {
  if (!(step > 0)) return;
  SectionLines out = head_of(l, first);
  for (std::size_t q = first; q < l.num_polylines(); ++q) {
    const std::size_t b = l.start[q], e = l.start[q + 1], k = e - b;
    const bool closed = l.closed[q] != 0;
    std::vector<Vec3d> p;
    for (std::size_t i = b; i < e; ++i) p.push_back(at(l, i));
    if (closed) p.push_back(p.front());
    std::vector<double> cum{0};
    for (std::size_t i = 1; i < p.size(); ++i) cum.push_back(cum.back() + norm(p[i] - p[i - 1]));
    const double len = cum.back();
    std::size_t pieces = static_cast<std::size_t>(std::ceil(len / step));
    pieces = std::max<std::size_t>(pieces, closed ? 3 : 1);
    if (k < 2 || !(len > 0) || pieces > (std::size_t{1} << 24)) {
      for (const Vec3d& v : p) out.x.push_back(v.x), out.y.push_back(v.y), out.z.push_back(v.z);
      if (closed) out.x.pop_back(), out.y.pop_back(), out.z.pop_back();
    } else {
      std::size_t seg = 0;
      const std::size_t count = closed ? pieces : pieces + 1;
      for (std::size_t j = 0; j < count; ++j) {
        Vec3d v;
        if (!closed && j == pieces) v = p.back();
        else {
          const double want = len * static_cast<double>(j) / static_cast<double>(pieces);
          while (seg + 2 < cum.size() && cum[seg + 1] < want) ++seg;
          const double sl = cum[seg + 1] - cum[seg];
          const double t = sl > 0 ? std::clamp((want - cum[seg]) / sl, 0.0, 1.0) : 0.0;
          v = j == 0 ? p.front() : p[seg] + t * (p[seg + 1] - p[seg]);
        }
        out.x.push_back(v.x), out.y.push_back(v.y), out.z.push_back(v.z);
      }
    }
    out.start.push_back(static_cast<uint32_t>(out.x.size()));
    out.closed.push_back(l.closed[q]);
  }
  l = std::move(out);
}

std::size_t remove_spikes(SectionLines& l, std::size_t first) {
  std::size_t gone = 0;
  SectionLines out = head_of(l, first);
  for (std::size_t q = first; q < l.num_polylines(); ++q) {
    const bool closed = l.closed[q] != 0;
    std::vector<Vec3d> p;
    for (std::size_t i = l.start[q]; i < l.start[q + 1]; ++i) p.push_back(at(l, i));
    // The update's own test of a line it refuses.
    auto back = [](const Vec3d& a, const Vec3d& b, const Vec3d& c) {
      const Vec3d u = b - a, w = c - b;
      return turns_straight_back(u.x, u.y, u.z, w.x, w.y, w.z);
    };
    for (bool changed = true; changed && p.size() >= 3;) {
      changed = false;
      const std::size_t k = p.size();
      for (std::size_t j = closed ? 0 : 1; j < (closed ? k : k - 1); ++j) {
        // A spike removed leaves its two neighbours, often the same point: one of them goes too.
        if (back(p[(j + k - 1) % k], p[j], p[(j + 1) % k]) || squared_norm(p[j] - p[(j + k - 1) % k]) == 0) {
          p.erase(p.begin() + static_cast<std::ptrdiff_t>(j));
          changed = true;
          break;
        }
      }
    }
    if (p.size() < (closed ? 3u : 2u)) {
      ++gone;
      continue;
    }
    for (const Vec3d& v : p) out.x.push_back(v.x), out.y.push_back(v.y), out.z.push_back(v.z);
    out.start.push_back(static_cast<uint32_t>(out.x.size()));
    out.closed.push_back(l.closed[q]);
  }
  l = std::move(out);
  return gone;
}

}  // namespace lode::kernels
