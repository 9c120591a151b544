// The batch runner (see lode/batch.hpp): parses and validates a manifest of jobs, then runs one
// shard of them on one oneTBB arena. At most `jobs` worker loops pull job indices from a shared
// counter; each job runs inside this_task_arena::isolate, so a thread waiting in a job's own
// parallel stage never picks up another job, and inside a catch-all, so one job's exception is
// only that job's result. Results land in a slot per job (manifest order), so the summary does
// not depend on scheduling; each job's outputs are written atomically by the io writers.
#include "lode/batch.hpp"

#include <nlohmann/json.hpp>
#include <tbb/info.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <mutex>
#include <new>
#include <optional>
#include <sstream>

#include "lode/error.hpp"
#include "lode/io.hpp"
#include "lode/points.hpp"

namespace lode {

namespace {

using Json = nlohmann::ordered_json;

// ---- the options each command takes (the CLI's long option names, without dashes) ----

enum class Kind : uint8_t {
  path_in,   // an input file
  paths_in,  // a list of input files (splice --mesh)
  path_out,  // an output file
  number,    // any finite number
  count,     // a non-negative integer
  flag,      // a boolean
  choice,    // one of `choices`
  vec3,      // "dx,dy,dz" or [dx, dy, dz]
  text,      // any string
  names,     // a string or an array of strings (element: the OMF elements to read)
  ignored,   // accepted and ignored (threads, quiet)
};

struct Opt {
  std::string_view name;
  Kind kind;
  bool required = false;
  std::vector<std::string_view> choices = {};
};

struct CommandSpec {
  std::string_view name;
  std::vector<Opt> opts;
  bool mesh_output = true;  // the output must have a mesh format (convert: mesh or polyline format)
};

const std::vector<CommandSpec>& specs() {
  static const std::vector<CommandSpec> table = [] {
    const Opt report{"report", Kind::path_out}, threads{"threads", Kind::ignored}, quiet{"quiet", Kind::ignored};
    std::vector<CommandSpec> t = {
        {"check",
         {{"mesh", Kind::path_in, true}, {"no-self-intersections", Kind::flag}, {"max-listed", Kind::count}}},
        {"update",
         {{"mesh", Kind::path_in, true},
          {"lines", Kind::path_in, true},
          {"out", Kind::path_out, true},
          {"sample", Kind::number},
          {"simplify-tolerance", Kind::number},
          {"corner-angle", Kind::number},
          {"crossing-tolerance", Kind::number},
          {"direction", Kind::vec3},
          {"max-distance", Kind::number},
          {"rings", Kind::count},
          {"adaptive-rings", Kind::flag},
          {"adaptive-factor", Kind::number},
          {"energy", Kind::choice, false, {"laplacian", "bilaplacian"}},
          {"weights", Kind::choice, false, {"cotangent", "uniform"}},
          {"snap-fraction", Kind::number},
          {"no-self-intersections", Kind::flag},
          {"repair-rounds", Kind::count}}},
        {"snap",
         {{"mesh", Kind::path_in, true},
          {"points", Kind::path_in},
          {"lines", Kind::path_in},
          {"boundary", Kind::path_in},
          {"tolerance", Kind::number},
          {"rings", Kind::count},
          {"keep-left", Kind::flag},
          {"no-clip", Kind::flag},
          {"out", Kind::path_out, true}}},
        {"clip",
         {{"mesh", Kind::path_in, true},
          {"boundary", Kind::path_in, true},
          {"tolerance", Kind::number},
          {"keep-left", Kind::flag},
          {"out", Kind::path_out, true}}},
        {"repair",
         {{"mesh", Kind::path_in, true},
          {"out", Kind::path_out, true},
          {"merge-tolerance", Kind::number},
          {"max-hole-edges", Kind::count},
          {"no-fill-holes", Kind::flag},
          {"no-self-intersections", Kind::flag}}},
        {"convert",
         {{"input", Kind::path_in, true}, {"output", Kind::path_out, true}, {"ascii", Kind::flag}, {"lines", Kind::flag}},
         false},
        {"loft",
         {{"lines", Kind::path_in, true},
          {"out", Kind::path_out, true},
          {"rule", Kind::choice, false, {"min-area", "min-perimeter", "synchronous"}},
          {"no-resample", Kind::flag}}},
        {"splice", {{"mesh", Kind::paths_in, true}, {"tolerance", Kind::number}, {"out", Kind::path_out, true}}},
        {"simplify",
         {{"mesh", Kind::path_in, true},
          {"out", Kind::path_out, true},
          {"ratio", Kind::number},
          {"faces", Kind::count},
          {"max-error", Kind::number},
          {"lock-lines", Kind::path_in},
          {"lock-distance", Kind::number},
          {"feature-angle", Kind::number},
          {"free-borders", Kind::flag},
          {"normal-turn", Kind::number},
          {"min-quality", Kind::number},
          {"no-self-intersections", Kind::flag}}},
    };
    for (auto& c : t) {
      // The OMF elements to read (lode --element), wherever a job reads a mesh or lines.
      if (std::any_of(c.opts.begin(), c.opts.end(),
                      [](const Opt& x) { return x.name == "mesh" || x.name == "input" || x.name == "lines"; }))
        c.opts.push_back({"element", Kind::names});
      // The model's length unit (lode --units), named in the report and in its keys.
      c.opts.push_back({"units", Kind::choice, false, {"m", "ft"}});
      c.opts.push_back(report);
      c.opts.push_back(threads);
      c.opts.push_back(quiet);
    }
    return t;
  }();
  return table;
}

const CommandSpec* find_spec(std::string_view command) {
  for (const auto& s : specs())
    if (s.name == command) return &s;
  return nullptr;
}

const Opt* find_opt(const CommandSpec& spec, std::string_view name) {
  for (const auto& o : spec.opts)
    if (o.name == name) return &o;
  return nullptr;
}

std::string job_label(const BatchManifest& m, std::size_t index, const std::string& command) {
  std::string s = m.name + ": job " + std::to_string(index);
  if (!command.empty()) s += " (" + command + ")";
  return s;
}

std::filesystem::path resolve(const std::filesystem::path& base, const std::string& p) {
  const std::filesystem::path path(p);
  if (base.empty() || path.is_absolute()) return path.lexically_normal();
  return (base / path).lexically_normal();
}

// A key under which two spellings of one file compare equal.
std::string path_key(const std::filesystem::path& p) {
  std::error_code ec;
  auto c = std::filesystem::weakly_canonical(p, ec);
  if (ec) c = std::filesystem::absolute(p, ec).lexically_normal();
  return c.string();
}

const char* kind_words(Kind k) {
  switch (k) {
    case Kind::path_in:
    case Kind::path_out: return "a path (string)";
    case Kind::paths_in: return "an array of paths";
    case Kind::number: return "a number";
    case Kind::count: return "a non-negative integer";
    case Kind::flag: return "true or false";
    case Kind::choice: return "one of its choices";
    case Kind::vec3: return "three numbers, \"dx,dy,dz\" or [dx, dy, dz]";
    case Kind::text: return "a string";
    case Kind::names: return "a string or an array of strings";
    case Kind::ignored: return "anything";
  }
  return "?";
}

std::optional<std::array<double, 3>> parse_vec3(const BatchValue& v) {
  std::array<double, 3> out{};
  if (const auto* a = std::get_if<std::vector<double>>(&v)) {
    if (a->size() != 3) return std::nullopt;
    std::copy(a->begin(), a->end(), out.begin());
  } else if (const auto* s = std::get_if<std::string>(&v)) {
    std::istringstream in(*s);
    char c1 = 0, c2 = 0;
    if (!(in >> out[0] >> c1 >> out[1] >> c2 >> out[2]) || c1 != ',' || c2 != ',') return std::nullopt;
    in >> std::ws;
    if (!in.eof()) return std::nullopt;
  } else {
    return std::nullopt;
  }
  for (double d : out)
    if (!std::isfinite(d)) return std::nullopt;
  return out;
}

// Throws unless `v` fits the option's kind; `where` names the job and field.
void check_value(const Opt& opt, const BatchValue& v, const std::string& where) {
  auto bad = [&](const std::string& extra = {}) {
    throw InvalidInput(where + " must be " + kind_words(opt.kind) + extra);
  };
  switch (opt.kind) {
    case Kind::path_in:
    case Kind::path_out: {
      const auto* s = std::get_if<std::string>(&v);
      if (!s) bad();
      if (s->empty()) throw InvalidInput(where + " is an empty path");
      break;
    }
    case Kind::paths_in: {
      const auto* a = std::get_if<std::vector<std::string>>(&v);
      if (!a) bad();
      if (a->size() < 2) throw InvalidInput(where + " needs two or more meshes, got " + std::to_string(a->size()));
      for (const auto& s : *a)
        if (s.empty()) throw InvalidInput(where + " holds an empty path");
      break;
    }
    case Kind::number: {
      const auto* d = std::get_if<double>(&v);
      if (!d || !std::isfinite(*d)) bad();
      break;
    }
    case Kind::count: {
      const auto* d = std::get_if<double>(&v);
      if (!d || !(*d >= 0) || *d != std::floor(*d) || *d > 4294967295.0) bad();
      break;
    }
    case Kind::flag:
      if (!std::holds_alternative<bool>(v)) bad();
      break;
    case Kind::choice: {
      const auto* s = std::get_if<std::string>(&v);
      std::string list;
      for (auto c : opt.choices) list += (list.empty() ? "" : ", ") + std::string(c);
      if (!s || std::find(opt.choices.begin(), opt.choices.end(), *s) == opt.choices.end())
        throw InvalidInput(where + " must be one of " + list);
      break;
    }
    case Kind::vec3:
      if (!parse_vec3(v)) bad();
      break;
    case Kind::text:
      if (!std::holds_alternative<std::string>(v)) bad();
      break;
    case Kind::names:
      if (!std::holds_alternative<std::string>(v) && !std::holds_alternative<std::vector<std::string>>(v)) bad();
      break;
    case Kind::ignored: break;
  }
}

const BatchValue* find_param(const BatchJob& job, std::string_view name) {
  for (const auto& [k, v] : job.params)
    if (k == name) return &v;
  return nullptr;
}

// The job's report path (job.report, or params.report), raw.
std::string raw_report(const BatchJob& job) {
  if (!job.report.empty()) return job.report;
  if (const auto* v = find_param(job, "report"))
    if (const auto* s = std::get_if<std::string>(v)) return *s;
  return {};
}

struct FileUse {
  std::size_t job;
  std::string field;
  std::filesystem::path path;
};

// ---- reading a job's resolved options while it runs ----

class JobOptions {
 public:
  JobOptions(const BatchJob& job, std::filesystem::path base) : job_(job), base_(std::move(base)) {}
  [[nodiscard]] const BatchValue* get(std::string_view name) const { return find_param(job_, name); }
  [[nodiscard]] std::filesystem::path path(std::string_view name) const {
    const auto* v = get(name);
    return v ? resolve(base_, std::get<std::string>(*v)) : std::filesystem::path{};
  }
  [[nodiscard]] std::vector<std::filesystem::path> paths(std::string_view name) const {
    std::vector<std::filesystem::path> out;
    if (const auto* v = get(name))
      for (const auto& s : std::get<std::vector<std::string>>(*v)) out.push_back(resolve(base_, s));
    return out;
  }
  [[nodiscard]] double number(std::string_view name, double fallback) const {
    const auto* v = get(name);
    return v ? std::get<double>(*v) : fallback;
  }
  template <class T>
  [[nodiscard]] T count(std::string_view name, T fallback) const {
    const auto* v = get(name);
    return v ? static_cast<T>(std::get<double>(*v)) : fallback;
  }
  [[nodiscard]] bool flag(std::string_view name) const {
    const auto* v = get(name);
    return v && std::get<bool>(*v);
  }
  [[nodiscard]] std::string text(std::string_view name, std::string fallback) const {
    const auto* v = get(name);
    return v ? std::get<std::string>(*v) : std::move(fallback);
  }

