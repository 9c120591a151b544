// The public entry points of lode/io.hpp: the format from the extension, then the per-format
// reader on the file's bytes or the per-format writer into bytes written atomically.
#include <string>

#include "engine/io/io_detail.hpp"
#include "lode/error.hpp"
#include "lode/io.hpp"

namespace lode::io {

namespace {

const char* format_name(Format format) noexcept {
  switch (format) {
    case Format::obj: return "OBJ";
    case Format::ply: return "PLY";
    case Format::stl: return "STL";
    case Format::off: return "OFF";
    case Format::csv: return "CSV";
    case Format::ts: return "GOCAD TSurf";
    case Format::pl: return "GOCAD PLine";
    case Format::dxf: return "DXF";
    case Format::str: return "Surpac string";
    case Format::dtm: return "Surpac DTM";
    case Format::gmt: return "GMT multi-segment";
    case Format::omf: return "OMF";
    case Format::vtp: return "VTK PolyData";
    case Format::vtu: return "VTK UnstructuredGrid";
  }
  return "?";
}

constexpr const char* mesh_extensions = ".obj .ply .stl .off .ts .dxf .dtm .omf .vtp .vtu";
constexpr const char* polyline_extensions = ".obj .csv .pl .dxf .str .gmt .utm .omf .vtp .vtu";

// Only the VTK formats carry per-vertex arrays.
void check_no_point_data(Format format, const WriteOptions& options, const std::string& name) {
  if (!options.point_data.empty() && format != Format::vtp && format != Format::vtu)
    throw InvalidInput("cannot write " + name + ": point data (" + options.point_data[0].name +
                       ") needs a VTK output (.vtp or .vtu)");
}

[[noreturn]] void vtu_not_read(const std::string& name) {
  detail::fail_file(name, "Lode writes .vtu but reads only .vtp (VTK PolyData)");
}

[[noreturn]] void not_meshes(Format format, const std::string& name) {
  std::string hint = " (meshes: ";
  hint += mesh_extensions;
  hint += ")";
  if (format == Format::str) hint = " (a Surpac surface is read from its .dtm, which names the .str)";
  detail::fail_file(name, std::string(format_name(format)) + " files hold polylines, not meshes" + hint);
}

[[noreturn]] void not_polylines(Format format, const std::string& name) {
  detail::fail_file(name, std::string(format_name(format)) + " files hold meshes, not polylines (polylines: " +
                              polyline_extensions + ")");
}

// The stem of a path, for the object names some formats carry (GOCAD HEADER name, Surpac header).
std::string stem_of(const std::filesystem::path& path) { return path.stem().string(); }

// The string file beside a DTM: same directory and stem, extension .str (or .STR when only that
// exists).
std::filesystem::path string_file_of(const std::filesystem::path& dtm) {
  std::filesystem::path str = dtm;
  str.replace_extension(".str");
  std::error_code ec;
  if (!std::filesystem::exists(str, ec)) {
    std::filesystem::path upper = dtm;
    upper.replace_extension(".STR");
    if (std::filesystem::exists(upper, ec)) return upper;
  }
  return str;
}

Mesh read_dtm_file(const std::filesystem::path& path) {
  const detail::FileBytes dtm = detail::read_file_bytes(path);
  const std::filesystem::path str_path = string_file_of(path);
  detail::FileBytes str;
  try {
    str = detail::read_file_bytes(str_path);
  } catch (const IoError& e) {
    throw IoError(path.string() + ": the DTM's points are in its string file " + str_path.string() +
                  ", which cannot be read (" + e.what() + ")");
  }
  return read_surpac_dtm_bytes(dtm.view(), str.view(), path.string(), str_path.string());
}

}  // namespace

Format format_of(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  if (ext == ".obj") return Format::obj;
  if (ext == ".ply") return Format::ply;
  if (ext == ".stl") return Format::stl;
  if (ext == ".off") return Format::off;
  if (ext == ".csv") return Format::csv;
  if (ext == ".ts") return Format::ts;
  if (ext == ".pl") return Format::pl;
  if (ext == ".dxf") return Format::dxf;
  if (ext == ".str") return Format::str;
  if (ext == ".dtm") return Format::dtm;
  if (ext == ".gmt" || ext == ".utm") return Format::gmt;
  if (ext == ".omf") return Format::omf;
  if (ext == ".vtp") return Format::vtp;
  if (ext == ".vtu") return Format::vtu;
  throw InvalidInput(path.string() + ": unknown file extension '" + ext + "' (meshes: " + mesh_extensions +
                     "; polylines: " + polyline_extensions + ")");
}

bool holds_meshes(Format format) noexcept {
  switch (format) {
    case Format::obj:
    case Format::ply:
    case Format::stl:
    case Format::off:
    case Format::ts:
    case Format::dxf:
    case Format::dtm:
    case Format::omf:
    case Format::vtp:
    case Format::vtu: return true;
    case Format::csv:
    case Format::pl:
    case Format::str:
    case Format::gmt: return false;
  }
  return false;
}

bool holds_polylines(Format format) noexcept {
  switch (format) {
    case Format::obj:
    case Format::csv:
    case Format::pl:
    case Format::dxf:
    case Format::str:
    case Format::gmt:
    case Format::omf:
    case Format::vtp:
    case Format::vtu: return true;
    case Format::ply:
    case Format::stl:
    case Format::off:
    case Format::ts:
    case Format::dtm: return false;
  }
  return false;
}

Mesh read_mesh_bytes(std::string_view bytes, Format format, const std::string& name) {
  return read_mesh_bytes(bytes, format, name, ReadOptions{});
}

Polylines read_polylines_bytes(std::string_view bytes, Format format, const std::string& name) {
  return read_polylines_bytes(bytes, format, name, ReadOptions{});
}

Mesh read_mesh_bytes(std::string_view bytes, Format format, const std::string& name, const ReadOptions& options) {
  const detail::ReadCancelScope cancel(options.cancel);
  if (bytes.empty()) detail::fail_file(name, "empty file");
  Mesh mesh;
  switch (format) {
    case Format::omf: mesh = detail::omf_mesh(bytes, name, options); break;
    case Format::vtp: mesh = detail::read_vtp_mesh(bytes, name); break;
    case Format::vtu: vtu_not_read(name);
    case Format::obj: mesh = detail::read_obj_mesh(bytes, name); break;
    case Format::ply: mesh = detail::read_ply_mesh(bytes, name); break;
    case Format::stl: mesh = detail::read_stl_mesh(bytes, name); break;
    case Format::off: mesh = detail::read_off_mesh(bytes, name); break;
    case Format::ts: mesh = detail::read_gocad_mesh(bytes, name); break;
    case Format::dxf: mesh = detail::read_dxf_mesh(bytes, name); break;
    case Format::dtm:
      detail::fail_file(name, "a Surpac DTM takes its points from its string file: read it with read_mesh on its path "
                              "or with read_surpac_dtm_bytes");
    case Format::pl:
      // The GOCAD reader says what the file holds instead (a .pl may hold TSurf objects too).
      mesh = detail::read_gocad_mesh(bytes, name);
      break;
    case Format::csv:
    case Format::str:
    case Format::gmt: not_meshes(format, name);
  }
  if (mesh.tri.empty()) detail::fail_file(name, "no triangles");
  return mesh;
}

Polylines read_polylines_bytes(std::string_view bytes, Format format, const std::string& name,
                               const ReadOptions& options) {
  const detail::ReadCancelScope cancel(options.cancel);
  if (bytes.empty()) detail::fail_file(name, "empty file");
  Polylines lines;
  switch (format) {
    case Format::omf: lines = detail::omf_polylines(bytes, name, options); break;
    case Format::vtp: lines = detail::read_vtp_polylines(bytes, name); break;
    case Format::vtu: vtu_not_read(name);
    case Format::obj: lines = detail::read_obj_polylines(bytes, name); break;
    case Format::csv: lines = detail::read_csv_polylines(bytes, name); break;
    case Format::pl:
    case Format::ts: lines = detail::read_gocad_polylines(bytes, name); break;
    case Format::dxf: lines = detail::read_dxf_polylines(bytes, name); break;
    case Format::str: lines = detail::read_surpac_polylines(bytes, name); break;
    case Format::gmt: lines = detail::read_gmt_polylines(bytes, name); break;
    case Format::ply:
    case Format::stl:
    case Format::off:
    case Format::dtm: not_polylines(format, name);
  }
  if (lines.num_polylines() == 0) detail::fail_file(name, "no polylines");
  return lines;
}

Mesh read_surpac_dtm_bytes(std::string_view dtm, std::string_view str, const std::string& dtm_name,
                           const std::string& str_name) {
  if (dtm.empty()) detail::fail_file(dtm_name, "empty file");
  if (str.empty()) detail::fail_file(str_name, "empty file");
  return detail::read_surpac_dtm(dtm, str, dtm_name, str_name);
}

Mesh read_mesh_as(const std::filesystem::path& path, Format format) {
  if (format == Format::dtm) return read_dtm_file(path);
  return read_mesh_bytes(detail::read_file_bytes(path).view(), format, path.string());
}

Polylines read_polylines_as(const std::filesystem::path& path, Format format) {
  return read_polylines_bytes(detail::read_file_bytes(path).view(), format, path.string());
}

Mesh read_mesh(const std::filesystem::path& path) { return read_mesh_as(path, format_of(path)); }

Polylines read_polylines(const std::filesystem::path& path) { return read_polylines_as(path, format_of(path)); }

Mesh read_mesh(const std::filesystem::path& path, const ReadOptions& options) {
  const detail::ReadCancelScope cancel(options.cancel);
  const Format format = format_of(path);
  if (format == Format::dtm) return read_dtm_file(path);
  return read_mesh_bytes(detail::read_file_bytes(path).view(), format, path.string(), options);
}

Polylines read_polylines(const std::filesystem::path& path, const ReadOptions& options) {
  const detail::ReadCancelScope cancel(options.cancel);
  return read_polylines_bytes(detail::read_file_bytes(path).view(), format_of(path), path.string(), options);
}

void write_mesh(const Mesh& mesh, const std::filesystem::path& path, const WriteOptions& options) {
  const Format format = format_of(path);
  const std::string name = path.string();
  if (!holds_meshes(format)) {
    throw InvalidInput("cannot write " + name + ": " + format_name(format) + " files hold polylines, not meshes (meshes: " +
                       mesh_extensions + ")");
  }
  detail::validate_mesh_for_write(mesh, name);
  check_no_point_data(format, options, name);
  // The formats of large binary meshes stream to the file; the others are built in memory.
  if (format == Format::ply || format == Format::stl) {
    AtomicFileWriter out(path);
    if (format == Format::ply) detail::write_ply_mesh(mesh, options.binary, out);
    else detail::write_stl_mesh(mesh, options.binary, name, out);
    out.commit();
    return;
  }
  std::string bytes;
  switch (format) {
    case Format::omf: bytes = detail::write_omf_mesh(mesh, stem_of(path), name); break;
    case Format::vtp:
    case Format::vtu: bytes = detail::write_vtk_mesh(mesh, format == Format::vtu, options, name); break;
    case Format::obj: bytes = detail::write_obj_mesh(mesh); break;
    case Format::ply:
    case Format::stl: break;
    case Format::off: bytes = detail::write_off_mesh(mesh); break;
    case Format::ts: bytes = detail::write_gocad_tsurf(mesh, stem_of(path)); break;
    case Format::dxf: bytes = detail::write_dxf_mesh(mesh); break;
    case Format::dtm: {
      std::filesystem::path str = path;
      str.replace_extension(".str");
      write_file_atomically(str, detail::write_surpac_points(mesh, stem_of(path)));
      bytes = detail::write_surpac_dtm(mesh, str.filename().string());
      break;
    }
    case Format::csv:
    case Format::pl:
    case Format::str:
    case Format::gmt: break;
  }
  write_file_atomically(path, bytes);
}

void write_polylines(const Polylines& lines, const std::filesystem::path& path, const WriteOptions& options) {
  const Format format = format_of(path);
  const std::string name = path.string();
  if (!holds_polylines(format)) {
    throw InvalidInput("cannot write " + name + ": " + format_name(format) +
                       " files hold meshes, not polylines (polylines: " + polyline_extensions + ")");
  }
  detail::validate_polylines_for_write(lines, name);
  check_no_point_data(format, options, name);
  std::string bytes;
  switch (format) {
    case Format::omf: bytes = detail::write_omf_polylines(lines, stem_of(path), name); break;
    case Format::vtp:
    case Format::vtu: bytes = detail::write_vtk_polylines(lines, format == Format::vtu, options, name); break;
    case Format::obj: bytes = detail::write_obj_polylines(lines); break;
    case Format::csv: bytes = detail::write_csv_polylines(lines); break;
    case Format::pl: bytes = detail::write_gocad_pline(lines, stem_of(path)); break;
    case Format::dxf: bytes = detail::write_dxf_polylines(lines); break;
    case Format::str: bytes = detail::write_surpac_polylines(lines, stem_of(path)); break;
    case Format::gmt: bytes = detail::write_gmt_polylines(lines); break;
    case Format::ply:
    case Format::stl:
    case Format::off:
    case Format::ts:
    case Format::dtm: break;
  }
  write_file_atomically(path, bytes);
}

}  // namespace lode::io
