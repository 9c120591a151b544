// The one sparse solver interface of Lode: a symmetric positive definite system factored once
// and solved for several right-hand sides (libigl's precompute/solve split). Backends: Eigen's
// SimplicialLDLT (always available, the default) and CHOLMOD's supernodal Cholesky with METIS
// or AMD ordering (Chen, Davis, Hager & Rajamanickam 2008), available when the build found
// libsuitesparse-dev. bench_update's BM_DeformSolve compares them; on the ROIs of an update
// Eigen's simplicial factorization is the faster one, so `automatic` picks it.
#pragma once

#include <Eigen/Dense>
#include <Eigen/Sparse>

#include <cstddef>
#include <memory>
#include <string_view>

namespace lode::kernels {

enum class SolverBackend { automatic, eigen_ldlt, cholmod };

/// True when this build has the CHOLMOD backend.
bool cholmod_available() noexcept;
std::string_view backend_name(SolverBackend b) noexcept;

class SpdSolver {
 public:
  explicit SpdSolver(SolverBackend backend = SolverBackend::automatic);
  ~SpdSolver();
  SpdSolver(SpdSolver&&) noexcept;
  SpdSolver& operator=(SpdSolver&&) noexcept;

  /// Factors A (only its lower triangle is read). Returns false when A is not positive
  /// definite or the factorization failed.
  bool factorize(const Eigen::SparseMatrix<double>& A);
  /// Solves A X = B for every column of B.
  [[nodiscard]] Eigen::MatrixXd solve(const Eigen::MatrixXd& B) const;
  [[nodiscard]] SolverBackend backend() const noexcept { return backend_; }
  /// Bytes the factorization holds (the factor's values and indices, the permutation); 0 before
  /// factorize. What the memory budget of an update counts as "the ROI solver".
  [[nodiscard]] std::size_t factor_bytes() const noexcept;

 private:
  struct Impl;
  SolverBackend backend_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lode::kernels
