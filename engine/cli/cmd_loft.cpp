// `lode loft --lines L --out O` and `lode splice --mesh A --mesh B [...] --out O`.
#include <sstream>

#include "engine/cli/cli.hpp"
#include "lode/error.hpp"
#include "lode/io.hpp"
#include "lode/loft.hpp"
#include "lode/splice.hpp"

namespace lode::cli {

Command add_loft(CLI::App& root, Common& common) {
  auto* app = root.add_subcommand("loft", "Triangulate between strings (consecutive open or closed polylines, any "
                                          "point counts)");
  struct Opts {
    std::string lines, out, report, rule = "min-area";
    bool no_resample = false;
  };
  auto o = std::make_shared<Opts>();
  app->add_option("--lines", o->lines, "Strings, in order (.csv .obj and the other polyline formats)")->required();
  app->add_option("--out", o->out, "Output mesh")->required();
  app->add_option("--rule", o->rule, "min-area, min-perimeter or synchronous")->default_val("min-area")
      ->check(CLI::IsMember({"min-area", "min-perimeter", "synchronous"}));
  app->add_flag("--no-resample", o->no_resample, "Use the strings' points only");
  app->add_option("--report", o->report, "Write the JSON report here");
  add_common_options(*app, common);
  add_element_option(*app, common);
  return {app, [o, &common]() {
            check_outputs({o->out, o->report}, {o->lines});
            (void)io::format_of(o->out);
            LoftParams p;
            p.rule = o->rule == "min-perimeter" ? LoftRule::min_perimeter
                     : o->rule == "synchronous" ? LoftRule::synchronous
                                                : LoftRule::min_area;
            p.resample = !o->no_resample;
            LoftReport r;
            const Polylines strings = read_lines_input(o->lines, common);
            check_elements(common);
            p.control = common.control;
            const Mesh m = loft(strings, p, r);
            io::write_mesh(m, o->out);
            if (!o->report.empty()) {
              Json j;
              j["command"] = "loft";
              j["units"] = units(common);
              j["lines"] = o->lines;
              j["out"] = o->out;
              j["strings"] = r.strings;
              j["strings_reversed"] = r.strings_reversed;
              j["output"] = {{"vertices", r.points}, {"faces", r.triangles}};
              j["points_inserted"] = r.points_inserted;
              j["min_angle_deg"] = r.min_angle_deg;
              j["self_intersecting_pairs"] = r.self_intersecting_pairs;
              j["timings_s"] = timings_json(r.timings_s);
              write_report(o->report, j);
            }
            say(common, o->out + ": " + std::to_string(r.triangles) + " triangles between " + std::to_string(r.strings) +
                            " strings" + (r.self_intersecting_pairs ? ", WITH self-intersections" : ""));
            return r.self_intersecting_pairs == 0 ? kExitOk : kExitDefects;
          }};
}

Command add_splice(CLI::App& root, Common& common) {
  auto* app = root.add_subcommand("splice", "Join meshes clipped along shared boundaries into one watertight mesh");
  struct Opts {
    std::vector<std::string> meshes;
    std::string out, report;
    SpliceParams p;
  };
  auto o = std::make_shared<Opts>();
  app->add_option("--mesh", o->meshes, "A mesh to join (give two or more)")->required();
  app->add_option("--tolerance", o->p.tolerance, "Seam tolerance, model units (negative: 1e-9 of the diagonal)")
      ->default_val(-1.0);
  app->add_option("--out", o->out, "Output mesh")->required();
  app->add_option("--report", o->report, "Write the JSON report here");
  add_common_options(*app, common);
  add_element_option(*app, common);
  return {app, [o, &common]() {
            std::vector<std::filesystem::path> ins(o->meshes.begin(), o->meshes.end());
            check_outputs({o->out, o->report}, ins);
            (void)io::format_of(o->out);
            std::vector<Mesh> ms;
            for (const auto& p : o->meshes) ms.push_back(read_mesh_input(p, common));
            check_elements(common);
            SpliceReport r;
            o->p.control = common.control;
            const Mesh m = splice(ms, o->p, r);
            io::write_mesh(m, o->out);
            if (!o->report.empty()) {
              Json j;
              j["command"] = "splice";
              j["units"] = units(common);
              j["meshes"] = o->meshes;
              j["out"] = o->out;
              j["input"] = {{"faces", r.input_faces}};
              j["output"] = {{"vertices", r.output_vertices}, {"faces", r.output_faces}};
              j["border_edges_split"] = r.border_edges_split;
              j["seam_vertices_merged"] = r.seam_vertices_merged;
              j["border_edges_left"] = r.border_edges_left;
              j["timings_s"] = timings_json(r.timings_s);
              write_report(o->report, j);
            }
            say(common, o->out + ": merged " + std::to_string(r.seam_vertices_merged) + " seam vertices, split " +
                            std::to_string(r.border_edges_split) + " border edges; " +
                            std::to_string(r.border_edges_left) + " border edges left");
            return kExitOk;
          }};
}

}  // namespace lode::cli
