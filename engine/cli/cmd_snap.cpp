// `lode snap` and `lode clip` (Zhong et al. 2022, sections 3.3-3.5).
#include <sstream>

#include "engine/cli/cli.hpp"
#include "lode/error.hpp"
#include "lode/io.hpp"
#include "lode/snap.hpp"

namespace lode::cli {

namespace {

std::string name_of(const std::string& path) { return std::filesystem::path(path).filename().string(); }

}  // namespace

Command add_snap(CLI::App& root, Common& common) {
  auto* app = root.add_subcommand("snap", "Snap a mesh exactly to constraint points, lines and boundaries, and clip at "
                                          "the boundaries (Zhong et al. 2022)");
  struct Opts {
    std::string mesh, points, lines, boundary, out, report, view;
    SnapParams p;
    bool no_clip = false;
  };
  auto o = std::make_shared<Opts>();
  app->add_option("--mesh", o->mesh, "Input mesh")->required();
  app->add_option("--points", o->points, "Constraint points (.csv x,y,z[,nx,ny,nz] or .obj v)");
  app->add_option("--lines", o->lines, "Non-boundary constraint polylines");
  app->add_option("--boundary", o->boundary, "Boundary constraint polylines (snapped, then clipped at)");
  app->add_option("--tolerance", o->p.tolerance, "Snap tolerance d_max, model units (negative: half the mean edge length)")
      ->default_val(-1.0);
  app->add_option("--rings", o->p.rings, "Rings of the relaxation around snapped vertices")->default_val(2);
  app->add_flag("--keep-left", o->p.keep_left, "Keep the left side of each boundary (default: the right, as the paper)");
  app->add_flag("--no-clip", o->no_clip, "Snap the boundaries but do not clip at them");
  app->add_option("--out", o->out, "Output mesh")->required();
  app->add_option("--report", o->report, "Write the JSON report here");
  add_view_option(*app, o->view);
  add_common_options(*app, common);
  add_element_option(*app, common);
  return {app, [o, &common]() {
            check_outputs({o->out, o->report, o->view}, {o->mesh, o->points, o->lines, o->boundary});
            (void)io::format_of(o->out);
            check_view_output(o->view);
            o->p.clip = !o->no_clip;
            const Mesh mesh = read_mesh_input(o->mesh, common);
            SnapInput in;
            if (!o->points.empty()) in.points = read_points_input(o->points, common);
            if (!o->lines.empty()) in.lines = read_lines_input(o->lines, common);
            if (!o->boundary.empty()) in.boundaries = read_lines_input(o->boundary, common);
            check_elements(common);
            o->p.control = common.control;
            check_memory(common, mesh.num_vertices(), mesh.num_faces(), "snap");
            const SnapResult r = snap(mesh, in, o->p);
            if (common.control.cancel && common.control.cancel->load()) throw Cancelled("snap: interrupted");
            Json j;
            j["command"] = "snap";
            j["units"] = units(common);
            j["mesh"] = o->mesh;
            j["out"] = o->out;
            j.update(snap_report_json(r.report, report_units(common)));
            std::string page;
            if (!o->view.empty()) {
              ViewInput v{&r.mesh, &mesh, {}, o->points.empty() ? nullptr : &in.points, j.dump(),
                          name_of(o->mesh) + " -> " + name_of(o->out)};
              if (!o->lines.empty()) v.lines.push_back({name_of(o->lines), &in.lines});
              if (!o->boundary.empty()) v.lines.push_back({name_of(o->boundary), &in.boundaries});
              page = view_page(v, common);
            }
            io::write_mesh(r.mesh, o->out);
            if (!o->report.empty()) write_report(o->report, j);
            if (!o->view.empty()) io::write_file_atomically(o->view, page);
            const SnapReport& s = r.report;
            std::ostringstream t;
            t << o->out << ": snapped " << s.points_snapped << "/" << s.points << " points, " << s.lines_snapped << "/"
              << s.lines << " lines, " << s.boundaries_snapped << "/" << s.boundaries << " boundaries within "
              << s.tolerance << ' ' << units(common) << "; max gap " << s.max_gap << ' ' << units(common) << "; faces " << s.input_faces << " -> " << s.faces_after_snap
              << " -> " << s.faces_after_clip;
            say(common, t.str());
            const bool all = s.points_left.empty() && s.lines_left.empty() && s.boundaries_left.empty();
            return all && s.self_intersecting_pairs == 0 ? kExitOk : kExitDefects;
          }};
}

Command add_clip(CLI::App& root, Common& common) {
  auto* app = root.add_subcommand("clip", "Snap boundary polylines into a mesh and keep one side of them");
  struct Opts {
    std::string mesh, boundary, out, report, view;
    SnapParams p;
  };
  auto o = std::make_shared<Opts>();
  app->add_option("--mesh", o->mesh, "Input mesh")->required();
  app->add_option("--boundary", o->boundary, "Boundary polylines (closed, or open from border to border)")->required();
  app->add_option("--tolerance", o->p.tolerance, "Snap tolerance d_max, model units (negative: half the mean edge length)")
      ->default_val(-1.0);
  app->add_flag("--keep-left", o->p.keep_left, "Keep the left side of each boundary (default: the right)");
  app->add_option("--out", o->out, "Output mesh")->required();
  app->add_option("--report", o->report, "Write the JSON report here");
  add_view_option(*app, o->view);
  add_common_options(*app, common);
  add_element_option(*app, common);
  return {app, [o, &common]() {
            check_outputs({o->out, o->report, o->view}, {o->mesh, o->boundary});
            (void)io::format_of(o->out);
            check_view_output(o->view);
            const Mesh mesh = read_mesh_input(o->mesh, common);
            SnapInput in;
            in.boundaries = read_lines_input(o->boundary, common);
            check_elements(common);
            o->p.control = common.control;
            check_memory(common, mesh.num_vertices(), mesh.num_faces(), "clip");
            const SnapResult r = snap(mesh, in, o->p);
            if (common.control.cancel && common.control.cancel->load()) throw Cancelled("clip: interrupted");
            if (!r.report.boundaries_left.empty())
              throw ConstraintError("clip: boundary " + std::to_string(r.report.boundaries_left.front()) +
                                    " lies farther than the tolerance " + std::to_string(r.report.tolerance) + " " +
                                    units(common) + " from the mesh; nothing was clipped or written");
            Json j;
            j["command"] = "clip";
            j["units"] = units(common);
            j["mesh"] = o->mesh;
            j["out"] = o->out;
            j.update(snap_report_json(r.report, report_units(common)));
            std::string page;
            if (!o->view.empty())
              page = view_page({&r.mesh, &mesh, {{name_of(o->boundary), &in.boundaries}}, nullptr, j.dump(),
                                name_of(o->mesh) + " -> " + name_of(o->out)},
                               common);
            io::write_mesh(r.mesh, o->out);
            if (!o->report.empty()) write_report(o->report, j);
            if (!o->view.empty()) io::write_file_atomically(o->view, page);
            say(common, o->out + ": removed " + std::to_string(r.report.faces_clipped) + " faces, " +
                            std::to_string(r.report.faces_after_clip) + " kept");
            return kExitOk;
          }};
}

}  // namespace lode::cli
