// ControlPolylines construction and node numbering; see control_polylines.hpp.
#include "kernels/polyline/control_polylines.hpp"

#include <algorithm>
#include <cassert>
#include <numeric>

#include "kernels/polyline/detail.hpp"

namespace lode::kernels {

bool well_formed(const PolylinesView& in) {
  const std::size_t n = in.x.size();
  if (in.start.empty()) return in.closed.empty() && n == 0 && in.y.empty() && in.z.empty();  // an empty view
  bool ok = in.y.size() == n && in.z.size() == n && in.start.size() == in.closed.size() + 1 && in.start[0] == 0 &&
            in.start.back() == n;
  for (std::size_t i = 0; ok && i + 1 < in.start.size(); ++i) ok = in.start[i] <= in.start[i + 1];
  assert(ok && "PolylinesView: start must rise from 0 to num_points with num_polylines + 1 entries");
  return ok;
}

ControlPolylines make_control_polylines(const PolylinesView& in) {
  ControlPolylines p;
  if (in.start.empty() && in.closed.empty()) return p;  // a default (empty) view: no polylines
  assert(well_formed(in));
  p.x.assign(in.x.begin(), in.x.end());
  p.y.assign(in.y.begin(), in.y.end());
  p.z.assign(in.z.begin(), in.z.end());
  p.start.assign(in.start.begin(), in.start.end());
  p.closed.assign(in.closed.begin(), in.closed.end());
  p.key_kind.assign(p.x.size(), 0);
  p.source.resize(p.closed.size());
  std::iota(p.source.begin(), p.source.end(), uint32_t{0});
  for (std::size_t i = 0; i < p.closed.size(); ++i) {
    const uint32_t b = p.start[i], e = p.start[i + 1];
    if (p.closed[i] || b == e) continue;
    p.key_kind[b] |= kKeyEnd;
    p.key_kind[e - 1] |= kKeyEnd;
  }
  number_nodes(p);
  return p;
}

void number_nodes(ControlPolylines& p) {
  const std::size_t n = p.x.size();
  p.key.resize(n);
  p.node.resize(n);
  std::vector<uint32_t> crossing;
  for (std::size_t i = 0; i < n; ++i) {
    p.key[i] = p.key_kind[i] != 0 ? 1 : 0;
    if (p.key_kind[i] & kKeyCrossing) crossing.push_back(static_cast<uint32_t>(i));
  }
  // Crossing points grouped by value (so -0.0 and 0.0 are the same place); within a group the
  // lowest point index leads, and ids follow first appearance in point order.
  auto less = [&](uint32_t a, uint32_t b) {
    if (p.x[a] != p.x[b]) return p.x[a] < p.x[b];
    if (p.y[a] != p.y[b]) return p.y[a] < p.y[b];
    if (p.z[a] != p.z[b]) return p.z[a] < p.z[b];
    return a < b;
  };
  std::sort(crossing.begin(), crossing.end(), less);
  std::vector<uint32_t> leader(n, kNoNode);
  for (std::size_t i = 0; i < crossing.size();) {
    std::size_t j = i + 1;
    const uint32_t a = crossing[i];
    while (j < crossing.size() && p.x[crossing[j]] == p.x[a] && p.y[crossing[j]] == p.y[a] && p.z[crossing[j]] == p.z[a])
      ++j;
    for (std::size_t k = i; k < j; ++k) leader[crossing[k]] = a;  // a is the group's lowest index
    i = j;
  }
  uint32_t next = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (leader[i] == kNoNode || leader[i] == i) {
      p.node[i] = next++;
    } else {
      p.node[i] = p.node[leader[i]];  // the leader comes earlier in point order
    }
  }
  p.num_nodes = next;
}

namespace polyline_detail {

ControlPolylines assemble(const ControlPolylines& in, std::vector<Piece>& pieces) {
  ControlPolylines out;
  std::size_t total = 0, kept = 0;
  for (const Piece& pc : pieces) {
    if (pc.dropped) continue;
    total += pc.size();
    ++kept;
  }
  assert(total < kNoNode && "polyline set too large for 32-bit point ids");
  out.x.reserve(total);
  out.y.reserve(total);
  out.z.reserve(total);
  out.key_kind.reserve(total);
  out.closed.reserve(kept);
  out.source.reserve(kept);
  out.start.reserve(kept + 1);
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    Piece& pc = pieces[i];
    if (pc.dropped) continue;
    out.x.insert(out.x.end(), pc.x.begin(), pc.x.end());
    out.y.insert(out.y.end(), pc.y.begin(), pc.y.end());
    out.z.insert(out.z.end(), pc.z.begin(), pc.z.end());
    out.key_kind.insert(out.key_kind.end(), pc.kind.begin(), pc.kind.end());
    out.start.push_back(static_cast<uint32_t>(out.x.size()));
    out.closed.push_back(in.closed[i]);
    out.source.push_back(in.source[i]);
    pc = Piece{};  // release as we go: the pieces can be as large as the output
  }
  number_nodes(out);
  return out;
}

}  // namespace polyline_detail
ControlPolylines without_polylines(const ControlPolylines& cl, const std::vector<uint8_t>& drop) {
  ControlPolylines out;
  out.start.assign(1, 0);
  for (uint32_t l = 0; l < cl.num_polylines(); ++l) {
    if (drop[l]) continue;
    for (uint32_t i = cl.start[l]; i < cl.start[l + 1]; ++i) {
      out.x.push_back(cl.x[i]), out.y.push_back(cl.y[i]), out.z.push_back(cl.z[i]);
      out.key.push_back(cl.key[i]);
      out.key_kind.push_back(cl.key_kind[i]);
    }
    out.start.push_back(static_cast<uint32_t>(out.x.size()));
    out.closed.push_back(cl.closed[l]);
    out.source.push_back(cl.source[l]);
  }
  number_nodes(out);
  return out;
}

}  // namespace lode::kernels
