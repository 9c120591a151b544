// Candidate pairs from Embree's rtcCollide, decided exactly; see self_intersection.hpp.
#include "kernels/spatial/self_intersection.hpp"

#include <embree3/rtcore.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_sort.h>

#include <atomic>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "kernels/core/parallel.hpp"
#include "kernels/geometry/measures.hpp"
#include "kernels/geometry/tri_tri_intersect.hpp"
#include "kernels/spatial/fan_certificate.hpp"
#include "kernels/topology/corner_table.hpp"

namespace lode::kernels {
namespace {

struct BoxSource {
  const MeshView* mesh;
  std::array<double, 3> origin;
  std::span<const uint32_t> faces;  // empty: primitive i is face i
  [[nodiscard]] uint32_t face(uint32_t prim) const { return faces.empty() ? prim : faces[prim]; }
};

float round_down(double v) {
  const auto f = static_cast<float>(v);
  return static_cast<double>(f) > v ? std::nextafter(f, -std::numeric_limits<float>::infinity()) : f;
}
float round_up(double v) {
  const auto f = static_cast<float>(v);
  return static_cast<double>(f) < v ? std::nextafter(f, std::numeric_limits<float>::infinity()) : f;
}

// One float step outward, never to a denormal: Embree's build threads flush denormals to zero,
// so a box of one point at the frame's origin (a mesh whose vertices all coincide, a fuzz find)
// kept zero extent and tripped an assertion in Embree's builder.
float step_down(float f) {
  const float g = std::nextafter(f, -INFINITY);
  return std::abs(g) < std::numeric_limits<float>::min() ? -std::numeric_limits<float>::min() : g;
}
float step_up(float f) {
  const float g = std::nextafter(f, INFINITY);
  return std::abs(g) < std::numeric_limits<float>::min() ? std::numeric_limits<float>::min() : g;
}

void bounds_callback(const RTCBoundsFunctionArguments* args) {
  const auto* src = static_cast<const BoxSource*>(args->geometryUserPtr);
  const MeshView& m = *src->mesh;
  const uint32_t f = src->face(args->primID);
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (int k = 0; k < 3; ++k) {
    const uint32_t v = m.tri[3 * f + k];
    const double p[3] = {m.x[v] - src->origin[0], m.y[v] - src->origin[1], m.z[v] - src->origin[2]};
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], p[a]), hi[a] = std::max(hi[a], p[a]);
  }
  // One extra float step outward covers the rounding of the origin subtraction above.
  RTCBounds* b = args->bounds_o;
  b->lower_x = step_down(round_down(lo[0]));
  b->lower_y = step_down(round_down(lo[1]));
  b->lower_z = step_down(round_down(lo[2]));
  b->upper_x = step_up(round_up(hi[0]));
  b->upper_y = step_up(round_up(hi[1]));
  b->upper_z = step_up(round_up(hi[2]));
}

struct DeviceScene {
  RTCDevice device = nullptr;
  RTCScene a = nullptr, b = nullptr;
  ~DeviceScene() {
    if (a) rtcReleaseScene(a);
    if (b) rtcReleaseScene(b);
    if (device) rtcReleaseDevice(device);
  }
};

RTCScene box_scene(RTCDevice device, BoxSource& src, std::size_t count) {
  RTCScene scene = rtcNewScene(device);
  rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_LOW);
  RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
  rtcSetGeometryUserPrimitiveCount(g, static_cast<unsigned>(count));
  rtcSetGeometryUserData(g, &src);
  rtcSetGeometryBoundsFunction(g, bounds_callback, &src);
  rtcCommitGeometry(g);
  rtcAttachGeometry(scene, g);
  rtcReleaseGeometry(g);
  rtcCommitScene(scene);
  return scene;
}

struct CollideState {
  const MeshView* mesh;
  const BoxSource* src0;
  const BoxSource* src1;
  std::span<const uint8_t> skip;
  tbb::enumerable_thread_specific<std::vector<std::pair<uint32_t, uint32_t>>> found;
  std::atomic<std::size_t> count{0};
  std::size_t max_pairs;
  bool self = true;                         // one scene against itself
  std::vector<uint8_t> near_in_subset;      // subset mode: second-scene primitive is also in the subset
  std::vector<uint8_t> certified;           // per vertex (whole-mesh mode): fan certified, see certified_fans
};

bool skipped(const CollideState& st, uint32_t f) { return !st.skip.empty() && st.skip[f]; }

