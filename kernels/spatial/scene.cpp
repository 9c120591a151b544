// Embree 3 scene wrapper; see scene.hpp. Embree answers in float in the local frame; each
// candidate is re-evaluated here in double on the world-coordinate mesh.
#include "kernels/spatial/scene.hpp"
#include "kernels/spatial/scene_impl.hpp"

#include <embree3/rtcore.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>
#include <stdexcept>
#include <string>

#include "kernels/core/parallel.hpp"
#include "kernels/geometry/closest_point.hpp"
#include "kernels/geometry/measures.hpp"
#include "kernels/spatial/face_box_tree.hpp"

namespace lode::kernels {

namespace {

std::array<double, 3> vertex(const MeshView& m, uint32_t v) { return {m.x[v], m.y[v], m.z[v]}; }

void upload_vertices(const MeshView& mesh, Scene::Impl& s, float* dst) {
  parallel_blocks(mesh.num_vertices(), 65536, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t v = lo; v < hi; ++v) {
      dst[3 * v + 0] = static_cast<float>(mesh.x[v] - s.origin[0]);
      dst[3 * v + 1] = static_cast<float>(mesh.y[v] - s.origin[1]);
      dst[3 * v + 2] = static_cast<float>(mesh.z[v] - s.origin[2]);
    }
  });
}

struct PointQueryState {
  const Scene::Impl* impl;
  bool in_patch;
  const MeshView* mesh;
  std::array<double, 3> q;
  double best_d2;
  uint32_t best_face;
  TrianglePoint best;
  float pad;
};

bool point_query_callback(RTCPointQueryFunctionArguments* args) {
  auto* st = static_cast<PointQueryState*>(args->userPtr);
  const MeshView& m = *st->mesh;
  bool shrunk = false;
  auto test = [&](uint32_t f) {
    const auto a = vertex(m, m.tri[3 * f]), b = vertex(m, m.tri[3 * f + 1]), c = vertex(m, m.tri[3 * f + 2]);
    // A face whose box is farther than the best so far cannot be closer or tie (the box's
    // distance is a lower bound): skipped before the exact test. In a leaf of 16 Embree culled
    // only the leaf; a triangle's own box is tighter than the BVH leaf it sits in too.
    {
      double box_d2 = 0;
      for (int k = 0; k < 3; ++k) {
        const double lo = std::min({a[k], b[k], c[k]}), hi = std::max({a[k], b[k], c[k]});
        const double d = st->q[k] < lo ? lo - st->q[k] : (st->q[k] > hi ? st->q[k] - hi : 0.0);
        box_d2 += d * d;
      }
      if (box_d2 > st->best_d2) return;
    }
    const TrianglePoint tp = closest_point_on_triangle(st->q, a, b, c);
    if (tp.dist2 < st->best_d2 || (tp.dist2 == st->best_d2 && f < st->best_face)) {
      st->best_d2 = tp.dist2;
      st->best_face = f;
      st->best = tp;
      const float r = static_cast<float>(std::sqrt(tp.dist2)) + st->pad;
      if (r < args->query->radius) {
        args->query->radius = r;
        shrunk = true;
      }
    }
  };
  if (st->in_patch) st->impl->for_each_patch_face(args->primID, test);
  else st->impl->for_each_base_face(args->primID, test);
  return shrunk;
}

}  // namespace

namespace {

// Rejects hits on base faces whose live version moved to the patch geometry.
void dead_filter(const RTCFilterFunctionNArguments* args) {
  const auto* impl = static_cast<const Scene::Impl*>(args->geometryUserPtr);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const unsigned prim = RTCHitN_primID(args->hit, args->N, i);
    if (impl->dead[prim]) args->valid[i] = 0;
  }
}

void share_faces(RTCGeometry g, const MeshView& mesh) {
  // Embree never writes an index buffer; its API takes a non-const pointer regardless.
  rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, const_cast<uint32_t*>(mesh.tri.data()), 0,
                             3 * sizeof(uint32_t), mesh.num_faces());
}

