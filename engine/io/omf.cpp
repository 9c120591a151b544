// Open Mining Format (Global Mining Guidelines Group), written for Lode from the format's
// description (../shared/reference/omf/README.md) and its sample files:
//   OMF 2: a ZIP of stored members; index.json.gz (gzip JSON: the project and its elements);
//          arrays as Parquet files (zip.cpp, parquet.cpp). Read: Surface, LineSet, PointSet,
//          Composite (its children); other elements skipped with a warning. Written: surfaces,
//          line sets and point sets, float64 vertices and uint32 indices.
//   OMF 1: a 60-byte header (magic, version, project UUID, JSON offset), zlib-compressed arrays,
//          then a JSON object of UUID -> object. Read: surfaces and line sets (and point sets).
// Vertex positions are the stored values plus the project origin plus the element origin.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <map>

#include "engine/io/io_detail.hpp"
#include "engine/io/omf_detail.hpp"
#include "lode/error.hpp"
#include "lode/io.hpp"

namespace lode::io {

namespace detail {
namespace {

using Json = nlohmann::json;

// Decompression-bomb bounds: an array member may decode to at most kValuesPerByte values per byte
// it holds (plain float64 holds 1/8; GZIP'd or dictionary-encoded real data stays far below the
// bound), the index to kValuesPerByte bytes per compressed byte plus 1 MiB.
constexpr std::size_t kValuesPerByte = 256;

std::string str_or(const Json& j, const char* key) {
  if (!j.is_object()) return {};
  const auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : std::string();
}

// An [x, y, z] origin ({0, 0, 0} when absent); InvalidInput when present but malformed.
std::array<double, 3> origin_of(const Json& j, const std::string& where) {
  std::array<double, 3> o{0, 0, 0};
  if (!j.is_object()) return o;
  const auto it = j.find("origin");
  if (it == j.end() || it->is_null()) return o;
  if (!it->is_array() || it->size() != 3) fail_file(where, "origin is not [x, y, z]");
  for (std::size_t k = 0; k < 3; ++k) {
    if (!(*it)[k].is_number()) fail_file(where, "origin is not [x, y, z]");
    o[k] = (*it)[k].get<double>();
    if (!std::isfinite(o[k])) fail_file(where, "origin is not finite");
  }
  return o;
}

void add_origin(std::vector<double>& x, std::vector<double>& y, std::vector<double>& z, const std::array<double, 3>& o) {
  if (o[0] != 0) for (double& v : x) v += o[0];
  if (o[1] != 0) for (double& v : y) v += o[1];
  if (o[2] != 0) for (double& v : z) v += o[2];
}

void check_finite(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& z,
                  const std::string& where) {
  for (std::size_t i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i]) || !std::isfinite(y[i]) || !std::isfinite(z[i]))
      fail_file(where, "vertex " + std::to_string(i) + " is not finite");
}

// Chains segments (pairs of vertex ids) into polylines: a segment that starts where the current
// polyline ends continues it, one that ends at its first vertex closes it.
Polylines chain_segments(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& z,
                         const std::vector<int64_t>& a, const std::vector<int64_t>& b) {
  Polylines out;
  int64_t first = -1, last = -1;
  bool open = false;
  for (std::size_t s = 0; s < a.size(); ++s) {
    const int64_t u = a[s], v = b[s];
    if (open && u == last && v == first && out.size(out.num_polylines() - 1) >= 2) {
      out.closed.back() = 1;
      open = false;
      continue;
    }
    if (!open || u != last) {
      out.begin_polyline(false);
      const auto k = static_cast<std::size_t>(u);
      out.add_point(x[k], y[k], z[k]);
      first = u;
      open = true;
    }
    const auto k = static_cast<std::size_t>(v);
    out.add_point(x[k], y[k], z[k]);
    last = v;
  }
  if (out.start.empty()) out.start.push_back(0);
  return out;
}

Polylines merge_lines(const std::vector<OmfLineSet>& sets) {
  Polylines out;
  for (const OmfLineSet& s : sets) {
    const Polylines& p = s.lines;
    for (std::size_t i = 0; i < p.num_polylines(); ++i) {
      out.begin_polyline(p.closed[i] != 0);
      for (uint32_t k = p.start[i]; k < p.start[i + 1]; ++k) out.add_point(p.x[k], p.y[k], p.z[k]);
    }
  }
  return out;
}

// ---- OMF 2 ----

class Omf2Reader {
 public:
  Omf2Reader(std::string_view bytes, const std::string& name) : name_(name) {
    for (ZipMember& m : read_zip(bytes, name)) members_.emplace(m.name, m.data);
    project_.version = zip_comment(bytes, name);
  }

