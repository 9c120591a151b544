// The one spatial index of Lode: an Embree 3 scene over a triangle mesh, in a local float
// frame whose origin is the bounding-box centre (float32 at X = 500000 has ~0.03 m spacing and
// at Y = 7000000 ~0.5 m; relative to the centre it has micrometres). Embree finds candidates;
// every answer is then recomputed in double precision on the world-coordinate mesh, so the
// float frame never limits the accuracy of a result, and every build (SceneBuild) gives the
// same closest points (ray hits may differ in which face of an edge they report). The trees hold Embree triangles, or (SceneBuild::compact) user-geometry leaves
// of 16 faces whose faces the callbacks test in double: a fifth of the memory, slower queries.
//
// Queries take the MeshView the scene was built from (the scene does not own the mesh: it
// reads the view's face buffer in place, but only while it builds or refits) and
// run in parallel with oneTBB; each query's answer depends only on its input (ties between
// equally distant faces go to the lower face id), so batches are deterministic.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "kernels/core/checkpoint.hpp"
#include "kernels/core/index_scratch.hpp"
#include "kernels/core/mesh_view.hpp"

namespace lode::kernels {

inline constexpr uint32_t kNoFace = 0xFFFFFFFFu;

/// Where on its face a query's answer lies.
enum class Location : uint8_t {
  none = 0,    ///< no answer (no hit along the ray, or an empty scene)
  vertex = 1,  ///< at vertex `index` of the face (0..2)
  edge = 2,    ///< on edge `index` of the face, from corner index to corner (index+1)%3
  face = 3,    ///< inside the face
};

struct SurfacePoint {
  uint32_t face = kNoFace;
  Location where = Location::none;
  uint8_t index = 0;
  std::array<double, 3> bary{0, 0, 0};  ///< weights of the face's vertices 0, 1, 2
  std::array<double, 3> point{0, 0, 0}; ///< world coordinates, double
  double distance = 0;                  ///< from the query point (rays: along the ray, >= 0)
};

struct QueryOptions {
  /// Relative tolerance for the vertex/edge/face classification: an answer closer than
  /// rel_tolerance * (longest edge of its face) to a vertex or an edge is reported there (the
  /// barycentric weights are snapped accordingly and the point recomputed).
  double rel_tolerance = 1e-6;
  /// Queries farther than this get Location::none (closest-point queries).
  double max_distance = std::numeric_limits<double>::infinity();
  /// The queries are already in a spatially coherent order (a mesh's vertices or faces, say):
  /// closest-point batches then skip their Morton sort. Answers are the same either way.
  bool coherent = false;
  /// Polled every 64 queries (its stop throws) and told the fraction of the queries answered.
  const Checkpoint* checkpoint = nullptr;
};

enum class RaySense : uint8_t { both = 0, forward = 1, backward = 2 };

/// How the index trees are built. `balanced`: Embree's SAH builder, refittable, ~35 bytes a
/// face, for a model that stays resident and answers many queries. `fast_build`: the Morton
/// builder, about 4x faster to build (6 vs 22-28 ms at 100k faces here), ~40% more memory and
/// slower queries, for a one-shot job that asks few queries of each tree (snap). `compact`: the
/// base tree's primitives are leaves of kSceneLeafFaces faces in Morton order (Embree user
/// geometry), about 7 bytes a face instead of 40 (no float copy of the vertices either), for a
/// resident model whose memory counts (update); each leaf's faces are tested in double.
enum class SceneBuild : uint8_t { balanced, fast_build, compact };
inline constexpr std::size_t kSceneLeafFaces = 16;

class Scene {
 public:
  explicit Scene(const MeshView& mesh, SceneBuild build = SceneBuild::balanced);
  ~Scene();
  Scene(Scene&&) noexcept;
  Scene& operator=(Scene&&) noexcept;
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  [[nodiscard]] const std::array<double, 3>& origin() const noexcept;
  [[nodiscard]] std::size_t num_faces() const noexcept;

