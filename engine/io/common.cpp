// Internal to engine/io: error helpers, number formatting and the writers' input validation,
// shared by every format.
#include <charconv>
#include <cmath>
#include <system_error>

#include "engine/io/io_detail.hpp"
#include "lode/error.hpp"

namespace lode::io::detail {

void fail_line(const std::string& name, std::size_t line, const std::string& what) {
  throw InvalidInput(name + ":" + std::to_string(line) + ": " + what);
}

void fail_byte(const std::string& name, std::size_t offset, const std::string& what) {
  throw InvalidInput(name + ": byte " + std::to_string(offset) + ": " + what);
}

void fail_file(const std::string& name, const std::string& what) { throw InvalidInput(name + ": " + what); }

void cancelled_at(const std::string& name, const char* unit, std::size_t where) {
  throw Cancelled("interrupted while reading " + name + " (at " + unit + " " + std::to_string(where) + ")");
}

std::string quote(std::string_view text) {
  constexpr std::size_t max_shown = 40;
  std::string out = "'";
  for (std::size_t i = 0; i < text.size() && i < max_shown; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      static constexpr char hex[] = "0123456789abcdef";
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  if (text.size() > max_shown) out += "...";
  out += "'";
  return out;
}

void append_double(std::string& out, double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, result.ptr);
}

void append_double_plain(std::string& out, double value) {
  const double magnitude = std::abs(value);
  if (value != 0 && !(magnitude >= 1e-4 && magnitude < 1e15)) {
    append_double(out, value);
    return;
  }
  char buffer[64];  // at most 15 integer digits, or "0.000" and 17 significant digits
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::fixed);
  out.append(buffer, result.ptr);
}

void append_float(std::string& out, float value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, result.ptr);
}

void append_uint(std::string& out, uint64_t value) {
  char buffer[24];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, result.ptr);
}

namespace {

[[noreturn]] void fail_write(const std::string& name, const std::string& what) {
  throw InvalidInput("cannot write " + name + ": " + what);
}

void validate_points(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& z,
                     const std::string& name, const char* kind) {
  if (x.size() != y.size() || x.size() != z.size()) {
    fail_write(name, std::string(kind) + " coordinate arrays differ in length (x " + std::to_string(x.size()) + ", y " +
                         std::to_string(y.size()) + ", z " + std::to_string(z.size()) + ")");
  }
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i]) || !std::isfinite(z[i])) {
      fail_write(name, std::string(kind) + " " + std::to_string(i) + " has a non-finite coordinate");
    }
  }
}

}  // namespace

void validate_mesh_for_write(const Mesh& mesh, const std::string& name) {
  validate_points(mesh.x, mesh.y, mesh.z, name, "vertex");
  if (mesh.x.size() > UINT32_MAX) fail_write(name, "more than 2^32-1 vertices");
  if (mesh.tri.size() % 3 != 0) fail_write(name, "tri has " + std::to_string(mesh.tri.size()) + " entries, not a multiple of 3");
  const std::size_t n = mesh.x.size();
  for (std::size_t i = 0; i < mesh.tri.size(); ++i) {
    if (mesh.tri[i] >= n) {
      fail_write(name, "face " + std::to_string(i / 3) + " references vertex " + std::to_string(mesh.tri[i]) +
                           " but the mesh has " + std::to_string(n) + " vertices");
    }
  }
}

void validate_polylines_for_write(const Polylines& lines, const std::string& name) {
  validate_points(lines.x, lines.y, lines.z, name, "point");
  const std::size_t count = lines.closed.size();
  if (count == 0) {
    if (lines.start.size() > 1 || (lines.start.size() == 1 && lines.start[0] != 0) || !lines.x.empty()) {
      fail_write(name, "points or starts without polylines (closed is empty)");
    }
    return;
  }
  if (lines.start.size() != count + 1) {
    fail_write(name, "start has " + std::to_string(lines.start.size()) + " entries for " + std::to_string(count) +
                         " polylines (needs one more than the polylines)");
  }
  if (lines.start[0] != 0) fail_write(name, "start[0] is not 0");
  if (lines.start[count] != lines.x.size()) fail_write(name, "the last start is not the point count");
  for (std::size_t i = 0; i < count; ++i) {
    if (lines.start[i + 1] < lines.start[i]) fail_write(name, "start decreases at polyline " + std::to_string(i));
    if (lines.start[i + 1] - lines.start[i] < 2) {
      fail_write(name, "polyline " + std::to_string(i) + " has fewer than 2 points");
    }
  }
}

}  // namespace lode::io::detail
