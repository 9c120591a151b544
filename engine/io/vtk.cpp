// VTK XML files (Kitware's "VTK File Formats", XML section), written for Lode:
//   write .vtp (PolyData: Polys for a mesh, Lines for polylines) and .vtu (UnstructuredGrid:
//   VTK_TRIANGLE = 5 or VTK_POLY_LINE = 4 cells), Float64 points, Int64 connectivity and end
//   offsets, optional Float64 point-data arrays; data appended after the XML, raw (default) or
//   base64, with UInt64 block headers; version 1.0, little-endian.
//   read .vtp: Points with Polys (polygons fan-triangulated) or Lines; DataArrays ascii, inline
//   binary (base64) or appended (raw or base64), UInt32 or UInt64 headers, any integer or float
//   type. Compressed files (a `compressor` attribute) and big-endian files are refused, named.
// A closed polyline is written with its first point id repeated at the end (VTK has no closed
// flag), and read back as closed.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <type_traits>
#include <cstring>

#include "engine/io/io_detail.hpp"
#include "lode/error.hpp"
#include "lode/io.hpp"

namespace lode::io::detail {

namespace {

constexpr char kB64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

void base64_append(std::string& out, std::string_view in) {
  std::size_t i = 0;
  for (; i + 3 <= in.size(); i += 3) {
    const uint32_t v = (uint32_t{static_cast<uint8_t>(in[i])} << 16) | (uint32_t{static_cast<uint8_t>(in[i + 1])} << 8) |
                       static_cast<uint8_t>(in[i + 2]);
    out += kB64[v >> 18];
    out += kB64[(v >> 12) & 63];
    out += kB64[(v >> 6) & 63];
    out += kB64[v & 63];
  }
  if (i < in.size()) {
    uint32_t v = uint32_t{static_cast<uint8_t>(in[i])} << 16;
    if (i + 1 < in.size()) v |= uint32_t{static_cast<uint8_t>(in[i + 1])} << 8;
    out += kB64[v >> 18];
    out += kB64[(v >> 12) & 63];
    out += i + 1 < in.size() ? kB64[(v >> 6) & 63] : '=';
    out += '=';
  }
}

// Decodes base64, skipping white space; stops at the first character that is not base64.
std::string base64_decode(std::string_view in, const std::string& where, std::size_t* used = nullptr,
                          std::size_t max_bytes = SIZE_MAX) {
  std::string out;
  uint32_t acc = 0;
  int bits = 0;
  std::size_t i = 0;
  for (; i < in.size() && out.size() < max_bytes; ++i) {
    const char c = in[i];
    int v = -1;
    if (c >= 'A' && c <= 'Z') v = c - 'A';
    else if (c >= 'a' && c <= 'z') v = c - 'a' + 26;
    else if (c >= '0' && c <= '9') v = c - '0' + 52;
    else if (c == '+') v = 62;
    else if (c == '/') v = 63;
    else if (c == '=') {
      acc = 0, bits = 0;
      continue;
    } else if (c == ' ' || c == '\n' || c == '\r' || c == '\t') {
      continue;
    } else {
      break;
    }
    acc = (acc << 6) | static_cast<uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out += static_cast<char>((acc >> bits) & 0xff);
    }
  }
  if (used) *used = i;
  (void)where;
  return out;
}

void put_u64(std::string& s, uint64_t v) {
  char b[8];
  store_le(b, v);
  s.append(b, 8);
}

struct Block {
  std::string header;  // the XML of the DataArray, with its offset
  std::string bytes;   // its values, little-endian
};

std::string doubles_bytes(const std::vector<double>& v) {
  std::string s(v.size() * 8, '\0');
  for (std::size_t i = 0; i < v.size(); ++i) store_le(s.data() + 8 * i, v[i]);
  return s;
}

std::string points_bytes(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& z) {
  std::string s(x.size() * 24, '\0');
  for (std::size_t i = 0; i < x.size(); ++i) {
    store_le(s.data() + 24 * i, x[i]);
    store_le(s.data() + 24 * i + 8, y[i]);
    store_le(s.data() + 24 * i + 16, z[i]);
  }
  return s;
}

std::string int64_bytes(const std::vector<int64_t>& v) {
  std::string s(v.size() * 8, '\0');
  for (std::size_t i = 0; i < v.size(); ++i) store_le(s.data() + 8 * i, v[i]);
  return s;
}

std::string xml_escape(std::string_view s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

// Assembles the file: `sections` are XML fragments where "@N@" stands for block N's offset.
std::string assemble(const std::string& type, const std::string& body, const std::vector<std::string>& blocks, bool raw) {
  std::string data;
  std::vector<std::size_t> offsets;
  for (const std::string& b : blocks) {
    offsets.push_back(data.size());
    std::string header;
    put_u64(header, b.size());
    if (raw) {
      data += header;
      data += b;
    } else {
      base64_append(data, header);
      base64_append(data, b);
    }
  }
  std::string xml = body;
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    std::string key(1, '@');  // built in steps: GCC 12 warns falsely (-Wrestrict) on "@" + ... + "@"
    key += std::to_string(k);
    key += '@';
    const std::size_t at = xml.find(key);
    xml.replace(at, key.size(), std::to_string(offsets[k]));
  }
  std::string out = "<?xml version=\"1.0\"?>\n<VTKFile type=\"" + type +
                    "\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n";
  out += xml;
  out += "  <AppendedData encoding=\"";
  out += raw ? "raw" : "base64";
  out += "\">\n   _";
  out += data;
  out += "\n  </AppendedData>\n</VTKFile>\n";
  return out;
}

std::string array_xml(const char* type, const std::string& name, int components, std::size_t block) {
  std::string s = "<DataArray type=\"";
  s += type;
  s += "\" Name=\"" + xml_escape(name) + "\"";
  if (components != 1) s += " NumberOfComponents=\"" + std::to_string(components) + "\"";
  s += " format=\"appended\" offset=\"@" + std::to_string(block) + "@\"/>\n";
  return s;
}

void check_point_data(const std::vector<PointData>& data, std::size_t n, const std::string& name) {
  for (const PointData& d : data) {
    if (d.values.size() != n)
      throw InvalidInput("cannot write " + name + ": point data " + quote(d.name) + " has " + std::to_string(d.values.size()) +
                         " values for " + std::to_string(n) + " points");
    if (d.name.empty()) throw InvalidInput("cannot write " + name + ": point data without a name");
  }
}

// Cells as connectivity + end offsets (+ types for .vtu), and the file around them.
std::string write_vtk(bool unstructured, const std::vector<double>& x, const std::vector<double>& y,
                      const std::vector<double>& z, const std::vector<int64_t>& conn, const std::vector<int64_t>& offs,
                      uint8_t cell_type, bool lines, const WriteOptions& options) {
  std::vector<std::string> blocks;
  std::string body = unstructured ? "  <UnstructuredGrid>\n" : "  <PolyData>\n";
  const std::size_t cells = offs.size();
  body += "    <Piece NumberOfPoints=\"" + std::to_string(x.size()) + "\"";
  if (unstructured) {
    body += " NumberOfCells=\"" + std::to_string(cells) + "\">\n";
  } else {
    body += " NumberOfVerts=\"0\" NumberOfLines=\"" + std::to_string(lines ? cells : 0) +
            "\" NumberOfStrips=\"0\" NumberOfPolys=\"" + std::to_string(lines ? 0 : cells) + "\">\n";
  }
  if (!options.point_data.empty()) {
    body += "      <PointData Scalars=\"" + xml_escape(options.point_data[0].name) + "\">\n";
    for (const PointData& d : options.point_data) {
      body += "        " + array_xml("Float64", d.name, 1, blocks.size());
      blocks.push_back(doubles_bytes(d.values));
    }
    body += "      </PointData>\n";
  }
  body += "      <Points>\n        " + array_xml("Float64", "Points", 3, blocks.size()) + "      </Points>\n";
  blocks.push_back(points_bytes(x, y, z));
  const char* section = unstructured ? "Cells" : (lines ? "Lines" : "Polys");
  body += std::string("      <") + section + ">\n";
  body += "        " + array_xml("Int64", "connectivity", 1, blocks.size());
  blocks.push_back(int64_bytes(conn));
  body += "        " + array_xml("Int64", "offsets", 1, blocks.size());
  blocks.push_back(int64_bytes(offs));
  if (unstructured) {
    body += "        " + array_xml("UInt8", "types", 1, blocks.size());
    blocks.emplace_back(cells, static_cast<char>(cell_type));
  }
  body += std::string("      </") + section + ">\n    </Piece>\n";
  body += unstructured ? "  </UnstructuredGrid>\n" : "  </PolyData>\n";
  return assemble(unstructured ? "UnstructuredGrid" : "PolyData", body, blocks, options.binary);
}

// ---- reading ----

struct Tag {
  std::string_view name;
  std::string_view attrs;
  std::size_t end = 0;  // just past '>'
  bool self_closing = false;
};

// The next tag named `name` at or after `from`, not beyond `limit`.
bool find_tag(std::string_view s, std::string_view name, std::size_t from, std::size_t limit, Tag& tag) {
  std::size_t p = from;
  while (true) {
    p = s.find('<', p);
    if (p == std::string_view::npos || p >= limit) return false;
    const std::size_t q = p + 1;
    if (s.compare(q, name.size(), name) == 0 && q + name.size() < s.size()) {
      const char c = s[q + name.size()];
      if (c == ' ' || c == '>' || c == '/' || c == '\n' || c == '\t' || c == '\r') {
        const std::size_t close = s.find('>', q);
        if (close == std::string_view::npos) return false;
        tag.name = s.substr(q, name.size());
        tag.attrs = s.substr(q + name.size(), close - q - name.size());
        tag.self_closing = close > 0 && s[close - 1] == '/';
        tag.end = close + 1;
        return true;
      }
    }
    p = q;
  }
}

std::string attr(std::string_view attrs, std::string_view key) {
  std::size_t p = 0;
  while ((p = attrs.find(key, p)) != std::string_view::npos) {
    const bool boundary = p == 0 || attrs[p - 1] == ' ' || attrs[p - 1] == '\n' || attrs[p - 1] == '\t';
    std::size_t q = p + key.size();
    while (q < attrs.size() && attrs[q] == ' ') ++q;
    if (boundary && q < attrs.size() && attrs[q] == '=') {
      ++q;
      while (q < attrs.size() && attrs[q] == ' ') ++q;
      if (q < attrs.size() && (attrs[q] == '"' || attrs[q] == '\'')) {
        const char quote_char = attrs[q];
        const std::size_t e = attrs.find(quote_char, q + 1);
        if (e != std::string_view::npos) return std::string(attrs.substr(q + 1, e - q - 1));
      }
    }
    p += key.size();
  }
  return {};
}

class VtpReader {
 public:
  VtpReader(std::string_view bytes, const std::string& name) : s_(bytes), name_(name) {
    Tag file;
    if (!find_tag(s_, "VTKFile", 0, s_.size(), file)) fail_file(name_, "not a VTK XML file (no <VTKFile>)");
    const std::string type = attr(file.attrs, "type");
    if (type != "PolyData") fail_file(name_, "a VTK " + quote(type) + " file: Lode reads PolyData (.vtp)");
    const std::string compressor = attr(file.attrs, "compressor");
    if (!compressor.empty()) fail_file(name_, "compressed VTK data (" + compressor + ") is not supported");
    const std::string order = attr(file.attrs, "byte_order");
    if (!order.empty() && order != "LittleEndian") fail_file(name_, "byte order " + quote(order) + " is not supported");
    const std::string header = attr(file.attrs, "header_type");
    if (header == "UInt64") header_bytes_ = 8;
    else if (header.empty() || header == "UInt32") header_bytes_ = 4;
    else fail_file(name_, "header_type " + quote(header) + " is not supported");
    // The appended data start just after the '_' that follows <AppendedData ...>.
    Tag app;
    if (find_tag(s_, "AppendedData", file.end, s_.size(), app)) {
      appended_base64_ = attr(app.attrs, "encoding") == "base64";
      const std::size_t u = s_.find('_', app.end);
      if (u == std::string_view::npos) fail_file(name_, "AppendedData without its '_' marker");
      appended_ = s_.substr(u + 1);
      xml_end_ = app.end;
    } else {
      xml_end_ = s_.size();
    }
    if (!find_tag(s_, "Piece", file.end, xml_end_, piece_)) fail_file(name_, "no <Piece>");
    if (find_tag(s_, "Piece", piece_.end, xml_end_, second_)) fail_file(name_, "several pieces are not supported");
    points_ = count_attr("NumberOfPoints");
  }

