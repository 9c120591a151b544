// `make_view` (lode/view.hpp): matches the meshes, computes the displacement, the ghost and the
// outline, and writes the page: the template (viewer/page.html) with three.js, OrbitControls and
// viewer/view.js inlined as text blocks, a JSON block of metadata and one base64 block per binary
// buffer. Before deflating (zlib format, which the browser's DecompressionStream("deflate")
// reads; kept only when it makes a buffer smaller), index buffers are delta-coded and float32
// positions are delta-coded per coordinate on their bit patterns and byte-shuffled (all the
// first bytes, then all the second bytes, ...), which is lossless and takes a 1M-triangle mesh's
// positions from 5.5 to 3.2 MB deflated. three.js is inlined deflated too.
#include <zlib.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "engine/src/stage_clock.hpp"
#include "engine/src/view_internal.hpp"
#include "lode/error.hpp"
#include "lode/view.hpp"

namespace lode {

namespace {

using Json = nlohmann::ordered_json;

struct Box {
  double lo[3] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                  std::numeric_limits<double>::infinity()};
  double hi[3] = {-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                  -std::numeric_limits<double>::infinity()};
  void add(double x, double y, double z) {
    const double p[3] = {x, y, z};
    for (int i = 0; i < 3; ++i) lo[i] = std::min(lo[i], p[i]), hi[i] = std::max(hi[i], p[i]);
  }
  void add(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& z) {
    for (std::size_t i = 0; i < x.size(); ++i) add(x[i], y[i], z[i]);
  }
  [[nodiscard]] bool empty() const { return !(lo[0] <= hi[0]); }
  [[nodiscard]] double diagonal() const {
    if (empty()) return 0;
    return std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                     (hi[2] - lo[2]) * (hi[2] - lo[2]));
  }
};

bool finite_all(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double d) { return std::isfinite(d); });
}

// The binary blocks of the page, in order; buffers are referred to by index in the metadata.
class Buffers {
 public:
  int f32_relative(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& z,
                   const double origin[3]) {
    std::vector<float> v(3 * x.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
      v[3 * i] = static_cast<float>(x[i] - origin[0]);
      v[3 * i + 1] = static_cast<float>(y[i] - origin[1]);
      v[3 * i + 2] = static_cast<float>(z[i] - origin[2]);
    }
    return add("f32", v.size(), bytes_of(v), 3, true);
  }
  int f32_interleaved(const std::vector<double>& xyz, const double origin[3]) {
    std::vector<float> v(xyz.size());
    for (std::size_t i = 0; i < xyz.size(); ++i) v[i] = static_cast<float>(xyz[i] - origin[i % 3]);
    return add("f32", v.size(), bytes_of(v), 3, true);
  }
  int f32(const std::vector<double>& d) {
    std::vector<float> v(d.size());
    for (std::size_t i = 0; i < d.size(); ++i) v[i] = static_cast<float>(d[i]);
    return add("f32", v.size(), bytes_of(v), 0, false);
  }
  /// Indices, delta-coded (each minus the previous): neighbouring faces share vertices, so the
  /// deltas are small and deflate well.
  int u32_delta(const std::vector<uint32_t>& ids) { return add("u32", ids.size(), bytes_of(ids), 1, false); }
  int u32(const std::vector<uint32_t>& ids) { return add("u32", ids.size(), bytes_of(ids), 0, false); }
  int u8(const std::vector<uint8_t>& b) { return add("u8", b.size(), bytes_of(b), 0, false); }

  [[nodiscard]] Json json() const { return meta_; }
  [[nodiscard]] const std::vector<std::string>& blocks() const { return blocks_; }

