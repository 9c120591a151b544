// `lode section --mesh M (--axis x|y|z [--at F] | --plane px,py,pz,nx,ny,nz) [--spacing S]
// [--offset D] [--step S] --out L`: section polylines of a mesh, in any polyline format.
#include <sstream>

#include "engine/cli/cli.hpp"
#include "lode/error.hpp"
#include "lode/io.hpp"
#include "lode/section.hpp"

namespace lode::cli {

namespace {

std::vector<double> parse_numbers(const std::string& text, const std::string& option) {
  std::vector<double> v;
  std::stringstream s(text);
  std::string item;
  while (std::getline(s, item, ',')) {
    std::size_t used = 0;
    double d = 0;
    try {
      d = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size()) throw InvalidInput(option + ": '" + item + "' is not a number");
    v.push_back(d);
  }
  return v;
}

}  // namespace

Command add_section(CLI::App& root, Common& common) {
  auto* app = root.add_subcommand("section", "Cut a mesh by planes and write the section polylines (closed loops where "
                                             "the mesh is closed, open lines at borders)");
  struct Opts {
    std::string mesh, out, report, axis, plane;
    SectionParams p;
  };
  auto o = std::make_shared<Opts>();
  app->add_option("--mesh", o->mesh, "Input mesh")->required();
  app->add_option("--out", o->out, "Output polylines (.csv .obj .pl .dxf .str .gmt)")->required();
  auto* axis = app->add_option("--axis", o->axis, "Axis-aligned planes across x, y or z")
                   ->check(CLI::IsMember({"x", "y", "z"}));
  app->add_option("--at", o->p.at, "Position of the plane along --axis, a fraction of the mesh's extent (0..1)")
      ->default_val(0.5);
  auto* plane = app->add_option("--plane", o->plane, "A plane through a point with a normal: px,py,pz,nx,ny,nz (model units)");
  axis->excludes(plane);
  app->add_option("--spacing", o->p.spacing,
                  "A series of parallel planes this far apart through the first one, across the whole mesh (model units; "
                  "0: one plane)")
      ->default_val(0.0);
  app->add_option("--offset", o->p.offset,
                  "Push each line within its plane along its outward normal by this distance (model units; negative: "
                  "inward)")
      ->default_val(0.0);
  app->add_option("--step", o->p.step, "Resample each line at this arc-length step (model units; 0: keep the crossings)")
      ->default_val(0.0);
  app->add_option("--report", o->report, "Write the JSON report here");
  add_common_options(*app, common);
  add_element_option(*app, common);
  return {app, [o, &common]() {
            check_outputs({o->out, o->report}, {o->mesh});
            if (!io::holds_polylines(io::format_of(o->out)))
              throw InvalidInput("--out: " + o->out + " is a mesh format; give a polyline format");
            SectionParams p = o->p;
            if (!o->plane.empty()) {
              const std::vector<double> v = parse_numbers(o->plane, "--plane");
              if (v.size() != 6) throw InvalidInput("--plane: needs six numbers px,py,pz,nx,ny,nz, got " + std::to_string(v.size()));
              p.plane = SectionPlane{{v[0], v[1], v[2]}, {v[3], v[4], v[5]}};
            } else if (!o->axis.empty()) {
              p.axis = o->axis == "x" ? 0 : o->axis == "y" ? 1 : 2;
            } else {
              throw InvalidInput("section: give --axis x|y|z (with --at) or --plane px,py,pz,nx,ny,nz");
            }
            p.control = common.control;
            ProgressBar bar(common, "section");
            if (bar.enabled()) p.control.progress = bar.callback();
            const Mesh m = read_mesh_input(o->mesh, common);
            check_elements(common);
            const SectionResult r = section(m, p);
            bar.finish();
            io::write_polylines(r.lines, o->out);
            if (!o->report.empty()) {
              Json j;
              j["command"] = "section";
              j["units"] = units(common);
              j["mesh"] = o->mesh;
              j["out"] = o->out;
              j.update(section_report_json(r.report, p, report_units(common)));
              write_report(o->report, j);
            }
            say(common, o->out + ": " + std::to_string(r.report.polylines) + " section lines (" +
                            std::to_string(r.report.loops) + " closed, " + std::to_string(r.report.open_lines) + " open cut" +
                            (r.report.vanished ? "; " + std::to_string(r.report.vanished) + " loop(s) narrower than the push dropped" : "") +
                            ") on " +
                            std::to_string(r.report.planes_cutting) + " of " + std::to_string(r.report.planes) + " planes, " +
                            std::to_string(r.report.points) + " points");
            return kExitOk;
          }};
}

}  // namespace lode::cli
