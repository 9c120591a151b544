// Plane sections of a triangle mesh: the polylines where a plane cuts the surface (the section
// outlines geologists digitise on cross- and long-sections, and edit before an update).
//
// Method: marching triangles with symbolic perturbation. Each vertex's side of the plane is
// evaluated once (a vertex exactly on the plane counts as above it, as if the plane were moved
// down by an infinitesimal), so every face is cut by zero or two of its edges and every cut edge
// gives one crossing node shared by the faces around it: the segments chain by shared edges into
// closed loops on a closed manifold and open lines ending at border edges, with no special case
// for vertices, edges or faces lying in the plane. A crossing at a vertex on the plane is that
// vertex's position, bit for bit; the consecutive copies it gives (one per cut edge around the
// vertex) are merged, and a loop that shrinks to one point (the plane only touching the surface)
// is dropped. For an axis-aligned plane the side test is exact (a subtraction's sign) and every
// crossing's coordinate along the axis is the plane's value exactly.
//
// Each polyline runs so that the outward in-plane normal (the face normals' part in the plane)
// is on its right seen from the side the plane normal points to: counter-clockwise around a
// closed solid's section. offset_section_lines uses that to push a line out or in.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "kernels/core/mesh_view.hpp"

namespace lode::kernels {

struct Plane {
  std::array<double, 3> point{0, 0, 0};
  std::array<double, 3> normal{0, 0, 1};  ///< need not be unit; non-zero
  int axis = -1;                          ///< 0, 1, 2 when normal is +-that axis exactly; -1 otherwise
};

/// Owning polylines (polyline i is points [start[i], start[i+1]); closed loops not repeated).
struct SectionLines {
  std::vector<double> x, y, z;
  std::vector<uint32_t> start{0};
  std::vector<uint8_t> closed;
  [[nodiscard]] std::size_t num_polylines() const noexcept { return closed.size(); }
  [[nodiscard]] PolylinesView view() const noexcept { return {x, y, z, start, closed}; }
};

struct SectionStats {
  std::size_t faces_cut = 0;
  std::size_t loops = 0, open_lines = 0;
  std::size_t branching_nodes = 0;  ///< crossings on non-manifold edges (met by more than two faces)
  std::size_t dropped = 0;          ///< chains that shrank to a point (the plane touches the surface)
};

/// The section of `m` by `plane`, appended to `out`. Polylines come in a fixed order (by the
/// lowest face that starts them), so the output does not depend on the thread count.
SectionStats plane_section(const MeshView& m, const Plane& plane, SectionLines& out);

/// Pushes the polylines [first, out.num_polylines()) within `plane` by `distance` along the
/// outward in-plane normal (negative: inward): each segment moves by `distance` along its
/// normal and the moved segments are joined where their lines cross (a mitre), or, at a corner
/// sharper than 120 degrees that the push opens up, by one point per segment (a bevel, no
/// spike). Segments the push reverses (short ones at corners it closes) are removed and their
/// neighbours joined, and the small loops where the pushed line folds over itself are cut out,
/// so no line doubles back on itself. A closed line pushed in farther than it is wide vanishes.
/// Returns the number of lines that vanished.
std::size_t offset_section_lines(SectionLines& lines, std::size_t first, const Plane& plane, double distance);

/// Resamples the polylines [first, ...) at arc-length `step`: each polyline gets
/// ceil(length / step) equal pieces (open lines keep their end points).
void resample_section_lines(SectionLines& lines, std::size_t first, double step);

/// Removes, from the polylines [first, ...), every point where the line turns straight back on
/// itself (the segments on either side overlap: what the update refuses, since no surface holds
/// both) and every point repeating the one before, until none is; a closed line left with fewer than 3 points, or an open one with fewer
/// than 2, goes. The offset and the resampling are built not to make such points; this is the
/// guard for what they miss. Returns the number of lines that went.
std::size_t remove_spikes(SectionLines& lines, std::size_t first);

}  // namespace lode::kernels
