// Internal to engine/io: the per-format entry points that format.cpp dispatches to, the error
// helpers that give every message its "file:line" or "file: byte N" prefix, and small helpers
// shared by the readers and writers (number formatting, unaligned endian-aware loads/stores).
#pragma once

#include <atomic>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>
#include <type_traits>

#include "lode/io.hpp"
#include "lode/mesh.hpp"

namespace lode::io::detail {

// ---- errors: InvalidInput for bad contents, IoError for files that cannot be read ----

/// Throws InvalidInput "name:line: what".
[[noreturn]] void fail_line(const std::string& name, std::size_t line, const std::string& what);
/// Throws InvalidInput "name: byte offset: what".
[[noreturn]] void fail_byte(const std::string& name, std::size_t offset, const std::string& what);
/// Throws InvalidInput "name: what" (problems of the whole file, such as "no triangles").
[[noreturn]] void fail_file(const std::string& name, const std::string& what);

// ---- cancellation: the read's RunControl flag, polled by the parsers ----

/// The cancel flag of the read running on this thread (ReadOptions::cancel), or null. A
/// thread-local, set for the length of a read by ReadCancelScope, so the per-format parsers poll
/// it without taking it as an argument.
inline thread_local const std::atomic<bool>* read_cancel = nullptr;

/// Throws lode::Cancelled "interrupted while reading name (at unit N)".
[[noreturn]] void cancelled_at(const std::string& name, const char* unit, std::size_t where);

/// Polled every so many lines or records: one relaxed load when a flag is set.
inline void poll_cancel(const std::string& name, const char* unit, std::size_t where) {
  if (read_cancel != nullptr && read_cancel->load(std::memory_order_relaxed)) [[unlikely]] cancelled_at(name, unit, where);
}

class ReadCancelScope {
 public:
  explicit ReadCancelScope(const std::atomic<bool>* cancel) noexcept : previous_(read_cancel) {
    if (cancel != nullptr) read_cancel = cancel;
  }
  ~ReadCancelScope() { read_cancel = previous_; }
  ReadCancelScope(const ReadCancelScope&) = delete;
  ReadCancelScope& operator=(const ReadCancelScope&) = delete;

 private:
  const std::atomic<bool>* previous_;
};

/// `text` in single quotes for a message: at most 40 characters, unprintable bytes as \xNN, so a
/// garbage file cannot produce a huge or binary message.
std::string quote(std::string_view text);

// ---- per-format readers (bytes in memory) and writers (bytes to be written atomically) ----

Mesh read_obj_mesh(std::string_view bytes, const std::string& name);
Polylines read_obj_polylines(std::string_view bytes, const std::string& name);
std::string write_obj_mesh(const Mesh& mesh);
std::string write_obj_polylines(const Polylines& lines);

Mesh read_ply_mesh(std::string_view bytes, const std::string& name);
/// Streams to `file` (in pieces of about 1 MB).
void write_ply_mesh(const Mesh& mesh, bool binary, AtomicFileWriter& file);

Mesh read_stl_mesh(std::string_view bytes, const std::string& name);
/// Streams to `file` (in pieces of about 1 MB).
void write_stl_mesh(const Mesh& mesh, bool binary, const std::string& name, AtomicFileWriter& file);

Mesh read_off_mesh(std::string_view bytes, const std::string& name);
std::string write_off_mesh(const Mesh& mesh);

Polylines read_csv_polylines(std::string_view bytes, const std::string& name);
std::string write_csv_polylines(const Polylines& lines);

// GOCAD (gocad.cpp): both readers take any GOCAD ASCII file; the mesh reader uses its TSurf
// objects, the polyline reader its PLine objects. `object_name` goes on the HEADER's name line.
Mesh read_gocad_mesh(std::string_view bytes, const std::string& name);
Polylines read_gocad_polylines(std::string_view bytes, const std::string& name);
std::string write_gocad_tsurf(const Mesh& mesh, std::string_view object_name);
std::string write_gocad_pline(const Polylines& lines, std::string_view object_name);

Mesh read_dxf_mesh(std::string_view bytes, const std::string& name);
Polylines read_dxf_polylines(std::string_view bytes, const std::string& name);
std::string write_dxf_mesh(const Mesh& mesh);
std::string write_dxf_polylines(const Polylines& lines);

// Surpac (surpac.cpp): a DTM takes its points from its string file. `title` goes in the string
// file's header line; `str_file_name` in the DTM's.
Polylines read_surpac_polylines(std::string_view bytes, const std::string& name);
Mesh read_surpac_dtm(std::string_view dtm, std::string_view str, const std::string& dtm_name, const std::string& str_name);
std::string write_surpac_polylines(const Polylines& lines, std::string_view title);
std::string write_surpac_points(const Mesh& mesh, std::string_view title);
std::string write_surpac_dtm(const Mesh& mesh, std::string_view str_file_name);

Polylines read_gmt_polylines(std::string_view bytes, const std::string& name);
std::string write_gmt_polylines(const Polylines& lines);

// Open Mining Format (omf.cpp): the mesh or polylines read_mesh / read_polylines take from an
// OMF file (see ReadOptions), and OMF 2 files of one surface or one line set named `element`.
Mesh omf_mesh(std::string_view bytes, const std::string& name, const ReadOptions& options);
Polylines omf_polylines(std::string_view bytes, const std::string& name, const ReadOptions& options);
std::string write_omf_mesh(const Mesh& mesh, const std::string& element, const std::string& name);
std::string write_omf_polylines(const Polylines& lines, const std::string& element, const std::string& name);

// VTK XML (vtk.cpp): .vtp (PolyData) read and write, .vtu (UnstructuredGrid) write; point data
// from WriteOptions::point_data.
std::string write_vtk_mesh(const Mesh& mesh, bool unstructured, const WriteOptions& options, const std::string& name);
std::string write_vtk_polylines(const Polylines& lines, bool unstructured, const WriteOptions& options,
                                const std::string& name);
Mesh read_vtp_mesh(std::string_view bytes, const std::string& name);
Polylines read_vtp_polylines(std::string_view bytes, const std::string& name);

/// A whole file in memory, read with one read(2) into an anonymous mapping. Move-only.
class FileBytes {
 public:
  FileBytes() = default;
  FileBytes(const FileBytes&) = delete;
  FileBytes& operator=(const FileBytes&) = delete;
  FileBytes(FileBytes&& other) noexcept;
  FileBytes& operator=(FileBytes&& other) noexcept;
  ~FileBytes();