 private:
  template <class T>
  static std::string bytes_of(const std::vector<T>& v) {
    std::string s(v.size() * sizeof(T), '\0');
    if (!v.empty()) std::memcpy(s.data(), v.data(), s.size());
    return s;
  }
  /// `raw` as stored: for delta > 0, each 32-bit word minus the word `delta` before it (mod 2^32);
  /// for shuffle, byte k of word i moved to k * words + i. The page undoes both after inflating.
  int add(const char* type, std::size_t count, const std::string& plain, int delta, bool shuffle) {
    std::string raw = plain;
    const std::size_t words = plain.size() / 4;
    if (delta > 0 && words > 0) {
      std::vector<uint32_t> w(words);
      std::memcpy(w.data(), plain.data(), 4 * words);
      for (std::size_t i = words; i-- > static_cast<std::size_t>(delta);) w[i] -= w[i - static_cast<std::size_t>(delta)];
      std::memcpy(raw.data(), w.data(), 4 * words);
    }
    if (shuffle) {
      const std::string unshuffled = raw;
      for (std::size_t i = 0; i < words; ++i)
        for (std::size_t k = 0; k < 4; ++k) raw[k * words + i] = unshuffled[4 * i + k];
    }
    std::string stored = raw;
    std::string encoding = "raw";
    if (raw.size() >= 1024) {
      uLongf len = compressBound(static_cast<uLong>(raw.size()));
      std::string z(len, '\0');
      // Level 1: most of the gain (the delta-coded indices) at a fraction of the time of 6.
      if (compress2(reinterpret_cast<Bytef*>(z.data()), &len, reinterpret_cast<const Bytef*>(raw.data()),
                    static_cast<uLong>(raw.size()), 1) == Z_OK &&
          len < raw.size() * 9 / 10) {
        z.resize(len);
        stored = std::move(z);
        encoding = "deflate";
      }
    }
    meta_.push_back({{"type", type}, {"count", count}, {"bytes", raw.size()}, {"encoding", encoding}, {"delta", delta},
                     {"shuffle", shuffle}});
    blocks_.push_back(view_detail::base64(stored));
    return static_cast<int>(blocks_.size() - 1);
  }
  Json meta_ = Json::array();
  std::vector<std::string> blocks_;
};

// JSON inside <script>: no '<' at all (only strings can hold one), so no "</script" or "<!--".
std::string script_safe(const std::string& json) {
  std::string out;
  out.reserve(json.size());
  for (const char c : json) {
    if (c == '<') out += "\\u003c";
    else out += c;
  }
  return out;
}

// three.js and OrbitControls go in deflated and base64-encoded (0.75 MB of script -> 0.27 MB);
// the page inflates them with DecompressionStream before loading them as modules.
std::string deflated_base64(std::string_view text) {
  uLongf len = compressBound(static_cast<uLong>(text.size()));
  std::string z(len, '\0');
  if (compress2(reinterpret_cast<Bytef*>(z.data()), &len, reinterpret_cast<const Bytef*>(text.data()),
                static_cast<uLong>(text.size()), 9) != Z_OK)
    throw Error("view: deflate failed");
  z.resize(len);
  return view_detail::base64(z);
}

// Script text inlined as-is: it must not close its <script> element early.
std::string script_text(std::string_view js) {
  std::string s(js);
  for (std::size_t p = 0; (p = s.find("</script", p)) != std::string::npos; p += 2) s.replace(p, 2, "<\\/");
  return s;
}

}  // namespace

bool view_available() noexcept { return !view_detail::assets().three_core.empty(); }

