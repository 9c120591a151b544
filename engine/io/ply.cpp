// Stanford PLY (Turk 1994): ascii, binary_little_endian and binary_big_endian. The vertex element
// supplies x, y, z (any scalar type); the face element supplies a `vertex_indices` (or
// `vertex_index`) list, fan-triangulated. Every other property and element is skipped, sized from
// the header (lists included). Binary bodies are decoded straight from the bytes in memory with
// memcpy loads; every count in the header is checked against the bytes left before anything is
// allocated, so a corrupt header cannot ask for unbounded memory.
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "engine/io/io_detail.hpp"
#include "engine/io/text_scanner.hpp"

namespace lode::io::detail {

namespace {

enum class Scalar : uint8_t { i8, u8, i16, u16, i32, u32, f32, f64 };

std::size_t size_of(Scalar t) noexcept {
  switch (t) {
    case Scalar::i8:
    case Scalar::u8: return 1;
    case Scalar::i16:
    case Scalar::u16: return 2;
    case Scalar::i32:
    case Scalar::u32:
    case Scalar::f32: return 4;
    case Scalar::f64: return 8;
  }
  return 1;
}

bool is_integer(Scalar t) noexcept { return t != Scalar::f32 && t != Scalar::f64; }

// Both the original type names and the sized ones of later PLY writers.
std::optional<Scalar> scalar_named(std::string_view name) noexcept {
  if (name == "char" || name == "int8") return Scalar::i8;
  if (name == "uchar" || name == "uint8") return Scalar::u8;
  if (name == "short" || name == "int16") return Scalar::i16;
  if (name == "ushort" || name == "uint16") return Scalar::u16;
  if (name == "int" || name == "int32") return Scalar::i32;
  if (name == "uint" || name == "uint32") return Scalar::u32;
  if (name == "float" || name == "float32") return Scalar::f32;
  if (name == "double" || name == "float64") return Scalar::f64;
  return std::nullopt;
}

struct Property {
  std::string name;
  Scalar type = Scalar::f32;  // the item type for a list
  bool is_list = false;
  Scalar count_type = Scalar::u8;
};

struct Element {
  std::string name;
  uint64_t count = 0;
  std::vector<Property> properties;
  std::size_t line = 0;  // header line, for messages about the element as a whole

