// `lode repair --mesh M --out O [--report R]`: make a wireframe a valid closed manifold where
// possible. Exit 0 when the result is valid, 1 when defects are left (listed), 2 for bad input.
#include <sstream>

#include "engine/cli/cli.hpp"
#include "lode/error.hpp"
#include "lode/io.hpp"
#include "lode/repair.hpp"

namespace lode::cli {

Command add_repair(CLI::App& root, Common& common) {
  auto* app = root.add_subcommand("repair", "Repair a wireframe: weld, drop degenerate and duplicate faces, split "
                                            "non-manifold elements, unify orientation, fill holes, resolve "
                                            "self-intersections");
  struct Opts {
    std::string mesh, out, report;
    RepairParams p;
    bool no_holes = false, no_self = false;
  };
  auto o = std::make_shared<Opts>();
  app->add_option("--mesh", o->mesh, "Input mesh (.obj .ply .stl .off)")->required();
  app->add_option("--out", o->out, "Output mesh; format from its extension")->required();
  app->add_option("--report", o->report, "Write the JSON report here");
  app->add_option("--merge-tolerance", o->p.merge_tolerance,
                  "Weld vertices closer than this, model units (negative: 1e-7 of the bounding-box diagonal)")
      ->default_val(-1.0);
  app->add_option("--max-hole-edges", o->p.max_hole_edges, "Fill holes with at most this many boundary edges")
      ->default_val(200);
  app->add_flag("--no-fill-holes", o->no_holes, "Leave holes open");
  app->add_flag("--no-self-intersections", o->no_self, "Do not resolve self-intersections");
  add_common_options(*app, common);
  add_element_option(*app, common);
  return {app, [o, &common]() {
            check_outputs({o->out, o->report}, {o->mesh});
            (void)io::format_of(o->out);
            o->p.fill_holes = !o->no_holes;
            o->p.resolve_self_intersections = !o->no_self;
            const Mesh mesh = read_mesh_input(o->mesh, common);
            check_elements(common);
            o->p.control = common.control;
            check_memory(common, mesh.num_vertices(), mesh.num_faces(), "repair");
            const RepairResult r = repair(mesh, o->p);
            if (common.control.cancel && common.control.cancel->load()) throw Cancelled("repair: interrupted");
            io::write_mesh(r.mesh, o->out);
            if (!o->report.empty()) {
              Json j;
              j["command"] = "repair";
              j["units"] = units(common);
              j["mesh"] = o->mesh;
              j["out"] = o->out;
              j.update(repair_report_json(r.report, report_units(common)));
              write_report(o->report, j);
            }
            std::ostringstream s;
            const RepairReport& rr = r.report;
            s << o->out << ": " << rr.output_vertices << " vertices, " << rr.output_faces << " faces; welded "
              << rr.vertices_welded << ", removed " << rr.faces_with_repeated_vertex_removed + rr.duplicate_faces_removed
              << " faces, split " << rr.non_manifold_edges_split << " edges / " << rr.non_manifold_vertices_split
              << " vertices, reoriented " << rr.faces_reoriented << ", filled " << rr.holes_filled << " holes, fixed "
              << rr.self_intersections_fixed << " of " << rr.self_intersections_found << " self-intersections; "
              << (rr.final_check.valid ? "valid" : "NOT valid");
            for (const auto& n : rr.not_repaired) s << "; left: " << n;
            say(common, s.str());
            return rr.final_check.valid ? kExitOk : kExitDefects;
          }};
}

}  // namespace lode::cli
