// The inside of Scene (kernels/spatial/scene.hpp), shared by the files that implement its
// queries. Not part of any public interface.
#pragma once

#include <embree3/rtcore.h>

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
  // Slack added to Embree's float search radius so that float rounding of the boxes (relative
  // 2^-24 of the local extent) can never prune the face that is closest in double.
  float radius_pad = 0;

  ~Impl() {
    if (patch_scene) rtcReleaseScene(patch_scene);
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

}  // namespace lode::kernels