  OmfProject read() {
    const auto it = members_.find("index.json.gz");
    if (it == members_.end()) fail_file(name_, "an OMF 2 archive without index.json.gz");
    const std::string text =
        inflate_stream(it->second, true, kValuesPerByte * it->second.size() + (std::size_t{1} << 20), name_ + ": index.json.gz");
    const Json root = Json::parse(text, nullptr, false);
    if (root.is_discarded() || !root.is_object()) fail_file(name_, "index.json.gz is not a JSON object");
    project_.name = str_or(root, "name");
    project_.description = str_or(root, "description");
    if (const auto u = root.find("units"); u != root.end() && u->is_string()) project_.units = u->get<std::string>();
    if (const auto m = root.find("metadata"); m != root.end() && m->is_object()) {
      for (const char* key : {"units", "unit", "length_unit"})
        if (const auto u = m->find(key); u != m->end() && u->is_string()) project_.units = u->get<std::string>();
    }
    const auto origin = origin_of(root, name_ + ": project");
    const auto elements = root.find("elements");
    if (elements != root.end() && !elements->is_array()) fail_file(name_, "the project's elements are not a list");
    if (elements != root.end()) read_elements(*elements, origin, "", 0);
    return std::move(project_);
  }

 private:
  void read_elements(const Json& list, const std::array<double, 3>& origin, const std::string& prefix, int depth) {
    if (depth > 16) fail_file(name_, "Composite elements nested too deeply");
    for (const Json& e : list) {
      if (!e.is_object()) fail_file(name_, "an element that is not a JSON object");
      const std::string ename = prefix + str_or(e, "name");
      const std::string where = name_ + ": element " + quote(ename);
      const auto g = e.find("geometry");
      if (g == e.end() || !g->is_object()) fail_file(where, "no geometry");
      const std::string type = str_or(*g, "type");
      project_.elements.emplace_back(ename, type);
      auto o = origin_of(*g, where);
      for (std::size_t k = 0; k < 3; ++k) o[k] += origin[k];
      const bool used = type == "Surface" || type == "LineSet" || type == "PointSet";
      if (used) warn_attributes(e, ename);
      if (type == "Surface") {
        OmfSurface s{ename, str_or(e, "description"), {}};
        read_vertices(*g, where, o, s.mesh.x, s.mesh.y, s.mesh.z);
        std::vector<int64_t> a, b, c;
        read_indices(*g, "triangles", {"a", "b", "c"}, where, {&a, &b, &c}, s.mesh.num_vertices());
        s.mesh.tri.resize(a.size() * 3);
        for (std::size_t t = 0; t < a.size(); ++t) {
          s.mesh.tri[3 * t] = static_cast<uint32_t>(a[t]);
          s.mesh.tri[3 * t + 1] = static_cast<uint32_t>(b[t]);
          s.mesh.tri[3 * t + 2] = static_cast<uint32_t>(c[t]);
        }
        project_.surfaces.push_back(std::move(s));
      } else if (type == "LineSet") {
        std::vector<double> x, y, z;
        read_vertices(*g, where, o, x, y, z);
        std::vector<int64_t> a, b;
        read_indices(*g, "segments", {"a", "b"}, where, {&a, &b}, x.size());
        project_.line_sets.push_back({ename, str_or(e, "description"), chain_segments(x, y, z, a, b)});
      } else if (type == "PointSet") {
        OmfPointSet p{ename, str_or(e, "description"), {}};
        read_vertices(*g, where, o, p.points.x, p.points.y, p.points.z);
        project_.point_sets.push_back(std::move(p));
      } else if (type == "Composite") {
        const auto children = g->find("elements");
        if (children != g->end()) {
          if (!children->is_array()) fail_file(where, "a Composite whose elements are not a list");
          read_elements(*children, o, ename + "/", depth + 1);
        }
      } else {
        project_.skipped.push_back(ename + " (" + (type.empty() ? "no type" : type) + ")");
        project_.warnings.push_back(name_ + ": element " + quote(ename) + " skipped: Lode does not use " +
                                    (type.empty() ? std::string("elements without a type") : type + " elements"));
      }
    }
  }