 private:
  const BatchJob& job_;
  std::filesystem::path base_;
};

// The job with every path option (and its report) resolved against the manifest's directory.
BatchJob resolved_job(const BatchJob& job, const CommandSpec& spec, const std::filesystem::path& base) {
  BatchJob r;
  r.command = job.command;
  const std::string rep = raw_report(job);
  if (!rep.empty()) r.report = resolve(base, rep).string();
  for (const auto& [k, v] : job.params) {
    if (k == "report") continue;
    const Opt* o = find_opt(spec, k);
    if (o && (o->kind == Kind::path_in || o->kind == Kind::path_out)) {
      r.params.emplace_back(k, resolve(base, std::get<std::string>(v)).string());
    } else if (o && o->kind == Kind::paths_in) {
      std::vector<std::string> ps;
      for (const auto& s : std::get<std::vector<std::string>>(v)) ps.push_back(resolve(base, s).string());
      r.params.emplace_back(k, ps);
    } else {
      r.params.emplace_back(k, v);
    }
  }
  return r;
}

// Every file a job reads and writes (outputs include the report and a DTM's string file).
void job_files(const BatchJob& rj, const CommandSpec& spec, std::vector<FileUse>& ins, std::vector<FileUse>& outs,
               std::size_t index) {
  for (const auto& [k, v] : rj.params) {
    const Opt* o = find_opt(spec, k);
    if (!o) continue;
    if (o->kind == Kind::path_in) ins.push_back({index, k, std::get<std::string>(v)});
    if (o->kind == Kind::paths_in)
      for (const auto& s : std::get<std::vector<std::string>>(v)) ins.push_back({index, k, s});
    if (o->kind == Kind::path_out) {
      const std::filesystem::path p = std::get<std::string>(v);
      outs.push_back({index, k, p});
      // A Surpac DTM writes its string file beside it.
      if (p.extension() == ".dtm" || p.extension() == ".DTM")
        outs.push_back({index, k + " (its .str)", std::filesystem::path(p).replace_extension(".str")});
    }
  }
  if (!rj.report.empty()) outs.push_back({index, "report", rj.report});
}

// ---- key figures ----

using Figures = std::vector<std::pair<std::string, BatchFigure>>;

void fig(Figures& f, const std::string& name, bool v) { f.emplace_back(name, BatchFigure(v)); }
void fig(Figures& f, const std::string& name, std::size_t v) { f.emplace_back(name, BatchFigure(static_cast<uint64_t>(v))); }
void fig(Figures& f, const std::string& name, double v) { f.emplace_back(name, BatchFigure(v)); }

// Lengths, areas and volumes carry the job's unit in their names, as in the reports
// (engine/src/report_json.hpp): max_gap_m, area_m2, volume_m3.
std::string len(const char* name, const std::string& unit) { return std::string(name) + "_" + unit; }
std::string area(const char* name, const std::string& unit) { return len(name, unit) + "2"; }
std::string volume(const char* name, const std::string& unit) { return len(name, unit) + "3"; }

Figures figures_of(const CheckReport& r, const std::string& u) {
  Figures f;
  fig(f, "vertices", r.vertices);
  fig(f, "faces", r.faces);
  fig(f, "valid", r.valid);
  fig(f, "closed", r.closed);
  fig(f, "manifold", r.manifold);
  fig(f, "oriented", r.oriented);
  fig(f, "components", r.components);
  fig(f, "border_edges", r.border_edges);
  fig(f, "non_manifold_edges", r.non_manifold_edges);
  fig(f, "self_intersecting_pairs", r.self_intersecting_pairs);
  fig(f, volume("volume", u), r.volume);
  fig(f, area("area", u), r.area);
  return f;
}

Figures figures_of(const UpdateReport& r, const std::string& u) {
  Figures f;
  fig(f, "input_faces", r.input_faces);
  fig(f, "output_vertices", r.output_vertices);
  fig(f, "output_faces", r.output_faces);
  fig(f, "samples", r.samples);
  fig(f, "deformation_points", r.deformation_points);
  fig(f, "roi_vertices", r.roi_vertices);
  fig(f, "vertices_moved", r.vertices_moved);
  fig(f, len("max_displacement", u), r.max_displacement);
  fig(f, "snap_ratio", r.snap_ratio);
  fig(f, len("max_snap_gap", u), r.max_snap_gap);
  fig(f, volume("volume_before", u), r.volume_before);
  fig(f, volume("volume_after", u), r.volume_after);
  fig(f, "output_valid", r.output_valid);
  return f;
}

Figures figures_of(const SnapReport& r, const std::string& u) {
  Figures f;
  fig(f, "input_faces", r.input_faces);
  fig(f, "output_vertices", r.output_vertices);
  fig(f, "output_faces", r.faces_after_clip);
  fig(f, "points_snapped", r.points_snapped);
  fig(f, "lines_snapped", r.lines_snapped);
  fig(f, "boundaries_snapped", r.boundaries_snapped);
  fig(f, len("max_gap", u), r.max_gap);
  fig(f, "faces_clipped", r.faces_clipped);
  fig(f, "self_intersecting_pairs", r.self_intersecting_pairs);
  return f;
}

Figures figures_of(const RepairReport& r) {
  Figures f;
  fig(f, "input_faces", r.input_faces);
  fig(f, "output_vertices", r.output_vertices);
  fig(f, "output_faces", r.output_faces);
  fig(f, "valid", r.final_check.valid);
  fig(f, "vertices_welded", r.vertices_welded);
  fig(f, "holes_filled", r.holes_filled);
  fig(f, "self_intersections_fixed", r.self_intersections_fixed);
  fig(f, "not_repaired", r.not_repaired.size());
  return f;
}

Figures figures_of(const ConvertReport& r) {
  Figures f;
  if (r.polylines) {
    fig(f, "polylines", r.lines);
    fig(f, "points", r.points);
  } else {
    fig(f, "vertices", r.vertices);
    fig(f, "faces", r.faces);
  }
  return f;
}

Figures figures_of(const LoftReport& r) {
  Figures f;
  fig(f, "strings", r.strings);
  fig(f, "output_vertices", r.points);
  fig(f, "output_faces", r.triangles);
  fig(f, "points_inserted", r.points_inserted);
  fig(f, "min_angle_deg", r.min_angle_deg);
  fig(f, "self_intersecting_pairs", r.self_intersecting_pairs);
  return f;
}

Figures figures_of(const SpliceReport& r) {
  Figures f;
  fig(f, "meshes", r.meshes);
  fig(f, "input_faces", r.input_faces);
  fig(f, "output_vertices", r.output_vertices);
  fig(f, "output_faces", r.output_faces);
  fig(f, "seam_vertices_merged", r.seam_vertices_merged);
  fig(f, "border_edges_split", r.border_edges_split);
  fig(f, "border_edges_left", r.border_edges_left);
  return f;
}

// Defects a simplification must not add (as `lode simplify` judges its output): everything
// lode check counts except being open and the face order.
bool simplify_defects(const CheckReport& c) {
  return c.non_manifold_edges > 0 || c.non_manifold_vertices > 0 || c.degenerate_faces > 0 || c.duplicate_faces > 0 ||
         c.self_intersecting_pairs > 0 || c.flipped_edges > 0;
}

Figures figures_of(const SimplifyOutcome& o, const std::string& u) {
  const SimplifyReport& r = o.report;
  Figures f;
  fig(f, "input_faces", r.input_faces);
  fig(f, "output_vertices", r.output_vertices);
  fig(f, "output_faces", r.output_faces);
  fig(f, "target_faces", r.target_faces);
  fig(f, "target_reached", r.target_reached);
  fig(f, "locked_vertices", r.locked_vertices);
  fig(f, "collapses", r.collapses);
  fig(f, len("max_error", u), r.max_error);
  fig(f, "output_valid", o.output_check.valid);
  fig(f, "output_defects", simplify_defects(o.output_check));
  return f;
}

Json figure_json(const BatchFigure& f) {
  return std::visit([](auto v) { return Json(v); }, f);
}

Json figures_json(const Figures& f) {
  Json j = Json::object();
  for (const auto& [k, v] : f) j[k] = figure_json(v);
  return j;
}

Json timings_json(const Timings& t) {
  Json j = Json::object();
  for (const auto& [k, s] : t) j[k] = s;
  return j;
}

std::string generic_report(const BatchJob&, const BatchJobResult& r) {
  Json j;
  j["command"] = r.command;
  j["units"] = r.units;
  j["inputs"] = r.inputs;
  j["outputs"] = r.outputs;
  j["figures"] = figures_json(r.figures);
  j["timings_s"] = timings_json(r.timings_s);
  return j.dump(2) + "\n";
}

// ---- running one job ----

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

class Stopwatch {
 public:
  explicit Stopwatch(Timings& t) : t_(t), last_(Clock::now()) {}
  void lap(const char* name) {
    t_.emplace_back(name, seconds_since(last_));
    last_ = Clock::now();
  }
  void append(const Timings& stages) {
    for (const auto& s : stages) t_.push_back(s);
    last_ = Clock::now();
  }

