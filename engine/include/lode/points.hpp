// Constraint points (drillhole contacts, spot interpretations): positions with optional normals.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace lode {

struct PointSet {
  std::vector<double> x, y, z;
  std::vector<double> nx, ny, nz;  ///< empty, or one normal per point
  [[nodiscard]] std::size_t size() const noexcept { return x.size(); }
  [[nodiscard]] bool has_normals() const noexcept { return !nx.empty(); }
};

namespace io {

/// Reads points from CSV rows `x,y,z` or `x,y,z,nx,ny,nz` (header optional; separators `,` `;`
/// tab or blanks; every row the same width), from OBJ `v` records, or from the PointSet elements
/// of an OMF file (.omf, all of them, in order). Throws InvalidInput naming
/// the file and line for anything malformed (NaN, missing columns, mixed widths, no points).
PointSet read_points(const std::filesystem::path& path);
struct ReadOptions;
/// The same; for an OMF file options.element names the one PointSet to read, and the
/// elements skipped are reported through options.warnings (lode/io.hpp ReadOptions).
PointSet read_points(const std::filesystem::path& path, const ReadOptions& options);
PointSet read_points_bytes(std::string_view bytes, bool obj, const std::string& name);

}  // namespace io
}  // namespace lode