bool shares_certified_vertex(const std::vector<uint8_t>& certified, const uint32_t vf[3], const uint32_t vg[3]) {
  for (int i = 0; i < 3; ++i)
    if (certified[vf[i]] && (vf[i] == vg[0] || vf[i] == vg[1] || vf[i] == vg[2])) return true;
  return false;
}

void collide_callback(void* user, RTCCollision* collisions, unsigned int n) {
  auto* st = static_cast<CollideState*>(user);
  const MeshView& m = *st->mesh;
  auto& out = st->found.local();
  for (unsigned i = 0; i < n; ++i) {
    // Collide reports every overlapping pair in both orders (and, for a subset against its
    // neighbourhood, pairs inside the subset twice): keep one order only.
    if (st->self && collisions[i].primID0 >= collisions[i].primID1) continue;
    uint32_t f = st->src0->face(collisions[i].primID0);
    uint32_t g = st->src1->face(collisions[i].primID1);
    if (f == g) continue;
    if (!st->self && st->near_in_subset[collisions[i].primID1] && g < f) continue;
    if (f > g) std::swap(f, g);
    if (skipped(*st, f) || skipped(*st, g)) continue;
    uint32_t vf[3], vg[3];
    for (int k = 0; k < 3; ++k) vf[k] = m.tri[3 * f + k], vg[k] = m.tri[3 * g + k];
    // Before any coordinate is loaded: most candidates are neighbours around a certified fan.
    if (!st->certified.empty() && shares_certified_vertex(st->certified, vf, vg)) continue;
    Vec3d tf[3], tg[3];
    for (int k = 0; k < 3; ++k) {
      tf[k] = {m.x[vf[k]], m.y[vf[k]], m.z[vf[k]]};
      tg[k] = {m.x[vg[k]], m.y[vg[k]], m.z[vg[k]]};
    }
    if (!faces_intersect_improperly(tf, vf, tg, vg)) continue;
    if (st->count.fetch_add(1, std::memory_order_relaxed) < st->max_pairs) out.emplace_back(f, g);
  }
}

// Faces whose boxes touch a cell of a 64^3 grid (over the mesh's box) that a box of `subset`
// touches; increasing ids.
std::vector<uint32_t> faces_near(const MeshView& m, std::span<const uint32_t> subset) {
  constexpr int kCells = 64;
  const Box3 box = face_bounding_box(m);
  double inv[3];
  for (int a = 0; a < 3; ++a) {
    const double ext = box.hi[a] - box.lo[a];
    inv[a] = ext > 0 ? kCells / ext : 0;
  }
  auto cell_range = [&](uint32_t f, int lo[3], int hi[3]) {
    for (int a = 0; a < 3; ++a) {
      const std::span<const double>& c = a == 0 ? m.x : (a == 1 ? m.y : m.z);
      const double v0 = c[m.tri[3 * f]], v1 = c[m.tri[3 * f + 1]], v2 = c[m.tri[3 * f + 2]];
      const double mn = std::min({v0, v1, v2}), mx = std::max({v0, v1, v2});
      lo[a] = std::clamp(static_cast<int>(std::floor((mn - box.lo[a]) * inv[a])) - 1, 0, kCells - 1);
      hi[a] = std::clamp(static_cast<int>(std::floor((mx - box.lo[a]) * inv[a])) + 1, 0, kCells - 1);
    }
  };
  std::vector<uint8_t> marked(kCells * kCells * kCells, 0);
  for (uint32_t f : subset) {
    int lo[3], hi[3];
    cell_range(f, lo, hi);
    for (int i = lo[0]; i <= hi[0]; ++i)
      for (int j = lo[1]; j <= hi[1]; ++j)
        for (int k = lo[2]; k <= hi[2]; ++k) marked[(i * kCells + j) * kCells + k] = 1;
  }
  std::vector<uint8_t> keep(m.num_faces(), 0);
  parallel_blocks(m.num_faces(), 16384, [&](std::size_t b, std::size_t e) {
    for (std::size_t f = b; f < e; ++f) {
      int lo[3], hi[3];
      cell_range(static_cast<uint32_t>(f), lo, hi);
      bool hit = false;
      for (int i = lo[0]; i <= hi[0] && !hit; ++i)
        for (int j = lo[1]; j <= hi[1] && !hit; ++j)
          for (int k = lo[2]; k <= hi[2] && !hit; ++k) hit = marked[(i * kCells + j) * kCells + k] != 0;
      keep[f] = hit ? 1 : 0;
    }
  });
  std::vector<uint32_t> out;
  for (std::size_t f = 0; f < keep.size(); ++f)
    if (keep[f]) out.push_back(static_cast<uint32_t>(f));
  return out;
}