 private:
  Timings& t_;
  Clock::time_point last_;
};

// The job's --element names, for the picker its reads go through (warnings are not kept: a
// batch reports figures, not messages).
std::vector<std::string> element_names(const JobOptions& o) {
  const BatchValue* v = o.get("element");
  if (!v) return {};
  if (const auto* s = std::get_if<std::string>(v)) return {*s};
  return std::get<std::vector<std::string>>(*v);
}

// Runs the job's pipeline and writes its outputs; fills status, figures, details, timings.
void execute(const BatchJob& rj, const JobOptions& o, const RunControl& control, BatchJobResult& res) {
  Stopwatch sw(res.timings_s);
  const std::string& c = rj.command;
  // The job's length unit, as `lode COMMAND` takes it: --units, else what its inputs declare
  // (GOCAD AXIS_UNIT, OMF units; the first that says one), else metres.
  res.units = o.text("units", "");
  for (std::size_t k = 0; res.units.empty() && k < res.inputs.size(); ++k) res.units = io::length_unit_of(res.inputs[k]);
  if (res.units.empty()) res.units = "m";
  io::ElementPicker picker(element_names(o));
  // Outputs never replace inputs (hard links included), checked again now the files exist.
  for (const auto& out : res.outputs)
    for (const auto& in : res.inputs) io::ensure_not_same_file(out, in);

  auto done = [&](bool clean) {
    res.status = clean ? JobStatus::ok : JobStatus::defects;
    res.exit_code = clean ? 0 : 1;
  };
  if (c == "check") {
    const Mesh mesh = picker.read_mesh(o.path("mesh"));
    picker.check();
    sw.lap("read");
    CheckParams p;
    p.self_intersections = !o.flag("no-self-intersections");
    p.max_listed = o.count<std::size_t>("max-listed", 100);
    p.control = control;
    CheckReport r = check(mesh, p);
    sw.append(r.timings_s);
    res.figures = figures_of(r, res.units);
    done(r.valid);
    res.details = std::move(r);
  } else if (c == "update") {
    UpdateParams p;
    p.sample_interval = o.number("sample", p.sample_interval);
    p.simplify_tolerance = o.number("simplify-tolerance", p.simplify_tolerance);
    p.corner_angle_deg = o.number("corner-angle", p.corner_angle_deg);
    p.crossing_tolerance = o.number("crossing-tolerance", p.crossing_tolerance);
    if (const auto* d = o.get("direction")) p.direction = parse_vec3(*d);
    p.max_distance = o.number("max-distance", p.max_distance);
    p.rings = o.count<uint32_t>("rings", p.rings);
    p.adaptive_rings = o.flag("adaptive-rings");
    p.adaptive_factor = o.number("adaptive-factor", p.adaptive_factor);
    p.energy = o.text("energy", "laplacian") == "bilaplacian" ? Energy::bilaplacian : Energy::laplacian;
    p.weights = o.text("weights", "cotangent") == "uniform" ? Weights::uniform : Weights::cotangent;
    p.snap_fraction = o.number("snap-fraction", p.snap_fraction);
    p.check_self_intersections = !o.flag("no-self-intersections");
    p.repair_rounds = o.count<int>("repair-rounds", p.repair_rounds);
    p.control = control;
    const Mesh mesh = picker.read_mesh(o.path("mesh"));
    const Polylines lines = picker.read_polylines(o.path("lines"));
    picker.check();
    sw.lap("read");
    UpdateResult r = update(mesh, lines, p);
    sw.append(r.report.timings_s);
    io::write_mesh(r.mesh, o.path("out"));
    sw.lap("write");
    res.figures = figures_of(r.report, res.units);
    done(r.report.output_valid && r.report.snap_ratio == 1.0);
    res.details = std::move(r.report);
  } else if (c == "snap" || c == "clip") {
    SnapParams p;
    p.tolerance = o.number("tolerance", p.tolerance);
    p.keep_left = o.flag("keep-left");
    if (c == "snap") {
      p.rings = o.count<uint32_t>("rings", p.rings);
      p.clip = !o.flag("no-clip");
    }
    p.control = control;
    const Mesh mesh = picker.read_mesh(o.path("mesh"));
    SnapInput in;
    if (o.get("points")) in.points = picker.read_points(o.path("points"));
    if (o.get("lines")) in.lines = picker.read_polylines(o.path("lines"));
    if (o.get("boundary")) in.boundaries = picker.read_polylines(o.path("boundary"));
    picker.check();
    sw.lap("read");
    SnapResult r = snap(mesh, in, p);
    sw.append(r.report.timings_s);
    const SnapReport& s = r.report;
    if (c == "clip" && !s.boundaries_left.empty())
      throw ConstraintError("clip: boundary " + std::to_string(s.boundaries_left.front()) +
                            " lies farther than the tolerance " + std::to_string(s.tolerance) +
                            " from the mesh; nothing was clipped or written");
    io::write_mesh(r.mesh, o.path("out"));
    sw.lap("write");
    res.figures = figures_of(s, res.units);
    const bool all = s.points_left.empty() && s.lines_left.empty() && s.boundaries_left.empty();
    done(c == "clip" || (all && s.self_intersecting_pairs == 0));
    res.details = std::move(r.report);
  } else if (c == "repair") {
    RepairParams p;
    p.merge_tolerance = o.number("merge-tolerance", p.merge_tolerance);
    p.max_hole_edges = o.count<std::size_t>("max-hole-edges", p.max_hole_edges);
    p.fill_holes = !o.flag("no-fill-holes");
    p.resolve_self_intersections = !o.flag("no-self-intersections");
    p.control = control;
    const Mesh mesh = picker.read_mesh(o.path("mesh"));
    picker.check();
    sw.lap("read");
    RepairResult r = repair(mesh, p);
    sw.append(r.report.timings_s);
    io::write_mesh(r.mesh, o.path("out"));
    sw.lap("write");
    res.figures = figures_of(r.report);
    done(r.report.final_check.valid);
    res.details = std::move(r.report);
  } else if (c == "convert") {
    const auto in = o.path("input"), out = o.path("output");
    ConvertReport r;
    r.polylines = o.flag("lines") || !io::holds_meshes(io::format_of(in)) || !io::holds_meshes(io::format_of(out)) ||
                  picker.holds_only_polylines(in);
    if (r.polylines) {
      const Polylines p = picker.read_polylines(in);
      picker.check();
    sw.lap("read");
      r.lines = p.num_polylines();
      r.points = p.num_points();
      io::write_polylines(p, out);
    } else {
      const Mesh m = picker.read_mesh(in);
      picker.check();
    sw.lap("read");
      r.vertices = m.num_vertices();
      r.faces = m.num_faces();
      io::WriteOptions w;
      w.binary = !o.flag("ascii");
      io::write_mesh(m, out, w);
    }
    sw.lap("write");
    res.figures = figures_of(r);
    done(true);
    res.details = std::move(r);
  } else if (c == "loft") {
    LoftParams p;
    const std::string rule = o.text("rule", "min-area");
    p.rule = rule == "min-perimeter" ? LoftRule::min_perimeter
             : rule == "synchronous" ? LoftRule::synchronous
                                     : LoftRule::min_area;
    p.resample = !o.flag("no-resample");
    p.control = control;
    const Polylines strings = picker.read_polylines(o.path("lines"));
    picker.check();
    sw.lap("read");
    LoftReport r;
    const Mesh m = loft(strings, p, r);
    sw.append(r.timings_s);
    io::write_mesh(m, o.path("out"));
    sw.lap("write");
    res.figures = figures_of(r);
    done(r.self_intersecting_pairs == 0);
    res.details = std::move(r);
  } else if (c == "splice") {
    SpliceParams p;
    p.tolerance = o.number("tolerance", p.tolerance);
    p.control = control;
    std::vector<Mesh> meshes;
    for (const auto& path : o.paths("mesh")) meshes.push_back(picker.read_mesh(path));
    picker.check();
    sw.lap("read");
    SpliceReport r;
    const Mesh m = splice(meshes, p, r);
    sw.append(r.timings_s);
    io::write_mesh(m, o.path("out"));
    sw.lap("write");
    res.figures = figures_of(r);
    done(true);
    res.details = std::move(r);
  } else if (c == "simplify") {
    SimplifyParams p;
    p.target_faces = o.count<std::size_t>("faces", 0);
    p.ratio = o.number("ratio", p.ratio);
    p.max_error = o.number("max-error", p.max_error);
    p.feature_angle_deg = o.number("feature-angle", p.feature_angle_deg);
    p.lock_borders = !o.flag("free-borders");
    p.max_normal_turn_deg = o.number("normal-turn", p.max_normal_turn_deg);
    p.min_quality = o.number("min-quality", p.min_quality);
    p.check_self_intersections = !o.flag("no-self-intersections");
    p.control = control;
    const Mesh mesh = picker.read_mesh(o.path("mesh"));
    if (o.get("lock-lines")) {
      p.lock_lines = picker.read_polylines(o.path("lock-lines"));
      p.lock_distance = o.number("lock-distance", 0);
    }
    picker.check();
    sw.lap("read");
    SimplifyResult r = simplify(mesh, p);
    sw.append(r.report.timings_s);
    io::write_mesh(r.mesh, o.path("out"));
    sw.lap("write");
    SimplifyOutcome out{std::move(r.report), check(r.mesh)};
    sw.lap("check_output");
    res.figures = figures_of(out, res.units);
    done(out.report.target_reached && !simplify_defects(out.output_check));
    res.details = std::move(out);
  } else {
    throw InvalidInput("unknown command '" + c + "'");  // validate_manifest refuses it first
  }
}

void fail(BatchJobResult& res, int exit_code, const std::string& message) {
  res.status = JobStatus::failed;
  res.exit_code = exit_code;
  res.error = message;
  res.figures.clear();
  res.details = std::monostate{};
}

BatchJobResult run_job(const BatchManifest& m, std::size_t index, const BatchParams& params) {
  const auto start = Clock::now();
  const BatchJob& job = m.jobs[index];
  const CommandSpec& spec = *find_spec(job.command);
  BatchJobResult res;
  res.index = index;
  res.command = job.command;
  try {
    const BatchJob rj = resolved_job(job, spec, m.base_dir);
    std::vector<FileUse> ins, outs;
    job_files(rj, spec, ins, outs, index);
    for (const auto& f : ins) res.inputs.push_back(f.path.string());
    for (const auto& f : outs) res.outputs.push_back(f.path.string());
    res.report = rj.report;
    if (params.control.cancel && params.control.cancel->load()) throw Cancelled("cancelled before it started");
    RunControl control;
    control.cancel = params.control.cancel;
    execute(rj, JobOptions(rj, {}), control, res);
    if (!rj.report.empty()) {
      res.timings_s.emplace_back("job", seconds_since(start));
      const std::string text = params.report_writer ? params.report_writer(rj, res) : generic_report(rj, res);
      res.timings_s.pop_back();
      io::write_file_atomically(rj.report, text);
    }
  } catch (const InvalidInput& e) {
    fail(res, 2, e.what());
  } catch (const IoError& e) {
    fail(res, 2, e.what());
  } catch (const ConstraintError& e) {
    fail(res, 1, e.what());
  } catch (const Cancelled& e) {
    fail(res, 130, e.what());
  } catch (const std::bad_alloc&) {
    fail(res, 3, "out of memory");
  } catch (const std::exception& e) {
    fail(res, 3, std::string("internal error: ") + e.what());
  } catch (...) {
    fail(res, 3, "internal error: unknown exception");
  }
  res.timings_s.emplace_back("job", seconds_since(start));
  return res;
}

// ---- manifest JSON ----

BatchValue to_value(const Json& v, const std::string& where) {
  if (v.is_boolean()) return v.get<bool>();
  if (v.is_number()) return v.get<double>();
  if (v.is_string()) return v.get<std::string>();
  if (v.is_array()) {
    if (std::all_of(v.begin(), v.end(), [](const Json& e) { return e.is_string(); })) {
      std::vector<std::string> s;
      for (const auto& e : v) s.push_back(e.get<std::string>());
      return s;
    }
    if (std::all_of(v.begin(), v.end(), [](const Json& e) { return e.is_number(); })) {
      std::vector<double> d;
      for (const auto& e : v) d.push_back(e.get<double>());
      return d;
    }
    throw InvalidInput(where + ": an array must hold only strings or only numbers");
  }
  throw InvalidInput(where + ": expected a boolean, number, string or array, got " + std::string(v.type_name()));
}

}  // namespace

const char* to_string(JobStatus s) noexcept {
  switch (s) {
    case JobStatus::ok: return "ok";
    case JobStatus::defects: return "defects";
    case JobStatus::failed: return "failed";
  }
  return "failed";
}

const std::vector<std::string>& batch_commands() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& s : specs()) n.emplace_back(s.name);
    return n;
  }();
  return names;
}

