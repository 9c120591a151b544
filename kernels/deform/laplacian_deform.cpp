// Assembly and solve of the constrained Laplacian / bi-Laplacian deformation; see
// laplacian_deform.hpp.
#include "kernels/deform/laplacian_deform.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "kernels/core/index_scratch.hpp"
#include "kernels/core/parallel.hpp"
#include "kernels/topology/neighbourhood.hpp"

namespace lode::kernels {
namespace {

constexpr double kMinCot = 1e-2;
constexpr double kMaxCot = 1e2;

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

struct Neighbour {
  uint32_t v;
  double w;
};

double cot_at(const MeshView& m, uint32_t apex, uint32_t a, uint32_t b) {
  const double ux = m.x[a] - m.x[apex], uy = m.y[a] - m.y[apex], uz = m.z[a] - m.z[apex];
  const double vx = m.x[b] - m.x[apex], vy = m.y[b] - m.y[apex], vz = m.z[b] - m.z[apex];
  const double d = ux * vx + uy * vy + uz * vz;
  const double cx = uy * vz - uz * vy, cy = uz * vx - ux * vz, cz = ux * vy - uy * vx;
  const double s = std::sqrt(cx * cx + cy * cy + cz * cz);
  if (!(s > 0)) return d >= 0 ? kMaxCot : -kMaxCot;
  return d / s;
}

// Edge weights of vertex i to each neighbour, in fan order. Each face around i contributes
// half the cotangent of its angle opposite each of i's two edges in it.
void vertex_weights(const MeshView& m, const CornerTable& ct, uint32_t i, LaplacianWeights kind,
                    std::vector<Neighbour>& out) {
  out.clear();
  auto add = [&](uint32_t j, double w) {
    for (Neighbour& n : out)
      if (n.v == j) {
        n.w += w;
        return;
      }
    out.push_back({j, w});
  };
  for_each_fan_corner(ct, i, [&](uint32_t c) {
    const uint32_t j = m.tri[next_corner(c)], k = m.tri[prev_corner(c)];
    if (kind == LaplacianWeights::uniform) {
      add(j, 0.5);
      add(k, 0.5);
    } else {
      add(j, 0.5 * cot_at(m, k, i, j));
      add(k, 0.5 * cot_at(m, j, i, k));
    }
  });
  for (Neighbour& n : out) n.w = kind == LaplacianWeights::uniform ? 1.0 : std::clamp(n.w, kMinCot, kMaxCot);
}

struct UnionFind {
  std::vector<uint32_t> p;
  explicit UnionFind(std::size_t n) : p(n) { std::iota(p.begin(), p.end(), 0u); }
  uint32_t find(uint32_t x) {
    while (p[x] != x) x = p[x] = p[p[x]];
    return x;
  }
  void unite(uint32_t a, uint32_t b) {
    a = find(a), b = find(b);
    if (a != b) p[std::max(a, b)] = std::min(a, b);
  }
};

}  // namespace

DeformStats deform_roi(const MeshView& m, const CornerTable& ct, std::span<const uint32_t> roi,
                       const IndexScratch& target, std::span<const double> ux, std::span<const double> uy,
                       std::span<const double> uz, std::span<double> out_u, const DeformParams& params,
                       DeformScratch* scratch) {
  DeformScratch local;
  DeformScratch& sc = scratch ? *scratch : local;
  sc.free_id.ensure(m.num_vertices());
  sc.roi_slot.ensure(m.num_vertices());
  sc.row_id.ensure(m.num_vertices());
  // Whatever happens below, the scratch is handed back clean.
  struct Reset {
    DeformScratch& s;
    ~Reset() {
      s.free_id.reset();
      s.roi_slot.reset();
      s.row_id.reset();
    }
  } reset{sc};
  auto target_index = [&](uint32_t v) { return target.get(v); };
  DeformStats st;
  const auto t0 = Clock::now();
  const std::size_t nv = m.num_vertices();
  const bool bilap = params.energy == DeformEnergy::bilaplacian;

  // Free vertices in ROI order, and each vertex's slot in `roi` (for writing results).
  (void)nv;
  struct Ids {
    IndexScratch& s;
    uint32_t operator[](uint32_t v) const { return s.get(v); }
  };
  const Ids free_id{sc.free_id}, roi_slot{sc.roi_slot}, row_id{sc.row_id};
  std::vector<uint32_t> free;
  for (std::size_t s = 0; s < roi.size(); ++s) {
    const uint32_t v = roi[s];
    sc.roi_slot.set(v, static_cast<uint32_t>(s));
    if (target_index(v) == kNoVertex) {
      sc.free_id.set(v, static_cast<uint32_t>(free.size()));
      free.push_back(v);
    } else {
      ++st.constrained_vertices;
      out_u[3 * s] = ux[target_index(v)];
      out_u[3 * s + 1] = uy[target_index(v)];
      out_u[3 * s + 2] = uz[target_index(v)];
    }
  }
  st.free_vertices = free.size();
  if (free.empty()) return st;

  // Rows of the Laplacian needed: the free vertices, plus (bi-Laplacian) every neighbour.
  std::vector<uint32_t> rows = free;
  for (std::size_t r = 0; r < rows.size(); ++r) sc.row_id.set(rows[r], static_cast<uint32_t>(r));
  std::vector<std::vector<Neighbour>> w(free.size());
  parallel_blocks(free.size(), 256, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t r = lo; r < hi; ++r) vertex_weights(m, ct, free[r], params.weights, w[r]);
  });
  if (bilap) {
    for (std::size_t r = 0; r < free.size(); ++r)
      for (const Neighbour& n : w[r])
        if (row_id[n.v] == kNoVertex) {
          sc.row_id.set(n.v, static_cast<uint32_t>(rows.size()));
          rows.push_back(n.v);
        }
    w.resize(rows.size());
    parallel_blocks(rows.size() - free.size(), 256, [&](std::size_t lo, std::size_t hi) {
      for (std::size_t r = lo; r < hi; ++r) vertex_weights(m, ct, rows[free.size() + r], params.weights, w[free.size() + r]);
    });
  }

  // Components of the free vertices: coupled through an edge (membrane) or through any shared
  // Laplacian row (thin plate).
  UnionFind uf(free.size());
  for (std::size_t r = 0; r < rows.size(); ++r) {
    uint32_t anchor = r < free.size() ? static_cast<uint32_t>(r) : kNoVertex;
    for (const Neighbour& n : w[r]) {
      const uint32_t f = free_id[n.v];
      if (f == kNoVertex) continue;
      if (!bilap && r >= free.size()) break;
      if (anchor == kNoVertex) anchor = f;
      else uf.unite(anchor, f);
    }
  }
  std::vector<uint32_t> comp_of(free.size()), comp_local(free.size());
  std::vector<std::vector<uint32_t>> comps;
  {
    std::vector<uint32_t> root_comp(free.size(), kNoVertex);
    for (uint32_t f = 0; f < free.size(); ++f) {
      const uint32_t r = uf.find(f);
      if (root_comp[r] == kNoVertex) {
        root_comp[r] = static_cast<uint32_t>(comps.size());
        comps.emplace_back();
      }
      comp_of[f] = root_comp[r];
      comps[root_comp[r]].push_back(f);
    }
  }
  st.components = comps.size();
  // Small components are solved together: their systems are independent blocks of one matrix,
  // and one factorization of a few thousand unknowns costs far less than thousands of tiny ones
  // (snapping makes a component per constraint point). Large ones keep their own, in parallel.
  {
    constexpr std::size_t kGroup = 4096;
    std::vector<std::vector<uint32_t>> groups;
    std::vector<uint32_t> group_of_comp(comps.size());
    for (std::size_t c = 0; c < comps.size(); ++c) {
      if (groups.empty() || groups.back().size() >= kGroup || comps[c].size() >= kGroup) groups.emplace_back();
      group_of_comp[c] = static_cast<uint32_t>(groups.size() - 1);
      groups.back().insert(groups.back().end(), comps[c].begin(), comps[c].end());
      if (comps[c].size() >= kGroup) groups.emplace_back();
    }
    groups.erase(std::remove_if(groups.begin(), groups.end(), [](const auto& g) { return g.empty(); }), groups.end());
    // Renumber: group ids in order of first appearance, local ids within the group.
    comps = std::move(groups);
    for (std::size_t g = 0; g < comps.size(); ++g)
      for (std::size_t i = 0; i < comps[g].size(); ++i) {
        comp_of[comps[g][i]] = static_cast<uint32_t>(g);
        comp_local[comps[g][i]] = static_cast<uint32_t>(i);
      }
  }

  // Fixed displacement of a vertex (constrained: prescribed; anything else not free: zero).
  auto fixed_u = [&](uint32_t v, int k) -> double {
    const uint32_t t = target_index(v);
    if (t == kNoVertex) return 0.0;
    return k == 0 ? ux[t] : (k == 1 ? uy[t] : uz[t]);
  };
  // Rows of the thin-plate system that each component touches.
  std::vector<std::vector<uint32_t>> comp_rows(comps.size());
  if (bilap) {
    std::vector<uint32_t> owner(rows.size(), kNoVertex);
    for (std::size_t r = 0; r < rows.size(); ++r) {
      for (const Neighbour& n : w[r])
        if (free_id[n.v] != kNoVertex) {
          owner[r] = comp_of[free_id[n.v]];
          break;
        }
      if (r < free.size()) owner[r] = comp_of[r];
      if (owner[r] != kNoVertex) comp_rows[owner[r]].push_back(static_cast<uint32_t>(r));
    }
  }
  st.assemble_s = seconds_since(t0);

  std::vector<double> factor_s(comps.size(), 0), solve_s(comps.size(), 0);
  std::vector<std::size_t> nnz(comps.size(), 0), bytes(comps.size(), 0);
  std::vector<uint8_t> failed(comps.size(), 0);
  // Largest components first so the concurrent solves finish together.
  std::vector<uint32_t> order(comps.size());
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return comps[a].size() > comps[b].size(); });
  tbb::parallel_for(std::size_t{0}, comps.size(), [&](std::size_t oi) {
    const uint32_t ci = order[oi];
    const std::vector<uint32_t>& cf = comps[ci];
    const auto n = static_cast<Eigen::Index>(cf.size());
    const auto ta = Clock::now();
    Eigen::SparseMatrix<double> A(n, n);
    Eigen::MatrixXd B = Eigen::MatrixXd::Zero(n, 3);
    std::vector<Eigen::Triplet<double>> trip;
    if (!bilap) {
      trip.reserve(cf.size() * 8);
      for (Eigen::Index li = 0; li < n; ++li) {
        const uint32_t r = cf[static_cast<std::size_t>(li)];
        double diag = 0;
        for (const Neighbour& nb : w[r]) {
          diag += nb.w;
          const uint32_t f = free_id[nb.v];
          if (f != kNoVertex) {
            trip.emplace_back(li, comp_local[f], -nb.w);
          } else {
            for (int k = 0; k < 3; ++k) B(li, k) += nb.w * fixed_u(nb.v, k);
          }
        }
        trip.emplace_back(li, li, diag);
      }
      A.setFromTriplets(trip.begin(), trip.end());
    } else {
      // Thin plate: A = R^T R with R = L[rows, free], B = -R^T (L u_fixed)[rows].
      const std::vector<uint32_t>& cr = comp_rows[ci];
      const auto nr = static_cast<Eigen::Index>(cr.size());
      Eigen::SparseMatrix<double> R(nr, n);
      Eigen::MatrixXd r_fixed = Eigen::MatrixXd::Zero(nr, 3);
      trip.reserve(cr.size() * 8);
      for (Eigen::Index lr = 0; lr < nr; ++lr) {
        const uint32_t r = cr[static_cast<std::size_t>(lr)];
        const uint32_t v = rows[r];
        double diag = 0;
        for (const Neighbour& nb : w[r]) {
          diag += nb.w;
          const uint32_t f = free_id[nb.v];
          if (f != kNoVertex) trip.emplace_back(lr, comp_local[f], -nb.w);
          else
            for (int k = 0; k < 3; ++k) r_fixed(lr, k) -= nb.w * fixed_u(nb.v, k);
        }
        const uint32_t fv = free_id[v];
        if (fv != kNoVertex) trip.emplace_back(lr, comp_local[fv], diag);
        else
          for (int k = 0; k < 3; ++k) r_fixed(lr, k) += diag * fixed_u(v, k);
      }
      R.setFromTriplets(trip.begin(), trip.end());
      A = (R.transpose() * R).pruned();
      B = -(R.transpose() * r_fixed);
    }
    nnz[ci] = static_cast<std::size_t>(A.nonZeros());
    SpdSolver solver(params.backend);
    const auto tf = Clock::now();
    if (!solver.factorize(A)) {
      failed[ci] = 1;
      return;
    }
    // The system, its right-hand sides and solution, the triplets it came from and the factor:
    // what this component's solve holds at once.
    const auto un = static_cast<std::size_t>(n);
    bytes[ci] = nnz[ci] * (sizeof(double) + sizeof(int)) + (un + 1) * sizeof(int) + 2 * un * 3 * sizeof(double) +
                trip.capacity() * sizeof(Eigen::Triplet<double>) + solver.factor_bytes();
    const auto ts = Clock::now();
    const Eigen::MatrixXd U = solver.solve(B);
    solve_s[ci] = seconds_since(ts);
    factor_s[ci] = std::chrono::duration<double>(ts - tf).count();
    (void)ta;
    for (Eigen::Index li = 0; li < n; ++li) {
      const uint32_t v = free[cf[static_cast<std::size_t>(li)]];
      const uint32_t s = roi_slot[v];
      for (int k = 0; k < 3; ++k) out_u[3 * s + static_cast<std::size_t>(k)] = U(li, k);
    }
  });
  for (std::size_t c = 0; c < comps.size(); ++c) {
    st.factor_s += factor_s[c];
    st.solve_s += solve_s[c];
    st.nonzeros += nnz[c];
    st.solver_bytes += bytes[c];
    if (failed[c]) st.failed = true;
  }
  if (st.failed)
    for (uint32_t v : free) {
      const uint32_t s = roi_slot[v];
      out_u[3 * s] = out_u[3 * s + 1] = out_u[3 * s + 2] = 0;
    }
  return st;
}

}  // namespace lode::kernels
