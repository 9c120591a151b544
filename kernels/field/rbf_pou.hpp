// Radial basis function interpolation of scattered constraint values (Zhong et al. 2022,
// "Feature snapping and boundary clipping of orebody models", section 3.1, equations 1-5:
// s(x) = sum_i gamma_i phi(|x - x_i|) + h(x) with a linear polynomial h and the orthogonality
// condition H^T gamma = 0, solved as the saddle-point system of eq. 3), made near-linear in the
// number of constraints by a partition of unity of local fits (Wendland, "Fast evaluation of
// radial basis functions: methods based on partition of unity", 2002; Ohtake et al., "Multi-level
// partition of unity implicits", 2003):
//
//   - an octree splits the constraint centres until a leaf holds at most `leaf_points`;
//   - every non-empty leaf is a patch: a ball around the leaf's centre, of radius
//     max(overlap x half diagonal, half diagonal + margin), grown by 1.25x until it holds at
//     least `min_points` centres that are not (nearly) coplanar (section loops are planar: a
//     patch must reach another section to say anything between them); balls that grow past
//     `max_points` centres keep an evenly strided subset;
//   - each patch solves eq. 3 densely (Eigen, partial-pivot LU) in coordinates normalised by its
//     radius, with phi(r) = r^3 (triharmonic spline, conditionally positive definite of order 2,
//     so the linear term of eq. 5 makes the system non-singular for non-coplanar centres; the
//     polynomial drops the principal directions the centres do not span);
//   - the field is sum_j w_j(x) s_j(x) / sum_j w_j(x) with the compactly supported Wendland
//     weight w(t) = (1 - t)^4 (4 t + 1), t = |x - c_j| / R_j.
//
// Building fits the patches in parallel; each fit depends only on its own centres and values, and
// every evaluation sums its patches in patch order, so the field is the same bits for any number
// of threads. Points covered by no patch read as +infinity (outside).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace lode::kernels {

struct RbfPouParams {
  uint32_t leaf_points = 40;   ///< octree leaf capacity (centres)
  uint32_t min_points = 20;    ///< fewest centres a patch fits
  uint32_t max_points = 320;   ///< most centres a patch fits (larger balls are strided)
  double overlap = 1.5;        ///< ball radius / leaf half diagonal
  double margin = 0;           ///< least distance the ball reaches beyond its leaf (model units)
  double min_spread = 0.08;    ///< least sqrt(smallest / largest) principal variance of a patch's centres
};

struct RbfPouStats {
  std::size_t centres = 0, patches = 0, octree_leaves = 0, grown_patches = 0, strided_patches = 0;
  std::size_t largest_patch = 0;
  std::size_t lu_fallbacks = 0;  ///< patches whose null-space Cholesky failed and took the LU
  double mean_patch = 0;
};

class RbfPou {
 public:
  /// Centres (local coordinates, distinct) and their values. Precondition (assert): equal sizes.
  RbfPou(std::span<const double> x, std::span<const double> y, std::span<const double> z, std::span<const double> value,
         const RbfPouParams& params = {});

  /// out[i] = field at (x[i], y[i], z[i]); safe to call from several threads at once.
  void evaluate(std::span<const double> x, std::span<const double> y, std::span<const double> z, std::span<double> out) const;
  [[nodiscard]] double evaluate(double x, double y, double z) const;

  [[nodiscard]] const RbfPouStats& stats() const noexcept { return stats_; }

 private:
  struct Patch {
    double cx, cy, cz, radius;    // ball (local coordinates)
    uint32_t begin, end;          // into the centre/coefficient arrays below
    double poly[4];               // constant, then the coefficients along axis[0..2]
    double axis[3][3];            // polynomial directions (zero rows are dropped directions)
  };
  std::vector<Patch> patches_;
  std::vector<double> px_, py_, pz_, gamma_;  // per patch: normalised centres, coefficients
  // Lookup: a uniform grid of patch lists plus the balls too big for it.
  double gx0_ = 0, gy0_ = 0, gz0_ = 0, gh_ = 1;
  int gnx_ = 0, gny_ = 0, gnz_ = 0;
  std::vector<uint32_t> cell_start_, cell_patches_, big_;
  RbfPouStats stats_;
};

}  // namespace lode::kernels