BatchManifest parse_manifest(std::string_view json_text, const std::string& name, const std::filesystem::path& base_dir) {
  BatchManifest m;
  m.name = name;
  m.base_dir = base_dir;
  Json doc;
  try {
    doc = Json::parse(json_text.begin(), json_text.end());
  } catch (const nlohmann::json::parse_error& e) {
    throw InvalidInput(name + ": not valid JSON: " + e.what());
  }
  if (!doc.is_object()) throw InvalidInput(name + ": expected a JSON object with a \"jobs\" array");
  for (const auto& [k, v] : doc.items())
    if (k != "jobs") throw InvalidInput(name + ": unknown top-level field '" + k + "' (expected \"jobs\")");
  if (!doc.contains("jobs") || !doc["jobs"].is_array()) throw InvalidInput(name + ": missing the \"jobs\" array");
  const Json& jobs = doc["jobs"];
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const Json& j = jobs[i];
    const std::string at = name + ": job " + std::to_string(i);
    if (!j.is_object()) throw InvalidInput(at + ": expected an object {\"command\", \"params\", \"report\"}");
    BatchJob job;
    for (const auto& [k, v] : j.items()) {
      if (k == "command") {
        if (!v.is_string()) throw InvalidInput(at + ": field 'command' must be a string");
        job.command = v.get<std::string>();
      } else if (k == "params") {
        if (!v.is_object()) throw InvalidInput(at + ": field 'params' must be an object of option names to values");
        for (const auto& [pk, pv] : v.items())
          job.params.emplace_back(pk, to_value(pv, at + ": field 'params." + pk + "'"));
      } else if (k == "report") {
        if (!v.is_string()) throw InvalidInput(at + ": field 'report' must be a path (string)");
        job.report = v.get<std::string>();
        if (job.report.empty()) throw InvalidInput(at + ": field 'report' is an empty path");
      } else {
        throw InvalidInput(at + ": unknown field '" + k + "' (expected command, params, report)");
      }
    }
    if (!j.contains("command")) throw InvalidInput(at + ": missing field 'command'");
    m.jobs.push_back(std::move(job));
  }
  return m;
}

