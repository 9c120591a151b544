// Constraint point files: CSV `x,y,z[,nx,ny,nz]` or OBJ `v` records; see lode/points.hpp.
#include <algorithm>
#include <cmath>
#include <string>

#include "engine/io/io_detail.hpp"
#include "engine/io/text_scanner.hpp"
#include "lode/error.hpp"
#include "lode/io.hpp"
#include "lode/points.hpp"

namespace lode::io {
namespace {

bool lower_ext_is(const std::filesystem::path& p, std::string_view ext) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return e == ext;
}

// Splits one line into fields at , ; tab or runs of blanks.
std::vector<std::string_view> fields(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  const bool has_sep = line.find_first_of(",;\t") != std::string_view::npos;
  while (i <= line.size()) {
    std::size_t j = has_sep ? line.find_first_of(",;\t", i) : line.find(' ', i);
    if (j == std::string_view::npos) j = line.size();
    std::string_view f = line.substr(i, j - i);
    while (!f.empty() && (f.front() == ' ' || f.front() == '"')) f.remove_prefix(1);
    while (!f.empty() && (f.back() == ' ' || f.back() == '"' || f.back() == '\r')) f.remove_suffix(1);
    if (has_sep || !f.empty()) out.push_back(f);
    i = j + 1;
  }
  return out;
}

bool number(std::string_view f, double& v) {
  const char* end = detail::parse_double(f.data(), f.data() + f.size(), v);
  return end == f.data() + f.size() && !f.empty();
}

}  // namespace

PointSet read_points_bytes(std::string_view bytes, bool obj, const std::string& name) {
  PointSet ps;
  std::size_t line_no = 0, width = 0;
  std::size_t pos = 0;
  if (bytes.size() >= 3 && static_cast<unsigned char>(bytes[0]) == 0xEF) pos = 3;  // byte-order mark
  while (pos < bytes.size()) {
    std::size_t eol = bytes.find('\n', pos);
    if (eol == std::string_view::npos) eol = bytes.size();
    std::string_view line = bytes.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t')) line.remove_suffix(1);
    while (!line.empty() && (line.front() == ' ' || line.front() == '\t')) line.remove_prefix(1);
    if (line.empty() || line.front() == '#') continue;
    if (obj) {
      if (line.size() < 2 || line[0] != 'v' || (line[1] != ' ' && line[1] != '\t')) continue;
      line.remove_prefix(2);
    }
    const auto f = fields(line);
    double v[6];
    bool numeric = f.size() >= 3;
    for (std::size_t k = 0; k < std::min<std::size_t>(f.size(), 6) && numeric; ++k) numeric = number(f[k], v[k]);
    if (!numeric) {
      if (!obj && ps.size() == 0 && width == 0) {  // a header
        width = f.size() >= 6 ? 6 : 3;
        continue;
      }
      detail::fail_line(name, line_no, "expected x,y,z numbers, got " + detail::quote(line));
    }
    const std::size_t w = obj ? 3 : (f.size() >= 6 ? 6 : 3);
    if (!obj && ps.size() > 0 && w != (ps.has_normals() ? 6 : 3))
      detail::fail_line(name, line_no, "this row has " + std::to_string(f.size()) + " columns, earlier rows have " +
                                           std::to_string(ps.has_normals() ? 6 : 3));
    for (std::size_t k = 0; k < w; ++k)
      if (!std::isfinite(v[k])) detail::fail_line(name, line_no, "coordinate is not a finite number");
    ps.x.push_back(v[0]), ps.y.push_back(v[1]), ps.z.push_back(v[2]);
    if (w == 6) ps.nx.push_back(v[3]), ps.ny.push_back(v[4]), ps.nz.push_back(v[5]);
  }
  if (ps.size() == 0) detail::fail_file(name, "no points");
  return ps;
}

PointSet read_points(const std::filesystem::path& path) { return read_points(path, ReadOptions{}); }

PointSet read_points(const std::filesystem::path& path, const ReadOptions& options) {
  const detail::ReadCancelScope cancel(options.cancel);
  const detail::FileBytes bytes = detail::read_file_bytes(path);
  if (lower_ext_is(path, ".omf")) {
    // Every PointSet element of the project in order, or the one named (no normals).
    const OmfProject p = read_omf_bytes(bytes.view(), path.string());
    if (options.warnings)
      for (const std::string& w : p.warnings) options.warnings->push_back(w);
    PointSet out;
    bool named = false;
    for (const OmfPointSet& s : p.point_sets) {
      if (!options.element.empty() && s.name != options.element) continue;
      named = true;
      out.x.insert(out.x.end(), s.points.x.begin(), s.points.x.end());
      out.y.insert(out.y.end(), s.points.y.begin(), s.points.y.end());
      out.z.insert(out.z.end(), s.points.z.begin(), s.points.z.end());
      if (!options.element.empty()) break;
    }
    if (!options.element.empty() && !named) {
      std::string names;
      for (const OmfPointSet& s : p.point_sets) names += (names.empty() ? "" : ", ") + detail::quote(s.name);
      detail::fail_file(path.string(), "no point set named " + detail::quote(options.element) +
                                           " (point sets: " + (names.empty() ? "none" : names) + ")");
    }
    if (out.size() == 0) detail::fail_file(path.string(), "no PointSet element with points");
    return out;
  }
  return read_points_bytes(bytes.view(), lower_ext_is(path, ".obj"), path.string());
}

}  // namespace lode::io
