// The geometry the view draws besides the coloured mesh: the ghost (old faces the new mesh does
// not share, vertex-clustered on a uniform grid when there are too many: Rossignac & Borrel,
// "Multi-resolution 3D approximations for rendering complex scenes", 1993), the outline of the
// moved region (edges between faces with and without a moved vertex), and base64.
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "engine/src/view_internal.hpp"
#include "kernels/topology/corner_table.hpp"

namespace lode::view_detail {

namespace {

// The faces `keep` of `m` with only the vertices they use, in face order (deterministic).
Mesh compact(const Mesh& m, const std::vector<uint32_t>& keep) {
  Mesh out;
  std::vector<uint32_t> remap(m.num_vertices(), kernels::kNoVertex);
  out.tri.reserve(3 * keep.size());
  for (const uint32_t f : keep)
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = m.tri[3 * f + k];
      if (remap[v] == kernels::kNoVertex) {
        remap[v] = static_cast<uint32_t>(out.num_vertices());
        out.add_vertex(m.x[v], m.y[v], m.z[v]);
      }
      out.tri.push_back(remap[v]);
    }
  return out;
}

// One clustering pass at cell size `cell`: every vertex goes to the mean of its cell; faces
// with two corners in one cell vanish, repeated faces (the same cells in any rotation) are kept
// once.
Mesh cluster(const Mesh& m, double cell) {
  const std::size_t nv = m.num_vertices();
  double lo[3] = {std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
                  std::numeric_limits<double>::max()};
  for (std::size_t v = 0; v < nv; ++v)
    lo[0] = std::min(lo[0], m.x[v]), lo[1] = std::min(lo[1], m.y[v]), lo[2] = std::min(lo[2], m.z[v]);
  std::vector<std::pair<uint64_t, uint32_t>> key(nv);
  for (std::size_t v = 0; v < nv; ++v) {
    const auto q = [&](double p, double l) {
      return std::min<uint64_t>(static_cast<uint64_t>(std::floor((p - l) / cell)), (1u << 21) - 1);
    };
    key[v] = {q(m.x[v], lo[0]) << 42 | q(m.y[v], lo[1]) << 21 | q(m.z[v], lo[2]), static_cast<uint32_t>(v)};
  }
  tbb::parallel_sort(key.begin(), key.end());
  Mesh out;
  std::vector<uint32_t> cell_of(nv);
  std::vector<double> count;
  for (std::size_t i = 0; i < nv; ++i) {
    if (i == 0 || key[i].first != key[i - 1].first) {
      out.add_vertex(0, 0, 0);
      count.push_back(0);
    }
    const uint32_t c = static_cast<uint32_t>(out.num_vertices() - 1), v = key[i].second;
    cell_of[v] = c;
    out.x[c] += m.x[v], out.y[c] += m.y[v], out.z[c] += m.z[v];
    count[c] += 1;
  }
  for (std::size_t c = 0; c < out.num_vertices(); ++c) out.x[c] /= count[c], out.y[c] /= count[c], out.z[c] /= count[c];
  std::vector<std::array<uint32_t, 3>> faces;
  faces.reserve(m.num_faces());
  for (std::size_t f = 0; f < m.num_faces(); ++f) {
    std::array<uint32_t, 3> t = {cell_of[m.tri[3 * f]], cell_of[m.tri[3 * f + 1]], cell_of[m.tri[3 * f + 2]]};
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
    std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
    faces.push_back(t);
  }
  tbb::parallel_sort(faces.begin(), faces.end());
  faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
  out.tri.reserve(3 * faces.size());
  for (const auto& t : faces) out.add_face(t[0], t[1], t[2]);
  return out;
}

}  // namespace