  // Bytes of one element when every list is empty: a lower bound used to check counts.
  [[nodiscard]] std::size_t min_bytes() const noexcept {
    std::size_t bytes = 0;
    for (const auto& p : properties) bytes += p.is_list ? size_of(p.count_type) : size_of(p.type);
    return bytes;
  }
  [[nodiscard]] bool has_lists() const noexcept {
    for (const auto& p : properties) {
      if (p.is_list) return true;
    }
    return false;
  }
};

enum class Encoding { ascii, little, big };

struct Header {
  Encoding encoding = Encoding::ascii;
  std::vector<Element> elements;
  std::size_t body_offset = 0;  // first byte after end_header's line break
  std::size_t body_line = 0;    // line number of the first body line (ASCII)
};

Header parse_header(std::string_view bytes, const std::string& name) {
  TextScanner in(bytes, name);
  if (in.word() != "ply" || !in.rest_is_empty('\0')) in.fail("not a PLY file (the first line is not 'ply')");
  in.next_line();
  Header header;
  bool have_format = false;
  for (;;) {
    if (in.at_end()) in.fail("the header has no end_header line");
    const std::string_view key = in.word();
    if (key == "format") {
      const std::string_view kind = in.word();
      if (kind == "ascii") {
        header.encoding = Encoding::ascii;
      } else if (kind == "binary_little_endian") {
        header.encoding = Encoding::little;
      } else if (kind == "binary_big_endian") {
        header.encoding = Encoding::big;
      } else {
        in.fail("unknown PLY format " + quote(kind));
      }
      if (in.word() != "1.0") in.fail("unsupported PLY version (expected 1.0)");
      have_format = true;
    } else if (key == "comment" || key == "obj_info" || key.empty()) {
      // Free text (or a blank line, which some writers emit).
    } else if (key == "element") {
      Element element;
      element.name = std::string(in.word());
      if (element.name.empty()) in.fail("element without a name");
      const int64_t count = in.integer("element count");
      if (count < 0) in.fail("negative element count");
      element.count = static_cast<uint64_t>(count);
      element.line = in.line();
      for (const auto& other : header.elements) {
        if (other.name == element.name) in.fail("element " + quote(element.name) + " appears twice");
      }
      header.elements.push_back(std::move(element));
    } else if (key == "property") {
      if (header.elements.empty()) in.fail("property before any element");
      Property property;
      std::string_view type = in.word();
      if (type == "list") {
        property.is_list = true;
        const std::string_view count_type = in.word();
        const auto count_scalar = scalar_named(count_type);
        if (!count_scalar) in.fail("unknown list count type " + quote(count_type));
        if (!is_integer(*count_scalar)) in.fail("list count type " + quote(count_type) + " is not an integer type");
        property.count_type = *count_scalar;
        type = in.word();
      }
      const auto scalar = scalar_named(type);
      if (!scalar) in.fail("unknown property type " + quote(type));
      property.type = *scalar;
      property.name = std::string(in.word());
      if (property.name.empty()) in.fail("property without a name");
      header.elements.back().properties.push_back(std::move(property));
    } else if (key == "end_header") {
      if (!in.rest_is_empty('\0')) in.fail("text after end_header");
      if (!have_format) in.fail("the header has no format line");
      in.next_line();
      header.body_offset = in.offset();
      header.body_line = in.line();
      return header;
    } else {
      in.fail("unknown header keyword " + quote(key));
    }
    in.next_line();
  }
}

// What the mesh reader needs from the header, found once.
struct Layout {
  const Element* vertex = nullptr;
  const Element* face = nullptr;
  std::size_t x = 0, y = 0, z = 0;  // property positions in the vertex element
  std::size_t indices = 0;          // property position of the index list in the face element
};

Layout find_layout(const Header& header, const std::string& name) {
  Layout layout;
  for (const auto& element : header.elements) {
    if (element.name == "vertex") layout.vertex = &element;
    if (element.name == "face") layout.face = &element;
  }
  if (layout.vertex == nullptr) fail_file(name, "the PLY header has no vertex element");
  if (layout.vertex->count > UINT32_MAX) {
    fail_line(name, layout.vertex->line, "more than 2^32-1 vertices");
  }
  auto find = [&](const Element& element, std::string_view property, std::size_t& position) {
    for (std::size_t i = 0; i < element.properties.size(); ++i) {
      if (element.properties[i].name == property) {
        position = i;
        return true;
      }
    }
    return false;
  };
  const char* axes[3] = {"x", "y", "z"};
  std::size_t* positions[3] = {&layout.x, &layout.y, &layout.z};
  for (int a = 0; a < 3; ++a) {
    if (!find(*layout.vertex, axes[a], *positions[a])) {
      fail_line(name, layout.vertex->line, std::string("the vertex element has no property ") + axes[a]);
    }
    if (layout.vertex->properties[*positions[a]].is_list) {
      fail_line(name, layout.vertex->line, std::string("vertex property ") + axes[a] + " is a list");
    }
  }
  if (layout.face == nullptr) fail_file(name, "no triangles (the PLY header has no face element)");
  if (!find(*layout.face, "vertex_indices", layout.indices) && !find(*layout.face, "vertex_index", layout.indices)) {
    fail_line(name, layout.face->line, "the face element has no vertex_indices list");
  }
  const Property& list = layout.face->properties[layout.indices];
  if (!list.is_list) fail_line(name, layout.face->line, "face property " + quote(list.name) + " is not a list");
  if (!is_integer(list.type)) fail_line(name, layout.face->line, "face vertex indices have a floating-point type");
  return layout;
}

// ---- binary bodies ----

template <bool big>
double load_real(Scalar t, const char* p) noexcept {
  switch (t) {
    case Scalar::i8: return load<int8_t, big>(p);
    case Scalar::u8: return load<uint8_t, big>(p);
    case Scalar::i16: return load<int16_t, big>(p);
    case Scalar::u16: return load<uint16_t, big>(p);
    case Scalar::i32: return load<int32_t, big>(p);
    case Scalar::u32: return load<uint32_t, big>(p);
    case Scalar::f32: return static_cast<double>(load<float, big>(p));
    case Scalar::f64: return load<double, big>(p);
  }
  return 0;
}

// Only called for integer types (checked in the header).
template <bool big>
int64_t load_integer(Scalar t, const char* p) noexcept {
  switch (t) {
    case Scalar::i8: return load<int8_t, big>(p);
    case Scalar::u8: return load<uint8_t, big>(p);
    case Scalar::i16: return load<int16_t, big>(p);
    case Scalar::u16: return load<uint16_t, big>(p);
    case Scalar::i32: return load<int32_t, big>(p);
    case Scalar::u32: return load<uint32_t, big>(p);
    case Scalar::f32:
    case Scalar::f64: break;
  }
  return 0;
}

template <bool big>
class BinaryBody {
 public:
  BinaryBody(std::string_view bytes, std::size_t offset, const std::string& name)
      : data_(bytes.data()), size_(bytes.size()), pos_(offset), name_(name) {}

