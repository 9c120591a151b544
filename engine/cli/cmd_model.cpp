// `lode model --points P [--lines L] [--boundary B] --cell S --out O [--report R]`: an orebody
// from its constraint data (Zhong et al. 2022, section 3.1, then snapped as in 3.3-3.5).
#include <sstream>

#include "engine/cli/cli.hpp"
#include "lode/error.hpp"
#include "lode/io.hpp"
#include "lode/model.hpp"

namespace lode::cli {

Command add_model(CLI::App& root, Common& common) {
  auto* app = root.add_subcommand("model", "Build an orebody from constraint points, section loops and boundaries by "
                                           "RBF interpolation (partition of unity), then snap it to them (Zhong et al. 2022)");
  struct Opts {
    std::string points, lines, boundary, out, report;
    ImplicitModelParams p;
    bool no_snap = false;
  };
  auto o = std::make_shared<Opts>();
  app->add_option("--points", o->points, "Constraint points (.csv x,y,z[,nx,ny,nz] with outward normals, or .obj v)");
  app->add_option("--lines", o->lines, "Constraint polylines (closed section loops get in-plane normals from their shape)");
  app->add_option("--boundary", o->boundary, "Boundary constraint polylines (snapped, then the model is clipped at them)");
  app->add_option("--cell", o->p.cell, "Voxel side of the band, model units")->required()->check(positive());
  app->add_option("--offset", o->p.offset, "Off-surface constraint offset along normals, model units (negative: half a cell)")
      ->default_val(-1.0);
  app->add_option("--tolerance", o->p.snap_tolerance, "Snap tolerance d_max, model units (negative: two cells)")->default_val(-1.0);
  app->add_option("--band", o->p.band_half_width, "Band half width, voxels")->default_val(2)->check(between(1, 16));
  app->add_option("--leaf-points", o->p.leaf_points, "Partition of unity: octree leaf capacity (centres)")->default_val(40);
  app->add_flag("--no-snap", o->no_snap, "Leave the iso-surface unsnapped");
  app->add_flag("--keep-left", o->p.keep_left, "Keep the left side of each boundary (default: the right)");
  app->add_option("--out", o->out, "Output mesh")->required();
  app->add_option("--report", o->report, "Write the JSON report here");
  add_common_options(*app, common);
  add_element_option(*app, common);
  return {app, [o, &common]() {
            if (o->points.empty() && o->lines.empty())
              throw InvalidInput("model: give --points or --lines (the data to interpolate)");
            check_outputs({o->out, o->report}, {o->points, o->lines, o->boundary});
            (void)io::format_of(o->out);
            ImplicitModelInput in;
            if (!o->points.empty()) in.points = read_points_input(o->points, common);
            if (!o->lines.empty()) in.lines = read_lines_input(o->lines, common);
            if (!o->boundary.empty()) in.boundaries = read_lines_input(o->boundary, common);
            check_elements(common);
            o->p.snap = !o->no_snap;
            o->p.control = common.control;
            const ImplicitModelResult r = implicit_model(in, o->p);
            if (common.control.cancel && common.control.cancel->load()) throw Cancelled("model: interrupted");
            io::write_mesh(r.mesh, o->out);
            if (!o->report.empty()) {
              Json j;
              j["command"] = "model";
              j["units"] = units(common);
              j["points"] = o->points;
              j["lines"] = o->lines;
              j["boundary"] = o->boundary;
              j["out"] = o->out;
              j.update(model_report_json(r.report, report_units(common)));
              write_report(o->report, j);
            }
            const ImplicitModelReport& s = r.report;
            const bool valid = s.closed && s.manifold && s.self_intersecting_pairs == 0;
            const bool all = s.points_left.empty() && s.lines_left.empty() && s.boundaries_left.empty();
            std::ostringstream t;
            t.precision(6);
            t << o->out << ": " << s.output_faces << " faces from " << s.constraints_on_surface << " + "
              << s.constraints_off_surface << " constraints (" << s.patches << " patches, " << s.band_voxels
              << " band voxels)";
            if (s.snapped)
              t << "; snap ratio points " << s.point_snap_ratio << ", lines " << s.line_snap_ratio << ", max gap " << s.max_gap << ' ' << units(common);
            t << "; " << (valid ? "closed manifold, no self-intersections" : "HAS DEFECTS");
            say(common, t.str());
            return valid && all ? kExitOk : kExitDefects;
          }};
}

}  // namespace lode::cli