// Ray / triangle in double (Moller & Trumbore 1997): the ray parameter t and the weights u, v
// of the face's vertices 1 and 2, unclamped. False when the ray is parallel to the plane.
bool ray_triangle(const MeshView& m, uint32_t f, const std::array<double, 3>& o, const std::array<double, 3>& d,
                  double& t, double& u, double& v) {
  const auto a = vertex(m, m.tri[3 * f]), b = vertex(m, m.tri[3 * f + 1]), c = vertex(m, m.tri[3 * f + 2]);
  const double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  const double pv[3] = {d[1] * e2[2] - d[2] * e2[1], d[2] * e2[0] - d[0] * e2[2], d[0] * e2[1] - d[1] * e2[0]};
  const double det = e1[0] * pv[0] + e1[1] * pv[1] + e1[2] * pv[2];
  if (det == 0 || !std::isfinite(det)) return false;
  const double inv = 1.0 / det;
  const double tv[3] = {o[0] - a[0], o[1] - a[1], o[2] - a[2]};
  u = (tv[0] * pv[0] + tv[1] * pv[1] + tv[2] * pv[2]) * inv;
  const double qv[3] = {tv[1] * e1[2] - tv[2] * e1[1], tv[2] * e1[0] - tv[0] * e1[2], tv[0] * e1[1] - tv[1] * e1[0]};
  v = (d[0] * qv[0] + d[1] * qv[1] + d[2] * qv[2]) * inv;
  t = (e2[0] * qv[0] + e2[1] * qv[1] + e2[2] * qv[2]) * inv;
  return std::isfinite(t) && std::isfinite(u) && std::isfinite(v);
}

// The double hit on the face a tree reported; barycentrics are clamped onto the triangle so a
// hit found on an edge stays on that edge.
bool refine_ray_hit(const MeshView& m, uint32_t f, const std::array<double, 3>& o, const std::array<double, 3>& d,
                    double& t, std::array<double, 3>& bary) {
  double u, v;
  if (!ray_triangle(m, f, o, d, t, u, v)) return false;
  u = std::clamp(u, 0.0, 1.0);
  v = std::clamp(v, 0.0, 1.0);
  if (u + v > 1) {
    const double s = u + v;
    u /= s;
    v /= s;
  }
  bary = {1 - u - v, u, v};
  return true;
}

// A ray query's own state, reachable from Embree's callbacks: Embree passes the context it was
// given to every callback, so it is the first member (the documented way to extend it).
struct RayContext {
  RTCIntersectContext context;
  const MeshView* mesh;
  std::array<double, 3> o, d;  // the ray in world coordinates, d of unit length
  double best_t;
  uint32_t best_face;
};

// Slack of the leaf test, in barycentric weight and in ray parameter relative to the face's
// size: a ray through a shared edge or vertex hits at least one of its faces (a plain double
// test can miss both by one rounding), and a query point on the surface hits at t ~ 0.
constexpr double kRaySlack = 1e-9;

// SceneBuild::compact: the bounds of a leaf, from its faces' double coordinates, rounded
// outward to float so that Embree's float traversal cannot prune a face the double test hits.
void leaf_bounds(const RTCBoundsFunctionArguments* args) {
  const auto* leaves = static_cast<const Scene::Impl::LeafGeometry*>(args->geometryUserPtr);
  const Scene::Impl* s = leaves->impl;
  const MeshView& m = *s->bounds_mesh;
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  const std::size_t b = std::size_t{args->primID} * kSceneLeafFaces, e = std::min(leaves->order.size(), b + kSceneLeafFaces);
  const std::span<const double> axis[3] = {m.x, m.y, m.z};
  for (std::size_t i = b; i < e; ++i)
    for (int c = 0; c < 3; ++c) {
      const uint32_t v = m.tri[3 * std::size_t{leaves->order[i]} + static_cast<std::size_t>(c)];
      for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], axis[k][v]), hi[k] = std::max(hi[k], axis[k][v]);
    }
  constexpr double kMax = std::numeric_limits<float>::max();
  float flo[3], fhi[3];
  for (int k = 0; k < 3; ++k) {
    flo[k] = std::nextafter(static_cast<float>(std::clamp(lo[k] - s->origin[k], -kMax, kMax)), -INFINITY);
    fhi[k] = std::nextafter(static_cast<float>(std::clamp(hi[k] - s->origin[k], -kMax, kMax)), INFINITY);
  }
  RTCBounds* o = args->bounds_o;
  o->lower_x = flo[0], o->lower_y = flo[1], o->lower_z = flo[2];
  o->upper_x = fhi[0], o->upper_y = fhi[1], o->upper_z = fhi[2];
}

