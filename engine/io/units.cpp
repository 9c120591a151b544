// The length unit a file declares (lode/io.hpp length_unit_of): GOCAD's AXIS_UNIT in a
// coordinate-system header, OMF's project units (OMF 1 "units", OMF 2 metadata "units"). Names
// are normalised to "m" or "ft"; anything else, or no declaration, gives "".
#include <string>

#include "engine/io/io_detail.hpp"
#include "lode/io.hpp"

namespace lode::io {

std::string normalise_length_unit(std::string_view unit) {
  std::string u;
  for (char c : unit) {
    if (c == '"' || c == '\'' || c == ' ' || c == '\t' || c == '\r') continue;
    u += (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
  }
  if (u == "m" || u == "meter" || u == "meters" || u == "metre" || u == "metres") return "m";
  if (u == "ft" || u == "feet" || u == "foot" || u == "usft" || u == "us_ft" || u == "ftus") return "ft";
  return {};
}

std::string length_unit_of(const std::filesystem::path& path) {
  const Format format = format_of(path);
  if (format == Format::omf) return normalise_length_unit(read_omf(path).units);
  if (format != Format::ts && format != Format::pl) return {};
  const detail::FileBytes bytes = detail::read_file_bytes(path);
  const std::string_view s = bytes.view();
  // The first AXIS_UNIT line: its first unit (the horizontal axes').
  for (std::size_t p = s.find("AXIS_UNIT"); p != std::string_view::npos; p = s.find("AXIS_UNIT", p + 9)) {
    if (p > 0 && s[p - 1] != '\n' && s[p - 1] != ' ' && s[p - 1] != '\t') continue;
    std::size_t q = p + 9;
    while (q < s.size() && (s[q] == ' ' || s[q] == '\t')) ++q;
    std::size_t e = q;
    if (q < s.size() && s[q] == '"') e = s.find('"', q + 1);
    else
      while (e < s.size() && s[e] != ' ' && s[e] != '\t' && s[e] != '\n' && s[e] != '\r') ++e;
    if (e == std::string_view::npos || e <= q) return {};
    return normalise_length_unit(s.substr(q, e - q + (s[q] == '"' ? 1 : 0)));
  }
  return {};
}

}  // namespace lode::io