  Mesh mesh() {
    if (count_attr("NumberOfStrips") != 0) fail_file(name_, "triangle strips are not supported");
    Mesh m;
    read_points(m.x, m.y, m.z);
    std::vector<int64_t> conn, offs;
    if (!read_cells("Polys", conn, offs)) fail_file(name_, "no polygons (<Polys>): the file holds no mesh");
    int64_t begin = 0;
    for (std::size_t c = 0; c < offs.size(); ++c) {
      const int64_t end = offs[c];
      if (end - begin < 3) fail_file(name_, "polygon " + std::to_string(c) + " has fewer than 3 points");
      for (int64_t k = begin + 1; k + 1 < end; ++k) {
        m.tri.push_back(static_cast<uint32_t>(conn[static_cast<std::size_t>(begin)]));
        m.tri.push_back(static_cast<uint32_t>(conn[static_cast<std::size_t>(k)]));
        m.tri.push_back(static_cast<uint32_t>(conn[static_cast<std::size_t>(k + 1)]));
      }
      begin = end;
    }
    return m;
  }

  Polylines polylines() {
    std::vector<double> x, y, z;
    read_points(x, y, z);
    std::vector<int64_t> conn, offs;
    if (!read_cells("Lines", conn, offs)) fail_file(name_, "no lines (<Lines>): the file holds no polylines");
    Polylines p;
    int64_t begin = 0;
    for (std::size_t c = 0; c < offs.size(); ++c) {
      int64_t end = offs[c];
      if (end - begin < 2) fail_file(name_, "line " + std::to_string(c) + " has fewer than 2 points");
      const bool closed = end - begin >= 3 && conn[static_cast<std::size_t>(begin)] == conn[static_cast<std::size_t>(end - 1)];
      p.begin_polyline(closed);
      for (int64_t k = begin; k < end - (closed ? 1 : 0); ++k) {
        const auto v = static_cast<std::size_t>(conn[static_cast<std::size_t>(k)]);
        p.add_point(x[v], y[v], z[v]);
      }
      begin = end;
    }
    if (p.start.empty()) p.start.push_back(0);
    return p;
  }

