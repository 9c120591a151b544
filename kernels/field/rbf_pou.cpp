// Partition-of-unity RBF interpolation; see rbf_pou.hpp (Zhong et al. 2022 eqs. 1-5, Wendland 2002).
#include "kernels/field/rbf_pou.hpp"

#include <Eigen/Dense>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>

namespace lode::kernels {
namespace {

struct Node {
  double cx, cy, cz, half;
  uint32_t begin, end;
  int32_t child = -1;  // first of 8 consecutive children, -1 for a leaf
};

struct Octree {
  std::vector<Node> nodes;
  std::vector<uint32_t> perm;  // centre ids, grouped by node
  std::span<const double> x, y, z;

  // Appends to `out` the ids of the centres within `r` of (qx, qy, qz), in ascending order.
  void ball(double qx, double qy, double qz, double r, std::vector<uint32_t>& out) const {
    out.clear();
    const double r2 = r * r;
    std::vector<uint32_t> stack{0};
    while (!stack.empty()) {
      const Node& n = nodes[stack.back()];
      stack.pop_back();
      // Distance from the query to the node's cube.
      const double dx = std::max(0.0, std::fabs(qx - n.cx) - n.half), dy = std::max(0.0, std::fabs(qy - n.cy) - n.half),
                   dz = std::max(0.0, std::fabs(qz - n.cz) - n.half);
      if (dx * dx + dy * dy + dz * dz > r2) continue;
      if (n.child < 0) {
        for (uint32_t i = n.begin; i < n.end; ++i) {
          const uint32_t p = perm[i];
          const double ex = x[p] - qx, ey = y[p] - qy, ez = z[p] - qz;
          if (ex * ex + ey * ey + ez * ez <= r2) out.push_back(p);
        }
      } else {
        for (int k = 0; k < 8; ++k) stack.push_back(static_cast<uint32_t>(n.child + k));
      }
    }
    std::sort(out.begin(), out.end());
  }
};

Octree build_octree(std::span<const double> x, std::span<const double> y, std::span<const double> z, uint32_t capacity) {
  Octree t;
  t.x = x, t.y = y, t.z = z;
  const std::size_t n = x.size();
  t.perm.resize(n);
  for (uint32_t i = 0; i < n; ++i) t.perm[i] = i;
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (std::size_t i = 0; i < n; ++i) {
    lo[0] = std::min(lo[0], x[i]), hi[0] = std::max(hi[0], x[i]);
    lo[1] = std::min(lo[1], y[i]), hi[1] = std::max(hi[1], y[i]);
    lo[2] = std::min(lo[2], z[i]), hi[2] = std::max(hi[2], z[i]);
  }
  const double half = 0.5 * std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1e-9}) * 1.001;
  t.nodes.push_back({0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2]), half, 0, static_cast<uint32_t>(n), -1});
  std::vector<uint32_t> scratch;
  for (std::size_t ni = 0; ni < t.nodes.size(); ++ni) {
    const Node nd = t.nodes[ni];
    if (nd.end - nd.begin <= capacity || nd.half < 1e-9 * half) continue;
    // Counting sort of the node's centres by octant.
    std::array<uint32_t, 9> count{};
    auto octant = [&](uint32_t p) {
      return (x[p] >= nd.cx ? 1 : 0) | (y[p] >= nd.cy ? 2 : 0) | (z[p] >= nd.cz ? 4 : 0);
    };
    for (uint32_t i = nd.begin; i < nd.end; ++i) ++count[octant(t.perm[i]) + 1];
    for (int k = 0; k < 8; ++k) count[k + 1] += count[k];
    scratch.assign(nd.end - nd.begin, 0);
    std::array<uint32_t, 9> fill = count;
    for (uint32_t i = nd.begin; i < nd.end; ++i) scratch[fill[octant(t.perm[i])]++] = t.perm[i];
    std::copy(scratch.begin(), scratch.end(), t.perm.begin() + nd.begin);
    t.nodes[ni].child = static_cast<int32_t>(t.nodes.size());
    const double h = 0.5 * nd.half;
    for (int k = 0; k < 8; ++k)
      t.nodes.push_back({nd.cx + ((k & 1) ? h : -h), nd.cy + ((k & 2) ? h : -h), nd.cz + ((k & 4) ? h : -h), h,
                         nd.begin + count[k], nd.begin + count[k + 1], -1});
  }
  return t;
}

