// `lode view --mesh NEW [--before OLD] [--lines L]... [--points P] [--report R] --out view.html`,
// and the --view option the editing commands share (add_view_option, check_view_output, view_page).
#include <fstream>
#include <sstream>

#include "engine/cli/cli.hpp"
#include "lode/error.hpp"
#include "lode/io.hpp"
#include "lode/view.hpp"

namespace lode::cli {

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open for reading");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string file_name(const std::string& path) { return std::filesystem::path(path).filename().string(); }

}  // namespace

void add_view_option(CLI::App& app, std::string& view) {
  app.add_option("--view", view,
                 "Also write a self-contained 3D HTML view of the result: coloured by displacement from the input, "
                 "with the input as a ghost and the control data (.html)");
}

void check_view_output(const std::string& view) {
  if (view.empty()) return;
  if (!view_available())
    throw InvalidInput("--view " + view + ": this build of lode has no 3D viewer (three.js was not built in: "
                       "viewer/node_modules was missing; run `npm ci` in viewer/, then configure and build again)");
  const std::string ext = std::filesystem::path(view).extension().string();
  if (ext != ".html" && ext != ".htm") throw InvalidInput("--view " + view + ": the view is an HTML page: name it .html");
}

std::string view_page(const ViewInput& input, const Common& common) {
  ViewParams p;
  p.control = common.control;
  ViewInput in = input;
  in.units = units(common);
  return make_view(in, p).html;
}

Command add_view(CLI::App& root, Common& common) {
  auto* app = root.add_subcommand("view", "Write a self-contained 3D HTML view of a mesh, coloured by its signed "
                                          "displacement from an old mesh, with control lines and points");
  struct Opts {
    std::string mesh, before, points, report_in, out, title;
    std::vector<std::string> lines;
    ViewParams p;
  };
  auto o = std::make_shared<Opts>();
  app->add_option("--mesh", o->mesh, "The mesh to show (the new one)")->required();
  app->add_option("--before", o->before, "The mesh before the change: colours by displacement from it, drawn as a ghost");
  app->add_option("--lines", o->lines, "Polylines to draw (control lines, boundaries); repeat for several files");
  app->add_option("--points", o->points, "Points to draw (.csv x,y,z or .obj v)");
  app->add_option("--report", o->report_in, "A JSON report (from --report of update, snap, ...) shown in the panel");
  app->add_option("--title", o->title, "Page title (default: the mesh file names)");
  app->add_option("--ghost-faces", o->p.ghost_max_faces,
                  "Most faces of the old mesh's changed part drawn; beyond it that part is simplified (the coloured "
                  "mesh never is; 0: no limit)")
      ->default_val(400000);
  app->add_option("--out", o->out, "Output page (.html)")->required();
  add_common_options(*app, common);
  add_element_option(*app, common);
  return {app, [o, &common]() {
            std::vector<std::filesystem::path> inputs = {o->mesh, o->before, o->points, o->report_in};
            for (const auto& l : o->lines) inputs.emplace_back(l);
            check_outputs({o->out}, inputs);
            if (!view_available())
              throw InvalidInput("this build of lode has no 3D viewer: three.js was not built in (viewer/node_modules "
                                 "was missing when lode was configured); run `npm ci` in viewer/ (scripts/setup.sh does "
                                 "when npm is installed), then configure and build again");
            const std::string ext = std::filesystem::path(o->out).extension().string();
            if (ext != ".html" && ext != ".htm") throw InvalidInput("--out " + o->out + ": the view is an HTML page: name it .html");
            const Mesh after = read_mesh_input(o->mesh, common);
            Mesh before;
            if (!o->before.empty()) before = read_mesh_input(o->before, common);
            std::vector<Polylines> lines;
            lines.reserve(o->lines.size());
            for (const auto& l : o->lines) lines.push_back(read_lines_input(l, common));
            PointSet points;
            if (!o->points.empty()) points = read_points_input(o->points, common);
            check_elements(common);
            check_memory(common, after.num_vertices() + before.num_vertices(), after.num_faces() + before.num_faces(),
                         "view");
            ViewInput in;
            in.after = &after;
            if (!o->before.empty()) in.before = &before;
            for (std::size_t i = 0; i < lines.size(); ++i) in.lines.push_back({file_name(o->lines[i]), &lines[i]});
            if (!o->points.empty()) in.points = &points;
            if (!o->report_in.empty()) {
              in.report_json = read_text(o->report_in);
              bool object = false;
              try {
                object = Json::parse(in.report_json).is_object();
              } catch (const nlohmann::json::parse_error& e) {
                throw InvalidInput(o->report_in + ": not JSON: " + e.what());
              }
              if (!object) throw InvalidInput(o->report_in + ": not a JSON object");
            }
            in.title = o->title.empty() ? (o->before.empty() ? file_name(o->mesh) : file_name(o->before) + " -> " + file_name(o->mesh))
                                        : o->title;
            o->p.control = common.control;
            in.units = units(common);
            const ViewResult r = make_view(in, o->p);
            if (common.control.cancel && common.control.cancel->load()) throw Cancelled("view: interrupted");
            io::write_file_atomically(o->out, r.html);
            const ViewReport& v = r.report;
            std::ostringstream s;
            s.precision(6);
            s << o->out << ": " << v.faces << " faces";
            if (!o->before.empty())
              s << ", " << v.vertices_moved << " vertices moved, displacement " << v.min_displacement << " to "
                << v.max_displacement << ' ' << units(common) << "; ghost " << v.ghost_shared_faces << " shared + " << v.ghost_faces
                << (v.ghost_decimated ? " (simplified)" : "") << " faces";
            s << "; " << v.bytes / 1024 << " KiB;";
            s.precision(3);
            for (const auto& [stage, t] : v.timings_s) s << ' ' << stage << ' ' << t << " s" << (stage == "total" ? "" : ",");
            say(common, s.str());
            return kExitOk;
          }};
}

}  // namespace lode::cli