// SceneBuild::compact: a ray against a leaf's live faces, in double. The nearest hit (ties to
// the lower face) is kept in the RayContext; Embree's tfar is brought down to it (rounded up)
// so that the traversal prunes behind it.
void leaf_intersect(const RTCIntersectFunctionNArguments* args) {
  auto* rc = reinterpret_cast<RayContext*>(args->context);
  const MeshView& m = *rc->mesh;
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    RTCRayHitN* rh = args->rayhit;
    RTCRayN* ray = RTCRayHitN_RayN(rh, args->N);
    bool hit = false;
    static_cast<const Scene::Impl::LeafGeometry*>(args->geometryUserPtr)->for_each_face(args->primID, [&](uint32_t f) {
      double t, u, v;
      if (!ray_triangle(m, f, rc->o, rc->d, t, u, v)) return;
      if (u < -kRaySlack || v < -kRaySlack || u + v > 1 + kRaySlack) return;
      if (t < 0) {
        // Behind the origin: kept only within the slack, relative to the face's size (read
        // again only here; most hits are ahead).
        const auto a = vertex(m, m.tri[3 * f]), b = vertex(m, m.tri[3 * f + 1]), c = vertex(m, m.tri[3 * f + 2]);
        const double size = std::max({std::fabs(b[0] - a[0]) + std::fabs(b[1] - a[1]) + std::fabs(b[2] - a[2]),
                                      std::fabs(c[0] - a[0]) + std::fabs(c[1] - a[1]) + std::fabs(c[2] - a[2])});
        if (t < -kRaySlack * size) return;
        t = 0;
      }
      if (t < rc->best_t || (t == rc->best_t && f < rc->best_face)) rc->best_t = t, rc->best_face = f, hit = true;
    });
    if (!hit) continue;
    RTCRayN_tfar(ray, args->N, i) = std::nextafter(static_cast<float>(rc->best_t), INFINITY);
    RTCHitN* h = RTCRayHitN_HitN(rh, args->N);
    RTCHitN_geomID(h, args->N, i) = args->geomID;
    RTCHitN_primID(h, args->N, i) = args->primID;
    RTCHitN_u(h, args->N, i) = 0;
    RTCHitN_v(h, args->N, i) = 0;
    RTCHitN_Ng_x(h, args->N, i) = 0;
    RTCHitN_Ng_y(h, args->N, i) = 0;
    RTCHitN_Ng_z(h, args->N, i) = 1;
    RTCHitN_instID(h, args->N, i, 0) = RTC_INVALID_GEOMETRY_ID;
  }
}

// SceneBuild::compact: a geometry of leaves of kSceneLeafFaces faces (`faces`, empty: every
// face) in Morton order.
RTCGeometry make_leaves(Scene::Impl& s, const MeshView& mesh, std::span<const uint32_t> faces, Scene::Impl::LeafGeometry& leaves) {
  std::array<double, 3> unused;
  leaves.order.resize(faces.empty() ? mesh.num_faces() : faces.size());
  leaves.order.shrink_to_fit();
  morton_face_order(mesh, faces, unused, leaves.order);
  RTCGeometry g = rtcNewGeometry(s.device, RTC_GEOMETRY_TYPE_USER);
  rtcSetGeometryUserPrimitiveCount(g, static_cast<unsigned>((leaves.order.size() + kSceneLeafFaces - 1) / kSceneLeafFaces));
  rtcSetGeometryUserData(g, &leaves);  // what the callbacks get as geometryUserPtr
  rtcSetGeometryBoundsFunction(g, leaf_bounds, nullptr);
  rtcSetGeometryIntersectFunction(g, leaf_intersect);
  return g;
}

RTCGeometry make_triangles(Scene::Impl& s, const MeshView& mesh, std::span<const uint32_t> faces, bool refit) {
  // faces empty: every face of the mesh, vertices shared as they are; otherwise a compact copy
  // of just those faces and their vertices.
  RTCGeometry g = rtcNewGeometry(s.device, RTC_GEOMETRY_TYPE_TRIANGLE);
  const std::size_t nf = faces.empty() ? mesh.num_faces() : faces.size();
  std::vector<uint32_t>& local = s.local;
  std::vector<uint32_t> verts;
  if (!faces.empty()) {
    if (local.size() < mesh.num_vertices()) local.resize(mesh.num_vertices(), kNoFace);
    verts.reserve(faces.size());
    for (uint32_t f : faces)
      for (int k = 0; k < 3; ++k) {
        const uint32_t v = mesh.tri[3 * f + k];
        if (local[v] == kNoFace) local[v] = static_cast<uint32_t>(verts.size()), verts.push_back(v);
      }
  }
  const std::size_t nv = faces.empty() ? mesh.num_vertices() : verts.size();
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), nv));
  // The base geometry reads the mesh's own face buffer instead of a copy (12 bytes a face, half
  // the size of the input's buffers again on a 1M model). Embree reads an index buffer only when
  // it builds or refits: the compact BVH (RTC_SCENE_FLAG_COMPACT) keeps its own vertex ids per
  // primitive, and every build and refit below shares the buffer of the view it is given.
  uint32_t* ib = nullptr;
  if (faces.empty())
    share_faces(g, mesh);
  else
    ib = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), nf));
  if (!vb || rtcGetDeviceError(s.device) != RTC_ERROR_NONE) {
    rtcReleaseGeometry(g);
    throw std::runtime_error("Embree: out of memory for the mesh buffers");
  }
  if (faces.empty()) {
    upload_vertices(mesh, s, vb);
  } else {
    for (std::size_t i = 0; i < verts.size(); ++i) {
      const uint32_t v = verts[i];
      vb[3 * i] = static_cast<float>(mesh.x[v] - s.origin[0]);
      vb[3 * i + 1] = static_cast<float>(mesh.y[v] - s.origin[1]);
      vb[3 * i + 2] = static_cast<float>(mesh.z[v] - s.origin[2]);
    }
    for (std::size_t i = 0; i < faces.size(); ++i)
      for (int k = 0; k < 3; ++k) ib[3 * i + k] = local[mesh.tri[3 * faces[i] + k]];
    for (uint32_t v : verts) local[v] = kNoFace;
  }
  // Refit keeps the tree when only positions change; the patch tree is rebuilt on every edit, so
  // it takes Embree's fast (Morton) builder.
  rtcSetGeometryBuildQuality(g, refit ? RTC_BUILD_QUALITY_REFIT : RTC_BUILD_QUALITY_LOW);
  return g;
}