 private:
  std::size_t count_attr(const char* key) {
    const std::string v = attr(piece_.attrs, key);
    if (v.empty()) return 0;
    uint64_t n = 0;
    const auto r = std::from_chars(v.data(), v.data() + v.size(), n);
    if (r.ec != std::errc() || r.ptr != v.data() + v.size()) fail_file(name_, std::string(key) + " " + quote(v) + " is not a count");
    if (n > s_.size()) fail_file(name_, std::string(key) + " " + v + " is more than the file can hold");
    return static_cast<std::size_t>(n);
  }

  // The values of the DataArray whose tag is `tag` (content up to `content_end`), as doubles or
  // integers, `count` of them.
  template <class T>
  std::vector<T> values(const Tag& tag, std::size_t count, const std::string& what) {
    const std::string type = attr(tag.attrs, "type");
    const std::string format = attr(tag.attrs, "format");
    std::size_t width = 0;
    bool is_float = false, is_signed = true;
    if (type == "Float32") width = 4, is_float = true;
    else if (type == "Float64") width = 8, is_float = true;
    else if (type == "Int8" || type == "UInt8") width = 1, is_signed = type[0] == 'I';
    else if (type == "Int16" || type == "UInt16") width = 2, is_signed = type[0] == 'I';
    else if (type == "Int32" || type == "UInt32") width = 4, is_signed = type[0] == 'I';
    else if (type == "Int64" || type == "UInt64") width = 8, is_signed = type[0] == 'I';
    else fail_file(name_, what + ": unsupported DataArray type " + quote(type));
    std::vector<T> out;
    if (format == "ascii") {
      const std::size_t close = s_.find("</DataArray>", tag.end);
      if (close == std::string_view::npos || close > xml_end_) fail_file(name_, what + ": unterminated DataArray");
      std::string_view text = s_.substr(tag.end, close - tag.end);
      std::size_t p = 0;
      out.reserve(std::min(count, text.size() / 2 + 1));
      while (out.size() < count) {
        while (p < text.size() && (text[p] == ' ' || text[p] == '\n' || text[p] == '\r' || text[p] == '\t')) ++p;
        if (p >= text.size()) fail_file(name_, what + ": " + std::to_string(out.size()) + " values of " + std::to_string(count));
        T v{};
        const auto r = std::from_chars(text.data() + p, text.data() + text.size(), v);
        if (r.ec != std::errc()) fail_file(name_, what + ": bad number " + quote(text.substr(p, 20)));
        p = static_cast<std::size_t>(r.ptr - text.data());
        out.push_back(v);
      }
      return out;
    }
    std::string raw;
    if (format == "binary") {
      const std::size_t close = s_.find('<', tag.end);
      if (close == std::string_view::npos) fail_file(name_, what + ": unterminated DataArray");
      raw = block_base64(s_.substr(tag.end, close - tag.end), what);
    } else if (format == "appended") {
      const std::string off = attr(tag.attrs, "offset");
      uint64_t o = 0;
      const auto r = std::from_chars(off.data(), off.data() + off.size(), o);
      if (off.empty() || r.ec != std::errc() || o > appended_.size()) fail_file(name_, what + ": bad appended offset " + quote(off));
      const std::string_view at = appended_.substr(static_cast<std::size_t>(o));
      if (appended_base64_) {
        raw = block_base64(at, what);
      } else {
        if (at.size() < header_bytes_) fail_file(name_, what + ": truncated appended data");
        const uint64_t n = header_bytes_ == 8 ? load_le<uint64_t>(at.data()) : load_le<uint32_t>(at.data());
        if (n > at.size() - header_bytes_) fail_file(name_, what + ": appended block runs past the end of the file");
        raw.assign(at.substr(header_bytes_, static_cast<std::size_t>(n)));
      }
    } else {
      fail_file(name_, what + ": unsupported DataArray format " + quote(format));
    }
    if (raw.size() / width < count) fail_file(name_, what + ": " + std::to_string(raw.size() / width) + " values of " + std::to_string(count));
    out.resize(count);
    for (std::size_t i = 0; i < count; ++i) {
      const char* p = raw.data() + i * width;
      if (is_float) {
        const double d = width == 4 ? double{load_le<float>(p)} : load_le<double>(p);
        if constexpr (std::is_integral_v<T>) {
          // An index array written as floats: only whole numbers in range are indices (a cast
          // of anything else is undefined).
          if (!(d >= -9.0e18 && d <= 9.0e18) || d != std::floor(d))
            fail_file(name_, what + ": value " + std::to_string(d) + " is not an index");
        }
        out[i] = static_cast<T>(d);
      } else {
        int64_t v = 0;
        switch (width) {
          case 1: v = is_signed ? int64_t{static_cast<int8_t>(*p)} : int64_t{static_cast<uint8_t>(*p)}; break;
          case 2: v = is_signed ? int64_t{load_le<int16_t>(p)} : int64_t{load_le<uint16_t>(p)}; break;
          case 4: v = is_signed ? int64_t{load_le<int32_t>(p)} : int64_t{load_le<uint32_t>(p)}; break;
          default: v = load_le<int64_t>(p); break;
        }
        out[i] = static_cast<T>(v);
      }
    }
    return out;
  }

