// Reading and writing meshes and polylines. The format comes from the file's extension
// (case-insensitive), or is given (read_mesh_as, read_polylines_as); binary or ASCII variants are
// recognised from the contents.
// Every reader validates what it reads and throws lode::InvalidInput naming the file and the
// line (text) or byte offset (binary) at fault; every writer writes a temporary file beside the
// target and renames it, so a failure never leaves a partial output.
#pragma once

#include <atomic>
#include <filesystem>
#include <string>
#include <string_view>

#include <vector>

#include "lode/mesh.hpp"
#include "lode/points.hpp"

namespace lode::io {

/// Mesh formats: .obj, .ply, .stl, .off; the mining formats .ts (GOCAD TSurf), .dxf (3DFACE and
/// polyface / polygon-mesh POLYLINE entities) and .dtm (Surpac DTM, whose points are in the .str
/// file of the same name beside it).
/// Polyline formats: .obj (l records), .csv (id,x,y,z); the mining formats .pl (GOCAD PLine),
/// .dxf (3D and 2D POLYLINE, LWPOLYLINE), .str (Surpac string file) and .gmt / .utm (GMT
/// multi-segment text). See engine/io/<format>.cpp for what each reader accepts.
/// Interchange: .omf (Open Mining Format: OMF 2 read and write, OMF 1 read; surfaces as meshes,
/// line sets as polylines), .vtp (VTK XML PolyData, read and write) and .vtu (VTK XML
/// UnstructuredGrid, write).
/// New formats are added at the end, so the values of the existing ones do not change.
enum class Format { obj, ply, stl, off, csv, ts, pl, dxf, str, dtm, gmt, omf, vtp, vtu };

/// The format named by a path's extension; throws InvalidInput for an unknown extension.
/// .txt is not recognised (Surpac string files are often named so): use read_polylines_as.
Format format_of(const std::filesystem::path& path);

/// What a format is for: holds_meshes is true for obj ply stl off ts dxf dtm omf vtp vtu,
/// holds_polylines for obj csv pl dxf str gmt omf vtp vtu (OBJ, DXF, OMF and VTK hold both). A caller choosing between read_mesh and
/// read_polylines by extension reads polylines when the format does not hold meshes.
bool holds_meshes(Format format) noexcept;
bool holds_polylines(Format format) noexcept;

/// A named per-vertex (per-point) array written beside the geometry by the formats that carry
/// one (.vtp, .vtu); the others refuse it.
struct PointData {
  std::string name;
  std::vector<double> values;  ///< one per vertex
};

struct WriteOptions {
  /// Binary where the format has one (PLY little-endian, STL); ASCII otherwise or when false.
  /// VTK: raw appended data when true, base64 appended data when false.
  bool binary = true;
  /// Per-vertex arrays for .vtp / .vtu (InvalidInput for any other format, or a size that is not
  /// the vertex count).
  std::vector<PointData> point_data{};
};

/// Options of a read, for the formats that hold several objects (OMF).
struct ReadOptions {
  /// OMF: the element to read, by name, or "#N" for a mesh: the N-th surface counting from 1
  /// (for files whose surfaces have no names). Empty: a mesh is the file's only surface
  /// (InvalidInput listing the surfaces when there are several); polylines are every line set
  /// merged.
  std::string element;
  /// When set, receives one line per thing the read skipped (OMF elements of kinds Lode does not
  /// use, attributes, textures). The library never prints: the caller shows them.
  std::vector<std::string>* warnings = nullptr;
  /// When set, polled while the file is read and parsed (every 64 MB read, every 65,536 lines
  /// or binary records): once raised, the read stops with lode::Cancelled naming the file and
  /// where it was, so a signal is honoured within a fraction of a second even in a 10M-face file.
  const std::atomic<bool>* cancel = nullptr;
};

/// `--element NAME` of a command with several inputs (lode, lode batch): every OMF input reads
/// the named elements of its own kind (a mesh input the named surface, a polyline input the named
/// line sets merged, a points input the named point sets) and reads as without a name when none
/// of its kind is named; "#N" names the N-th element of each kind (from 1). Inputs that are not
/// OMF take no name. check() then refuses a name that no input read, listing what the OMF inputs
/// hold, so a misspelt name is an error rather than a silent default. One picker per command run.
class ElementPicker {
 public:
  explicit ElementPicker(std::vector<std::string> names = {});
  [[nodiscard]] const std::vector<std::string>& names() const noexcept { return names_; }
  Mesh read_mesh(const std::filesystem::path& path, std::vector<std::string>* warnings = nullptr);
  Polylines read_polylines(const std::filesystem::path& path, std::vector<std::string>* warnings = nullptr);
  PointSet read_points(const std::filesystem::path& path, std::vector<std::string>* warnings = nullptr);
  /// Throws InvalidInput naming every name no read has used so far.
  void check() const;
  /// Whether `lode convert` reads the OMF file `path` as polylines when not told: when the names
  /// pick a line set and no surface of it, or, without names, when it holds line sets but no
  /// surface.
  [[nodiscard]] bool holds_only_polylines(const std::filesystem::path& path) const;
  /// Every read through the picker polls this flag (ReadOptions::cancel).
  void set_cancel(const std::atomic<bool>* cancel) noexcept { cancel_ = cancel; }