void build_all(Scene::Impl& s, const MeshView& mesh) {
  if (s.patch_scene) rtcReleaseScene(s.patch_scene);
  s.patch_scene = nullptr;
  if (s.scene) rtcReleaseScene(s.scene);
  s.scene = rtcNewScene(s.device);
  rtcSetSceneFlags(s.scene, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_COMPACT);
  const bool balanced = s.build == SceneBuild::balanced;
  rtcSetSceneBuildQuality(s.scene, balanced ? RTC_BUILD_QUALITY_MEDIUM : RTC_BUILD_QUALITY_LOW);
  s.base = nullptr;
  s.num_faces = s.base_faces = mesh.num_faces();
  s.base_vertices = mesh.num_vertices();
  s.dead.assign(s.base_faces, 0);
  s.patch_faces.clear();
  s.in_patch.assign(s.num_faces, 0);
  s.base_leaves.order.clear();
  s.patch_leaves.order.clear();
  if (s.num_faces > 0 && s.build == SceneBuild::compact) {
    // The leaves' tree is small (one primitive per kSceneLeafFaces faces): the SAH builder
    // costs little on it, and a refit is a rebuild.
    rtcSetSceneBuildQuality(s.scene, RTC_BUILD_QUALITY_MEDIUM);
    RTCGeometry g = make_leaves(s, mesh, {}, s.base_leaves);
    s.bounds_mesh = &mesh;
    rtcCommitGeometry(g);
    rtcAttachGeometryByID(s.scene, g, 0);
    rtcReleaseGeometry(g);
    s.base = g;
    rtcCommitScene(s.scene);
    s.bounds_mesh = nullptr;
  } else if (s.num_faces > 0) {
    // A geometry built for refitting makes Embree take its SAH builder whatever the scene's
    // quality, so the fast build gives that up (a refit then rebuilds, quickly).
    RTCGeometry g = make_triangles(s, mesh, {}, balanced);
    rtcSetGeometryUserData(g, &s);
    rtcSetGeometryIntersectFilterFunction(g, dead_filter);
    rtcCommitGeometry(g);
    rtcAttachGeometryByID(s.scene, g, 0);
    rtcReleaseGeometry(g);
    s.base = g;
    rtcCommitScene(s.scene);
  } else {
    rtcCommitScene(s.scene);
  }
  if (rtcGetDeviceError(s.device) != RTC_ERROR_NONE) throw std::runtime_error("Embree: scene build failed");
}

}  // namespace

Scene::Scene(const MeshView& mesh, SceneBuild build) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.build = build;
  const Box3 box = face_bounding_box(mesh);
  s.origin = box.centre();
  const double extent = std::max(box.diagonal(), 1e-30);
  s.radius_pad = static_cast<float>(extent * 1e-6);
  s.device = rtcNewDevice(nullptr);
  if (!s.device) throw std::runtime_error("Embree: rtcNewDevice failed (error " + std::to_string(rtcGetDeviceError(nullptr)) + ")");
  build_all(s, mesh);
}