ViewResult make_view(const ViewInput& input, const ViewParams& params) {
  if (!view_available())
    throw InvalidInput("view: this build of lode has no 3D viewer: three.js (viewer/node_modules) was missing when it was "
                       "built; run `npm ci` in viewer/ (scripts/setup.sh does when npm is installed), then rebuild");
  if (input.after == nullptr) throw InvalidInput("view: no mesh to show");
  const Mesh& after = *input.after;
  view_detail::validate_mesh(after, "new");
  if (!finite_all(after.x) || !finite_all(after.y) || !finite_all(after.z))
    throw InvalidInput("view: the new mesh has a coordinate that is not a finite number");
  if (input.before != nullptr) {
    view_detail::validate_mesh(*input.before, "old");
    if (!finite_all(input.before->x) || !finite_all(input.before->y) || !finite_all(input.before->z))
      throw InvalidInput("view: the old mesh has a coordinate that is not a finite number");
  }
  Json report = nullptr;
  if (!input.report_json.empty()) {
    try {
      report = Json::parse(input.report_json);
    } catch (const nlohmann::json::parse_error& e) {
      throw InvalidInput(std::string("view: the report is not JSON: ") + e.what());
    }
    if (!report.is_object()) throw InvalidInput("view: the report is JSON but not an object");
  }

  ViewResult result;
  ViewReport& r = result.report;
  StageClock clock(r.timings_s, params.control, "view");
  r.vertices = after.num_vertices();
  r.faces = after.num_faces();

  Box box;
  box.add(after.x, after.y, after.z);
  if (input.before) box.add(input.before->x, input.before->y, input.before->z);
  for (const ViewLines& l : input.lines)
    if (l.lines) box.add(l.lines->x, l.lines->y, l.lines->z);
  if (input.points) box.add(input.points->x, input.points->y, input.points->z);
  double origin[3] = {0, 0, 0};
  if (!box.empty())
    for (int i = 0; i < 3; ++i) origin[i] = std::round(0.5 * (box.lo[i] + box.hi[i]));
  r.moved_threshold = params.moved_fraction * box.diagonal();

  // Displacement, shared faces and the ghost.
  std::vector<double> disp;
  std::vector<uint8_t> after_shared;
  view_detail::Ghost ghost;
  const bool have_before = input.before != nullptr && input.before->num_faces() > 0;
  if (have_before) {
    const Mesh& before = *input.before;
    const view_detail::PositionIds ids = view_detail::match_positions(before, after);
    const view_detail::FaceMatch fm = view_detail::match_faces(before, after, ids);
    clock.stage("match", 0.2);
    disp = view_detail::signed_displacement(before, after, ids, r.vertices_queried);
    clock.stage("displacement", 0.6);
    std::vector<uint32_t> keep;
    for (uint32_t f = 0; f < before.num_faces(); ++f)
      if (!fm.before_shared[f]) keep.push_back(f);
    r.ghost_faces_changed = keep.size();
    r.ghost_shared_faces = before.num_faces() - keep.size();
    ghost = view_detail::build_ghost(before, keep, params.ghost_max_faces);
    r.ghost_faces = ghost.mesh.num_faces();
    r.ghost_decimated = ghost.decimated;
    after_shared = fm.after_shared;
    clock.stage("ghost", 0.7);
  }
  std::vector<uint8_t> moved(after.num_vertices(), 0);
  bool first = true;
  for (std::size_t v = 0; v < disp.size(); ++v) {
    if (!std::isfinite(disp[v])) continue;
    if (first || disp[v] < r.min_displacement) r.min_displacement = disp[v];
    if (first || disp[v] > r.max_displacement) r.max_displacement = disp[v];
    first = false;
    if (std::abs(disp[v]) > r.moved_threshold) moved[v] = 1, ++r.vertices_moved;
  }
  const std::vector<double> outline = view_detail::moved_outline(after, moved);
  r.outline_segments = outline.size() / 6;
  clock.stage("outline", 0.75);

  // Metadata and buffers.
  Buffers buf;
  Json meta;
  meta["format"] = "lode-view 1";
  meta["title"] = input.title;
  meta["units"] = input.units == "ft" ? "ft" : "m";
  meta["three"] = std::string(view_detail::assets().three_version);
  meta["origin"] = {origin[0], origin[1], origin[2]};
  if (!box.empty()) meta["box"] = {{"lo", {box.lo[0], box.lo[1], box.lo[2]}}, {"hi", {box.hi[0], box.hi[1], box.hi[2]}}};
  Json mesh;
  mesh["vertices"] = after.num_vertices();
  mesh["faces"] = after.num_faces();
  mesh["position"] = buf.f32_relative(after.x, after.y, after.z, origin);
  mesh["index"] = buf.u32_delta(after.tri);
  if (have_before) {
    // Vertices the query could not place (none for a finite old surface) draw as unmoved.
    std::vector<double> d = disp;
    for (double& x : d)
      if (!std::isfinite(x)) x = 0;
    mesh["displacement"] = buf.f32(d);
  }
  meta["mesh"] = mesh;
  if (have_before) {
    meta["displacement"] = {{"min", r.min_displacement}, {"max", r.max_displacement},
                            {"threshold", r.moved_threshold}, {"moved", r.vertices_moved},
                            {"queried", r.vertices_queried}};
    std::vector<uint8_t> bits((after.num_faces() + 7) / 8, 0);
    for (std::size_t f = 0; f < after_shared.size(); ++f)
      if (after_shared[f]) bits[f / 8] = static_cast<uint8_t>(bits[f / 8] | (1u << (f % 8)));
    Json g;
    g["shared_faces"] = r.ghost_shared_faces;
    g["shared"] = buf.u8(bits);
    g["faces"] = ghost.mesh.num_faces();
    g["faces_changed"] = r.ghost_faces_changed;
    g["decimated"] = ghost.decimated;
    g["position"] = buf.f32_relative(ghost.mesh.x, ghost.mesh.y, ghost.mesh.z, origin);
    g["index"] = buf.u32_delta(ghost.mesh.tri);
    meta["ghost"] = g;
  }
  Json lines = Json::array();
  for (const ViewLines& l : input.lines) {
    if (!l.lines || l.lines->num_polylines() == 0) continue;
    const Polylines& p = *l.lines;
    lines.push_back({{"name", l.name}, {"polylines", p.num_polylines()}, {"points", p.num_points()},
                     {"position", buf.f32_relative(p.x, p.y, p.z, origin)}, {"start", buf.u32(p.start)},
                     {"closed", buf.u8(p.closed)}});
  }
  meta["lines"] = lines;
  if (input.points && input.points->size() > 0)
    meta["points"] = {{"count", input.points->size()},
                      {"position", buf.f32_relative(input.points->x, input.points->y, input.points->z, origin)}};
  if (!outline.empty()) meta["outline"] = {{"segments", r.outline_segments}, {"position", buf.f32_interleaved(outline, origin)}};
  meta["report"] = report;
  clock.stage("encode", 0.95);
  meta["view"] = {{"vertices_moved", r.vertices_moved}, {"vertices_queried", r.vertices_queried},
                  {"ghost_faces", r.ghost_faces}, {"ghost_decimated", r.ghost_decimated}};
  meta["buffers"] = buf.json();

  // The page: template pieces around the markers.
  const view_detail::Assets& a = view_detail::assets();
  std::string_view tpl = a.page_html;
  std::string& html = result.html;
  std::size_t total = tpl.size() + a.three_core.size() + a.three_module.size() + a.orbit_controls.size() + a.view_js.size();
  for (const std::string& b : buf.blocks()) total += b.size() + 80;
  html.reserve(total + 4096);
  const std::string meta_text = script_safe(meta.dump());
  auto emit = [&](std::string_view marker) {
    if (marker == "DATA") {
      html += "<script type=\"application/json\" id=\"lode-meta\">";
      html += meta_text;
      html += "</script>\n";
      for (std::size_t i = 0; i < buf.blocks().size(); ++i) {
        html += "<script type=\"application/octet-stream\" id=\"lode-buf-" + std::to_string(i) + "\">";
        html += buf.blocks()[i];
        html += "</script>\n";
      }
    } else if (marker == "THREE_CORE") {
      html += deflated_base64(a.three_core);
    } else if (marker == "THREE_MODULE") {
      html += deflated_base64(a.three_module);
    } else if (marker == "ORBIT_CONTROLS") {
      html += deflated_base64(a.orbit_controls);
    } else if (marker == "VIEW_JS") {
      html += script_text(a.view_js);
    } else {
      throw Error("view: unknown marker @@" + std::string(marker) + "@@ in the page template");
    }
  };
  for (std::size_t pos = 0;;) {
    const std::size_t m = tpl.find("@@", pos);
    if (m == std::string_view::npos) {
      html.append(tpl.substr(pos));
      break;
    }
    const std::size_t e = tpl.find("@@", m + 2);
    if (e == std::string_view::npos) throw Error("view: unterminated marker in the page template");
    html.append(tpl.substr(pos, m - pos));
    emit(tpl.substr(m + 2, e - m - 2));
    pos = e + 2;
  }
  r.bytes = html.size();
  clock.stage("page", 1.0);
  clock.finish();
  return result;
}

}  // namespace lode