// Principal variances (ascending) and axes (columns) of a point set.
struct Spread {
  Eigen::Vector3d mean, var;
  Eigen::Matrix3d axes;
};
Spread spread(std::span<const double> x, std::span<const double> y, std::span<const double> z, const std::vector<uint32_t>& ids) {
  Spread s;
  s.mean.setZero();
  for (uint32_t i : ids) s.mean += Eigen::Vector3d(x[i], y[i], z[i]);
  s.mean /= static_cast<double>(std::max<std::size_t>(ids.size(), 1));
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  for (uint32_t i : ids) {
    const Eigen::Vector3d d = Eigen::Vector3d(x[i], y[i], z[i]) - s.mean;
    c += d * d.transpose();
  }
  c /= static_cast<double>(std::max<std::size_t>(ids.size(), 1));
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(c);
  s.var = es.eigenvalues().cwiseMax(0.0);
  s.axes = es.eigenvectors();
  return s;
}

inline double cube_dist(double dx, double dy, double dz) {
  const double d2 = dx * dx + dy * dy + dz * dz;
  return d2 * std::sqrt(d2);
}

inline double wendland(double t) {
  const double u = 1 - t;
  const double u2 = u * u;
  return u2 * u2 * (4 * t + 1);
}

}  // namespace

RbfPou::RbfPou(std::span<const double> x, std::span<const double> y, std::span<const double> z, std::span<const double> value,
               const RbfPouParams& p) {
  assert(x.size() == y.size() && x.size() == z.size() && x.size() == value.size());
  const std::size_t n = x.size();
  stats_.centres = n;
  if (n == 0) return;
  const Octree tree = build_octree(x, y, z, std::max<uint32_t>(p.leaf_points, 1));
  const double domain = 2 * tree.nodes[0].half * std::sqrt(3.0);

  std::vector<uint32_t> leaves;
  for (uint32_t i = 0; i < tree.nodes.size(); ++i)
    if (tree.nodes[i].child < 0) {
      ++stats_.octree_leaves;
      if (tree.nodes[i].end > tree.nodes[i].begin) leaves.push_back(i);
    }
  const std::size_t np = leaves.size();

  // 1. Balls and their centres (parallel; each leaf on its own).
  std::vector<std::vector<uint32_t>> members(np);
  std::vector<double> radius(np);
  std::vector<uint8_t> grown(np, 0), strided(np, 0), fallback(np, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, np, 8), [&](const tbb::blocked_range<std::size_t>& r) {
    std::vector<uint32_t> ids;
    for (std::size_t j = r.begin(); j < r.end(); ++j) {
      const Node& nd = tree.nodes[leaves[j]];
      const double hd = nd.half * std::sqrt(3.0);
      double rad = std::max(p.overlap * hd, hd + p.margin);
      for (int step = 0;; ++step) {
        tree.ball(nd.cx, nd.cy, nd.cz, rad, ids);
        bool ok = ids.size() >= p.min_points || ids.size() == n;
        if (ok && ids.size() >= 4) {
          const Spread s = spread(x, y, z, ids);
          ok = s.var[2] > 0 && std::sqrt(s.var[0] / s.var[2]) >= p.min_spread;
        }
        if (ok || rad > 2 * domain || ids.size() == n) break;
        rad *= 1.25;
        grown[j] = 1;
      }
      if (ids.size() > p.max_points) {
        // An even stride through the ball's centres (ascending ids).
        std::vector<uint32_t> keep;
        keep.reserve(p.max_points);
        for (std::size_t k = 0; k < p.max_points; ++k) keep.push_back(ids[k * ids.size() / p.max_points]);
        ids.swap(keep);
        strided[j] = 1;
      }
      members[j] = ids;
      radius[j] = rad;
    }
  });

  // 2. The local fits (eq. 3 in ball-normalised coordinates).
  patches_.resize(np);
  std::vector<std::size_t> offset(np + 1, 0);
  for (std::size_t j = 0; j < np; ++j) offset[j + 1] = offset[j] + members[j].size();
  px_.resize(offset[np]), py_.resize(offset[np]), pz_.resize(offset[np]), gamma_.resize(offset[np]);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, np, 1), [&](const tbb::blocked_range<std::size_t>& r) {
    std::vector<double> phi_buf;
    for (std::size_t j = r.begin(); j < r.end(); ++j) {
      const Node& nd = tree.nodes[leaves[j]];
      Patch& pa = patches_[j];
      pa.cx = nd.cx, pa.cy = nd.cy, pa.cz = nd.cz, pa.radius = radius[j];
      pa.begin = static_cast<uint32_t>(offset[j]), pa.end = static_cast<uint32_t>(offset[j + 1]);
      const auto& ids = members[j];
      const std::size_t m = ids.size();
      const double inv = 1.0 / pa.radius;
      for (std::size_t k = 0; k < m; ++k) {
        px_[pa.begin + k] = (x[ids[k]] - pa.cx) * inv;
        py_[pa.begin + k] = (y[ids[k]] - pa.cy) * inv;
        pz_[pa.begin + k] = (z[ids[k]] - pa.cz) * inv;
      }
      const std::span<const double> qx(px_.data() + pa.begin, m), qy(py_.data() + pa.begin, m), qz(pz_.data() + pa.begin, m);
      std::vector<uint32_t> local(m);
      for (uint32_t k = 0; k < m; ++k) local[k] = k;
      const Spread s = spread(qx, qy, qz, local);
      // Polynomial directions the centres span (eq. 5 in the principal frame).
      int kept = 0;
      for (int a = 0; a < 3; ++a) {
        const bool keep = m >= 4 && std::sqrt(s.var[a]) > 1e-6;
        for (int c = 0; c < 3; ++c) pa.axis[a][c] = keep ? s.axes(c, a) : 0.0;
        if (keep) ++kept;
      }
      const int q = 1 + kept;
      const auto mi = static_cast<Eigen::Index>(m);
      // Phi (eq. 4) in a scratch buffer reused across the range's patches; H (eq. 5) and f.
      phi_buf.resize(m * m);
      Eigen::Map<Eigen::MatrixXd> Phi(phi_buf.data(), mi, mi);
      auto fill_phi = [&] {
        for (Eigen::Index i = 0; i < mi; ++i) {
          Phi(i, i) = 0;
          for (Eigen::Index k = 0; k < i; ++k) Phi(i, k) = Phi(k, i) = cube_dist(qx[i] - qx[k], qy[i] - qy[k], qz[i] - qz[k]);
        }
      };
      fill_phi();
      Eigen::MatrixXd H(mi, q);
      Eigen::VectorXd f(mi);
      for (Eigen::Index i = 0; i < mi; ++i) {
        H(i, 0) = 1;
        int col = 1;
        for (int a = 0; a < 3; ++a) {
          if (pa.axis[a][0] == 0 && pa.axis[a][1] == 0 && pa.axis[a][2] == 0) continue;
          H(i, col++) = qx[i] * pa.axis[a][0] + qy[i] * pa.axis[a][1] + qz[i] * pa.axis[a][2];
        }
        f[i] = value[ids[static_cast<std::size_t>(i)]];
      }
      // Null-space solve: with H = Q [R; 0] (Householder QR), the orthogonality H^T gamma = 0
      // makes gamma = Q [0; g], and g solves (Q^T Phi Q)_22 g = (Q^T f)_2, positive definite for
      // r^3 (conditionally positive definite of order 2): an in-place Cholesky, half the work of
      // an LU of the whole saddle-point matrix (eq. 3). The polynomial coefficients follow from
      // the first q rows. Falls back to LU, then QR, of eq. 3 itself.
      Eigen::VectorXd sol;
      if (mi > q) {
        const Eigen::HouseholderQR<Eigen::MatrixXd> qr(H);
        Phi.applyOnTheLeft(qr.householderQ().adjoint());
        Phi.applyOnTheRight(qr.householderQ());
        Eigen::VectorXd qf = f;
        qf.applyOnTheLeft(qr.householderQ().adjoint());
        const Eigen::Index k = mi - q;
        Eigen::Ref<Eigen::MatrixXd> block = Phi.bottomRightCorner(k, k);
        Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(block);  // in place: block's lower triangle becomes L
        const Eigen::MatrixXd R = qr.matrixQR().topLeftCorner(q, q).triangularView<Eigen::Upper>();
        if (llt.info() == Eigen::Success && std::fabs(R.diagonal().prod()) > 0) {
          Eigen::VectorXd g = Eigen::VectorXd::Zero(mi);
          g.tail(k) = llt.solve(qf.tail(k));
          const Eigen::VectorXd rhs = qf.head(q) - Phi.topRightCorner(q, k) * g.tail(k);
          const Eigen::VectorXd beta = R.triangularView<Eigen::Upper>().solve(rhs);
          g.applyOnTheLeft(qr.householderQ());
          sol.resize(mi + q);
          sol.head(mi) = g, sol.tail(q) = beta;
        }
      }
      if (sol.size() == 0 || !sol.allFinite()) {
        fallback[j] = 1;
        fill_phi();
        Eigen::MatrixXd A = Eigen::MatrixXd::Zero(mi + q, mi + q);
        A.topLeftCorner(mi, mi) = Phi;
        A.topRightCorner(mi, q) = H;
        A.bottomLeftCorner(q, mi) = H.transpose();
        Eigen::VectorXd b = Eigen::VectorXd::Zero(mi + q);
        b.head(mi) = f;
        sol = A.partialPivLu().solve(b);
        if (!sol.allFinite() || (A * sol - b).norm() > 1e-6 * (b.norm() + 1)) sol = A.colPivHouseholderQr().solve(b);
      }
      for (std::size_t k = 0; k < m; ++k) gamma_[pa.begin + k] = sol[static_cast<Eigen::Index>(k)];
      pa.poly[0] = sol[mi];
      int col = 1;
      for (int a = 0; a < 3; ++a) {
        const bool used = !(pa.axis[a][0] == 0 && pa.axis[a][1] == 0 && pa.axis[a][2] == 0);
        pa.poly[a + 1] = used ? sol[mi + col++] : 0.0;
      }
    }
  });
  stats_.patches = np;
  for (std::size_t j = 0; j < np; ++j) {
    stats_.grown_patches += grown[j], stats_.strided_patches += strided[j], stats_.lu_fallbacks += fallback[j];
    stats_.largest_patch = std::max(stats_.largest_patch, members[j].size());
  }
  stats_.mean_patch = np ? static_cast<double>(offset[np]) / static_cast<double>(np) : 0;

  // 3. Lookup grid over the balls: cell side about the median radius, at most 256 cells a side;
  // a ball spanning more than 8^3 cells goes to the list every query checks.
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (const Patch& pa : patches_) {
    const double c[3] = {pa.cx, pa.cy, pa.cz};
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], c[a] - pa.radius), hi[a] = std::max(hi[a], c[a] + pa.radius);
  }
  std::vector<double> radii(radius);
  std::nth_element(radii.begin(), radii.begin() + static_cast<std::ptrdiff_t>(np / 2), radii.end());
  gh_ = radii[np / 2];
  for (int a = 0; a < 3; ++a) gh_ = std::max(gh_, (hi[a] - lo[a]) / 256);
  gx0_ = lo[0], gy0_ = lo[1], gz0_ = lo[2];
  gnx_ = std::max(1, static_cast<int>(std::ceil((hi[0] - lo[0]) / gh_)));
  gny_ = std::max(1, static_cast<int>(std::ceil((hi[1] - lo[1]) / gh_)));
  gnz_ = std::max(1, static_cast<int>(std::ceil((hi[2] - lo[2]) / gh_)));
  const std::size_t ncells = static_cast<std::size_t>(gnx_) * gny_ * gnz_;
  auto range = [&](const Patch& pa, int r[6]) {
    auto cl = [](double v, int nmax) { return std::clamp(static_cast<int>(std::floor(v)), 0, nmax - 1); };
    r[0] = cl((pa.cx - pa.radius - gx0_) / gh_, gnx_), r[1] = cl((pa.cx + pa.radius - gx0_) / gh_, gnx_);
    r[2] = cl((pa.cy - pa.radius - gy0_) / gh_, gny_), r[3] = cl((pa.cy + pa.radius - gy0_) / gh_, gny_);
    r[4] = cl((pa.cz - pa.radius - gz0_) / gh_, gnz_), r[5] = cl((pa.cz + pa.radius - gz0_) / gh_, gnz_);
    return static_cast<std::size_t>(r[1] - r[0] + 1) * (r[3] - r[2] + 1) * (r[5] - r[4] + 1);
  };
  cell_start_.assign(ncells + 1, 0);
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<uint32_t> fill;
    if (pass == 1) {
      for (std::size_t c = 0; c < ncells; ++c) cell_start_[c + 1] += cell_start_[c];
      cell_patches_.resize(cell_start_[ncells]);
      fill.assign(cell_start_.begin(), cell_start_.end() - 1);
    }
    for (uint32_t j = 0; j < np; ++j) {
      int r[6];
      if (range(patches_[j], r) > 512) {
        if (pass == 0) big_.push_back(j);
        continue;
      }
      for (int k = r[4]; k <= r[5]; ++k)
        for (int jj = r[2]; jj <= r[3]; ++jj)
          for (int i = r[0]; i <= r[1]; ++i) {
            const std::size_t c = (static_cast<std::size_t>(k) * gny_ + jj) * gnx_ + i;
            if (pass == 0) ++cell_start_[c + 1];
            else cell_patches_[fill[c]++] = j;
          }
    }
  }
}

