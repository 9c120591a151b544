// Scene::intersecting_pairs: the self-intersection check of a region against the whole mesh,
// with candidates from the resident Embree index instead of a tree built for the check. Each
// face of the region queries the index with a sphere around its box (rtcPointQuery, both the
// base and the patch tree); every face whose box overlaps it is decided exactly
// (faces_intersect_improperly). Pairs inside the region are decided once, from their lower face.
#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>

#include "kernels/core/parallel.hpp"
#include "kernels/geometry/tri_tri_intersect.hpp"
#include "kernels/spatial/scene.hpp"
#include "kernels/spatial/scene_impl.hpp"

namespace lode::kernels {
namespace {

struct Box {
  double lo[3], hi[3];
};

Box face_box(const MeshView& m, uint32_t f) {
  Box b{{INFINITY, INFINITY, INFINITY}, {-INFINITY, -INFINITY, -INFINITY}};
  for (int k = 0; k < 3; ++k) {
    const uint32_t v = m.tri[3 * f + k];
    const double p[3] = {m.x[v], m.y[v], m.z[v]};
    for (int a = 0; a < 3; ++a) b.lo[a] = std::min(b.lo[a], p[a]), b.hi[a] = std::max(b.hi[a], p[a]);
  }
  return b;
}

bool overlap(const Box& a, const Box& b) {
  for (int k = 0; k < 3; ++k)
    if (a.hi[k] < b.lo[k] || b.hi[k] < a.lo[k]) return false;
  return true;
}

struct PairQuery {
  const Scene::Impl* impl;
  const MeshView* mesh;
  const std::vector<uint64_t>* in_region;  // bitmap over faces
  bool in_patch;
  uint32_t f;
  Box box;
  Vec3d tf[3];
  uint32_t vf[3];
  std::vector<std::pair<uint32_t, uint32_t>>* out;
};

bool in_region(const std::vector<uint64_t>& bits, uint32_t g) { return (bits[g >> 6] >> (g & 63)) & 1u; }

bool pair_callback(RTCPointQueryFunctionArguments* args) {
  auto* q = static_cast<PairQuery*>(args->userPtr);
  const MeshView& m = *q->mesh;
  auto test = [&](uint32_t g) {
    if (g == q->f) return;
    if (g < q->f && in_region(*q->in_region, g)) return;  // decided from g's side
    if (!overlap(q->box, face_box(m, g))) return;
    Vec3d tg[3];
    uint32_t vg[3];
    for (int k = 0; k < 3; ++k) {
      vg[k] = m.tri[3 * g + k];
      tg[k] = {m.x[vg[k]], m.y[vg[k]], m.z[vg[k]]};
    }
    if (faces_intersect_improperly(q->tf, q->vf, tg, vg)) q->out->emplace_back(std::min(q->f, g), std::max(q->f, g));
  };
  if (q->in_patch) q->impl->for_each_patch_face(args->primID, test);
  else q->impl->for_each_base_face(args->primID, test);
  return false;
}

}  // namespace

std::vector<std::pair<uint32_t, uint32_t>> Scene::intersecting_pairs(const MeshView& mesh,
                                                                     std::span<const uint32_t> faces) const {
  const Impl& s = *impl_;
  std::vector<std::pair<uint32_t, uint32_t>> pairs;
  if (faces.empty() || !s.scene) return pairs;
  std::vector<uint64_t> bits((mesh.num_faces() + 63) / 64, 0);
  for (uint32_t f : faces) bits[f >> 6] |= uint64_t{1} << (f & 63);
  constexpr std::size_t kBlock = 512;
  const std::size_t nblocks = (faces.size() + kBlock - 1) / kBlock;
  std::vector<std::vector<std::pair<uint32_t, uint32_t>>> found(nblocks);
  parallel_blocks(nblocks, 1, [&](std::size_t b0, std::size_t b1) {
    RTCPointQueryContext context;
    for (std::size_t b = b0; b < b1; ++b) {
      const std::size_t lo = b * kBlock, hi = std::min(faces.size(), lo + kBlock);
      for (std::size_t i = lo; i < hi; ++i) {
        PairQuery q{&s, &mesh, &bits, false, faces[i], face_box(mesh, faces[i]), {}, {}, &found[b]};
        for (int k = 0; k < 3; ++k) {
          q.vf[k] = mesh.tri[3 * q.f + k];
          q.tf[k] = {mesh.x[q.vf[k]], mesh.y[q.vf[k]], mesh.z[q.vf[k]]};
        }
        // A sphere around the box, in the local float frame, padded for the float rounding.
        RTCPointQuery pq;
        double c[3], r2 = 0;
        for (int a = 0; a < 3; ++a) {
          c[a] = 0.5 * (q.box.lo[a] + q.box.hi[a]);
          const double h = 0.5 * (q.box.hi[a] - q.box.lo[a]);
          r2 += h * h;
        }
        pq.x = static_cast<float>(c[0] - s.origin[0]);
        pq.y = static_cast<float>(c[1] - s.origin[1]);
        pq.z = static_cast<float>(c[2] - s.origin[2]);
        pq.time = 0;
        pq.radius = static_cast<float>(std::sqrt(r2)) * (1 + 1e-5f) + 2 * s.radius_pad;
        rtcInitPointQueryContext(&context);
        rtcPointQuery(s.scene, &pq, &context, pair_callback, &q);
        if (s.patch_scene) {
          q.in_patch = true;
          rtcInitPointQueryContext(&context);
          rtcPointQuery(s.patch_scene, &pq, &context, pair_callback, &q);
        }
      }
    }
  });
  for (auto& v : found) pairs.insert(pairs.end(), v.begin(), v.end());
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  return pairs;
}

}  // namespace lode::kernels
