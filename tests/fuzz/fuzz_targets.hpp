// The fuzz targets: what each libFuzzer harness in tests/fuzz/ does with one input, shared with
// tests/fuzz_regression_test.cpp so a checked-in regression input goes through exactly the code
// path that found it. Each function takes the raw input bytes and returns normally for every
// input Lode handles correctly: a value, or an exception derived from lode::Error (caught here).
// Anything else is a bug: a crash or sanitizer report, another exception escaping (std::bad_alloc,
// std::length_error, ...), or a broken promise of the API, which throws fuzz::Violation (not a
// lode::Error, so it escapes: libFuzzer reports it as a crash, the regression test as a failure).
//
// Targets (the harness file is tests/fuzz/<name>_fuzz.cpp, its seeds tests/fuzz/corpus/<name>/):
//   obj ply stl off csv gmt str   one reader each (read_mesh_bytes / read_polylines_bytes,
//                                 whichever the format holds; OBJ both)
//   gocad                         TSurf (read_mesh_bytes ts) and PLine (read_polylines_bytes pl)
//   dxf                           DXF mesh and DXF polylines, both on the same bytes
//   omf                           read_omf_bytes (OMF 2: ZIP + gzip JSON + Parquet; OMF 1 when the
//                                 bytes start with its magic), then the mesh and polyline readers
//   omf1                          the same with the first 4 bytes replaced by OMF 1's magic, so
//                                 every input reaches the OMF 1 reader (header, JSON, zlib arrays)
//   parquet                       the Parquet reader alone (engine/io/parquet.cpp)
//   vtp                           VTK PolyData mesh and polylines, both on the same bytes
//   dtm                           read_surpac_dtm_bytes: the .dtm bytes, a NUL byte, the .str bytes
//   points                        read_points_bytes; first byte odd: OBJ, even: CSV; rest the file
//   preprocess                    kernels::preprocess_polylines on polylines decoded from the bytes
//   check                         lode::check on a mesh decoded from the bytes (after validate_mesh)
//   update                        lode::update of a tiny fixed lens with a few fuzzed polylines
// The binary layouts of preprocess, check and update are described above their functions.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>

#include "engine/io/omf_detail.hpp"
#include "kernels/polyline/preprocess.hpp"
#include "lode/check.hpp"
#include "lode/error.hpp"
#include "lode/generate.hpp"
#include "lode/io.hpp"
#include "lode/mesh.hpp"
#include "lode/points.hpp"
#include "lode/update.hpp"