void Scene::update(const MeshView& mesh, std::span<const uint32_t> changed_faces) {
  Impl& s = *impl_;
  s.num_faces = mesh.num_faces();
  s.in_patch.resize(s.num_faces, 0);
  for (uint32_t f : changed_faces) {
    if (f < s.base_faces) s.dead[f] = 1;
    if (!s.in_patch[f]) s.in_patch[f] = 1, s.patch_faces.push_back(f);
  }
  if (s.base == nullptr || 4 * s.patch_faces.size() > s.base_faces) {
    build_all(s, mesh);
    return;
  }
  std::sort(s.patch_faces.begin(), s.patch_faces.end());
  if (s.patch_scene) rtcReleaseScene(s.patch_scene);
  s.patch_scene = nullptr;
  if (s.patch_faces.empty()) return;
  s.patch_scene = rtcNewScene(s.device);
  // Compact (indices, not vertex copies, in its leaves): 3x smaller, which counts after a large
  // update (9.6 -> ~3.3 MB for the 97k faces of a 55k-vertex ROI).
  rtcSetSceneFlags(s.patch_scene, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_COMPACT);
  rtcSetSceneBuildQuality(s.patch_scene, RTC_BUILD_QUALITY_LOW);
  s.patch_leaves.order.clear();
  const bool leaves = s.build == SceneBuild::compact;
  RTCGeometry g = leaves ? make_leaves(s, mesh, s.patch_faces, s.patch_leaves) : make_triangles(s, mesh, s.patch_faces, false);
  s.bounds_mesh = &mesh;
  rtcCommitGeometry(g);
  rtcAttachGeometryByID(s.patch_scene, g, 0);
  rtcReleaseGeometry(g);
  rtcCommitScene(s.patch_scene);
  s.bounds_mesh = nullptr;
  if (rtcGetDeviceError(s.device) != RTC_ERROR_NONE) throw std::runtime_error("Embree: scene update failed");
}

Scene::~Scene() = default;
Scene::Scene(Scene&&) noexcept = default;
Scene& Scene::operator=(Scene&&) noexcept = default;

const std::array<double, 3>& Scene::origin() const noexcept { return impl_->origin; }
std::size_t Scene::num_faces() const noexcept { return impl_->num_faces; }

void Scene::refit(const MeshView& mesh) {
  Impl& s = *impl_;
  if (!s.base) return;
  if (s.patch_scene || mesh.num_faces() != s.base_faces || mesh.num_vertices() != s.base_vertices) {
    build_all(s, mesh);
    return;
  }
  if (!s.base_leaves.order.empty()) {
    // The same leaves, their bounds read again (and the small tree over them rebuilt).
    s.bounds_mesh = &mesh;
    rtcCommitGeometry(s.base);
    rtcCommitScene(s.scene);
    s.bounds_mesh = nullptr;
    return;
  }
  auto* vb = static_cast<float*>(rtcGetGeometryBufferData(s.base, RTC_BUFFER_TYPE_VERTEX, 0));
  upload_vertices(mesh, s, vb);
  rtcUpdateGeometryBuffer(s.base, RTC_BUFFER_TYPE_VERTEX, 0);
  share_faces(s.base, mesh);  // the refit reads the faces: from this view, which may have moved
  rtcCommitGeometry(s.base);
  rtcCommitScene(s.scene);
}

void classify_surface_point(const MeshView& m, uint32_t f, double rel_tolerance, SurfacePoint& sp) {
  const uint32_t id[3] = {m.tri[3 * f], m.tri[3 * f + 1], m.tri[3 * f + 2]};
  const std::array<double, 3> p[3] = {vertex(m, id[0]), vertex(m, id[1]), vertex(m, id[2])};
  auto dist = [](const std::array<double, 3>& a, const std::array<double, 3>& b) {
    return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
  };
  const double len[3] = {dist(p[0], p[1]), dist(p[1], p[2]), dist(p[2], p[0])};  // edge k: k -> k+1
  const double tol = rel_tolerance * std::max({len[0], len[1], len[2]});
  sp.face = f;
  // Vertex case: the nearest vertex within tolerance.
  int best_v = -1;
  double best_vd = tol;
  for (int k = 0; k < 3; ++k) {
    const double d = dist(sp.point, p[k]);
    if (d <= best_vd) best_v = k, best_vd = d;
  }
  if (best_v >= 0) {
    sp.where = Location::vertex;
    sp.index = static_cast<uint8_t>(best_v);
    sp.bary = {0, 0, 0};
    sp.bary[best_v] = 1;
    sp.point = p[best_v];
    return;
  }
  // Edge case: distance to edge k equals the weight of the opposite vertex times its height.
  const double twice_area = [&] {
    const double ux = p[1][0] - p[0][0], uy = p[1][1] - p[0][1], uz = p[1][2] - p[0][2];
    const double vx = p[2][0] - p[0][0], vy = p[2][1] - p[0][1], vz = p[2][2] - p[0][2];
    const double nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    return std::sqrt(nx * nx + ny * ny + nz * nz);
  }();
  int best_e = -1;
  double best_ed = tol;
  for (int k = 0; k < 3; ++k) {
    const int opp = (k + 2) % 3;
    const double h = len[k] > 0 ? twice_area / len[k] : 0;
    const double d = std::fabs(sp.bary[opp]) * h;
    if (d <= best_ed) best_e = k, best_ed = d;
  }
  if (best_e >= 0) {
    const int a = best_e, b = (best_e + 1) % 3, o = (best_e + 2) % 3;
    const double s = sp.bary[a] + sp.bary[b];
    const double t = s > 0 ? std::clamp(sp.bary[b] / s, 0.0, 1.0) : 0.5;
    sp.where = Location::edge;
    sp.index = static_cast<uint8_t>(best_e);
    sp.bary[o] = 0;
    sp.bary[a] = 1 - t;
    sp.bary[b] = t;
    for (int k = 0; k < 3; ++k) sp.point[k] = (1 - t) * p[a][k] + t * p[b][k];
    return;
  }
  sp.where = Location::face;
  sp.index = 0;
}