  void warn_attributes(const Json& e, const std::string& ename) {
    const auto attrs = e.find("attributes");
    if (attrs == e.end() || !attrs->is_array()) return;
    for (const Json& a : *attrs) {
      std::string kind = a.is_object() && a.contains("data") ? str_or(a["data"], "type") : std::string();
      project_.warnings.push_back(name_ + ": element " + quote(ename) + ": attribute " + quote(str_or(a, "name")) +
                                  (kind.empty() ? "" : " (" + kind + ")") + " skipped");
    }
  }

  // The Parquet member an array reference names, decoded, with its item count checked.
  std::vector<ParquetColumn> array(const Json& g, const char* key, const std::string& where, std::size_t& count) {
    const auto ref = g.find(key);
    if (ref == g.end() || !ref->is_object()) fail_file(where, std::string("no ") + key + " array");
    const std::string file = str_or(*ref, "filename");
    const auto n = ref->find("item_count");
    if (n == ref->end() || !n->is_number_unsigned()) fail_file(where, std::string(key) + ": no item_count");
    const auto m = members_.find(file);
    if (m == members_.end()) fail_file(where, std::string(key) + ": the archive has no member " + quote(file));
    const uint64_t items = n->get<uint64_t>();
    const std::size_t limit = kValuesPerByte * m->second.size() + 4096;
    if (items > limit) fail_file(where, std::string(key) + ": item_count " + std::to_string(items) + " beyond what " + file + " can hold");
    std::vector<ParquetColumn> cols = read_parquet(m->second, static_cast<std::size_t>(items), where + ": " + file);
    for (const ParquetColumn& c : cols) {
      const std::size_t got = c.floating ? c.real.size() : c.integer.size();
      if (got != items)
        fail_file(where, std::string(key) + ": " + file + " holds " + std::to_string(got) + " rows, item_count says " +
                             std::to_string(items));
    }
    count = static_cast<std::size_t>(items);
    return cols;
  }

  static ParquetColumn* column(std::vector<ParquetColumn>& cols, const char* name) {
    for (ParquetColumn& c : cols)
      if (c.name == name) return &c;
    return nullptr;
  }

  void read_vertices(const Json& g, const std::string& where, const std::array<double, 3>& o, std::vector<double>& x,
                     std::vector<double>& y, std::vector<double>& z) {
    std::size_t n = 0;
    std::vector<ParquetColumn> cols = array(g, "vertices", where, n);
    ParquetColumn* c[3] = {column(cols, "x"), column(cols, "y"), column(cols, "z")};
    for (ParquetColumn* k : c)
      if (!k || !k->floating) fail_file(where, "vertices: need floating-point columns x, y, z");
    x = std::move(c[0]->real);
    y = std::move(c[1]->real);
    z = std::move(c[2]->real);
    add_origin(x, y, z, o);
    check_finite(x, y, z, where);
  }

  void read_indices(const Json& g, const char* key, std::initializer_list<const char*> names, const std::string& where,
                    std::initializer_list<std::vector<int64_t>*> out, std::size_t vertices) {
    std::size_t n = 0;
    std::vector<ParquetColumn> cols = array(g, key, where, n);
    auto target = out.begin();
    for (const char* cname : names) {
      ParquetColumn* c = column(cols, cname);
      if (!c || c->floating) fail_file(where, std::string(key) + ": need integer column " + cname);
      for (std::size_t i = 0; i < c->integer.size(); ++i)
        if (c->integer[i] < 0 || static_cast<uint64_t>(c->integer[i]) >= vertices)
          fail_file(where, std::string(key) + " " + std::to_string(i) + ": vertex " + std::to_string(c->integer[i]) +
                               " out of range (" + std::to_string(vertices) + " vertices)");
      **target = std::move(c->integer);
      ++target;
    }
  }

  const std::string& name_;
  std::map<std::string, std::string_view> members_;
  OmfProject project_;
};

// ---- OMF 1 ----

class Omf1Reader {
 public:
  Omf1Reader(std::string_view bytes, const std::string& name) : b_(bytes), name_(name) {}

