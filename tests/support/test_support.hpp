// Helpers shared by the test files: small meshes, temporary directories, running the `lode`
// binary, and the geological properties tests assert (manifold, closed, vertices on lines).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "lode/mesh.hpp"

namespace lode::test {

/// A unit-free axis-aligned box [lo, hi], 12 triangles, outward-oriented.
Mesh make_box(double x0, double y0, double z0, double x1, double y1, double z1);

/// A UV-sphere-like lens at mine coordinates (centre 500000.37, 7000000.81, 250): `rings`
/// latitude rings of `around` vertices, a single vertex at each pole closing a fan of
/// `around` thin triangles (the end closure of lofted and UV-style wireframes), bumps on the
/// surface, and each pole raised `apex` metres above the surface so it is a cone apex. Closed,
/// manifold, outward.
Mesh make_fan_pole_lens(uint32_t around = 300, uint32_t rings = 40, double apex = 3.0);

/// A fandisk-like machined part at mine coordinates (corner 500000.25, 7000000.5, 100): a
/// five-sided profile (corners of 90, 116, 115, 52 and 90 degrees, one side a concave circular
/// arc) extruded up to a curved top (a cosine ridge across x and a sine swell across y), in
/// triangles about `step` metres across. Sharp edges: the five vertical edges and both rims
/// (dihedral angles 52-90 degrees, varying along the top rim); ten corners where three feature
/// lines meet; smooth curved faces between them. Closed, manifold, outward.
Mesh make_cad_part(double step = 2.0);

/// Moves the topmost vertex (the first of the highest) down by `depth`: through the bottom of
/// a lens deeper than `depth`, a spike whose faces cross the far side.
void push_top_down(Mesh& m, double depth);

/// A fresh directory under the system temp dir, removed when the object goes away.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  [[nodiscard]] std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

struct RunResult {
  int exit_code = -1;
  std::string out, err;
};

/// Runs the built `lode` binary with the given arguments (no shell), capturing its output.
RunResult run_lode(const std::vector<std::string>& args);
/// The same, sending `signal` to the child `delay_ms` milliseconds after it started.
RunResult run_lode_signalled(const std::vector<std::string>& args, int signal, int delay_ms);

/// tests/data/<relative>: inputs written for Lode (malformed files, fuzz regressions).
std::filesystem::path data_path(const std::string& relative);

/// ../shared/data/real/<relative> beside the source tree (PROVENANCE.md there says where each
/// file comes from). The project holds no copies of these files, so a test reads them where they
/// are; a missing file throws (the test fails naming the path; CI always has shared/).
std::filesystem::path real_path(const std::string& relative);

/// The folder real_path() resolves against.
std::filesystem::path real_dir();

std::string read_text(const std::filesystem::path& p);

}  // namespace lode::test
