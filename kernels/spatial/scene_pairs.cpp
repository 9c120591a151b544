// Scene::intersecting_pairs: the self-intersection check of a region against the whole mesh,
// with candidates from the resident Embree index instead of a tree built for the check. Each
// group of a few consecutive faces of the region (neighbours, mostly: ids follow the surface)
// queries the index once with a sphere around the group's box (rtcPointQuery, both the base and
// the patch tree); every candidate's box is made once and tested against each face of the group,
// and the overlapping pairs are decided exactly (faces_intersect_improperly), except those
// through a certified shared corner. Pairs inside the region are decided once, from their lower
// face. One query per face spent most of its time walking the same tree nodes and re-reading
// the same candidates for each of a face's neighbours.
#include <embree3/rtcore.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "kernels/core/parallel.hpp"
#include "kernels/core/radix_sort.hpp"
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

// Faces per query: a group's box grows with it and so does its candidate list; at 16 the
// traversal and candidate boxes are shared by neighbours without many more box tests.
constexpr uint32_t kGroup = 16;

struct PairQuery {
  const Scene::Impl* impl;
  const MeshView* mesh;
  const std::vector<uint64_t>* in_region;  // bitmap over faces
  const IndexScratch* certified;
  std::vector<std::pair<uint32_t, uint32_t>>* out;
  bool in_patch = false;
  uint32_t n = 0;  // faces in the group
  Box group{};     // their union: most candidates of the sphere around it miss it
  uint32_t f[kGroup]{};
  Box box[kGroup]{};
  Vec3d tf[kGroup][3]{};
  uint32_t vf[kGroup][3]{};
};

bool in_region(const std::vector<uint64_t>& bits, uint32_t g) { return (bits[g >> 6] >> (g & 63)) & 1u; }

bool pair_callback(RTCPointQueryFunctionArguments* args) {
  auto* q = static_cast<PairQuery*>(args->userPtr);
  const MeshView& m = *q->mesh;
  auto test = [&](uint32_t g) {
    const Box bg = face_box(m, g);
    if (!overlap(q->group, bg)) return;
    const bool g_in = in_region(*q->in_region, g);
    uint32_t vg[3] = {m.tri[3 * g], m.tri[3 * g + 1], m.tri[3 * g + 2]};
    Vec3d tg[3];
    bool have_tg = false;
    for (uint32_t i = 0; i < q->n; ++i) {
      const uint32_t f = q->f[i];
      if (g == f) continue;
      if (g < f && g_in) continue;  // decided from g's side
      if (!overlap(q->box[i], bg)) continue;
      if (q->certified) {
        bool skip = false;
        for (uint32_t v : q->vf[i])
          if ((v == vg[0] || v == vg[1] || v == vg[2]) && q->certified->get(v) == 1) skip = true;
        if (skip) continue;
      }
      if (!have_tg) {
        for (int k = 0; k < 3; ++k) tg[k] = {m.x[vg[k]], m.y[vg[k]], m.z[vg[k]]};
        have_tg = true;
      }
      if (faces_intersect_improperly(q->tf[i], q->vf[i], tg, vg)) q->out->emplace_back(std::min(f, g), std::max(f, g));
    }
  };
  if (q->in_patch) q->impl->for_each_patch_face(args->primID, test);
  else q->impl->for_each_base_face(args->primID, test);
  return false;
}

}  // namespace