namespace {

// Batches at least this large are answered in Morton (Z-order) order of their query points.
constexpr std::size_t kMortonBatch = 2048;

// The 21 low bits of v spread to every third bit.
uint64_t spread_bits3(uint64_t v) {
  v &= 0x1fffffu;
  v = (v | v << 32) & 0x1f00000000ffffull;
  v = (v | v << 16) & 0x1f0000ff0000ffull;
  v = (v | v << 8) & 0x100f00f00f00f00full;
  v = (v | v << 4) & 0x10c30c30c30c30c3ull;
  v = (v | v << 2) & 0x1249249249249249ull;
  return v;
}

// The query indices in Morton order of their points (ties by index; non-finite points first).
// Neighbouring queries then walk the same BVH nodes and faces while they are in cache: on the
// 1M-face lens, 200k scattered queries run 2-3x faster. Only the order of the work changes:
// each answer is computed exactly as before, so results do not depend on it.
std::vector<uint32_t> morton_order(std::span<const double> x, std::span<const double> y, std::span<const double> z) {
  const std::size_t n = x.size();
  std::array<double, 3> lo{}, hi{};
  lo.fill(std::numeric_limits<double>::infinity());
  hi.fill(-std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < n; ++i) {
    const double p[3] = {x[i], y[i], z[i]};
    for (int k = 0; k < 3; ++k)
      if (std::isfinite(p[k])) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
  }
  std::array<double, 3> scale{};
  for (int k = 0; k < 3; ++k) scale[k] = hi[k] > lo[k] ? 2097151.0 / (hi[k] - lo[k]) : 0.0;
  std::vector<std::pair<uint64_t, uint32_t>> key(n);
  parallel_blocks(n, 8192, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const double p[3] = {x[i], y[i], z[i]};
      uint64_t code = 0;
      if (std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]))
        for (int k = 0; k < 3; ++k) {
          const double c = std::clamp((p[k] - lo[k]) * scale[k], 0.0, 2097151.0);
          code |= spread_bits3(static_cast<uint64_t>(c)) << k;
        }
      key[i] = {code, static_cast<uint32_t>(i)};
    }
  });
  tbb::parallel_sort(key.begin(), key.end());
  std::vector<uint32_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = key[i].second;
  return order;
}

}  // namespace

namespace {

// The nearest face of every query within options.max_distance, found in Morton order of the
// queries; done(i, state) receives each query's answer (state.best_face == kNoFace: none).
template <class Done>
void nearest_faces(const Scene::Impl& s, const MeshView& mesh, std::span<const double> x, std::span<const double> y,
                   std::span<const double> z, const QueryOptions& options, Done&& done) {
  const std::vector<uint32_t> order =
      !options.coherent && x.size() >= kMortonBatch && x.size() <= std::numeric_limits<uint32_t>::max()
          ? morton_order(x, y, z)
          : std::vector<uint32_t>{};
  WorkMeter meter(options.checkpoint, x.size(), "closest points");
  parallel_blocks(x.size(), 64, [&](std::size_t lo, std::size_t hi) {
    meter.add(hi - lo);
    RTCPointQueryContext context;
    for (std::size_t j = lo; j < hi; ++j) {
      const std::size_t i = order.empty() ? j : order[j];
      // A bounded search starts with its bound as the best so far, so faces whose boxes lie
      // beyond it are skipped before the exact test (an answer beyond the bound is dropped).
      const double bound2 = std::isfinite(options.max_distance)
                                ? options.max_distance * options.max_distance * (1 + 1e-9)
                                : std::numeric_limits<double>::infinity();
      PointQueryState st{&s, false, &mesh, {x[i], y[i], z[i]}, bound2, kNoFace, {}, s.radius_pad};
      if (s.num_faces == 0) {
        done(i, st);
        continue;
      }
      RTCPointQuery q;
      q.x = static_cast<float>(x[i] - s.origin[0]);
      q.y = static_cast<float>(y[i] - s.origin[1]);
      q.z = static_cast<float>(z[i] - s.origin[2]);
      q.time = 0;
      q.radius = std::isfinite(options.max_distance)
                     ? static_cast<float>(options.max_distance) * (1 + 1e-6f) + s.radius_pad
                     : std::numeric_limits<float>::infinity();
      // The patch tree first: it holds the faces an edit changed, which is where queries after
      // an edit tend to be (its snap measures, the next update's projection). Its answer
      // shrinks the radius before the base tree, whose faces there are all dead, is searched;
      // the other way round the base search widened until it met live faces beyond the edit
      // (21 ms for 2,300 queries after a 52k-vertex update of a 1M model). The answer is the
      // same either way: closest face, ties to the lower face id.
      if (s.patch_scene) {
        st.in_patch = true;
        rtcInitPointQueryContext(&context);
        rtcPointQuery(s.patch_scene, &q, &context, point_query_callback, &st);
        st.in_patch = false;
      }
      rtcInitPointQueryContext(&context);
      rtcPointQuery(s.scene, &q, &context, point_query_callback, &st);
      if (st.best_face != kNoFace && std::sqrt(st.best_d2) > options.max_distance) st.best_face = kNoFace;
      done(i, st);
    }
  });
}

}  // namespace