namespace lode::fuzz {

/// A broken promise found by a target (not a lode::Error, so nothing here catches it).
class Violation : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

inline void expect(bool ok, const char* what) {
  if (!ok) throw Violation(what);
}

// ---- output checks: what every reader promises about what it returns ----

// Structurally sound, every coordinate finite. Not validate_mesh: it also refuses magnitudes
// above 1e15, which the pipelines refuse (their computation would overflow) but a reader may
// return (a file is read as it is; `lode convert` of such a file is fine).
inline void expect_valid_mesh(const Mesh& m) {
  const std::size_t n = m.x.size();
  expect(m.y.size() == n && m.z.size() == n, "mesh: x, y, z sizes differ");
  expect(m.tri.size() % 3 == 0, "mesh: face array not a multiple of 3");
  for (std::size_t i = 0; i < n; ++i)
    expect(std::isfinite(m.x[i]) && std::isfinite(m.y[i]) && std::isfinite(m.z[i]), "mesh: non-finite vertex");
  for (uint32_t v : m.tri) expect(v < n, "mesh: face refers to a vertex past the end");
}

inline void expect_valid_polylines(const Polylines& p) {
  const std::size_t n = p.x.size();
  expect(p.y.size() == n && p.z.size() == n, "polylines: x, y, z sizes differ");
  for (std::size_t i = 0; i < n; ++i)
    expect(std::isfinite(p.x[i]) && std::isfinite(p.y[i]) && std::isfinite(p.z[i]), "polylines: non-finite point");
  if (p.start.empty()) {
    expect(p.closed.empty() && n == 0, "polylines: points or polylines without start entries");
    return;
  }
  expect(p.start.size() == p.closed.size() + 1, "polylines: start does not have num_polylines + 1 entries");
  expect(p.start.front() == 0 && p.start.back() == n, "polylines: start does not run from 0 to num_points");
  for (std::size_t i = 0; i + 1 < p.start.size(); ++i) expect(p.start[i] <= p.start[i + 1], "polylines: start falls");
}

// ---- the reader targets ----

inline void read_mesh_as(std::string_view bytes, io::Format format) {
  Mesh m;
  try {
    m = io::read_mesh_bytes(bytes, format, "fuzz");
  } catch (const Error&) {
    return;
  }
  expect_valid_mesh(m);
}

inline void read_polylines_as(std::string_view bytes, io::Format format) {
  Polylines p;
  try {
    p = io::read_polylines_bytes(bytes, format, "fuzz");
  } catch (const Error&) {
    return;
  }
  expect_valid_polylines(p);
}

inline void run_obj(std::string_view b) {
  read_mesh_as(b, io::Format::obj);
  read_polylines_as(b, io::Format::obj);
}
inline void run_ply(std::string_view b) { read_mesh_as(b, io::Format::ply); }
inline void run_stl(std::string_view b) { read_mesh_as(b, io::Format::stl); }
inline void run_off(std::string_view b) { read_mesh_as(b, io::Format::off); }
inline void run_csv(std::string_view b) { read_polylines_as(b, io::Format::csv); }
inline void run_gmt(std::string_view b) { read_polylines_as(b, io::Format::gmt); }
inline void run_str(std::string_view b) { read_polylines_as(b, io::Format::str); }
inline void run_gocad(std::string_view b) {
  read_mesh_as(b, io::Format::ts);
  read_polylines_as(b, io::Format::pl);
}
inline void run_dxf(std::string_view b) {
  read_mesh_as(b, io::Format::dxf);
  read_polylines_as(b, io::Format::dxf);
}

inline void run_omf_once(std::string_view b) {
  io::OmfProject p;
  try {
    p = io::read_omf_bytes(b, "fuzz.omf");
  } catch (const Error&) {
    return;
  }
  for (const io::OmfSurface& s : p.surfaces) expect_valid_mesh(s.mesh);
  for (const io::OmfLineSet& l : p.line_sets) expect_valid_polylines(l.lines);
  for (const io::OmfPointSet& s : p.point_sets) {
    expect(s.points.y.size() == s.points.x.size() && s.points.z.size() == s.points.x.size(), "omf: point set sizes");
    for (std::size_t i = 0; i < s.points.size(); ++i)
      expect(std::isfinite(s.points.x[i]) && std::isfinite(s.points.y[i]) && std::isfinite(s.points.z[i]), "omf: non-finite point");
  }
  read_mesh_as(b, io::Format::omf);
  read_polylines_as(b, io::Format::omf);
}
inline void run_omf(std::string_view b) {
  run_omf_once(b);
  // Mutated members fail their CRC-32 at once: also read them re-zipped with fresh CRCs, so the
  // fuzzer reaches the index, the Parquet arrays and the elements behind the ZIP.
  std::string rezipped;
  try {
    std::vector<io::detail::ZipInput> members;
    for (const auto& m : io::detail::read_zip(b, "fuzz.omf", false)) members.push_back({m.name, std::string(m.data)});
    rezipped = io::detail::write_zip(members, io::detail::zip_comment(b, "fuzz.omf"));
  } catch (const Error&) {
    return;
  }
  run_omf_once(rezipped);
}
inline void run_omf1(std::string_view b) {
  std::string in = "\x84\x83\x82\x81";
  if (b.size() > 4) in.append(b.substr(4));
  run_omf(in);
}
inline void run_parquet(std::string_view b) {
  try {
    const auto cols = io::detail::read_parquet(b, 1 << 16, "fuzz.parquet");
    for (const auto& c : cols) expect(c.floating ? c.integer.empty() : c.real.empty(), "parquet: both value kinds");
  } catch (const Error&) {
  }
}
inline void run_vtp(std::string_view b) {
  read_mesh_as(b, io::Format::vtp);
  read_polylines_as(b, io::Format::vtp);
}

inline void run_dtm(std::string_view b) {
  const std::size_t nul = b.find('\0');
  const std::string_view dtm = b.substr(0, nul);
  const std::string_view str = nul == std::string_view::npos ? std::string_view{} : b.substr(nul + 1);
  Mesh m;
  try {
    m = io::read_surpac_dtm_bytes(dtm, str, "fuzz.dtm", "fuzz.str");
  } catch (const Error&) {
    return;
  }
  expect_valid_mesh(m);
}

inline void run_points(std::string_view b) {
  if (b.empty()) return;
  const bool obj = (static_cast<unsigned char>(b[0]) & 1) != 0;
  PointSet ps;
  try {
    ps = io::read_points_bytes(b.substr(1), obj, "fuzz");
  } catch (const Error&) {
    return;
  }
  const std::size_t n = ps.x.size();
  expect(n > 0, "points: no points returned without an error");
  expect(ps.y.size() == n && ps.z.size() == n, "points: x, y, z sizes differ");
  expect(ps.nx.empty() || (ps.nx.size() == n && ps.ny.size() == n && ps.nz.size() == n), "points: normal sizes");
  for (std::size_t i = 0; i < n; ++i) expect(std::isfinite(ps.x[i]) && std::isfinite(ps.y[i]) && std::isfinite(ps.z[i]), "points: non-finite");
  for (std::size_t i = 0; i < ps.nx.size(); ++i)
    expect(std::isfinite(ps.nx[i]) && std::isfinite(ps.ny[i]) && std::isfinite(ps.nz[i]), "points: non-finite normal");
}

// ---- binary decoding for the geometry targets ----

/// Reads bytes front to back; past the end every read gives 0 and exhausted() is true.
class Bytes {
 public:
  explicit Bytes(std::string_view b) : b_(b) {}
  [[nodiscard]] bool exhausted() const { return pos_ >= b_.size(); }
  [[nodiscard]] std::size_t left() const { return pos_ >= b_.size() ? 0 : b_.size() - pos_; }
  uint8_t u8() { return pos_ < b_.size() ? static_cast<uint8_t>(b_[pos_++]) : uint8_t{0}; }
  int8_t i8() { return static_cast<int8_t>(u8()); }
  double f64() {
    unsigned char raw[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    for (unsigned char& c : raw) c = u8();
    double v = 0;
    std::memcpy(&v, raw, sizeof v);
    return v;
  }
  [[nodiscard]] std::string_view rest() const { return pos_ >= b_.size() ? std::string_view{} : b_.substr(pos_); }

 private:
  std::string_view b_;
  std::size_t pos_ = 0;
};

/// Coordinate decoding picked by two bits of a mode byte:
///   0: a signed byte, as is (a small integer grid: many exact coincidences and collinearities)
///   1: a signed byte times 2^-s (s from the scale byte) plus a mine-coordinate origin
///      (500000, 7000000, 250): the precision at the magnitudes Lode is meant for
///   2: 8 raw bytes, a double; not finite becomes 0 (any finite magnitude, overflow included)
struct CoordCodec {
  int mode = 0;
  double scale = 1;
  CoordCodec(int m, uint8_t scale_byte) : mode(m), scale(std::ldexp(1.0, -static_cast<int>(scale_byte % 40))) {}
  double get(Bytes& in, int axis) const {
    if (mode == 2) {
      const double v = in.f64();
      return std::isfinite(v) ? v : 0.0;
    }
    const double g = in.i8();
    if (mode == 0) return g;
    static constexpr double origin[3] = {500000.0, 7000000.0, 250.0};
    return origin[axis] + g * scale;
  }
  /// The grid step in model units (what tolerances are measured in).
  [[nodiscard]] double unit() const { return mode == 1 ? scale : 1.0; }
};

/// A tolerance from a byte: 0 for 0, else unit * 2^((b % 32) - 16).
inline double tolerance_of(uint8_t b, double unit) {
  return b == 0 ? 0.0 : unit * std::ldexp(1.0, static_cast<int>(b % 32) - 16);
}

/// Polylines from `in`: until the bytes run out, a header byte h (closed = h & 1, point count =
/// (h >> 1) % max_points) then that many points of three coordinates. At most max_lines lines.
inline Polylines decode_polylines(Bytes& in, const CoordCodec& codec, std::size_t max_lines, unsigned max_points) {
  Polylines p;
  while (!in.exhausted() && p.num_polylines() < max_lines) {
    const uint8_t h = in.u8();
    const unsigned count = (h >> 1) % max_points;
    p.begin_polyline((h & 1) != 0);
    for (unsigned i = 0; i < count && !in.exhausted(); ++i) {
      const double x = codec.get(in, 0), y = codec.get(in, 1), z = codec.get(in, 2);
      p.add_point(x, y, z);
    }
  }
  return p;
}

inline double diagonal(const Polylines& p) {
  if (p.x.empty()) return 0;
  const auto [x0, x1] = std::minmax_element(p.x.begin(), p.x.end());
  const auto [y0, y1] = std::minmax_element(p.y.begin(), p.y.end());
  const auto [z0, z1] = std::minmax_element(p.z.begin(), p.z.end());
  return std::hypot(*x1 - *x0, *y1 - *y0, *z1 - *z0);
}

/// preprocess: byte 0 = mode (bits 0-1 the coordinate codec, 3 = the rest is a CSV polyline
/// file read by the CSV reader), byte 1 the codec's scale, bytes 2-6 the parameters
/// (repeat, crossing (255: no search), simplify tolerances; corner angle b * 180 / 255;
/// sample interval 0 for 0, else the lines' bounding-box diagonal / b, so resampling is bounded),
/// then the polylines (decode_polylines, at most 16 lines of at most 63 points).
inline void run_preprocess(std::string_view b) {
  Bytes in(b);
  const uint8_t mode = in.u8() & 3;
  const CoordCodec codec(mode == 3 ? 0 : mode, in.u8());
  const uint8_t rep = in.u8(), cross = in.u8(), simp = in.u8(), angle = in.u8(), sam = in.u8();
  Polylines lines;
  if (mode == 3) {
    try {
      lines = io::read_polylines_bytes(in.rest(), io::Format::csv, "fuzz");
    } catch (const Error&) {
      return;
    }
    if (lines.num_points() > 4096) return;
  } else {
    lines = decode_polylines(in, codec, 16, 64);
  }
  kernels::PreprocessParams params;
  params.repeat_tolerance = tolerance_of(rep, codec.unit());
  params.crossing_tolerance = cross == 255 ? -1.0 : tolerance_of(cross, codec.unit());
  params.simplify_tolerance = tolerance_of(simp, codec.unit());
  params.corner_angle_deg = angle * (180.0 / 255.0);
  const double diag = diagonal(lines);
  params.sample_interval = (sam == 0 || !std::isfinite(diag)) ? 0.0 : diag / sam;
  if (!std::isfinite(params.sample_interval)) params.sample_interval = 0;

  const kernels::PolylinesView view{lines.x, lines.y, lines.z, lines.start, lines.closed};
  kernels::PreprocessResult r;
  try {
    r = kernels::preprocess_polylines(view, params);
  } catch (const kernels::TooManyCrossings&) {
    return;  // a tangle refused (the engine turns it into bad input): the promised refusal
  }
  const kernels::ControlPolylines& out = r.lines;
  const std::size_t n = out.num_points();
  expect(out.y.size() == n && out.z.size() == n, "preprocess: x, y, z sizes differ");
  expect(out.start.size() == out.num_polylines() + 1 && out.start.front() == 0 && out.start.back() == n,
         "preprocess: start malformed");
  for (std::size_t i = 0; i + 1 < out.start.size(); ++i) expect(out.start[i] <= out.start[i + 1], "preprocess: start falls");
  expect(out.key.size() == n && out.key_kind.size() == n && out.node.size() == n, "preprocess: per-point arrays sized wrong");
  expect(out.source.size() == out.num_polylines(), "preprocess: source sized wrong");
  for (uint32_t s : out.source) expect(s < lines.num_polylines(), "preprocess: source out of range");
  for (uint32_t v : out.node) expect(v < out.num_nodes, "preprocess: node id out of range");
  expect(r.report.output_points == n && r.report.output_polylines == out.num_polylines(), "preprocess: report counts");
}

/// check: byte 0 = mode (bits 0-1 the coordinate codec, 3 = the rest is an OFF file read by the
/// OFF reader; bit 2 set: no self-intersection search; bits 3-7: max_listed), byte 1 the codec's
/// scale, byte 2 the vertex count, then the vertices, then faces of three vertex-id bytes each
/// until the bytes run out. Meshes that validate_mesh refuses are skipped.
inline void run_check(std::string_view b) {
  Bytes in(b);
  const uint8_t mode = in.u8();
  const CoordCodec codec((mode & 3) == 3 ? 0 : (mode & 3), in.u8());
  Mesh m;
  if ((mode & 3) == 3) {
    try {
      m = io::read_mesh_bytes(in.rest(), io::Format::off, "fuzz");
    } catch (const Error&) {
      return;
    }
    if (m.num_faces() > 2000) return;
  } else {
    const unsigned nv = in.u8();
    for (unsigned v = 0; v < nv; ++v) {
      const double x = codec.get(in, 0), y = codec.get(in, 1), z = codec.get(in, 2);
      m.add_vertex(x, y, z);
    }
    while (in.left() >= 3) {
      const uint32_t a = in.u8(), bb = in.u8(), c = in.u8();
      m.add_face(a, bb, c);
    }
  }
  try {
    validate_mesh(m, "fuzz");
  } catch (const Error&) {
    return;
  }
  CheckParams params;
  params.self_intersections = (mode & 4) == 0;
  params.max_listed = mode >> 3;
  CheckReport r;
  try {
    r = check(m, params);
  } catch (const Error&) {
    return;
  }
  expect(r.vertices == m.num_vertices() && r.faces == m.num_faces(), "check: counts differ from the mesh");
  expect(r.closed == (r.border_edges == 0 && r.faces > 0), "check: closed disagrees with border_edges");
  expect(r.manifold == (r.non_manifold_edges == 0 && r.non_manifold_vertices == 0), "check: manifold disagrees with counts");
  expect(r.border_edge_list.size() <= params.max_listed && r.non_manifold_edge_list.size() <= params.max_listed &&
             r.flipped_edge_list.size() <= params.max_listed && r.degenerate_face_list.size() <= params.max_listed &&
             r.duplicate_face_list.size() <= params.max_listed && r.duplicate_vertex_list.size() <= params.max_listed &&
             r.non_manifold_vertex_list.size() <= params.max_listed &&
             r.self_intersecting_pair_list.size() <= params.max_listed,
         "check: a list is longer than max_listed");
  if (r.valid)
    expect(r.closed && r.manifold && r.orientable && r.degenerate_faces == 0 && r.duplicate_faces == 0 &&
               r.self_intersecting_pairs == 0,
           "check: valid although a defect is counted");
  for (const auto& [f, g] : r.self_intersecting_pair_list) expect(f < r.faces && g < r.faces, "check: pair face id out of range");
  for (uint32_t f : r.degenerate_face_list) expect(f < r.faces, "check: degenerate face id out of range");
  for (uint32_t v : r.duplicate_vertex_list) expect(v < r.vertices, "check: duplicate vertex id out of range");
}

/// The fixed mesh of the update target: a closed lens of 300 triangles at mine coordinates.
inline const Mesh& update_mesh() {
  static const Mesh mesh = [] {
    GenerateParams g;
    g.triangles = 300;
    return generate_orebody(g);
  }();
  return mesh;
}

/// Its mean edge length (each interior edge counted twice, which does not change the mean).
inline double update_mesh_edge() {
  static const double mean = [] {
    const Mesh& m = update_mesh();
    double sum = 0;
    for (std::size_t f = 0; f < m.num_faces(); ++f)
      for (int k = 0; k < 3; ++k) {
        const uint32_t a = m.tri[3 * f + k], c = m.tri[3 * f + (k + 1) % 3];
        sum += std::hypot(m.x[a] - m.x[c], m.y[a] - m.y[c], m.z[a] - m.z[c]);
      }
    return m.num_faces() == 0 ? 1.0 : sum / (3.0 * static_cast<double>(m.num_faces()));
  }();
  return mean;
}

/// update: byte 0 = options (bit 0 bi-Laplacian, bit 1 uniform weights, bit 2 adaptive rings,
/// bit 3 a projection direction from the next 3 bytes, bit 4 no self-intersection check,
/// bits 5-7 repair rounds), byte 1 rings (1 + b % 8), byte 2 sample interval (0: the mean edge
/// length, else the mean edge length * (0.25 + (b % 16) / 4)), byte 3 crossing tolerance
/// (255: default, else tolerance_of in metres), [3 direction bytes], then up to 4 polylines of up to
/// 15 points whose coordinates are signed bytes scaled to span the lens and a margin around it.
inline void run_update(std::string_view b) {
  const Mesh& mesh = update_mesh();
  Bytes in(b);
  const uint8_t opt = in.u8(), rings = in.u8(), sam = in.u8(), cross = in.u8();
  UpdateParams params;
  params.energy = (opt & 1) ? Energy::bilaplacian : Energy::laplacian;
  params.weights = (opt & 2) ? Weights::uniform : Weights::cotangent;
  params.adaptive_rings = (opt & 4) != 0;
  if (opt & 8) {
    const double dx = in.i8(), dy = in.i8(), dz = in.i8();
    params.direction = std::array<double, 3>{dx, dy, dz};
  }
  params.check_self_intersections = (opt & 16) == 0;
  params.repair_rounds = opt >> 5;
  params.rings = 1u + rings % 8u;
  GenerateParams g;  // the lens' centre and semi-axes, to place the lines around it
  params.sample_interval = sam == 0 ? 0.0 : update_mesh_edge() * (0.25 + (sam % 16) / 4.0);
  if (cross != 255) params.crossing_tolerance = tolerance_of(cross, 1.0);

  Polylines lines;
  while (!in.exhausted() && lines.num_polylines() < 4) {
    const uint8_t h = in.u8();
    const unsigned count = (h >> 1) % 16;
    lines.begin_polyline((h & 1) != 0);
    for (unsigned i = 0; i < count && !in.exhausted(); ++i) {
      const double x = g.centre_x + in.i8() * (g.semi_x * 1.3 / 127);
      const double y = g.centre_y + in.i8() * (g.semi_y * 1.3 / 127);
      const double z = g.centre_z + in.i8() * (g.semi_z * 1.3 / 127);
      lines.add_point(x, y, z);
    }
  }
  UpdateResult r;
  try {
    r = update(mesh, lines, params);
  } catch (const Error&) {
    return;
  }
  expect_valid_mesh(r.mesh);
  expect(r.report.output_vertices == r.mesh.num_vertices() && r.report.output_faces == r.mesh.num_faces(),
         "update: report counts differ from the mesh");
}

}  // namespace lode::fuzz