  void read(const Header& header, const Layout& layout, Mesh& mesh) {
    // Each element needs at least min_bytes(); a header that promises more than the file holds
    // is refused here, before any allocation sized from it.
    uint64_t needed = 0;
    for (const auto& element : header.elements) {
      const uint64_t per = element.min_bytes();
      if (per != 0 && element.count > (size_ - pos_) / per) {
        fail_at(pos_, "the header promises " + std::to_string(element.count) + " " + element.name +
                            " elements of at least " + std::to_string(per) + " bytes, but only " +
                            std::to_string(size_ - pos_) + " bytes follow the header");
      }
      needed += element.count * per;
      if (needed > size_ - pos_) {
        fail_at(pos_, "the header promises more data than the " + std::to_string(size_ - pos_) +
                            " bytes after it");
      }
    }
    for (const auto& element : header.elements) {
      if (&element == layout.vertex) {
        read_vertices(element, layout, mesh);
      } else if (&element == layout.face) {
        read_faces(element, layout, static_cast<uint32_t>(layout.vertex->count), mesh);
      } else {
        skip(element);
      }
    }
  }

 private:
  [[noreturn]] void fail_at(std::size_t at, const std::string& what) const { fail_byte(name_, at, what); }

  void need(std::size_t bytes, const char* what) const {
    if (bytes > size_ - pos_) fail_at(pos_, std::string("file ends inside ") + what);
  }

  // Walks one element of any layout, reporting its scalar properties to `on_scalar`.
  template <class OnScalar>
  void walk(const Element& element, const char* what, OnScalar on_scalar) {
    for (std::size_t i = 0; i < element.properties.size(); ++i) {
      const Property& p = element.properties[i];
      if (!p.is_list) {
        need(size_of(p.type), what);
        on_scalar(i, data_ + pos_);
        pos_ += size_of(p.type);
        continue;
      }
      need(size_of(p.count_type), what);
      const int64_t count = load_integer<big>(p.count_type, data_ + pos_);
      if (count < 0) fail_at(pos_, std::string("negative list length in ") + what);
      pos_ += size_of(p.count_type);
      const uint64_t bytes = static_cast<uint64_t>(count) * size_of(p.type);
      need(bytes, what);
      pos_ += bytes;
    }
  }

  void skip(const Element& element) {
    if (element.properties.empty() || element.count == 0) return;
    if (!element.has_lists()) {
      need(element.count * element.min_bytes(), "an element");  // no overflow: checked in read()
      pos_ += element.count * element.min_bytes();
      return;
    }
    for (uint64_t e = 0; e < element.count; ++e) {
      walk(element, "an element", [](std::size_t, const char*) {});
    }
  }

  // One coordinate of every vertex of a fixed-layout element; the type switch stays outside the
  // loop so that the common float/double case compiles to plain loads.
  template <class T>
  void decode_column(const char* base, std::size_t stride, std::size_t n, double* out) const {
    for (std::size_t v = 0; v < n; ++v) out[v] = static_cast<double>(load<T, big>(base + v * stride));
  }
  void decode_column(Scalar t, const char* base, std::size_t stride, std::size_t n, double* out) const {
    switch (t) {
      case Scalar::i8: decode_column<int8_t>(base, stride, n, out); break;
      case Scalar::u8: decode_column<uint8_t>(base, stride, n, out); break;
      case Scalar::i16: decode_column<int16_t>(base, stride, n, out); break;
      case Scalar::u16: decode_column<uint16_t>(base, stride, n, out); break;
      case Scalar::i32: decode_column<int32_t>(base, stride, n, out); break;
      case Scalar::u32: decode_column<uint32_t>(base, stride, n, out); break;
      case Scalar::f32: decode_column<float>(base, stride, n, out); break;
      case Scalar::f64: decode_column<double>(base, stride, n, out); break;
    }
    for (std::size_t v = 0; v < n; ++v) {
      if (!std::isfinite(out[v])) fail_at(static_cast<std::size_t>(base - data_) + v * stride, "non-finite vertex coordinate");
    }
  }