double RbfPou::evaluate(double x, double y, double z) const {
  double sw = 0, sv = 0;
  auto add = [&](uint32_t j) {
    const Patch& pa = patches_[j];
    const double dx = x - pa.cx, dy = y - pa.cy, dz = z - pa.cz;
    const double d2 = dx * dx + dy * dy + dz * dz;
    if (d2 >= pa.radius * pa.radius) return;
    const double inv = 1.0 / pa.radius;
    const double t = std::sqrt(d2) * inv;
    const double w = wendland(t);
    const double qx = dx * inv, qy = dy * inv, qz = dz * inv;
    double s = pa.poly[0];
    for (int a = 0; a < 3; ++a) s += pa.poly[a + 1] * (qx * pa.axis[a][0] + qy * pa.axis[a][1] + qz * pa.axis[a][2]);
    const double* X = px_.data() + pa.begin;
    const double* Y = py_.data() + pa.begin;
    const double* Z = pz_.data() + pa.begin;
    const double* G = gamma_.data() + pa.begin;
    const uint32_t m = pa.end - pa.begin;
    // Four partial sums in a fixed order (the same bits on every thread; lets the compiler use
    // vector lanes without reassociating).
    double acc4[4] = {0, 0, 0, 0};
    uint32_t k = 0;
    for (; k + 4 <= m; k += 4)
      for (uint32_t l = 0; l < 4; ++l) acc4[l] += G[k + l] * cube_dist(qx - X[k + l], qy - Y[k + l], qz - Z[k + l]);
    double acc = (acc4[0] + acc4[1]) + (acc4[2] + acc4[3]);
    for (; k < m; ++k) acc += G[k] * cube_dist(qx - X[k], qy - Y[k], qz - Z[k]);
    sw += w, sv += w * (s + acc);
  };
  const int i = static_cast<int>(std::floor((x - gx0_) / gh_)), j = static_cast<int>(std::floor((y - gy0_) / gh_)),
            k = static_cast<int>(std::floor((z - gz0_) / gh_));
  if (i >= 0 && j >= 0 && k >= 0 && i < gnx_ && j < gny_ && k < gnz_) {
    const std::size_t c = (static_cast<std::size_t>(k) * gny_ + j) * gnx_ + i;
    for (uint32_t e = cell_start_[c]; e < cell_start_[c + 1]; ++e) add(cell_patches_[e]);
  }
  for (uint32_t b : big_) add(b);
  return sw > 0 ? sv / sw : std::numeric_limits<double>::infinity();
}

void RbfPou::evaluate(std::span<const double> x, std::span<const double> y, std::span<const double> z, std::span<double> out) const {
  for (std::size_t i = 0; i < x.size(); ++i) out[i] = evaluate(x[i], y[i], z[i]);
}

}  // namespace lode::kernels