BatchManifest read_manifest(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot read manifest " + path.string());
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw IoError("cannot read manifest " + path.string());
  return parse_manifest(s.str(), path.string(), path.parent_path());
}

void validate_manifest(const BatchManifest& m) {
  std::vector<FileUse> ins, outs;
  for (std::size_t i = 0; i < m.jobs.size(); ++i) {
    const BatchJob& job = m.jobs[i];
    const CommandSpec* spec = find_spec(job.command);
    if (!spec) {
      std::string known;
      for (const auto& n : batch_commands()) known += (known.empty() ? "" : ", ") + n;
      throw InvalidInput(job_label(m, i, {}) + ": unknown command '" + job.command + "' (known: " + known + ")");
    }
    const std::string label = job_label(m, i, job.command);
    for (std::size_t a = 0; a < job.params.size(); ++a) {
      const auto& [k, v] = job.params[a];
      const Opt* o = find_opt(*spec, k);
      if (!o) {
        std::string known;
        for (const auto& op : spec->opts) known += (known.empty() ? "" : ", ") + std::string(op.name);
        throw InvalidInput(label + ": unknown option '" + k + "' (" + std::string(spec->name) + " takes " + known + ")");
      }
      for (std::size_t b = 0; b < a; ++b)
        if (job.params[b].first == k) throw InvalidInput(label + ": option '" + k + "' is given twice");
      check_value(*o, v, label + ": field '" + k + "'");
    }
    if (!job.report.empty() && find_param(job, "report"))
      throw InvalidInput(label + ": the report is given twice (field 'report' and params.report)");
    for (const auto& o : spec->opts)
      if (o.required && !find_param(job, o.name))
        throw InvalidInput(label + ": missing required field '" + std::string(o.name) + "'");
    if (job.command == "simplify") {  // the same rules as `lode simplify`
      const BatchValue* ratio = find_param(job, "ratio");
      if (!ratio && !find_param(job, "faces") && !find_param(job, "max-error"))
        throw InvalidInput(label + ": give field 'ratio' or 'faces', and/or 'max-error'");
      if (ratio && find_param(job, "faces")) throw InvalidInput(label + ": fields 'ratio' and 'faces' exclude each other");
      if (ratio && !(std::get<double>(*ratio) >= 0 && std::get<double>(*ratio) < 1))
        throw InvalidInput(label + ": field 'ratio' must be in [0, 1)");
      if (const BatchValue* f = find_param(job, "faces"); f && std::get<double>(*f) < 1)
        throw InvalidInput(label + ": field 'faces' must be positive");
      for (const char* k : {"max-error", "lock-distance"})
        if (const BatchValue* v = find_param(job, k); v && std::get<double>(*v) < 0)
          throw InvalidInput(label + ": field '" + k + "' must not be negative");
      if (!find_param(job, "lock-lines") != !find_param(job, "lock-distance"))
        throw InvalidInput(label + ": fields 'lock-lines' and 'lock-distance' go together");
    }
    const BatchJob rj = resolved_job(job, *spec, m.base_dir);
    const std::size_t first_out = outs.size();
    job_files(rj, *spec, ins, outs, i);
    for (std::size_t k = first_out; k < outs.size(); ++k) {
      const FileUse& f = outs[k];
      if (f.field == "report" || f.field.find(' ') != std::string::npos) continue;
      try {
        const io::Format fmt = io::format_of(f.path);
        if (spec->mesh_output && !io::holds_meshes(fmt))
          throw InvalidInput("'" + f.path.extension().string() + "' is not a mesh format");
      } catch (const InvalidInput& e) {
        throw InvalidInput(label + ": field '" + f.field + "': " + e.what());
      }
    }
  }
  // No output may be an input or another output, across all jobs: the jobs run concurrently.
  std::map<std::string, const FileUse*> written;
  for (const auto& f : outs) {
    const std::string key = path_key(f.path);
    auto [it, fresh] = written.emplace(key, &f);
    if (!fresh) {
      const FileUse& g = *it->second;
      throw InvalidInput(job_label(m, f.job, m.jobs[f.job].command) + ": field '" + f.field + "': output " +
                         f.path.string() + " is also the output '" + g.field + "' of job " + std::to_string(g.job));
    }
  }
  for (const auto& f : ins) {
    auto it = written.find(path_key(f.path));
    if (it == written.end()) continue;
    const FileUse& g = *it->second;
    throw InvalidInput(job_label(m, g.job, m.jobs[g.job].command) + ": field '" + g.field + "': output " +
                       g.path.string() + " is also the input '" + f.field + "' of job " + std::to_string(f.job) +
                       (g.job == f.job ? " (itself)" : "") + "; an output never replaces an input");
  }
}

