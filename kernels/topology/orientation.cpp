// Orientation: a parallel union-find where every edge already agrees, else breadth-first
// propagation; see orientation.hpp.
#include "kernels/topology/orientation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <unordered_map>

#include "kernels/core/parallel.hpp"
#include "kernels/core/union_find.hpp"
#include "kernels/geometry/measures.hpp"

namespace lode::kernels {
namespace {

// The other face on the undirected edge opposite corner e, and whether it runs the edge in
// the same direction (then the two faces disagree). kNoCorner when the edge has no single
// other face.
uint32_t partner(const MeshView& m, const CornerTable& ct, const VertexCorners& vc, uint32_t e, bool& same_direction) {
  if (ct.edge_status[e] == EdgeStatus::manifold) {
    same_direction = false;
    return ct.opp[e];
  }
  if (ct.edge_status[e] != EdgeStatus::flipped) return kNoCorner;
  // Same-direction twin: the other corner at a = tri[next(e)] whose next vertex is b.
  const uint32_t a = m.tri[next_corner(e)], b = m.tri[prev_corner(e)];
  for (uint32_t k = vc.offset[a]; k < vc.offset[a + 1]; ++k) {
    const uint32_t c = vc.corners[k];
    if (c != next_corner(e) && m.tri[next_corner(c)] == b) {
      same_direction = true;
      return prev_corner(c);
    }
  }
  return kNoCorner;
}

// Six times the signed volume of the tetrahedron (o, face f) as f is written.
double volume6(const MeshView& m, std::size_t f, const std::array<double, 3>& o) {
  std::array<std::array<double, 3>, 3> p;
  for (int k = 0; k < 3; ++k) {
    const uint32_t v = m.tri[3 * f + k];
    p[k] = {m.x[v] - o[0], m.y[v] - o[1], m.z[v] - o[2]};
  }
  return p[0][0] * (p[1][1] * p[2][2] - p[1][2] * p[2][1]) - p[0][1] * (p[1][0] * p[2][2] - p[1][2] * p[2][0]) +
         p[0][2] * (p[1][0] * p[2][1] - p[1][1] * p[2][0]);
}

// Every edge shared by two faces running it in opposite directions (the usual case: any closed
// manifold oriented wireframe): nothing within a component needs flipping, so only components
// (a parallel union-find across the edges) and their volumes are needed, with no walk (the
// walk is serial and bound by memory: 90 ms at 1M faces against ~20 ms for this).
Orientation orient_manifold(const MeshView& m, const CornerTable& ct) {
  const std::size_t nf = m.num_faces();
  Orientation out;
  std::vector<uint32_t> parent(nf);
  parallel_blocks(nf, 16384, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t f = lo; f < hi; ++f) parent[f] = static_cast<uint32_t>(f);
  });
  parallel_blocks(nf, 8192, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t f = lo; f < hi; ++f)
      for (uint32_t c = static_cast<uint32_t>(3 * f); c < 3 * f + 3; ++c)
        if (c < ct.opp[c]) unite(parent, static_cast<uint32_t>(f), face_of(ct.opp[c]));
  });
  // Each component's volume summed block by block (fixed blocks of faces, each summing its
  // faces in order per component, combined in block order: the same bits whatever the thread
  // count); a block seldom meets more than one component.
  const auto o = face_bounding_box(m).centre();
  struct Part {
    uint32_t root;
    double sum;
  };
  constexpr std::size_t kBlock = 16384;
  std::vector<std::vector<Part>> parts((nf + kBlock - 1) / kBlock);
  parallel_blocks(parts.size(), 1, [&](std::size_t b0, std::size_t b1) {
    std::unordered_map<uint32_t, std::size_t> where;  // root -> its part, once a block has many
    for (std::size_t b = b0; b < b1; ++b) {
      auto& pb = parts[b];
      where.clear();
      std::size_t last = 0;
      for (std::size_t f = b * kBlock; f < std::min(nf, (b + 1) * kBlock); ++f) {
        const uint32_t r = find_root(parent, static_cast<uint32_t>(f));
        if (pb.empty() || pb[last].root != r) {
          // Faces of one component come in runs, usually; a soup of many small bodies in
          // shuffled order takes the map instead of a scan of every part so far.
          std::size_t k = pb.size();
          if (pb.size() <= 16) {
            for (std::size_t i = 0; i < pb.size(); ++i)
              if (pb[i].root == r) k = i;
          } else {
            if (where.empty())
              for (std::size_t i = 0; i < pb.size(); ++i) where.emplace(pb[i].root, i);
            const auto it = where.find(r);
            if (it != where.end()) k = it->second;
          }
          if (k == pb.size()) {
            pb.push_back({r, 0.0});
            if (!where.empty()) where.emplace(r, k);
          }
          last = k;
        }
        pb[last].sum += volume6(m, f, o);
      }
    }
  });
  std::map<uint32_t, double> vol;  // root (the component's smallest face) -> 6 x volume
  for (const auto& pb : parts)
    for (const Part& p : pb) vol[p.root] += p.sum;
  out.flip.assign(nf, 0);
  bool any_inward = false;
  for (const auto& [root, v6] : vol) {
    out.volume += std::fabs(v6 / 6.0);
    any_inward = any_inward || v6 < 0;
  }
  if (any_inward)
    parallel_blocks(nf, 16384, [&](std::size_t lo, std::size_t hi) {
      for (std::size_t f = lo; f < hi; ++f) out.flip[f] = vol.at(find_root(parent, static_cast<uint32_t>(f))) < 0 ? 1 : 0;
    });
  for (uint8_t f : out.flip) out.flipped_faces += f;
  return out;
}

}  // namespace