Ghost build_ghost(const Mesh& before, const std::vector<uint32_t>& keep, std::size_t max_faces) {
  Ghost g;
  g.mesh = compact(before, keep);
  if (keep.size() <= max_faces || max_faces == 0) return g;
  // Start at the cell that leaves about max_faces faces on a surface (faces ~ 2 area / cell^2),
  // then grow it until the count fits.
  double area = 0;
  const Mesh& m = g.mesh;
  for (std::size_t f = 0; f < m.num_faces(); ++f) {
    const uint32_t a = m.tri[3 * f], b = m.tri[3 * f + 1], c = m.tri[3 * f + 2];
    const double ux = m.x[b] - m.x[a], uy = m.y[b] - m.y[a], uz = m.z[b] - m.z[a];
    const double wx = m.x[c] - m.x[a], wy = m.y[c] - m.y[a], wz = m.z[c] - m.z[a];
    const double cx = uy * wz - uz * wy, cy = uz * wx - ux * wz, cz = ux * wy - uy * wx;
    area += 0.5 * std::sqrt(cx * cx + cy * cy + cz * cz);
  }
  double cell = std::sqrt(2.0 * std::max(area, 1e-300) / static_cast<double>(max_faces));
  for (int pass = 0; pass < 40; ++pass, cell *= 1.25) {
    Mesh c = cluster(m, cell);
    if (c.num_faces() <= max_faces) {
      g.mesh = std::move(c);
      g.decimated = true;
      return g;
    }
  }
  g.mesh = Mesh{};  // never reached for finite input: a huge cell leaves no face
  g.decimated = true;
  return g;
}

std::vector<double> moved_outline(const Mesh& after, const std::vector<uint8_t>& moved) {
  const std::size_t nf = after.num_faces();
  std::vector<uint8_t> in(nf, 0);
  bool any = false;
  for (std::size_t f = 0; f < nf; ++f) {
    in[f] = moved[after.tri[3 * f]] | moved[after.tri[3 * f + 1]] | moved[after.tri[3 * f + 2]];
    any |= in[f] != 0;
  }
  std::vector<double> seg;
  if (!any) return seg;
  const kernels::CornerTable ct = kernels::build_corner_table(after.tri, after.num_vertices());
  for (std::size_t f = 0; f < nf; ++f) {
    if (!in[f]) continue;
    for (uint32_t k = 0; k < 3; ++k) {
      // The edge opposite corner c runs from next(c) to prev(c).
      const uint32_t c = static_cast<uint32_t>(3 * f + k), o = ct.opp[c];
      if (o != kernels::kNoCorner && in[o / 3]) continue;
      const uint32_t a = after.tri[3 * f + (k + 1) % 3], b = after.tri[3 * f + (k + 2) % 3];
      seg.insert(seg.end(), {after.x[a], after.y[a], after.z[a], after.x[b], after.y[b], after.z[b]});
    }
  }
  return seg;
}

std::string base64(std::string_view bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.resize((bytes.size() + 2) / 3 * 4);
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());
  const std::size_t n = bytes.size(), full = n / 3 * 3;
  char* o = out.data();
  for (std::size_t i = 0; i < full; i += 3, o += 4) {
    const uint32_t v = uint32_t{p[i]} << 16 | uint32_t{p[i + 1]} << 8 | p[i + 2];
    o[0] = kAlphabet[v >> 18], o[1] = kAlphabet[(v >> 12) & 63], o[2] = kAlphabet[(v >> 6) & 63], o[3] = kAlphabet[v & 63];
  }
  if (n - full == 1) {
    const uint32_t v = uint32_t{p[full]} << 16;
    o[0] = kAlphabet[v >> 18], o[1] = kAlphabet[(v >> 12) & 63], o[2] = '=', o[3] = '=';
  } else if (n - full == 2) {
    const uint32_t v = uint32_t{p[full]} << 16 | uint32_t{p[full + 1]} << 8;
    o[0] = kAlphabet[v >> 18], o[1] = kAlphabet[(v >> 12) & 63], o[2] = kAlphabet[(v >> 6) & 63], o[3] = '=';
  }
  return out;
}

}  // namespace lode::view_detail