 private:
  enum class Kind { surface, line_set, point_set };
  /// The names naming elements of `kind` in `path`; `of_kind` receives how many it holds.
  std::vector<std::string> pick(const std::filesystem::path& path, Kind kind, std::size_t* of_kind = nullptr);
  std::vector<std::string> names_;
  std::vector<bool> used_;
  const std::atomic<bool>* cancel_ = nullptr;
  std::vector<std::string> held_;  ///< per OMF input: "file: surfaces 'a'; line sets 'b'; point sets none"
};

/// Reads a triangle mesh. Polygons are fan-triangulated (OBJ, OFF, PLY); STL and DXF vertices are
/// welded exactly (bit-identical positions become one vertex). GOCAD: every TFACE of every TSurf
/// object in the file is merged into the one mesh (vertex ids are local to their object), with
/// z negated for objects whose coordinate system says `ZPOSITIVE Depth`. Surpac: read_mesh("x.dtm")
/// also reads "x.str" beside it (IoError naming both when it cannot be read); the mesh has every
/// point of the string file as a vertex, in order. A file of a polyline-only format (.csv .str .gmt
/// .utm, and a .pl without TSurf objects) is refused with InvalidInput saying it holds polylines.
Mesh read_mesh(const std::filesystem::path& path);
Mesh read_mesh(const std::filesystem::path& path, const ReadOptions& options);
/// Writes a mesh. "x.dtm" writes two files: x.str (the vertices, in order, as one segment of
/// string 1) first, then x.dtm (the triangles); each is written atomically.
void write_mesh(const Mesh& mesh, const std::filesystem::path& path, const WriteOptions& options = {});

/// Reads polylines: OBJ `l` records, or CSV rows `id,x,y,z` (header optional, separators `,` `;`
/// or tab; consecutive rows with one id form a polyline; a polyline whose last point equals its
/// first is closed and stored without the repeated point); GOCAD PLine (every ILINE of every
/// PLine object merged, SEG chains), DXF POLYLINE / LWPOLYLINE, Surpac strings (one polyline per
/// segment), GMT segments (z = 0 where a line has only x y). In every text format a polyline whose
/// last point repeats its first is closed and stored once.
Polylines read_polylines(const std::filesystem::path& path);
Polylines read_polylines(const std::filesystem::path& path, const ReadOptions& options);
void write_polylines(const Polylines& lines, const std::filesystem::path& path, const WriteOptions& options = {});

/// The same as read_mesh / read_polylines with the format given instead of taken from the
/// extension: for files whose extension says nothing, such as a Surpac string file named .txt
/// (`read_polylines_as("strings.txt", Format::str)`). read_mesh_as(p, Format::dtm) reads the .str
/// with p's stem beside p.
Mesh read_mesh_as(const std::filesystem::path& path, Format format);
Polylines read_polylines_as(const std::filesystem::path& path, Format format);

/// Reads a mesh from bytes in memory (what the fuzzers and tests use); `name` is used in error
/// messages in place of a file name. Format::dtm is refused here (a DTM needs its string file):
/// use read_surpac_dtm_bytes.
Mesh read_mesh_bytes(std::string_view bytes, Format format, const std::string& name);
Polylines read_polylines_bytes(std::string_view bytes, Format format, const std::string& name);
Mesh read_mesh_bytes(std::string_view bytes, Format format, const std::string& name, const ReadOptions& options);
Polylines read_polylines_bytes(std::string_view bytes, Format format, const std::string& name,
                               const ReadOptions& options);

// ---- Open Mining Format projects ----

struct OmfSurface {
  std::string name, description;
  Mesh mesh;  ///< world coordinates: stored values + project origin + element origin
};
struct OmfLineSet {
  std::string name, description;
  /// The segments chained: consecutive segments sharing an end continue a polyline, a segment
  /// back to the polyline's first vertex closes it.
  Polylines lines;
};
struct OmfPointSet {
  std::string name, description;
  PointSet points;
};
/// What Lode reads of an OMF file, and what it writes (write_omf uses name, description and the
/// three element lists; the other fields are filled by the readers).
struct OmfProject {
  std::string name, description;
  std::string version;  ///< the file's own: its ZIP comment (OMF 2) or header version (OMF 1)
  std::string units;    ///< the project's units where the file says them ("" otherwise)
  std::vector<OmfSurface> surfaces;
  std::vector<OmfLineSet> line_sets;
  std::vector<OmfPointSet> point_sets;
  /// Every element, in file order (elements of a Composite as "Composite/child"), with its type
  /// (Surface, LineSet, PointSet, GridSurface, BlockModel, ...).
  std::vector<std::pair<std::string, std::string>> elements;
  /// The elements not read ("name (type)"), and one warning per skipped element or attribute.
  std::vector<std::string> skipped, warnings;
};

/// Reads an OMF 2 (ZIP) or OMF 1 (binary header + JSON) file, told apart by their first bytes.
/// InvalidInput names the file and the element, member or column at fault; unsupported Parquet
/// encodings and codecs are named.
OmfProject read_omf(const std::filesystem::path& path);
OmfProject read_omf_bytes(std::string_view bytes, const std::string& name);
/// Writes OMF 2: float64 vertices, uint32 indices, Parquet arrays uncompressed, members stored,
/// the ZIP comment "Open Mining Format 2.0"; deterministic bytes.
void write_omf(const OmfProject& project, const std::filesystem::path& path);
std::string write_omf_bytes(const OmfProject& project, const std::string& name);

/// A Surpac DTM from the bytes of the .dtm and of its .str (point numbers in the DTM count the
/// point records of the string file from 1, in order of appearance). Errors name `dtm_name` or
/// `str_name`, whichever is at fault.
Mesh read_surpac_dtm_bytes(std::string_view dtm, std::string_view str, const std::string& dtm_name,
                           const std::string& str_name);

/// The length unit `path` declares: "m" or "ft" (GOCAD .ts/.pl: the first AXIS_UNIT; OMF: the
/// project's units), "" when it declares none or another one (every other format).
std::string length_unit_of(const std::filesystem::path& path);
/// "m" for metre spellings (m, metre(s), meter(s)), "ft" for feet (ft, foot, feet, usft), else "".
std::string normalise_length_unit(std::string_view unit);

/// Writes `bytes` to `path` atomically: a temporary file in the same directory, flushed, then
/// renamed over the target. Throws IoError (naming the path) on any failure and removes the
/// temporary.
void write_file_atomically(const std::filesystem::path& path, std::string_view bytes);

/// The same in pieces, for outputs too large to hold twice in memory: write() appends to the
/// temporary, commit() flushes it and renames it over the target. Destroyed without commit (an
/// exception on the way), the temporary is removed and the target is untouched. Throws IoError
/// naming the path.
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(const std::filesystem::path& path);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;
  void write(std::string_view bytes);
  void commit();

 private:
  [[noreturn]] void abandon(int error);
  std::filesystem::path path_;
  std::string temp_;
  int fd_ = -1;
};

/// Throws InvalidInput when `output` is the same file as `input` (so an output never replaces
/// an input), comparing canonical paths and, when both exist, file identity.
void ensure_not_same_file(const std::filesystem::path& output, const std::filesystem::path& input);

}  // namespace lode::io