  OmfProject read() {
    if (b_.size() < 60) fail_file(name_, "an OMF 1 file shorter than its 60-byte header");
    std::string version(b_.substr(4, 32));
    version.resize(std::strlen(version.c_str()));
    project_.version = version;
    const uint64_t json_at = load_le<uint64_t>(b_.data() + 52);
    if (json_at < 60 || json_at >= b_.size()) fail_byte(name_, 52, "the JSON offset lies outside the file");
    root_ = Json::parse(b_.substr(static_cast<std::size_t>(json_at)), nullptr, false);
    if (root_.is_discarded() || !root_.is_object()) fail_byte(name_, static_cast<std::size_t>(json_at), "the project JSON is not a JSON object");
    // The project: the header's UUID, else the only Project object.
    static constexpr char hex[] = "0123456789abcdef";
    std::string uuid;
    for (int k = 0; k < 16; ++k) {
      if (k == 4 || k == 6 || k == 8 || k == 10) uuid += '-';
      const auto c = static_cast<uint8_t>(b_[36 + k]);
      uuid += hex[c >> 4];
      uuid += hex[c & 15];
    }
    const Json* project = nullptr;
    if (const auto it = root_.find(uuid); it != root_.end() && str_or(*it, "__class__") == "Project") project = &*it;
    if (!project) {
      for (const auto& [key, v] : root_.items())
        if (str_or(v, "__class__") == "Project") {
          if (project) fail_file(name_, "several Project objects and none with the header's UUID");
          project = &v;
        }
    }
    if (!project) fail_file(name_, "no Project object");
    project_.name = str_or(*project, "name");
    project_.description = str_or(*project, "description");
    project_.units = str_or(*project, "units");
    const auto origin = origin_of(*project, name_ + ": project");
    const auto elements = project->find("elements");
    if (elements == project->end()) return std::move(project_);
    if (!elements->is_array()) fail_file(name_, "the project's elements are not a list");
    for (const Json& id : *elements) read_element(object(id, "element"), origin);
    return std::move(project_);
  }

 private:
  const Json& object(const Json& id, const std::string& what) {
    if (!id.is_string()) fail_file(name_, what + " reference is not a UUID string");
    const auto it = root_.find(id.get<std::string>());
    if (it == root_.end() || !it->is_object()) fail_file(name_, what + " " + quote(id.get<std::string>()) + " is missing");
    return *it;
  }

  void read_element(const Json& e, const std::array<double, 3>& project_origin) {
    const std::string cls = str_or(e, "__class__");
    const std::string ename = str_or(e, "name");
    const std::string where = name_ + ": element " + quote(ename);
    std::string type = cls;
    if (type.size() > 7 && type.ends_with("Element")) type.resize(type.size() - 7);
    project_.elements.emplace_back(ename, type);
    const bool used = cls == "SurfaceElement" || cls == "LineSetElement" || cls == "PointSetElement";
    const Json* g = used && e.contains("geometry") ? &object(e["geometry"], "geometry of " + quote(ename)) : nullptr;
    const std::string gcls = g ? str_or(*g, "__class__") : std::string();
    if (!used || (cls == "SurfaceElement" && gcls != "SurfaceGeometry") || !g) {
      const std::string what = cls == "SurfaceElement" && g ? gcls : type;
      project_.skipped.push_back(ename + " (" + what + ")");
      project_.warnings.push_back(name_ + ": element " + quote(ename) + " skipped: Lode does not use " + what + " elements");
      return;
    }
    if (const auto data = e.find("data"); data != e.end() && data->is_array()) {
      for (const Json& d : *data) {
        const auto it = d.is_string() ? root_.find(d.get<std::string>()) : root_.end();
        const std::string dname = it != root_.end() ? str_or(*it, "name") : std::string();
        project_.warnings.push_back(name_ + ": element " + quote(ename) + ": attribute " + quote(dname) + " skipped");
      }
    }
    auto o = origin_of(*g, where);
    for (std::size_t k = 0; k < 3; ++k) o[k] += project_origin[k];
    std::vector<double> x, y, z;
    vectors(*g, "vertices", where, x, y, z);
    add_origin(x, y, z, o);
    check_finite(x, y, z, where);
    if (cls == "SurfaceElement") {
      OmfSurface s{ename, str_or(e, "description"), {}};
      const std::vector<int64_t> t = indices(*g, "triangles", 3, where, x.size());
      s.mesh.x = std::move(x);
      s.mesh.y = std::move(y);
      s.mesh.z = std::move(z);
      s.mesh.tri.assign(t.begin(), t.end());
      project_.surfaces.push_back(std::move(s));
    } else if (cls == "LineSetElement") {
      const std::vector<int64_t> s = indices(*g, "segments", 2, where, x.size());
      std::vector<int64_t> a(s.size() / 2), b(s.size() / 2);
      for (std::size_t k = 0; k < a.size(); ++k) a[k] = s[2 * k], b[k] = s[2 * k + 1];
      project_.line_sets.push_back({ename, str_or(e, "description"), chain_segments(x, y, z, a, b)});
    } else {
      OmfPointSet p{ename, str_or(e, "description"), {}};
      p.points.x = std::move(x);
      p.points.y = std::move(y);
      p.points.z = std::move(z);
      project_.point_sets.push_back(std::move(p));
    }
  }