  // A base64 block: the header (the byte count) encoded on its own, then the data.
  std::string block_base64(std::string_view text, const std::string& what) {
    std::size_t used = 0;
    const std::size_t header_chars = (header_bytes_ + 2) / 3 * 4;
    const std::string h = base64_decode(text.substr(0, std::min(text.size(), header_chars)), what, &used);
    if (h.size() < header_bytes_) fail_file(name_, what + ": truncated base64 header");
    const uint64_t n = header_bytes_ == 8 ? load_le<uint64_t>(h.data()) : load_le<uint32_t>(h.data());
    if (n > text.size()) fail_file(name_, what + ": base64 block longer than the file");
    std::string data = base64_decode(text.substr(used), what, nullptr, static_cast<std::size_t>(n));
    if (data.size() < n) fail_file(name_, what + ": truncated base64 data");
    return data;
  }

  void read_points(std::vector<double>& x, std::vector<double>& y, std::vector<double>& z) {
    Tag pts, arr;
    if (!find_tag(s_, "Points", piece_.end, xml_end_, pts) || !find_tag(s_, "DataArray", pts.end, xml_end_, arr))
      fail_file(name_, "no <Points>");
    const std::string comps = attr(arr.attrs, "NumberOfComponents");
    if (!comps.empty() && comps != "3") fail_file(name_, "Points with " + comps + " components (needs 3)");
    const std::vector<double> v = values<double>(arr, 3 * points_, "Points");
    x.resize(points_), y.resize(points_), z.resize(points_);
    for (std::size_t i = 0; i < points_; ++i) {
      x[i] = v[3 * i], y[i] = v[3 * i + 1], z[i] = v[3 * i + 2];
      if (!std::isfinite(x[i]) || !std::isfinite(y[i]) || !std::isfinite(z[i]))
        fail_file(name_, "point " + std::to_string(i) + " is not finite");
    }
  }