  [[nodiscard]] std::string_view view() const noexcept { return {data_, size_}; }

 private:
  friend FileBytes read_file_bytes(const std::filesystem::path& path);
  char* data_ = nullptr;
  std::size_t size_ = 0;
  std::size_t mapped_ = 0;  // bytes mapped, 0 when nothing is
};

/// Reads a whole regular file; IoError when it is missing, a directory, or unreadable.
FileBytes read_file_bytes(const std::filesystem::path& path);

// ---- memory for big outputs ----

/// Asks the kernel to back [p, p + bytes) with transparent huge pages where it can. First touches
/// of fresh 4 KiB pages dominate reading large meshes (on the virtual machines Lode was measured
/// on, each fault costs ~14 us: 50 MB of faults alone take ~190 ms); 2 MiB pages remove ~99% of
/// them. Only a hint: correctness never depends on it.
void advise_huge_pages(void* p, std::size_t bytes) noexcept;

/// reserve(), plus the huge-page hint when the buffer is big enough to matter. Call it before the
/// buffer is first written, so that the first touches already use huge pages.
template <class Buffer>
void reserve_big(Buffer& buffer, std::size_t n) {
  buffer.reserve(n);
  constexpr std::size_t big = std::size_t{2} << 20;  // one huge page
  const std::size_t bytes = buffer.capacity() * sizeof(*buffer.data());
  if (bytes >= big) advise_huge_pages(buffer.data(), bytes);
}

/// Writers refuse what they could not write faithfully (sizes that disagree, indices out of
/// range, non-finite coordinates, polylines of fewer than 2 points): InvalidInput naming `name`.
void validate_mesh_for_write(const Mesh& mesh, const std::string& name);
void validate_polylines_for_write(const Polylines& lines, const std::string& name);

// ---- text output ----

/// Appends the shortest decimal form that reads back to the same double (std::to_chars).
void append_double(std::string& out, double value);
/// The same, but without an exponent for magnitudes in [1e-4, 1e15) and zero (7000000, not
/// 7e+06): the mining formats, whose readers elsewhere do not all take exponents on coordinates.
/// Still the shortest such form that reads back to the same double.
void append_double_plain(std::string& out, double value);
/// The same for float32 (STL).
void append_float(std::string& out, float value);
void append_uint(std::string& out, uint64_t value);

// ---- binary data: unaligned loads and stores with an explicit byte order ----

template <class T>
T byteswap(T value) noexcept {
  static_assert(std::is_trivially_copyable_v<T>);
  if constexpr (sizeof(T) == 1) {
    return value;
  } else if constexpr (sizeof(T) == 2) {
    return std::bit_cast<T>(__builtin_bswap16(std::bit_cast<uint16_t>(value)));
  } else if constexpr (sizeof(T) == 4) {
    return std::bit_cast<T>(__builtin_bswap32(std::bit_cast<uint32_t>(value)));
  } else {
    static_assert(sizeof(T) == 8);
    return std::bit_cast<T>(__builtin_bswap64(std::bit_cast<uint64_t>(value)));
  }
}

/// Loads a T stored at `p` (any alignment) in little-endian (`big` false) or big-endian order.
template <class T, bool big>
T load(const char* p) noexcept {
  T value;
  std::memcpy(&value, p, sizeof(T));
  if constexpr (big != (std::endian::native == std::endian::big)) value = byteswap(value);
  return value;
}

template <class T>
T load_le(const char* p) noexcept {
  return load<T, false>(p);
}

/// Stores `value` in little-endian order at `p` (any alignment).
template <class T>
void store_le(char* p, T value) noexcept {
  if constexpr (std::endian::native == std::endian::big) value = byteswap(value);
  std::memcpy(p, &value, sizeof(T));
}

}  // namespace lode::io::detail