void Scene::closest_points(const MeshView& mesh, std::span<const double> x, std::span<const double> y,
                           std::span<const double> z, std::span<SurfacePoint> out, const QueryOptions& options) const {
  nearest_faces(*impl_, mesh, x, y, z, options, [&](std::size_t i, const PointQueryState& st) {
    SurfacePoint& sp = out[i];
    sp = SurfacePoint{};
    if (st.best_face == kNoFace) return;
    sp.bary = {st.best.b0, st.best.b1, st.best.b2};
    sp.point = {st.best.px, st.best.py, st.best.pz};
    classify_surface_point(mesh, st.best_face, options.rel_tolerance, sp);
    const double dx = sp.point[0] - x[i], dy = sp.point[1] - y[i], dz = sp.point[2] - z[i];
    sp.distance = std::sqrt(dx * dx + dy * dy + dz * dz);
  });
}

void Scene::closest_distances(const MeshView& mesh, std::span<const double> x, std::span<const double> y,
                              std::span<const double> z, std::span<double> out, const QueryOptions& options) const {
  nearest_faces(*impl_, mesh, x, y, z, options, [&](std::size_t i, const PointQueryState& st) {
    out[i] = st.best_face == kNoFace ? std::numeric_limits<double>::infinity() : std::sqrt(st.best_d2);
  });
}

