// Backends of SpdSolver; see sparse_solver.hpp.
#include "kernels/deform/sparse_solver.hpp"

#include <Eigen/SparseCholesky>

#if defined(LODE_HAVE_CHOLMOD)
#include <Eigen/CholmodSupport>
#endif

namespace lode::kernels {

bool cholmod_available() noexcept {
#if defined(LODE_HAVE_CHOLMOD)
  return true;
#else
  return false;
#endif
}

std::string_view backend_name(SolverBackend b) noexcept {
  switch (b) {
    case SolverBackend::eigen_ldlt: return "eigen_simplicial_ldlt";
    case SolverBackend::cholmod: return "cholmod_supernodal";
    default: return "automatic";
  }
}

struct SpdSolver::Impl {
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower> ldlt;
#if defined(LODE_HAVE_CHOLMOD)
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower> cholmod;
#endif
};

SpdSolver::SpdSolver(SolverBackend backend) : backend_(backend), impl_(std::make_unique<Impl>()) {
  // Measured (bench_update BM_DeformSolve): on mesh Laplacians of ROIs up to ~55k vertices
  // Eigen's simplicial LDLT factors 3-6x faster than CHOLMOD's supernodal path (the supernodes
  // of a 2-manifold's Laplacian are too small to pay for the BLAS calls), so it is the default.
  if (backend_ == SolverBackend::automatic) backend_ = SolverBackend::eigen_ldlt;
  if (backend_ == SolverBackend::cholmod && !cholmod_available()) backend_ = SolverBackend::eigen_ldlt;
}
SpdSolver::~SpdSolver() = default;
SpdSolver::SpdSolver(SpdSolver&&) noexcept = default;
SpdSolver& SpdSolver::operator=(SpdSolver&&) noexcept = default;

bool SpdSolver::factorize(const Eigen::SparseMatrix<double>& A) {
#if defined(LODE_HAVE_CHOLMOD)
  if (backend_ == SolverBackend::cholmod) {
    impl_->cholmod.compute(A);
    return impl_->cholmod.info() == Eigen::Success;
  }
#endif
  impl_->ldlt.compute(A);
  return impl_->ldlt.info() == Eigen::Success;
}

std::size_t SpdSolver::factor_bytes() const noexcept {
  using Index = Eigen::SparseMatrix<double>::StorageIndex;
#if defined(LODE_HAVE_CHOLMOD)
  // CHOLMOD keeps its supernodal factor to itself; its size is not exposed through Eigen.
  if (backend_ == SolverBackend::cholmod) return 0;
#endif
  const auto& ldlt = impl_->ldlt;
  if (ldlt.info() != Eigen::Success || ldlt.rows() == 0) return 0;
  const auto n = static_cast<std::size_t>(ldlt.rows());
  const auto nnz = static_cast<std::size_t>(ldlt.matrixL().nestedExpression().nonZeros());
  // L's values and row indices, its column starts, D, and the two permutations.
  return nnz * (sizeof(double) + sizeof(Index)) + (n + 1) * sizeof(Index) + n * sizeof(double) +
         2 * n * sizeof(int);
}

Eigen::MatrixXd SpdSolver::solve(const Eigen::MatrixXd& B) const {
#if defined(LODE_HAVE_CHOLMOD)
  if (backend_ == SolverBackend::cholmod) return impl_->cholmod.solve(B);
#endif
  return impl_->ldlt.solve(B);
}

}  // namespace lode::kernels