BatchFiles batch_files(const BatchManifest& m) {
  BatchFiles files;
  for (std::size_t i = 0; i < m.jobs.size(); ++i) {
    const CommandSpec* spec = find_spec(m.jobs[i].command);
    if (!spec) continue;
    std::vector<FileUse> ins, outs;
    try {
      job_files(resolved_job(m.jobs[i], *spec, m.base_dir), *spec, ins, outs, i);
    } catch (const std::bad_variant_access&) {
      continue;  // a value of the wrong type: validate_manifest names it
    }
    for (auto& f : ins) files.inputs.push_back(std::move(f.path));
    for (auto& f : outs) files.outputs.push_back(std::move(f.path));
  }
  return files;
}

BatchShard parse_shard(std::string_view text) {
  const auto slash = text.find('/');
  auto bad = [&] {
    throw InvalidInput("--shard: expected I/N with 0 <= I < N, got '" + std::string(text) + "'");
  };
  if (slash == std::string_view::npos) bad();
  auto number = [&](std::string_view s) -> uint32_t {
    if (s.empty() || s.size() > 9) bad();
    uint32_t v = 0;
    for (char ch : s) {
      if (ch < '0' || ch > '9') bad();
      v = v * 10 + static_cast<uint32_t>(ch - '0');
    }
    return v;
  };
  BatchShard s;
  s.index = number(text.substr(0, slash));
  s.count = number(text.substr(slash + 1));
  if (s.count == 0 || s.index >= s.count) bad();
  return s;
}

