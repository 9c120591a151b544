// `lode check --mesh M [--report R.json]`: verify a wireframe. Exit 0 for a valid closed
// manifold, 1 when defects are found, 2 when the input cannot be read.
#include <sstream>

#include "engine/cli/cli.hpp"
#include "lode/check.hpp"
#include "lode/io.hpp"

namespace lode::cli {

std::string check_summary(const CheckReport& r, const std::string& unit) {
  std::ostringstream s;
  s << r.vertices << " vertices, " << r.faces << " faces, " << r.components << " component(s); ";
  if (r.valid) {
    s << "valid closed manifold";
    if (!r.oriented) s << " (mixed face order: " << r.faces_to_flip << " faces to flip)";
    s << ';';
  } else {
    s << "defects:";
    auto item = [&](std::size_t n, const char* what) {
      if (n) s << ' ' << n << ' ' << what << ',';
    };
    item(r.border_edges, "border edges");
    item(r.non_manifold_edges, "non-manifold edges");
    item(r.non_manifold_vertices, "non-manifold vertices");
    item(r.flipped_edges, "flipped edges");
    item(r.degenerate_faces, "degenerate faces");
    item(r.duplicate_faces, "duplicate faces");
    item(r.self_intersecting_pairs, "self-intersecting pairs");
    if (!r.orientable) s << " not orientable,";
    if (r.closed && r.oriented && !r.outward) s << " inside out (negative volume),";
    s.seekp(-1, std::ios_base::cur);
    s << ';';
  }
  s.precision(10);
  s << " volume " << r.volume << ' ' << unit << "^3, area " << r.area << ' ' << unit << "^2";
  return s.str();
}

Command add_check(CLI::App& root, Common& common) {
  auto* app = root.add_subcommand("check", "Verify a wireframe: closure, manifoldness, orientation, degenerate and "
                                           "duplicate elements, self-intersections, volume, area");
  struct Opts {
    std::string mesh, report;
    bool no_self = false;
    std::size_t max_listed = 100;
  };
  auto o = std::make_shared<Opts>();
  app->add_option("--mesh", o->mesh, "Input mesh (.obj .ply .stl .off)")->required();
  app->add_option("--report", o->report, "Write the JSON report here");
  app->add_flag("--no-self-intersections", o->no_self, "Skip the self-intersection search (the costliest stage)");
  app->add_option("--max-listed", o->max_listed, "How many offending elements each defect list keeps")->default_val(100);
  add_common_options(*app, common);
  add_element_option(*app, common);
  return {app, [o, &common]() {
            check_outputs({o->report}, {o->mesh});
            const Mesh mesh = read_mesh_input(o->mesh, common);
            check_elements(common);
            CheckParams p;
            p.self_intersections = !o->no_self;
            p.max_listed = o->max_listed;
            p.control = common.control;
            check_memory(common, mesh.num_vertices(), mesh.num_faces(), "check");
            const CheckReport r = check(mesh, p);
            if (!o->report.empty()) {
              Json j;
              j["command"] = "check";
              j["units"] = units(common);
              j["mesh"] = o->mesh;
              j.update(check_report_json(r, report_units(common)));
              write_report(o->report, j);
            }
            say(common, o->mesh + ": " + check_summary(r, units(common)));
            if (!o->report.empty()) say(common, "report: " + o->report);
            return r.valid ? kExitOk : kExitDefects;
          }};
}

}  // namespace lode::cli
