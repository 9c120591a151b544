// Constrained Laplacian deformation of a region of interest (Li et al. 2021 section 2.5: the
// differential coordinates L(v_i) = sum_j w_ij (v_i - v_j) of the free vertices are kept while
// the deformation points are moved onto their targets; Sorkine et al. 2004, "Laplacian surface
// editing"; Botsch & Sorkine 2008, "On linear variational surface deformation methods").
//
// Solved for displacements u rather than positions: L x' = L x is L u = 0, which keeps the
// mine-coordinate offsets (5e5, 7e6) out of the linear system entirely. Energies:
//   laplacian:   (L u)_i = 0 for every free vertex (membrane; u fixed on constrained
//                vertices and zero outside the ROI);
//   bilaplacian: (L L u)_i = 0 for every free vertex (thin plate; smooth, C1-like falloff at
//                the ROI border; u zero on the two rings outside).
// Weights: uniform (w = 1) or cotangent, made robust: each edge weight
// (cot a + cot b) / 2 is clamped to [kMinCot, kMaxCot] so obtuse triangles cannot give negative
// weights (no overshoot) and needles cannot give huge ones. The matrices are symmetric positive
// definite, so each connected free component gets one Cholesky factorization; components are
// solved concurrently and the three coordinates as one three-column right-hand side.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "kernels/core/index_scratch.hpp"
#include "kernels/core/mesh_view.hpp"
#include "kernels/deform/sparse_solver.hpp"
#include "kernels/topology/corner_table.hpp"

namespace lode::kernels {

enum class DeformEnergy : uint8_t { laplacian, bilaplacian };
enum class LaplacianWeights : uint8_t { uniform, cotangent };

struct DeformParams {
  DeformEnergy energy = DeformEnergy::laplacian;
  LaplacianWeights weights = LaplacianWeights::cotangent;
  SolverBackend backend = SolverBackend::automatic;
};

struct DeformStats {
  std::size_t free_vertices = 0, constrained_vertices = 0, components = 0, nonzeros = 0;
  /// Bytes of the sparse systems, right-hand sides, triplets and factors, summed over components
  /// (they may be solved concurrently): the "ROI solver" of the update's memory budget.
  std::size_t solver_bytes = 0;
  double assemble_s = 0, factor_s = 0, solve_s = 0;
  bool failed = false;  ///< a factorization failed (the ROI is left unmoved then)
};

/// Scratch a resident caller lends so that a deformation costs O(ROI), not O(mesh).
struct DeformScratch {
  IndexScratch free_id, roi_slot, row_id;
};

/// Displacements of the ROI's free vertices. `roi` lists the ROI vertices; `target.get(v)` is
/// the index into ux/uy/uz of a constrained vertex's prescribed displacement, or kNone for a
/// free or outside vertex. Writes the displacement of every free ROI vertex into out_u (3
/// doubles per entry of `roi`; constrained entries get their prescribed displacement).
/// Vertices not in `roi` are treated as fixed (u = 0).
DeformStats deform_roi(const MeshView& mesh, const CornerTable& ct, std::span<const uint32_t> roi,
                       const IndexScratch& target, std::span<const double> ux, std::span<const double> uy,
                       std::span<const double> uz, std::span<double> out_u, const DeformParams& params,
                       DeformScratch* scratch = nullptr);

}  // namespace lode::kernels