Orientation orient_consistently(const MeshView& m, const CornerTable& ct, const VertexCorners& vc) {
  const std::size_t nf = m.num_faces();
  if (std::all_of(ct.edge_status.begin(), ct.edge_status.end(), [](EdgeStatus e) { return e == EdgeStatus::manifold; }))
    return orient_manifold(m, ct);
  Orientation out;
  out.flip.assign(nf, 0);
  std::vector<uint8_t> seen(nf, 0);
  std::vector<uint32_t> queue, component;
  const auto o = face_bounding_box(m).centre();
  for (std::size_t seed = 0; seed < nf; ++seed) {
    if (seen[seed]) continue;
    seen[seed] = 1;
    queue.assign(1, static_cast<uint32_t>(seed));
    component.clear();
    bool has_border = false;
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const uint32_t f = queue[head];
      component.push_back(f);
      for (uint32_t k = 0; k < 3; ++k) {
        const uint32_t e = 3 * f + k;
        if (ct.edge_status[e] == EdgeStatus::border || ct.edge_status[e] == EdgeStatus::non_manifold) has_border = true;
        bool same = false;
        const uint32_t q = partner(m, ct, vc, e, same);
        if (q == kNoCorner) continue;
        const uint32_t g = face_of(q);
        const uint8_t want = static_cast<uint8_t>(out.flip[f] ^ (same ? 1 : 0));
        if (!seen[g]) {
          seen[g] = 1;
          out.flip[g] = want;
          queue.push_back(g);
        } else if (out.flip[g] != want && f < g) {
          ++out.conflicts;
        }
      }
    }
    // Signed volume of the component as oriented; a closed component pointing inward is
    // reversed as a whole.
    double vol = 0;
    for (uint32_t f : component) vol += out.flip[f] ? -volume6(m, f, o) : volume6(m, f, o);
    vol /= 6.0;
    if (!has_border && vol < 0) {
      for (uint32_t f : component) out.flip[f] ^= 1;
      vol = -vol;
    }
    out.volume += vol;
  }
  for (uint8_t f : out.flip) out.flipped_faces += f;
  return out;
}

}  // namespace lode::kernels