// Per vertex: 1 when its fan is certified (kernels/spatial/fan_certificate.hpp), so no pair of
// faces through it needs the exact test (they are most of the candidates: every face collides
// with the dozen faces around its corners). The faces at each vertex come from a vertex ->
// corner incidence over the whole mesh, so every face at the vertex is seen (a pinched vertex's
// two fans fail the one-cycle condition).
std::vector<uint8_t> certified_fans(const MeshView& m) {
  const std::size_t nv = m.num_vertices();
  const VertexCorners vc = build_vertex_corners(m.tri, nv);
  std::vector<uint8_t> ok(nv, 0);
  parallel_blocks(nv, 8192, [&](std::size_t lo, std::size_t hi) {
    uint32_t na[kMaxCertifiedFan], nb[kMaxCertifiedFan];
    for (std::size_t v = lo; v < hi; ++v) {
      const uint32_t k = vc.offset[v + 1] - vc.offset[v];
      if (k > kMaxCertifiedFan) continue;
      for (uint32_t i = 0; i < k; ++i) {
        const uint32_t c = vc.corners[vc.offset[v] + i];
        na[i] = m.tri[next_corner(c)];
        nb[i] = m.tri[prev_corner(c)];
      }
      ok[v] = fan_certified(m, static_cast<uint32_t>(v), na, nb, k) ? 1 : 0;
    }
  });
  return ok;
}

std::vector<std::pair<uint32_t, uint32_t>> run(const MeshView& mesh, std::span<const uint32_t> subset, bool use_subset,
                                               const SelfIntersectionOptions& options) {
  std::vector<std::pair<uint32_t, uint32_t>> pairs;
  if (mesh.num_faces() < 2 || (use_subset && subset.empty())) return pairs;
  DeviceScene ds;
  ds.device = rtcNewDevice(nullptr);
  if (!ds.device) throw std::runtime_error("Embree: rtcNewDevice failed");
  BoxSource all{&mesh, face_bounding_box(mesh).centre(), {}};
  BoxSource part{&mesh, all.origin, subset};
  // For a subset, the other side of each pair can only be a face near it: a coarse grid over
  // the mesh marks the cells the subset's boxes touch, and only faces touching a marked cell
  // enter the second tree (a linear scan instead of a tree over the whole mesh).
  std::vector<uint32_t> near;
  if (use_subset) {
    near = faces_near(mesh, subset);
    all.faces = near;
  }
  ds.b = box_scene(ds.device, all, use_subset ? near.size() : mesh.num_faces());
  ds.a = use_subset ? box_scene(ds.device, part, subset.size()) : nullptr;
  CollideState st{&mesh, use_subset ? &part : &all, &all, options.skip_face, {}, {}, options.max_pairs, !use_subset, {}, {}};
  if (!use_subset) st.certified = certified_fans(mesh);
  if (use_subset) {
    // Both lists are increasing: mark the neighbourhood entries that are subset faces.
    st.near_in_subset.assign(near.size(), 0);
    std::vector<uint32_t> sorted(subset.begin(), subset.end());
    std::sort(sorted.begin(), sorted.end());
    for (std::size_t i = 0, j = 0; i < near.size() && j < sorted.size();) {
      if (near[i] < sorted[j]) ++i;
      else if (near[i] > sorted[j]) ++j;
      else st.near_in_subset[i++] = 1, ++j;
    }
  }
  rtcCollide(use_subset ? ds.a : ds.b, ds.b, collide_callback, &st);
  if (rtcGetDeviceError(ds.device) != RTC_ERROR_NONE) throw std::runtime_error("Embree: rtcCollide failed");
  for (auto& v : st.found) pairs.insert(pairs.end(), v.begin(), v.end());
  // Collide may report a pair in both orders (and the subset form reports pairs inside the
  // subset twice): sorting then dropping repeats gives one deterministic list.
  tbb::parallel_sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  if (pairs.size() > options.max_pairs) pairs.resize(options.max_pairs);
  return pairs;
}

}  // namespace

std::vector<std::pair<uint32_t, uint32_t>> self_intersections(const MeshView& mesh,
                                                              const SelfIntersectionOptions& options) {
  return run(mesh, {}, false, options);
}

std::vector<std::pair<uint32_t, uint32_t>> self_intersections_of(const MeshView& mesh, std::span<const uint32_t> faces,
                                                                 const SelfIntersectionOptions& options) {
  return run(mesh, faces, true, options);
}

}  // namespace lode::kernels