  // The inflated bytes of an array object's {"start", "length", "dtype"}.
  std::string array_bytes(const Json& g, const char* key, const std::string& where, std::string& dtype) {
    const auto ref = g.find(key);
    if (ref == g.end()) fail_file(where, std::string("no ") + key);
    const Json& a = object(*ref, std::string(key) + " of " + where.substr(name_.size() + 2));
    const auto spec = a.find("array");
    if (spec == a.end() || !spec->is_object()) fail_file(where, std::string(key) + ": no binary array");
    const auto start = spec->find("start"), length = spec->find("length");
    if (start == spec->end() || length == spec->end() || !start->is_number_unsigned() || !length->is_number_unsigned())
      fail_file(where, std::string(key) + ": array without start and length");
    const uint64_t s = start->get<uint64_t>(), n = length->get<uint64_t>();
    if (s > b_.size() || n > b_.size() - s) fail_file(where, std::string(key) + ": array bytes outside the file");
    dtype = str_or(*spec, "dtype");
    return inflate_stream(b_.substr(static_cast<std::size_t>(s), static_cast<std::size_t>(n)), false,
                          kValuesPerByte * static_cast<std::size_t>(n) + 4096, where + ": " + key);
  }

  void vectors(const Json& g, const char* key, const std::string& where, std::vector<double>& x, std::vector<double>& y,
               std::vector<double>& z) {
    std::string dtype;
    const std::string raw = array_bytes(g, key, where, dtype);
    if (dtype != "<f8") fail_file(where, std::string(key) + ": unsupported dtype " + quote(dtype) + " (Lode reads <f8)");
    if (raw.size() % 24 != 0) fail_file(where, std::string(key) + ": not a whole number of float64 triples");
    const std::size_t n = raw.size() / 24;
    x.resize(n), y.resize(n), z.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      x[i] = load_le<double>(raw.data() + 24 * i);
      y[i] = load_le<double>(raw.data() + 24 * i + 8);
      z[i] = load_le<double>(raw.data() + 24 * i + 16);
    }
  }

  std::vector<int64_t> indices(const Json& g, const char* key, std::size_t width, const std::string& where,
                               std::size_t vertices) {
    std::string dtype;
    const std::string raw = array_bytes(g, key, where, dtype);
    std::size_t size = 8;
    if (dtype == "<i4" || dtype == "<u4") size = 4;
    else if (dtype != "<i8" && dtype != "<u8") fail_file(where, std::string(key) + ": unsupported dtype " + quote(dtype) + " (Lode reads <i8 and <i4)");
    if (raw.size() % (size * width) != 0) fail_file(where, std::string(key) + ": not a whole number of index tuples");
    std::vector<int64_t> out(raw.size() / size);
    for (std::size_t i = 0; i < out.size(); ++i) {
      const int64_t v = size == 8 ? load_le<int64_t>(raw.data() + 8 * i)
                                  : (dtype == "<u4" ? int64_t{load_le<uint32_t>(raw.data() + 4 * i)}
                                                    : int64_t{load_le<int32_t>(raw.data() + 4 * i)});
      if (v < 0 || static_cast<uint64_t>(v) >= vertices)
        fail_file(where, std::string(key) + " " + std::to_string(i / width) + ": vertex " + std::to_string(v) +
                             " out of range (" + std::to_string(vertices) + " vertices)");
      out[i] = v;
    }
    return out;
  }

  std::string_view b_;
  const std::string& name_;
  Json root_;
  OmfProject project_;
};

// ---- writing OMF 2 ----