  void read_vertices(const Element& element, const Layout& layout, Mesh& mesh) {
    const std::size_t n = element.count;
    for (auto* column : {&mesh.x, &mesh.y, &mesh.z}) {
      reserve_big(*column, n);
      column->resize(n);
    }
    if (!element.has_lists()) {
      // Fixed layout: every vertex is `stride` bytes with x, y, z at fixed offsets.
      const std::size_t stride = element.min_bytes();
      need(n * stride, "the vertex data");
      std::size_t offsets[3] = {0, 0, 0};
      const std::size_t positions[3] = {layout.x, layout.y, layout.z};
      double* columns[3] = {mesh.x.data(), mesh.y.data(), mesh.z.data()};
      std::size_t offset = 0;
      for (std::size_t i = 0; i < element.properties.size(); ++i) {
        for (int a = 0; a < 3; ++a) {
          if (i == positions[a]) offsets[a] = offset;
        }
        offset += size_of(element.properties[i].type);
      }
      for (int a = 0; a < 3; ++a) {
        decode_column(element.properties[positions[a]].type, data_ + pos_ + offsets[a], stride, n, columns[a]);
      }
      pos_ += n * stride;
      return;
    }
    for (std::size_t v = 0; v < n; ++v) {
      walk(element, "a vertex", [&](std::size_t i, const char* p) {
        if (i != layout.x && i != layout.y && i != layout.z) return;
        const double value = load_real<big>(element.properties[i].type, p);
        if (!std::isfinite(value)) fail_at(static_cast<std::size_t>(p - data_), "non-finite vertex coordinate");
        (i == layout.x ? mesh.x : (i == layout.y ? mesh.y : mesh.z))[v] = value;
      });
    }
  }

  void read_faces(const Element& element, const Layout& layout, uint32_t vertex_count, Mesh& mesh) {
    const Property& list = element.properties[layout.indices];
    const std::size_t count_size = size_of(list.count_type);
    const std::size_t index_size = size_of(list.type);
    // Reserve for triangles only when the file is big enough to hold them all as triangles.
    if (element.count <= (size_ - pos_) / (count_size + 3 * index_size)) reserve_big(mesh.tri, 3 * element.count);

    const bool only_list = element.properties.size() == 1;
    for (uint64_t f = 0; f < element.count; ++f) {
      if ((f & 0xFFFF) == 0xFFFF) [[unlikely]] poll_cancel(name_, "face", f + 1);
      if (!only_list) {
        // Properties before the list (rare: most files have the list alone or first).
        for (std::size_t i = 0; i < layout.indices; ++i) skip_property(element.properties[i]);
      }
      need(count_size, "a face");
      const std::size_t count_at = pos_;
      const int64_t count = load_integer<big>(list.count_type, data_ + pos_);
      pos_ += count_size;
      if (count < 3) fail_at(count_at, "face with " + std::to_string(count) + " vertices (needs at least 3)");
      need(static_cast<uint64_t>(count) * index_size, "a face");
      const uint32_t first = index(list.type, vertex_count);
      uint32_t previous = index(list.type, vertex_count);
      for (int64_t k = 2; k < count; ++k) {
        const uint32_t current = index(list.type, vertex_count);
        mesh.tri.push_back(first);
        mesh.tri.push_back(previous);
        mesh.tri.push_back(current);
        previous = current;
      }
      if (!only_list) {
        for (std::size_t i = layout.indices + 1; i < element.properties.size(); ++i) {
          skip_property(element.properties[i]);
        }
      }
    }
  }

  // Reads one vertex index (bounds already checked by the caller) and validates it.
  uint32_t index(Scalar type, uint32_t vertex_count) {
    const int64_t value = load_integer<big>(type, data_ + pos_);
    if (value < 0 || value >= vertex_count) {
      fail_at(pos_, "vertex index " + std::to_string(value) + " out of range (" + std::to_string(vertex_count) +
                          " vertices)");
    }
    pos_ += size_of(type);
    return static_cast<uint32_t>(value);
  }

