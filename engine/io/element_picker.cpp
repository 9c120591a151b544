// --element over the inputs of one command (lode/io.hpp ElementPicker). One name list serves
// every input, so `--mesh pit.omf --lines pit.omf --element Outline` reads the file's only
// surface as the mesh and its line set "Outline" as the lines; the names are matched by kind
// rather than given per option because an OMF project names each element once.
#include <string>
#include <vector>

#include "engine/io/io_detail.hpp"
#include "lode/error.hpp"
#include "lode/io.hpp"

namespace lode::io {

ElementPicker::ElementPicker(std::vector<std::string> names) : names_(std::move(names)), used_(names_.size(), false) {}

std::vector<std::string> ElementPicker::pick(const std::filesystem::path& path, Kind kind, std::size_t* count) {
  if (names_.empty() || format_of(path) != Format::omf) return {};
  const OmfProject p = read_omf(path);
  std::vector<std::string> surfaces, line_sets, point_sets;
  for (const OmfSurface& e : p.surfaces) surfaces.push_back(e.name);
  for (const OmfLineSet& e : p.line_sets) line_sets.push_back(e.name);
  for (const OmfPointSet& e : p.point_sets) point_sets.push_back(e.name);
  auto list = [](const char* what, const std::vector<std::string>& names) {
    std::string s = std::string(what) + " ";
    if (names.empty()) return s + "none";
    for (std::size_t k = 0; k < names.size(); ++k) s += (k ? ", " : "") + detail::quote(names[k]);
    return s;
  };
  held_.push_back(path.string() + ": " + list("surfaces", surfaces) + "; " + list("line sets", line_sets) + "; " +
                  list("point sets", point_sets));
  const std::vector<std::string>& of_kind = kind == Kind::surface ? surfaces : kind == Kind::line_set ? line_sets : point_sets;
  if (count) *count = of_kind.size();
  std::vector<std::string> picked;  // the element names (a "#N" turned into the N-th one's name)
  for (std::size_t n = 0; n < names_.size(); ++n) {
    const std::string& name = names_[n];
    std::size_t index = 0;
    if (name.size() > 1 && name[0] == '#' && name.size() < 12 && name.find_first_not_of("0123456789", 1) == std::string::npos)
      index = std::stoul(name.substr(1));
    for (std::size_t k = 0; k < of_kind.size(); ++k) {
      if (of_kind[k] != name && index != k + 1) continue;
      used_[n] = true;
      // A surface is read by name, or by "#N" where surfaces share a name (or have none).
      picked.push_back(index == k + 1 && kind == Kind::surface ? name : of_kind[k]);
      break;
    }
  }
  return picked;
}

Mesh ElementPicker::read_mesh(const std::filesystem::path& path, std::vector<std::string>* warnings) {
  std::size_t surfaces = 0;
  const std::vector<std::string> picked = pick(path, Kind::surface, &surfaces);
  // Several surfaces and none named: the names given were meant for this file (misspelt, or
  // of another kind), so say so rather than only "pick one".
  if (picked.empty() && surfaces > 1) {
    std::string given;
    for (const std::string& n : names_) given += (given.empty() ? "" : ", ") + detail::quote(n);
    throw InvalidInput("--element " + given + " names none of the surfaces (" + held_.back() + "); name one, or #N");
  }
  if (picked.size() > 1)
    throw InvalidInput(path.string() + ": --element names " + std::to_string(picked.size()) + " surfaces (" +
                       detail::quote(picked[0]) + ", " + detail::quote(picked[1]) + "); a mesh input reads one");
  ReadOptions o;
  o.cancel = cancel_;
  o.warnings = warnings;
  if (!picked.empty()) o.element = picked[0];
  return io::read_mesh(path, o);
}

Polylines ElementPicker::read_polylines(const std::filesystem::path& path, std::vector<std::string>* warnings) {
  const std::vector<std::string> picked = pick(path, Kind::line_set);
  ReadOptions o;
  o.cancel = cancel_;
  o.warnings = warnings;
  if (picked.empty()) return io::read_polylines(path, o);
  Polylines all;
  for (std::size_t k = 0; k < picked.size(); ++k) {
    o.element = picked[k];
    if (k > 0) o.warnings = nullptr;  // the file's warnings once
    const Polylines p = io::read_polylines(path, o);
    for (std::size_t i = 0; i < p.num_polylines(); ++i) {
      all.begin_polyline(p.closed[i] != 0);
      for (uint32_t v = p.start[i]; v < p.start[i + 1]; ++v) all.add_point(p.x[v], p.y[v], p.z[v]);
    }
  }
  return all;
}

PointSet ElementPicker::read_points(const std::filesystem::path& path, std::vector<std::string>* warnings) {
  const std::vector<std::string> picked = pick(path, Kind::point_set);
  ReadOptions o;
  o.cancel = cancel_;
  o.warnings = warnings;
  if (picked.empty()) return io::read_points(path, o);
  PointSet all;
  for (std::size_t k = 0; k < picked.size(); ++k) {
    o.element = picked[k];
    if (k > 0) o.warnings = nullptr;
    const PointSet p = io::read_points(path, o);
    all.x.insert(all.x.end(), p.x.begin(), p.x.end());
    all.y.insert(all.y.end(), p.y.begin(), p.y.end());
    all.z.insert(all.z.end(), p.z.begin(), p.z.end());
  }
  return all;
}

bool ElementPicker::holds_only_polylines(const std::filesystem::path& path) const {
  if (format_of(path) != Format::omf) return false;
  const OmfProject p = read_omf(path);
  if (names_.empty()) return p.surfaces.empty() && !p.line_sets.empty();
  bool surface = false, line_set = false;
  for (const std::string& name : names_) {
    surface = surface || (name.size() > 1 && name[0] == '#');
    for (const OmfSurface& s : p.surfaces) surface = surface || s.name == name;
    for (const OmfLineSet& l : p.line_sets) line_set = line_set || l.name == name;
  }
  return line_set && !surface;
}

void ElementPicker::check() const {
  std::string unused;
  for (std::size_t n = 0; n < names_.size(); ++n)
    if (!used_[n]) unused += (unused.empty() ? "" : ", ") + detail::quote(names_[n]);
  if (unused.empty()) return;
  std::string held;
  for (const std::string& h : held_) held += (held.empty() ? "" : "; ") + h;
  throw InvalidInput("--element " + unused + ": no input read an element so named (" +
                     (held.empty() ? std::string("no input is an OMF file") : held) + ")");
}

}  // namespace lode::io
