// The pieces `make_view` is built from (engine/src/view_*.cpp), shared between those files and
// their tests; not public API.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "lode/mesh.hpp"

namespace lode::view_detail {

/// Throws InvalidInput naming `what` ("old", "new") for arrays of unequal length or ids out of range.
void validate_mesh(const Mesh& m, const char* what);

/// Positions of two meshes matched by their bits: equal ids <=> bit-identical (x, y, z).
struct PositionIds {
  std::vector<uint32_t> before, after;  ///< one id per vertex
  std::vector<uint8_t> id_in_before;    ///< per id: 1 when some vertex of `before` has it
  std::vector<uint8_t> id_in_after;
};
PositionIds match_positions(const Mesh& before, const Mesh& after);

/// Faces present in both meshes: the same three positions (by id) in the same cyclic order.
struct FaceMatch {
  std::vector<uint8_t> after_shared;   ///< per face of `after`: 1 when `before` has it too
  std::vector<uint8_t> before_shared;  ///< per face of `before`: 1 when `after` has it too
};
FaceMatch match_faces(const Mesh& before, const Mesh& after, const PositionIds& ids);

/// signed_displacement with the matching already done; `queried` receives the number of
/// vertices that needed a closest-point query.
std::vector<double> signed_displacement(const Mesh& before, const Mesh& after, const PositionIds& ids,
                                        std::size_t& queried);

/// The old faces `keep` (ids into before.tri) as a compact mesh, vertex-clustered on a uniform
/// grid (Rossignac & Borrel, "Multi-resolution 3D approximations for rendering complex scenes",
/// 1993) until it has at most `max_faces` faces when it has more.
struct Ghost {
  Mesh mesh;
  bool decimated = false;
};
Ghost build_ghost(const Mesh& before, const std::vector<uint32_t>& keep, std::size_t max_faces);

/// Edges bounding the faces that have a moved vertex: each segment as two points, world
/// coordinates, flat (x0 y0 z0 x1 y1 z1 ...), in face order.
std::vector<double> moved_outline(const Mesh& after, const std::vector<uint8_t>& moved);

/// RFC 4648 base64 with padding.
std::string base64(std::string_view bytes);

/// The assets compiled in from viewer/ (the generated view_assets.cpp): the page template and
/// its script always; three.js and OrbitControls empty when viewer/node_modules was missing at
/// build time.
struct Assets {
  std::string_view page_html, view_js, three_core, three_module, orbit_controls, three_version;
};
const Assets& assets() noexcept;

}  // namespace lode::view_detail