  void skip_property(const Property& p) {
    if (!p.is_list) {
      need(size_of(p.type), "a face");
      pos_ += size_of(p.type);
      return;
    }
    need(size_of(p.count_type), "a face");
    const int64_t count = load_integer<big>(p.count_type, data_ + pos_);
    if (count < 0) fail_at(pos_, "negative list length");
    pos_ += size_of(p.count_type);
    need(static_cast<uint64_t>(count) * size_of(p.type), "a face");
    pos_ += static_cast<uint64_t>(count) * size_of(p.type);
  }

  const char* data_;
  std::size_t size_;
  std::size_t pos_;
  const std::string& name_;
};

// ---- ASCII bodies: whitespace-separated tokens (conventionally one element per line) ----

class AsciiBody {
 public:
  AsciiBody(std::string_view bytes, const Header& header, const std::string& name)
      : in_(bytes.substr(header.body_offset), name), first_line_(header.body_line) {}

  void read(const Header& header, const Layout& layout, Mesh& mesh) {
    // Every value takes at least two bytes (a digit and a separator; the very last one may have
    // no separator), so counts beyond that are refused before any allocation.
    const uint64_t limit = in_.remaining() / 2 + 1;
    uint64_t values = 0;
    for (const auto& element : header.elements) {
      const uint64_t per = element.properties.size();
      if ((per != 0 && element.count > limit / per) || (values += element.count * per) > limit) {
        fail_line(in_.name(), element.line,
                  "the header promises " + std::to_string(element.count) + " " + element.name +
                      " elements, more than the " + std::to_string(in_.remaining()) + " bytes after the header hold");
      }
    }
    for (const auto& element : header.elements) {
      if (element.properties.empty()) continue;
      if (&element == layout.vertex) {
        read_vertices(element, layout, mesh);
      } else if (&element == layout.face) {
        read_faces(element, layout, static_cast<uint32_t>(layout.vertex->count), mesh);
      } else {
        for (uint64_t e = 0; e < element.count; ++e) {
          for (const auto& p : element.properties) skip_property(p);
        }
      }
    }
  }

 private:
  std::size_t line() const { return first_line_ + in_.line() - 1; }
  [[noreturn]] void fail(const std::string& what) const { fail_line(in_.name(), line(), what); }

  // The next token, which must exist.
  std::string_view token(const char* what) {
    const std::string_view t = in_.token();
    if (t.empty()) fail(std::string("file ends before ") + what);
    return t;
  }
  double real(const char* what) {
    const std::string_view t = token(what);
    double value = 0;
    const char* end = parse_double(t.data(), t.data() + t.size(), value);
    if (end != t.data() + t.size()) fail(std::string("malformed ") + what + " " + quote(t));
    if (!std::isfinite(value)) fail(std::string("non-finite ") + what + " " + quote(t));
    return value;
  }
  int64_t integer(const char* what) {
    const std::string_view t = token(what);
    int64_t value = 0;
    const char* end = parse_int(t.data(), t.data() + t.size(), value);
    if (end != t.data() + t.size()) fail(std::string("malformed ") + what + " " + quote(t));
    return value;
  }
  void skip_property(const Property& p) {
    if (!p.is_list) {
      token("a property value");
      return;
    }
    const int64_t count = integer("list length");
    if (count < 0) fail("negative list length");
    for (int64_t k = 0; k < count; ++k) token("a list value");  // ends at the end of the text
  }

  void read_vertices(const Element& element, const Layout& layout, Mesh& mesh) {
    const std::size_t n = element.count;
    for (auto* column : {&mesh.x, &mesh.y, &mesh.z}) {
      reserve_big(*column, n);
      column->resize(n);
    }
    for (std::size_t v = 0; v < n; ++v) {
      for (std::size_t i = 0; i < element.properties.size(); ++i) {
        if (i == layout.x) {
          mesh.x[v] = real("x coordinate");
        } else if (i == layout.y) {
          mesh.y[v] = real("y coordinate");
        } else if (i == layout.z) {
          mesh.z[v] = real("z coordinate");
        } else {
          skip_property(element.properties[i]);
        }
      }
    }
  }

