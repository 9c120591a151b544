// The inside of Scene (kernels/spatial/scene.hpp), shared by the files that implement its
// queries. Not part of any public interface.
#pragma once

#include <embree3/rtcore.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "kernels/spatial/scene.hpp"

namespace lode::kernels {

struct Scene::Impl {
  RTCDevice device = nullptr;
  // Two separate scenes, so that an edit re-commits only the small one: Embree re-processes
  // every geometry of a scene on commit, which for the base tree of a 1M-face mesh costs as
  // much as a refit.
  RTCScene scene = nullptr;        // the faces the index was built with (base)
  RTCScene patch_scene = nullptr;  // faces changed or added since, or null
  RTCGeometry base = nullptr;
  SceneBuild build = SceneBuild::balanced;
  std::array<double, 3> origin{0, 0, 0};
  std::size_t num_faces = 0;
  std::size_t base_faces = 0, base_vertices = 0;
  std::vector<uint8_t> dead;            // per base face: 1 when its live version is in the patch
  std::vector<uint32_t> patch_faces;    // patch primitive -> face id, increasing
  std::vector<uint8_t> in_patch;        // per face: 1 when it is in patch_faces
  std::vector<uint32_t> local;          // per vertex scratch for the patch's vertex numbering (all kNoFace between uses)
  // SceneBuild::compact: a tree's primitive p is the leaf of faces order[p * kSceneLeafFaces, ...)
  // (fewer in the last leaf), Embree user geometry whose callbacks get the LeafGeometry. An empty
  // order means the tree holds triangles (base primitive p is face p, patch primitive p is
  // patch_faces[p]).
  struct LeafGeometry {
    const Impl* impl = nullptr;
    bool base = true;  // base leaves skip dead faces
    std::vector<uint32_t> order;
    template <class F>
    void for_each_face(unsigned prim, F&& f) const {
      const std::size_t lo = std::size_t{prim} * kSceneLeafFaces, hi = std::min(order.size(), lo + kSceneLeafFaces);
      for (std::size_t i = lo; i < hi; ++i)
        if (!base || !impl->dead[order[i]]) f(order[i]);
    }
  };
  LeafGeometry base_leaves, patch_leaves;
  const MeshView* bounds_mesh = nullptr;  // the view the leaves' bounds are read from, while Embree builds
  // Slack added to Embree's float search radius so that float rounding of the boxes (relative
  // 2^-24 of the local extent) can never prune the face that is closest in double.
  float radius_pad = 0;

  Impl() {
    base_leaves.impl = patch_leaves.impl = this;
    patch_leaves.base = false;
  }
  Impl(const Impl&) = delete;  // the leaves point back at it
  Impl& operator=(const Impl&) = delete;

  /// Calls f(face) for each live face of base primitive `prim`.
  template <class F>
  void for_each_base_face(unsigned prim, F&& f) const {
    if (base_leaves.order.empty()) {
      if (!dead[prim]) f(static_cast<uint32_t>(prim));
    } else {
      base_leaves.for_each_face(prim, f);
    }
  }
  /// Calls f(face) for each face of patch primitive `prim`.
  template <class F>
  void for_each_patch_face(unsigned prim, F&& f) const {
    if (patch_leaves.order.empty()) f(patch_faces[prim]);
    else patch_leaves.for_each_face(prim, f);
  }

  ~Impl() {
    if (patch_scene) rtcReleaseScene(patch_scene);
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

}  // namespace lode::kernels