void Scene::ray_hits(const MeshView& mesh, std::span<const double> x, std::span<const double> y,
                     std::span<const double> z, const std::array<double, 3>& direction, RaySense sense,
                     std::span<SurfacePoint> out, const QueryOptions& options) const {
  const Impl& s = *impl_;
  const double dn = std::sqrt(direction[0] * direction[0] + direction[1] * direction[1] + direction[2] * direction[2]);
  const std::array<double, 3> dir = {direction[0] / dn, direction[1] / dn, direction[2] / dn};
  WorkMeter meter(options.checkpoint, x.size(), "ray hits");
  parallel_blocks(x.size(), 64, [&](std::size_t lo, std::size_t hi) {
    meter.add(hi - lo);
    RayContext rc;
    rc.mesh = &mesh;
    for (std::size_t i = lo; i < hi; ++i) {
      SurfacePoint& sp = out[i];
      sp = SurfacePoint{};
      if (s.num_faces == 0 || !(dn > 0)) continue;
      const std::array<double, 3> o = {x[i], y[i], z[i]};
      double best_t = std::numeric_limits<double>::infinity();
      uint32_t best_f = kNoFace;
      std::array<double, 3> best_b{};
      for (int pass = 0; pass < 2; ++pass) {
        if (pass == 0 && sense == RaySense::backward) continue;
        if (pass == 1 && sense == RaySense::forward) continue;
        const double sgn = pass == 0 ? 1.0 : -1.0;
        RTCRayHit rh;
        rh.ray.org_x = static_cast<float>(o[0] - s.origin[0]);
        rh.ray.org_y = static_cast<float>(o[1] - s.origin[1]);
        rh.ray.org_z = static_cast<float>(o[2] - s.origin[2]);
        rh.ray.dir_x = static_cast<float>(sgn * dir[0]);
        rh.ray.dir_y = static_cast<float>(sgn * dir[1]);
        rh.ray.dir_z = static_cast<float>(sgn * dir[2]);
        rh.ray.tnear = 0;
        rh.ray.tfar = std::numeric_limits<float>::infinity();
        rh.ray.time = 0;
        rh.ray.mask = 0xFFFFFFFFu;
        rh.ray.id = 0;
        rh.ray.flags = 0;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        for (int part = 0; part < 2; ++part) {
          RTCScene sc = part == 0 ? s.scene : s.patch_scene;
          if (!sc) continue;
          rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
          rh.ray.tfar = std::numeric_limits<float>::infinity();
          const std::array<double, 3> d = {sgn * dir[0], sgn * dir[1], sgn * dir[2]};
          rc.o = o, rc.d = d;
          rc.best_t = std::numeric_limits<double>::infinity(), rc.best_face = kNoFace;
          rtcInitIntersectContext(&rc.context);
          rtcIntersect1(sc, &rc.context, &rh);
          if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
          double t;
          std::array<double, 3> b;
          // Leaves (SceneBuild::compact) report their nearest face through the context.
          const bool leaves = !(part == 0 ? s.base_leaves : s.patch_leaves).order.empty();
          const uint32_t hf = leaves ? rc.best_face : (part == 0 ? rh.hit.primID : s.patch_faces[rh.hit.primID]);
          if (hf == kNoFace) continue;
          if (!refine_ray_hit(mesh, hf, o, d, t, b)) continue;
          t = std::max(t, 0.0);
          if (t < best_t || (t == best_t && hf < best_f)) {
            best_t = t;
            best_f = hf;
            best_b = b;
          }
        }
      }
      if (best_f == kNoFace) continue;
      const uint32_t* id = &mesh.tri[3 * best_f];
      sp.bary = best_b;
      for (int k = 0; k < 3; ++k) {
        const std::span<const double>& coord = k == 0 ? mesh.x : (k == 1 ? mesh.y : mesh.z);
        sp.point[k] = best_b[0] * coord[id[0]] + best_b[1] * coord[id[1]] + best_b[2] * coord[id[2]];
      }
      classify_surface_point(mesh, best_f, options.rel_tolerance, sp);
      const double dx = sp.point[0] - o[0], dy = sp.point[1] - o[1], dz = sp.point[2] - o[2];
      sp.distance = std::sqrt(dx * dx + dy * dy + dz * dz);
    }
  });
}

namespace {

// A search within `reach` (capped at the caller's bound), then within the bound for the queries
// it left unanswered (missing(out[i])); `search` is the Scene query to run.
template <class T, class Missing>
void reach_first(const Scene& scene, const MeshView& mesh, std::span<const double> x, std::span<const double> y,
                 std::span<const double> z, std::span<T> out, double reach, QueryOptions options,
                 void (Scene::*search)(const MeshView&, std::span<const double>, std::span<const double>,
                                       std::span<const double>, std::span<T>, const QueryOptions&) const,
                 Missing&& missing) {
  const double bound = options.max_distance;
  options.max_distance = std::min(reach, bound);
  (scene.*search)(mesh, x, y, z, out, options);
  if (!(options.max_distance < bound)) return;
  std::vector<uint32_t> beyond;
  for (std::size_t i = 0; i < out.size(); ++i)
    if (missing(out[i])) beyond.push_back(static_cast<uint32_t>(i));
  if (beyond.empty()) return;
  std::vector<double> bx(beyond.size()), by(beyond.size()), bz(beyond.size());
  for (std::size_t k = 0; k < beyond.size(); ++k) bx[k] = x[beyond[k]], by[k] = y[beyond[k]], bz[k] = z[beyond[k]];
  std::vector<T> again(beyond.size());
  options.max_distance = bound;
  (scene.*search)(mesh, bx, by, bz, again, options);
  for (std::size_t k = 0; k < beyond.size(); ++k) out[beyond[k]] = again[k];
}

}  // namespace

void closest_distances_reach_first(const Scene& scene, const MeshView& mesh, std::span<const double> x,
                                   std::span<const double> y, std::span<const double> z, std::span<double> out,
                                   double reach, QueryOptions options) {
  reach_first(scene, mesh, x, y, z, out, reach, options, &Scene::closest_distances, [](double d) { return std::isinf(d); });
}

void closest_points_reach_first(const Scene& scene, const MeshView& mesh, std::span<const double> x,
                                std::span<const double> y, std::span<const double> z, std::span<SurfacePoint> out,
                                double reach, QueryOptions options) {
  reach_first(scene, mesh, x, y, z, out, reach, options, &Scene::closest_points,
              [](const SurfacePoint& sp) { return sp.where == Location::none; });
}

}  // namespace lode::kernels