  void read_faces(const Element& element, const Layout& layout, uint32_t vertex_count, Mesh& mesh) {
    for (uint64_t f = 0; f < element.count; ++f) {
      for (std::size_t i = 0; i < element.properties.size(); ++i) {
        if (i != layout.indices) {
          skip_property(element.properties[i]);
          continue;
        }
        const int64_t count = integer("face vertex count");
        if (count < 3) fail("face with " + std::to_string(count) + " vertices (needs at least 3)");
        const uint32_t first = index(vertex_count);
        uint32_t previous = index(vertex_count);
        for (int64_t k = 2; k < count; ++k) {
          const uint32_t current = index(vertex_count);
          mesh.add_face(first, previous, current);
          previous = current;
        }
      }
    }
  }

  uint32_t index(uint32_t vertex_count) {
    const int64_t value = integer("vertex index");
    if (value < 0 || value >= vertex_count) {
      fail("vertex index " + std::to_string(value) + " out of range (" + std::to_string(vertex_count) + " vertices)");
    }
    return static_cast<uint32_t>(value);
  }

  TextScanner in_;
  std::size_t first_line_;
};

void append_header(std::string& out, const Mesh& mesh, const char* format) {
  out += "ply\nformat ";
  out += format;
  out += " 1.0\ncomment written by lode\nelement vertex ";
  append_uint(out, mesh.x.size());
  out += "\nproperty double x\nproperty double y\nproperty double z\nelement face ";
  append_uint(out, mesh.num_faces());
  out += "\nproperty list uchar uint vertex_indices\nend_header\n";
}

}  // namespace

Mesh read_ply_mesh(std::string_view bytes, const std::string& name) {
  const Header header = parse_header(bytes, name);
  const Layout layout = find_layout(header, name);
  Mesh mesh;
  switch (header.encoding) {
    case Encoding::ascii: AsciiBody(bytes, header, name).read(header, layout, mesh); break;
    case Encoding::little: BinaryBody<false>(bytes, header.body_offset, name).read(header, layout, mesh); break;
    case Encoding::big: BinaryBody<true>(bytes, header.body_offset, name).read(header, layout, mesh); break;
  }
  return mesh;
}

void write_ply_mesh(const Mesh& mesh, bool binary, AtomicFileWriter& file) {
  // Written in pieces of about kPiece bytes: a 1M-face mesh is 25 MB of binary PLY, and holding
  // it whole beside the mesh was the peak of `lode update` (issue 7's memory line).
  constexpr std::size_t kPiece = std::size_t{1} << 20;
  std::string out;
  out.reserve(kPiece + 256);
  auto flush = [&](bool always) {
    if (!always && out.size() < kPiece) return;
    file.write(out);
    out.clear();
  };
  if (!binary) {
    append_header(out, mesh, "ascii");
    for (std::size_t i = 0; i < mesh.x.size(); ++i) {
      append_double(out, mesh.x[i]);
      out += ' ';
      append_double(out, mesh.y[i]);
      out += ' ';
      append_double(out, mesh.z[i]);
      out += '\n';
      flush(false);
    }
    for (std::size_t f = 0; f + 2 < mesh.tri.size(); f += 3) {
      out += "3 ";
      append_uint(out, mesh.tri[f]);
      out += ' ';
      append_uint(out, mesh.tri[f + 1]);
      out += ' ';
      append_uint(out, mesh.tri[f + 2]);
      out += '\n';
      flush(false);
    }
    flush(true);
    return;
  }
  append_header(out, mesh, "binary_little_endian");
  flush(true);
  constexpr std::size_t kVertices = kPiece / 24, kFaces = kPiece / 13;
  for (std::size_t lo = 0; lo < mesh.x.size(); lo += kVertices) {
    const std::size_t hi = std::min(mesh.x.size(), lo + kVertices);
    out.resize((hi - lo) * 24);
    char* p = out.data();
    for (std::size_t i = lo; i < hi; ++i, p += 24) {
      store_le(p, mesh.x[i]);
      store_le(p + 8, mesh.y[i]);
      store_le(p + 16, mesh.z[i]);
    }
    flush(true);
  }
  const std::size_t faces = mesh.num_faces();
  for (std::size_t lo = 0; lo < faces; lo += kFaces) {
    const std::size_t hi = std::min(faces, lo + kFaces);
    out.resize((hi - lo) * 13);
    char* p = out.data();
    for (std::size_t f = lo; f < hi; ++f, p += 13) {
      *p = 3;
      store_le(p + 1, mesh.tri[3 * f]);
      store_le(p + 5, mesh.tri[3 * f + 1]);
      store_le(p + 9, mesh.tri[3 * f + 2]);
    }
    flush(true);
  }
}

}  // namespace lode::io::detail