std::vector<std::pair<uint32_t, uint32_t>> Scene::intersecting_pairs(const MeshView& mesh,
                                                                     std::span<const uint32_t> faces,
                                                                     const IndexScratch* certified,
                                                                     const Checkpoint* checkpoint) const {
  const Impl& s = *impl_;
  std::vector<std::pair<uint32_t, uint32_t>> pairs;
  if (faces.empty() || !s.scene) return pairs;
  std::vector<uint64_t> bits((mesh.num_faces() + 63) / 64, 0);
  for (uint32_t f : faces) bits[f >> 6] |= uint64_t{1} << (f & 63);
  // The faces in Morton order of their box centres, so that consecutive ones are neighbours
  // (sorted ids are not: a region's faces come from rows of the mesh far apart, and appended
  // ones from wherever the edit was).
  std::vector<uint32_t> order(faces.begin(), faces.end());
  {
    Box all{{INFINITY, INFINITY, INFINITY}, {-INFINITY, -INFINITY, -INFINITY}};
    std::vector<std::array<double, 3>> centre(faces.size());
    for (std::size_t i = 0; i < faces.size(); ++i) {
      const Box b = face_box(mesh, faces[i]);
      for (int a = 0; a < 3; ++a) {
        centre[i][a] = 0.5 * (b.lo[a] + b.hi[a]);
        all.lo[a] = std::min(all.lo[a], centre[i][a]), all.hi[a] = std::max(all.hi[a], centre[i][a]);
      }
    }
    auto spread = [](uint32_t v) {  // 10 bits to every third of 30
      v &= 0x3FF;
      v = (v | (v << 16)) & 0x030000FF;
      v = (v | (v << 8)) & 0x0300F00F;
      v = (v | (v << 4)) & 0x030C30C3;
      v = (v | (v << 2)) & 0x09249249;
      return v;
    };
    std::vector<std::pair<uint32_t, uint32_t>> keyed(faces.size()), tmp;
    for (std::size_t i = 0; i < faces.size(); ++i) {
      uint32_t code = 0;
      for (int a = 0; a < 3; ++a) {
        const double ext = all.hi[a] - all.lo[a];
        const double t = ext > 0 ? (centre[i][a] - all.lo[a]) / ext : 0;
        code |= spread(static_cast<uint32_t>(std::clamp(t, 0.0, 1.0) * 1023)) << a;
      }
      keyed[i] = {code, faces[i]};
    }
    stable_radix_sort(keyed, tmp, [](const std::pair<uint32_t, uint32_t>& e) { return e.first; }, 30);
    for (std::size_t i = 0; i < faces.size(); ++i) order[i] = keyed[i].second;
  }
  constexpr std::size_t kBlock = 512;
  const std::size_t nblocks = (faces.size() + kBlock - 1) / kBlock;
  std::vector<std::vector<std::pair<uint32_t, uint32_t>>> found(nblocks);
  WorkMeter meter(checkpoint, nblocks, "region self-intersection search");
  parallel_blocks(nblocks, 1, [&](std::size_t b0, std::size_t b1) {
    RTCPointQueryContext context;
    for (std::size_t b = b0; b < b1; ++b) {
      meter.add(1);
      const std::size_t lo = b * kBlock, hi = std::min(faces.size(), lo + kBlock);
      for (std::size_t i = lo; i < hi;) {
        PairQuery q{&s, &mesh, &bits, certified, &found[b]};
        Box all{{INFINITY, INFINITY, INFINITY}, {-INFINITY, -INFINITY, -INFINITY}};
        double largest = 0;  // the largest member's box diagonal
        // A face joins the group while the group's box stays within three times its largest
        // member's (a jump of the Morton order starts a new group).
        for (; i < hi && q.n < kGroup; ++i) {
          const Box fb = face_box(mesh, order[i]);
          Box u = all;
          double diag = 0, udiag = 0;
          for (int a = 0; a < 3; ++a) {
            u.lo[a] = std::min(u.lo[a], fb.lo[a]), u.hi[a] = std::max(u.hi[a], fb.hi[a]);
            diag += (fb.hi[a] - fb.lo[a]) * (fb.hi[a] - fb.lo[a]);
            udiag += (u.hi[a] - u.lo[a]) * (u.hi[a] - u.lo[a]);
          }
          const double big = std::max(largest, std::sqrt(diag));
          if (q.n > 0 && std::sqrt(udiag) > 3 * big) break;
          largest = big;
          all = u;
          const uint32_t n = q.n++;
          q.f[n] = order[i];
          q.box[n] = fb;
          for (int k = 0; k < 3; ++k) {
            q.vf[n][k] = mesh.tri[3 * q.f[n] + k];
            q.tf[n][k] = {mesh.x[q.vf[n][k]], mesh.y[q.vf[n][k]], mesh.z[q.vf[n][k]]};
          }
        }
        q.group = all;
        // A sphere around the group's box, in the local float frame, padded for the float
        // rounding.
        RTCPointQuery pq;
        double c[3], r2 = 0;
        for (int a = 0; a < 3; ++a) {
          c[a] = 0.5 * (all.lo[a] + all.hi[a]);
          const double h = 0.5 * (all.hi[a] - all.lo[a]);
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
