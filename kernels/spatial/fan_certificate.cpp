// The fan certificate; see fan_certificate.hpp for what it proves and why.
#include "kernels/spatial/fan_certificate.hpp"

#include <cmath>
#include <span>

#include "kernels/geometry/predicates.hpp"

namespace lode::kernels {

bool fan_certified(const MeshView& m, uint32_t s, const uint32_t* na, const uint32_t* nb, uint32_t k) noexcept {
  if (k < 3 || k > kMaxCertifiedFan) return false;
  // One closed cycle of distinct neighbours: each a once, each b once, {a} = {b}.
  for (uint32_t i = 0; i < k; ++i) {
    if (na[i] == s || nb[i] == s || na[i] == nb[i]) return false;
    uint32_t as_b = 0;
    for (uint32_t j = 0; j < k; ++j) {
      if (j != i && na[j] == na[i]) return false;
      as_b += nb[j] == na[i] ? 1 : 0;
    }
    if (as_b != 1) return false;
  }
  // The axis to drop: the largest component of the summed normal (any choice is exact; this
  // one makes the projection least likely to be degenerate).
  const double sx = m.x[s], sy = m.y[s], sz = m.z[s];
  double n[3] = {0, 0, 0};
  for (uint32_t i = 0; i < k; ++i) {
    const double a[3] = {m.x[na[i]] - sx, m.y[na[i]] - sy, m.z[na[i]] - sz};
    const double b[3] = {m.x[nb[i]] - sx, m.y[nb[i]] - sy, m.z[nb[i]] - sz};
    n[0] += a[1] * b[2] - a[2] * b[1];
    n[1] += a[2] * b[0] - a[0] * b[2];
    n[2] += a[0] * b[1] - a[1] * b[0];
  }
  const int d = std::fabs(n[0]) >= std::fabs(n[1]) ? (std::fabs(n[0]) >= std::fabs(n[2]) ? 0 : 2)
                                                    : (std::fabs(n[1]) >= std::fabs(n[2]) ? 1 : 2);
  const std::span<const double> cu = d == 0 ? m.y : (d == 1 ? m.z : m.x);
  const std::span<const double> cv = d == 0 ? m.z : (d == 1 ? m.x : m.y);
  const double su = cu[s], sv = cv[s];
  int sign = 0;
  uint32_t cover = 0;
  for (uint32_t i = 0; i < k; ++i) {
    const int o = orient2d(su, sv, cu[na[i]], cv[na[i]], cu[nb[i]], cv[nb[i]]);
    if (o == 0 || (sign != 0 && o != sign)) return false;
    sign = o;
    // The counter-clockwise sector from p to q (less than a half turn) holds the ray from s
    // along +u, half-open at q, when p is on or below the line v = sv and q strictly above it.
    const uint32_t p = o > 0 ? na[i] : nb[i], q = o > 0 ? nb[i] : na[i];
    cover += cv[p] <= sv && cv[q] > sv ? 1 : 0;
  }
  return cover == 1;
}

}  // namespace lode::kernels