  bool read_cells(const char* section, std::vector<int64_t>& conn, std::vector<int64_t>& offs) {
    const std::size_t cells = count_attr(section == std::string("Polys") ? "NumberOfPolys" : "NumberOfLines");
    Tag sec;
    if (cells == 0 || !find_tag(s_, section, piece_.end, xml_end_, sec)) return false;
    const std::size_t sec_end = std::min(xml_end_, s_.find(std::string("</") + section, sec.end));
    Tag a;
    const Tag* c_tag = nullptr;
    const Tag* o_tag = nullptr;
    Tag ct, ot;
    std::size_t p = sec.end;
    while (find_tag(s_, "DataArray", p, sec_end, a)) {
      const std::string n = attr(a.attrs, "Name");
      if (n == "connectivity") ct = a, c_tag = &ct;
      if (n == "offsets") ot = a, o_tag = &ot;
      p = a.end;
    }
    if (!c_tag || !o_tag) fail_file(name_, std::string(section) + " without connectivity and offsets");
    offs = values<int64_t>(*o_tag, cells, std::string(section) + " offsets");
    int64_t last = 0;
    for (int64_t o : offs) {
      if (o < last) fail_file(name_, std::string(section) + " offsets decrease");
      last = o;
    }
    if (static_cast<uint64_t>(last) > s_.size()) fail_file(name_, std::string(section) + " offsets beyond the file");
    conn = values<int64_t>(*c_tag, static_cast<std::size_t>(last), std::string(section) + " connectivity");
    for (int64_t v : conn)
      if (v < 0 || static_cast<uint64_t>(v) >= points_)
        fail_file(name_, std::string(section) + ": point id " + std::to_string(v) + " out of range (" +
                             std::to_string(points_) + " points)");
    return true;
  }