Json array_ref(const std::string& file, std::size_t n) { return Json{{"filename", file}, {"item_count", n}}; }

}  // namespace

bool is_omf1(std::string_view bytes) noexcept { return bytes.size() >= 4 && bytes.substr(0, 4) == "\x84\x83\x82\x81"; }

}  // namespace detail

OmfProject read_omf_bytes(std::string_view bytes, const std::string& name) {
  if (bytes.empty()) detail::fail_file(name, "empty file");
  if (detail::is_omf1(bytes)) return detail::Omf1Reader(bytes, name).read();
  if (bytes.size() >= 4 && bytes.substr(0, 4) == "PK\x03\x04") return detail::Omf2Reader(bytes, name).read();
  detail::fail_file(name, "not an OMF file (neither an OMF 2 ZIP archive nor an OMF 1 header)");
}

OmfProject read_omf(const std::filesystem::path& path) {
  return read_omf_bytes(detail::read_file_bytes(path).view(), path.string());
}

std::string write_omf_bytes(const OmfProject& project, const std::string& name) {
  using detail::Json;
  std::vector<detail::ZipInput> members;
  auto add = [&](std::string data) {
    std::string file = std::to_string(members.size() + 1) + ".parquet";
    members.push_back({file, std::move(data)});
    return file;
  };
  auto vertices = [&](const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& z) {
    return detail::array_ref(add(detail::write_parquet_doubles({"x", "y", "z"}, {&x, &y, &z})), x.size());
  };
  auto element = [](const std::string& ename, const std::string& description, Json geometry) {
    Json e = Json::object();
    e["name"] = ename;
    e["description"] = description;
    e["metadata"] = Json::object();
    e["attributes"] = Json::array();
    e["geometry"] = std::move(geometry);
    return e;
  };
  Json elements = Json::array();
  for (const OmfSurface& s : project.surfaces) {
    detail::validate_mesh_for_write(s.mesh, name + ": surface " + detail::quote(s.name));
    Json g = Json::object();
    g["type"] = "Surface";
    g["origin"] = {0.0, 0.0, 0.0};
    g["vertices"] = vertices(s.mesh.x, s.mesh.y, s.mesh.z);
    std::vector<std::vector<uint32_t>> abc(3, std::vector<uint32_t>(s.mesh.num_faces()));
    for (std::size_t t = 0; t < s.mesh.num_faces(); ++t)
      for (int k = 0; k < 3; ++k) abc[k][t] = s.mesh.tri[3 * t + k];
    g["triangles"] = detail::array_ref(add(detail::write_parquet_uint32({"a", "b", "c"}, abc)), s.mesh.num_faces());
    elements.push_back(element(s.name, s.description, std::move(g)));
  }
  for (const OmfLineSet& l : project.line_sets) {
    detail::validate_polylines_for_write(l.lines, name + ": line set " + detail::quote(l.name));
    const Polylines& p = l.lines;
    std::vector<std::vector<uint32_t>> ab(2);
    for (std::size_t i = 0; i < p.num_polylines(); ++i) {
      for (uint32_t k = p.start[i]; k + 1 < p.start[i + 1]; ++k) ab[0].push_back(k), ab[1].push_back(k + 1);
      if (p.closed[i] && p.size(i) >= 2) ab[0].push_back(p.start[i + 1] - 1), ab[1].push_back(p.start[i]);
    }
    Json g = Json::object();
    g["type"] = "LineSet";
    g["origin"] = {0.0, 0.0, 0.0};
    g["vertices"] = vertices(p.x, p.y, p.z);
    g["segments"] = detail::array_ref(add(detail::write_parquet_uint32({"a", "b"}, ab)), ab[0].size());
    elements.push_back(element(l.name, l.description, std::move(g)));
  }
  for (const OmfPointSet& s : project.point_sets) {
    for (std::size_t i = 0; i < s.points.size(); ++i)
      if (!std::isfinite(s.points.x[i]) || !std::isfinite(s.points.y[i]) || !std::isfinite(s.points.z[i]))
        throw InvalidInput("cannot write " + name + ": point set " + detail::quote(s.name) + ": point " +
                           std::to_string(i) + " is not finite");
    Json g = Json::object();
    g["type"] = "PointSet";
    g["origin"] = {0.0, 0.0, 0.0};
    g["vertices"] = vertices(s.points.x, s.points.y, s.points.z);
    elements.push_back(element(s.name, s.description, std::move(g)));
  }
  Json index = Json::object();
  index["name"] = project.name;
  index["description"] = project.description;
  index["application"] = "Lode";
  index["date"] = "1970-01-01T00:00:00Z";  // fixed: the same input gives the same bytes
  index["metadata"] = Json::object();
  if (!project.units.empty()) index["metadata"]["units"] = project.units;
  index["elements"] = std::move(elements);
  members.push_back({"index.json.gz", detail::gzip_stream(index.dump())});
  return detail::write_zip(members, "Open Mining Format 2.0");
}