BatchResult run_batch(const BatchManifest& manifest, const BatchParams& params) {
  const auto start = Clock::now();
  if (params.shard.count == 0 || params.shard.index >= params.shard.count)
    throw InvalidInput("batch: shard " + std::to_string(params.shard.index) + "/" + std::to_string(params.shard.count) +
                       " is not I/N with 0 <= I < N");
  validate_manifest(manifest);

  BatchResult out;
  out.manifest = manifest.name;
  out.total_jobs = manifest.jobs.size();
  out.shard = params.shard;
  std::vector<std::size_t> mine;
  for (std::size_t k = 0; k < manifest.jobs.size(); ++k)
    if (params.shard.contains(k)) mine.push_back(k);

  unsigned threads = params.threads ? params.threads : static_cast<unsigned>(tbb::info::default_concurrency());
  unsigned loops = params.jobs ? params.jobs : threads;
  threads = std::max(threads, loops);
  loops = std::max(1u, std::min<unsigned>(loops, static_cast<unsigned>(mine.size())));
  out.jobs = loops;
  out.threads = threads;
  out.results.resize(mine.size());

  std::atomic<std::size_t> next{0};
  std::size_t finished = 0;
  std::mutex progress_mutex;
  tbb::task_arena arena(static_cast<int>(threads));
  arena.execute([&] {
    tbb::task_group group;
    for (unsigned w = 0; w < loops; ++w) {
      group.run([&] {
        for (;;) {
          const std::size_t slot = next.fetch_add(1);
          if (slot >= mine.size()) break;
          tbb::this_task_arena::isolate([&] { out.results[slot] = run_job(manifest, mine[slot], params); });
          if (params.control.progress) {
            const std::lock_guard<std::mutex> lock(progress_mutex);
            ++finished;
            const BatchJobResult& r = out.results[slot];
            params.control.progress("job " + std::to_string(r.index) + " " + r.command + " " + to_string(r.status),
                                    static_cast<double>(finished) / static_cast<double>(mine.size()));
          }
        }
      });
    }
    group.wait();
  });

  for (const auto& r : out.results) {
    if (r.status == JobStatus::ok) ++out.ok;
    else if (r.status == JobStatus::defects) ++out.defects;
    else ++out.failed;
  }
  out.wall_s = seconds_since(start);
  return out;
}