  std::string_view s_;
  const std::string& name_;
  Tag piece_, second_;
  std::string_view appended_;
  bool appended_base64_ = false;
  std::size_t header_bytes_ = 4, xml_end_ = 0, points_ = 0;
};

}  // namespace

std::string write_vtk_mesh(const Mesh& mesh, bool unstructured, const WriteOptions& options, const std::string& name) {
  check_point_data(options.point_data, mesh.num_vertices(), name);
  std::vector<int64_t> conn(mesh.tri.begin(), mesh.tri.end()), offs(mesh.num_faces());
  for (std::size_t f = 0; f < offs.size(); ++f) offs[f] = static_cast<int64_t>(3 * f + 3);
  return write_vtk(unstructured, mesh.x, mesh.y, mesh.z, conn, offs, 5, false, options);
}

std::string write_vtk_polylines(const Polylines& lines, bool unstructured, const WriteOptions& options,
                                const std::string& name) {
  check_point_data(options.point_data, lines.num_points(), name);
  std::vector<int64_t> conn, offs;
  for (std::size_t i = 0; i < lines.num_polylines(); ++i) {
    for (uint32_t k = lines.start[i]; k < lines.start[i + 1]; ++k) conn.push_back(k);
    if (lines.closed[i]) conn.push_back(lines.start[i]);
    offs.push_back(static_cast<int64_t>(conn.size()));
  }
  return write_vtk(unstructured, lines.x, lines.y, lines.z, conn, offs, 4, true, options);
}

Mesh read_vtp_mesh(std::string_view bytes, const std::string& name) { return VtpReader(bytes, name).mesh(); }

Polylines read_vtp_polylines(std::string_view bytes, const std::string& name) { return VtpReader(bytes, name).polylines(); }

}  // namespace lode::io::detail