  /// Closest point on the mesh of each query point (x[i], y[i], z[i]) -> out[i]. Batches of 2,048
  /// queries or more are worked through in Morton order of the points (cache reuse); each
  /// answer is the same whatever the order.
  void closest_points(const MeshView& mesh, std::span<const double> x, std::span<const double> y,
                      std::span<const double> z, std::span<SurfacePoint> out, const QueryOptions& options = {}) const;
  /// The distance of each query point to the mesh -> out[i] (infinity beyond
  /// options.max_distance): the nearest face's exact distance in double, as closest_points finds
  /// it, without the point's classification (so without its snapping to a vertex or an edge),
  /// for measures over many samples (a double each instead of a SurfacePoint's 72 bytes).
  void closest_distances(const MeshView& mesh, std::span<const double> x, std::span<const double> y,
                         std::span<const double> z, std::span<double> out, const QueryOptions& options = {}) const;

  /// Nearest hit along direction d from each query point (both senses by default) -> out[i];
  /// Location::none when nothing is hit. `distance` is the distance along the ray.
  void ray_hits(const MeshView& mesh, std::span<const double> x, std::span<const double> y, std::span<const double> z,
                const std::array<double, 3>& direction, RaySense sense, std::span<SurfacePoint> out,
                const QueryOptions& options = {}) const;

  /// Moves vertices after an edit that kept the faces (vertex count and face list unchanged)
  /// and refits the index instead of rebuilding it.
  void refit(const MeshView& mesh);

  /// Follows a local edit of the mesh without rebuilding the whole index: `changed_faces`
  /// lists every face whose vertex ids or vertex positions changed, and every appended face
  /// (in any order, repeats allowed).
  /// The faces the index was built with keep their tree (changed ones are masked out), and the
  /// changed faces go into a small second tree rebuilt on each call. When that second tree
  /// grows past a quarter of the mesh, the whole index is rebuilt.
  void update(const MeshView& mesh, std::span<const uint32_t> changed_faces);

  /// Every pair (f, g), f < g, with f in `faces` (or g in `faces`) and g any face of the
  /// mesh, whose faces intersect improperly (kernels/geometry/tri_tri_intersect.hpp), sorted.
  /// Candidates come from this index, so the cost follows the number of faces checked, not the
  /// size of the mesh. Precondition: the index is current for `mesh`.
  /// `certified`, when given, marks (value 1) vertices whose fans are certified
  /// (kernels/spatial/fan_certificate.hpp): pairs of faces through such a vertex meet properly
  /// and are not tested (most of the candidates are the faces around a face's own corners).
  /// `checkpoint`: polled per block of 512 faces (its stop throws), told the fraction done.
  [[nodiscard]] std::vector<std::pair<uint32_t, uint32_t>> intersecting_pairs(const MeshView& mesh,
                                                                              std::span<const uint32_t> faces,
                                                                              const IndexScratch* certified = nullptr,
                                                                              const Checkpoint* checkpoint = nullptr) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

/// Closest points searched within `reach` first (a search that stops early: several times
/// faster when most points lie that close), then within `options.max_distance` (unbounded by
/// default) for the points beyond it; the same answers as one search within max_distance.
void closest_points_reach_first(const Scene& scene, const MeshView& mesh, std::span<const double> x,
                                std::span<const double> y, std::span<const double> z, std::span<SurfacePoint> out,
                                double reach, QueryOptions options = {});

/// closest_distances searched within `reach` first, then within options.max_distance.
void closest_distances_reach_first(const Scene& scene, const MeshView& mesh, std::span<const double> x,
                                   std::span<const double> y, std::span<const double> z, std::span<double> out,
                                   double reach, QueryOptions options = {});

/// Classifies a barycentric point on face f as vertex, edge or face within the relative
/// tolerance, snapping the weights and recomputing the point in double from the vertices.
void classify_surface_point(const MeshView& mesh, uint32_t f, double rel_tolerance, SurfacePoint& sp);

}  // namespace lode::kernels