BatchResult run_batch(std::string_view manifest_json, const BatchParams& params, const std::filesystem::path& base_dir) {
  return run_batch(parse_manifest(manifest_json, "manifest", base_dir), params);
}

std::string batch_summary_json(const BatchResult& r) {
  Json j;
  j["command"] = "batch";
  j["manifest"] = r.manifest;
  j["shard"] = {{"index", r.shard.index}, {"count", r.shard.count}};
  j["jobs_total"] = r.total_jobs;
  j["jobs_in_shard"] = r.results.size();
  j["concurrency"] = {{"jobs", r.jobs}, {"threads", r.threads}};
  j["ok"] = r.ok;
  j["defects"] = r.defects;
  j["failed"] = r.failed;
  j["exit_code"] = r.exit_code();
  Json jobs = Json::array();
  for (const auto& job : r.results) {
    Json e;
    e["index"] = job.index;
    e["command"] = job.command;
    e["status"] = to_string(job.status);
    e["exit_code"] = job.exit_code;
    if (job.status == JobStatus::failed) e["error"] = job.error;
    if (!job.units.empty()) e["units"] = job.units;
    e["inputs"] = job.inputs;
    e["outputs"] = job.outputs;
    if (!job.report.empty()) e["report"] = job.report;
    e["figures"] = figures_json(job.figures);
    e["timings_s"] = timings_json(job.timings_s);
    jobs.push_back(std::move(e));
  }
  j["jobs"] = std::move(jobs);
  j["timings_s"] = {{"total", r.wall_s}};
  return j.dump(2) + "\n";
}

}  // namespace lode
