// `lode simplify --mesh M (--ratio R | --faces N | --max-error E) --out O [--report R.json]
// [--lock-lines L --lock-distance D] [--feature-angle DEG] [options]`: constrained quadric-error
// simplification (Li et al. 2021 section 2.5) that keeps the vertices near the lock lines, on
// features and on borders bit for bit.
#include <cmath>
#include <sstream>

#include "engine/cli/cli.hpp"
#include "lode/check.hpp"
#include "lode/error.hpp"
#include "lode/io.hpp"
#include "lode/simplify.hpp"

namespace lode::cli {

std::string simplify_summary(const SimplifyReport& r, const CheckReport& out, const std::string& unit) {
  std::ostringstream s;
  s.precision(6);
  s << r.input_faces << " -> " << r.output_faces << " faces";
  if (r.target_faces > 0) s << " (target " << r.target_faces << (r.target_reached ? ", reached" : ", NOT reached") << ")";
  s << ", " << r.input_vertices << " -> " << r.output_vertices << " vertices; " << r.locked_vertices << " locked ("
    << r.locked_by_lines << " near lines, " << r.locked_features << " on features, " << r.locked_borders
    << " on borders); " << r.collapses << " collapses in " << r.rounds << " rounds, refused: " << r.refused_link
    << " link, " << r.refused_flip << " flip, " << r.refused_quality << " quality, " << r.refused_self_intersection
    << " self-intersection, " << r.refused_error << " over the error bound; max error " << r.max_error << ' ' << unit << "; output "
    << (simplify_has_defects(out) ? "HAS DEFECTS" : (out.valid ? "valid" : "without new defects")) << "; "
    << r.timings_s.back().second << " s";
  return s.str();
}

Command add_simplify(CLI::App& root, Common& common) {
  auto* app = root.add_subcommand(
      "simplify",
      "Simplify an orebody mesh by quadric-error edge collapses, keeping the vertices near lock lines, on features "
      "and on borders exactly (Li et al. 2021 section 2.5). Give --ratio or --faces, and/or --max-error. Exit 0 when "
      "the face target is reached and the output has no defects, 1 otherwise, 2 for bad input");
  struct Opts {
    std::string mesh, out, report, lock_lines;
    double ratio = -1, max_error = -1, lock_distance = -1;
    std::size_t faces = 0;
    bool keep_borders_free = false;
    SimplifyParams p;
  };
  auto o = std::make_shared<Opts>();
  app->add_option("--mesh", o->mesh, "Input orebody mesh (.obj .ply .stl .off)")->required();
  app->add_option("--out", o->out, "Output mesh; format from its extension")->required();
  app->add_option("--report", o->report, "Write the JSON report here");
  auto* ratio = app->add_option("--ratio", o->ratio, "Output faces / input faces, in [0, 1)")
                    ->check(between(0, 1));
  // 4: the fewest faces a closed surface has (a tetrahedron).
  auto* faces = app->add_option("--faces", o->faces, "Output face count to reach (or fewer)")->check(at_least(4));
  ratio->excludes(faces);
  app->add_option("--max-error", o->max_error,
                  "Largest collapse error, model units (RMS distance of a new vertex to the planes of the faces it "
                  "replaces); alone, or as a second limit with --ratio or --faces")
      ->check(non_negative());
  auto* lines = app->add_option("--lock-lines", o->lock_lines,
                                "Polylines (.csv id,x,y,z or .obj l records) whose nearby vertices are kept exactly");
  auto* dist = app->add_option("--lock-distance", o->lock_distance,
                               "Vertices within this distance of the lock lines are kept, model units")
                   ->check(non_negative());
  lines->needs(dist);
  dist->needs(lines);
  app->add_option("--feature-angle", o->p.feature_angle_deg,
                  "Edges whose faces turn by more than this are features and keep their vertices, degrees (180: none)")
      ->default_val(60.0)
      ->check(between(0, 180));
  app->add_flag("--free-borders", o->keep_borders_free, "Let border vertices move along the border (default: locked)");
  app->add_option("--normal-turn", o->p.max_normal_turn_deg,
                  "Refuse a collapse that turns a face normal by more than this, degrees")
      ->default_val(90.0)
      ->check(between(0, 180));
  app->add_option("--min-quality", o->p.min_quality,
                  "Refuse new faces of lower quality (1 equilateral) unless no worse than those they replace")
      ->default_val(0.1)
      ->check(between(0, 1));
  app->add_flag("--no-self-intersections", [o](std::int64_t) { o->p.check_self_intersections = false; },
                "Skip the exact self-intersection tests of the collapses (faster, no guarantee)");
  add_common_options(*app, common);
  add_element_option(*app, common);
  return {app, [o, &common]() {
            if (o->ratio < 0 && o->faces == 0 && o->max_error < 0)
              throw InvalidInput("simplify: give --ratio or --faces, and/or --max-error");
            if (o->ratio >= 1) throw InvalidInput("simplify: --ratio must be below 1");
            check_outputs({o->out, o->report}, {o->mesh, o->lock_lines});
            (void)io::format_of(o->out);
            SimplifyParams& p = o->p;
            if (o->faces > 0) p.target_faces = o->faces;
            if (o->ratio >= 0) p.ratio = o->ratio;
            if (o->max_error >= 0) p.max_error = o->max_error;
            p.lock_borders = !o->keep_borders_free;
            p.control = common.control;
            const Mesh mesh = read_mesh_input(o->mesh, common);
            if (!o->lock_lines.empty()) {
              p.lock_lines = read_lines_input(o->lock_lines, common);
              p.lock_distance = o->lock_distance;
            }
            check_elements(common);
            SimplifyResult r = simplify(mesh, p);
            io::write_mesh(r.mesh, o->out);
            const CheckReport out = check(r.mesh);
            if (!o->report.empty()) {
              Json j;
              j["command"] = "simplify";
              j["units"] = units(common);
              j["mesh"] = o->mesh;
              j["out"] = o->out;
              if (!o->lock_lines.empty()) {
                j["lock_lines"] = o->lock_lines;
                j[report_units(common).len("lock_distance")] = o->lock_distance;
              }
              j["ratio"] = o->ratio >= 0 ? Json(o->ratio) : Json(nullptr);
              j["faces"] = o->faces > 0 ? Json(o->faces) : Json(nullptr);
              j[report_units(common).len("max_error_limit")] = o->max_error >= 0 ? Json(o->max_error) : Json(nullptr);
              j["feature_angle_deg"] = p.feature_angle_deg;
              j.update(simplify_report_json(r.report, out, report_units(common)));
              write_report(o->report, j);
            }
            say(common, o->out + ": " + simplify_summary(r.report, out, units(common)));
            if (!o->report.empty()) say(common, "report: " + o->report);
            return r.report.target_reached && !simplify_has_defects(out) ? kExitOk : kExitDefects;
          }};
}

}  // namespace lode::cli
