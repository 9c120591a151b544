// A fandisk-like CAD test part (see test_support.hpp): sharp creases and corners between
// smooth curved faces, the case of issue 24 that a cube (flat faces only) and the lens (no
// creases) leave out.
#include <cmath>
#include <vector>

#include "test_support.hpp"

namespace lode::test {

Mesh make_cad_part(double step) {
  const double x0 = 500000.25, y0 = 7000000.5, z0 = 100, pi = 3.14159265358979323846;
  // The profile, counter-clockwise: straight sides, then a concave arc of radius 57.04 from
  // (70, 60) to (0, 60) dipping to y = 48 (sagitta 12 on a chord of 70).
  std::vector<double> px, py;
  auto line = [&](double ax, double ay, double bx, double by) {
    const int n = std::max(1, static_cast<int>(std::ceil(std::hypot(bx - ax, by - ay) / step)));
    for (int i = 0; i < n; ++i) px.push_back(ax + (bx - ax) * i / n), py.push_back(ay + (by - ay) * i / n);
  };
  line(0, 0, 100, 0);
  line(100, 0, 100, 45);
  line(100, 45, 70, 60);
  {
    const double half = 35, sag = 12, r = (half * half + sag * sag) / (2 * sag);
    const double cx = 35, cy = 48 + r, a0 = std::asin(half / r);  // centre above the chord
    const int n = static_cast<int>(std::ceil(2 * a0 * r / step));
    // From (70, 60) (angle -pi/2 + a0 from the centre) to (0, 60) (-pi/2 - a0), clockwise
    // about the centre: the arc bulges into the part.
    px.push_back(70), py.push_back(60);  // the corner exactly
    for (int i = 1; i < n; ++i) {
      const double t = -pi / 2 + a0 - 2 * a0 * i / n;
      px.push_back(cx + r * std::cos(t)), py.push_back(cy + r * std::sin(t));
    }
  }
  line(0, 60, 0, 0);
  const auto nb = static_cast<uint32_t>(px.size());
  auto top = [&](double x, double y) { return 40 + 8 * std::cos(pi * (x - 50) / 100) + 3 * std::sin(pi * y / 60); };
  // Caps: rings scaled about a point the profile is star-shaped from, `rings` of them.
  const double sx = 40, sy = 15;
  double reach = 0;
  for (uint32_t j = 0; j < nb; ++j) reach = std::max(reach, std::hypot(px[j] - sx, py[j] - sy));
  const auto rings = static_cast<uint32_t>(std::ceil(reach / step));
  double hmin = 1e300;
  for (uint32_t j = 0; j < nb; ++j) hmin = std::min(hmin, top(px[j], py[j]));
  const auto rows = static_cast<uint32_t>(std::ceil(hmin / step));
  Mesh m;
  // Vertices: bottom centre, bottom rings 1..rings, top centre, top rings 1..rings, then the
  // walls' inner rows 1..rows-1 (row 0 is the bottom's outer ring, row `rows` the top's).
  auto cap = [&](bool up) {
    const double zc = up ? top(sx, sy) : 0;
    m.add_vertex(x0 + sx, y0 + sy, z0 + zc);
    for (uint32_t i = 1; i <= rings; ++i)
      for (uint32_t j = 0; j < nb; ++j) {
        const double s = static_cast<double>(i) / rings, x = sx + s * (px[j] - sx), y = sy + s * (py[j] - sy);
        m.add_vertex(x0 + x, y0 + y, z0 + (up ? top(x, y) : 0));
      }
  };
  cap(false);
  cap(true);
  const uint32_t per_cap = 1 + rings * nb, wall0 = 2 * per_cap;
  for (uint32_t r = 1; r < rows; ++r)
    for (uint32_t j = 0; j < nb; ++j)
      m.add_vertex(x0 + px[j], y0 + py[j], z0 + top(px[j], py[j]) * r / rows);
  auto ring = [&](uint32_t capi, uint32_t i, uint32_t j) { return capi * per_cap + 1 + (i - 1) * nb + j % nb; };
  auto wall = [&](uint32_t r, uint32_t j) {
    if (r == 0) return ring(0, rings, j);
    if (r == rows) return ring(1, rings, j);
    return wall0 + (r - 1) * nb + j % nb;
  };
  for (uint32_t capi = 0; capi < 2; ++capi) {
    const bool up = capi == 1;
    auto face = [&](uint32_t a, uint32_t b, uint32_t c) { up ? m.add_face(a, b, c) : m.add_face(a, c, b); };
    for (uint32_t j = 0; j < nb; ++j) face(capi * per_cap, ring(capi, 1, j), ring(capi, 1, j + 1));
    for (uint32_t i = 1; i < rings; ++i)
      for (uint32_t j = 0; j < nb; ++j) {
        face(ring(capi, i, j), ring(capi, i + 1, j), ring(capi, i + 1, j + 1));
        face(ring(capi, i, j), ring(capi, i + 1, j + 1), ring(capi, i, j + 1));
      }
  }
  for (uint32_t r = 0; r < rows; ++r)
    for (uint32_t j = 0; j < nb; ++j) {
      m.add_face(wall(r, j), wall(r, j + 1), wall(r + 1, j + 1));
      m.add_face(wall(r, j), wall(r + 1, j + 1), wall(r + 1, j));
    }
  return m;
}

}  // namespace lode::test