void write_omf(const OmfProject& project, const std::filesystem::path& path) {
  write_file_atomically(path, write_omf_bytes(project, path.string()));
}

namespace detail {

Mesh omf_mesh(std::string_view bytes, const std::string& name, const ReadOptions& options) {
  OmfProject p = read_omf_bytes(bytes, name);
  if (options.warnings) {
    for (const std::string& w : p.warnings) options.warnings->push_back(w);
    for (const OmfLineSet& l : p.line_sets) options.warnings->push_back(name + ": line set " + quote(l.name) + " not read as a mesh");
    for (const OmfPointSet& s : p.point_sets) options.warnings->push_back(name + ": point set " + quote(s.name) + " not read as a mesh");
  }
  auto list = [&] {
    std::string names;
    for (const OmfSurface& s : p.surfaces) names += (names.empty() ? "" : ", ") + quote(s.name);
    return names.empty() ? std::string("none") : names;
  };
  if (!options.element.empty()) {
    // By name, or "#N": the N-th surface (from 1), for files whose surfaces have no names.
    std::size_t index = 0;
    if (options.element.size() > 1 && options.element[0] == '#') {
      for (std::size_t k = 1; k < options.element.size() && index <= p.surfaces.size(); ++k) {
        const char c = options.element[k];
        index = c >= '0' && c <= '9' ? index * 10 + static_cast<std::size_t>(c - '0') : p.surfaces.size() + 1;
      }
    }
    for (std::size_t k = 0; k < p.surfaces.size(); ++k) {
      OmfSurface& s = p.surfaces[k];
      if (s.name != options.element && index != k + 1) continue;
      if (options.warnings)
        for (const OmfSurface& o : p.surfaces)
          if (&o != &s) options.warnings->push_back(name + ": surface " + quote(o.name) + " not read (--element)");
      return std::move(s.mesh);
    }
    fail_file(name, "no surface named " + quote(options.element) + " (surfaces: " + list() + "; #N picks the N-th)");
  }
  if (p.surfaces.empty()) fail_file(name, "no Surface element (surfaces: none)");
  if (p.surfaces.size() > 1) fail_file(name, std::to_string(p.surfaces.size()) + " surfaces: pick one with --element NAME or #N (surfaces: " + list() + ")");
  return std::move(p.surfaces[0].mesh);
}

Polylines omf_polylines(std::string_view bytes, const std::string& name, const ReadOptions& options) {
  OmfProject p = read_omf_bytes(bytes, name);
  if (options.warnings) {
    for (const std::string& w : p.warnings) options.warnings->push_back(w);
    for (const OmfSurface& s : p.surfaces) options.warnings->push_back(name + ": surface " + quote(s.name) + " not read as polylines");
  }
  if (!options.element.empty()) {
    for (const OmfLineSet& l : p.line_sets)
      if (l.name == options.element) return merge_lines({l});
    std::string names;
    for (const OmfLineSet& l : p.line_sets) names += (names.empty() ? "" : ", ") + quote(l.name);
    fail_file(name, "no line set named " + quote(options.element) + " (line sets: " + (names.empty() ? "none" : names) + ")");
  }
  if (p.line_sets.empty()) fail_file(name, "no LineSet element");
  return merge_lines(p.line_sets);
}

std::string write_omf_mesh(const Mesh& mesh, const std::string& element_name, const std::string& name) {
  OmfProject p;
  p.name = element_name;
  p.surfaces.push_back({element_name, "", mesh});
  return write_omf_bytes(p, name);
}

std::string write_omf_polylines(const Polylines& lines, const std::string& element_name, const std::string& name) {
  OmfProject p;
  p.name = element_name;
  p.line_sets.push_back({element_name, "", lines});
  return write_omf_bytes(p, name);
}

}  // namespace detail
}  // namespace lode::io
