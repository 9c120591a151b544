// `lode update --mesh M --lines L --out O [--report R.json] [options]`: the main job.
#include <sstream>

#include "engine/cli/cli.hpp"
#include "lode/error.hpp"
#include "lode/io.hpp"
#include "lode/reconstruct.hpp"
#include "lode/update.hpp"

namespace lode::cli {

std::string update_summary(const UpdateReport& r, const std::string& unit) {
  std::ostringstream s;
  s.precision(6);
  s << r.samples << " control points on " << r.polylines << " polylines -> " << r.deformation_points
    << " deformation points, " << r.chain_vertices << " chain vertices; ROI " << r.roi_vertices << " vertices ("
    << r.rings << " rings), " << r.vertices_moved << " moved, max displacement " << r.max_displacement << ' ' << unit
    << "; snap ratio " << r.snap_ratio << ", max gap " << r.max_snap_gap << ' ' << unit << "; volume " << r.volume_before
    << " -> " << r.volume_after << ' ' << unit << "^3; output " << (r.output_valid ? "valid" : "HAS DEFECTS");
  if (!r.output_valid) {
    // Why, in the user's words.
    std::vector<std::string> why;
    if (r.self_intersecting_pairs)
      why.push_back(std::to_string(r.self_intersecting_pairs) +
                    " self-intersecting face pairs left in the ROI (the edit runs the surface into itself, or into "
                    "another part of the body)");
    if (r.degenerate_faces) why.push_back(std::to_string(r.degenerate_faces) + " degenerate faces (collinear corners) in the ROI");
    if (!r.output_closed) why.push_back("the output is not closed");
    if (!r.output_manifold) why.push_back("the output is not manifold");
    if (!r.segments_covered) {
      std::ostringstream g;
      g.precision(4);
      g << "control segments lie up to " << r.max_snap_gap << ' ' << unit << " off the output";
      why.push_back(g.str());
    }
    s << " (";
    for (std::size_t k = 0; k < why.size(); ++k) s << (k ? "; " : "") << why[k];
    s << ")";
  }
  if (!r.crossing_merges.empty())
    s << "; " << r.crossing_merges.size() << " crossing(s) of lines on the mesh merged into shared nodes (largest gap "
      << r.max_crossing_gap << ' ' << unit << ")";
  s << "; " << r.timings_s.back().second << " s";
  return s.str();
}

namespace {

std::array<double, 3> parse_vector(const std::string& text, const std::string& what) {
  std::array<double, 3> v{};
  std::istringstream in(text);
  char c1 = 0, c2 = 0;
  if (!(in >> v[0] >> c1 >> v[1] >> c2 >> v[2]) || c1 != ',' || c2 != ',' || !in.eof())
    throw InvalidInput(what + ": expected three numbers dx,dy,dz, got '" + text + "'");
  return v;
}

}  // namespace

Command add_update(CLI::App& root, Common& common) {
  auto* app = root.add_subcommand("update", "Update an orebody mesh locally so it passes exactly through new control "
                                            "polylines (Li et al. 2021)");
  struct Opts {
    std::string mesh, lines, out, report, view, direction, energy = "laplacian", weights = "cotangent";
    UpdateParams p;
    double reconstruct_edge = 0;
    bool displacement_field = false;
  };
  auto o = std::make_shared<Opts>();
  app->add_option("--mesh", o->mesh, "Input orebody mesh (.obj .ply .stl .off)")->required();
  app->add_option("--lines", o->lines, "Control polylines (.csv id,x,y,z or .obj l records)")->required();
  app->add_option("--out", o->out, "Output mesh; format from its extension")->required();
  app->add_option("--report", o->report, "Write the JSON report here");
  add_view_option(*app, o->view);
  app->add_flag("--displacement-field", o->displacement_field,
                "Write each output vertex's signed displacement from the input surface (model units, positive "
                "outward) as the point-data array 'displacement' (needs a .vtp or .vtu --out)");
  app->add_option("--sample", o->p.sample_interval, "Sample interval d_sam in model units (0: mean edge length)")
      ->default_val(0.0);
  app->add_option("--simplify-tolerance", o->p.simplify_tolerance,
                  "Douglas-Peucker tolerance of the control polylines, model units")
      ->default_val(0.001);
  app->add_option("--corner-angle", o->p.corner_angle_deg, "Turning angle (degrees) that makes a key node")
      ->default_val(30.0);
  app->add_option("--crossing-tolerance", o->p.crossing_tolerance,
                  "Lines closer than this (model units) are joined at a shared node, and where two lines' images "
                  "cross on the mesh although the lines are farther apart than this the update is refused (default: "
                  "join within 2% of the mean edge length, merge every crossing on the mesh)")
      ->default_val(-1.0);
  app->add_flag("--priority", o->p.crossing_priority,
                "Where two lines are merged into one node, the line given first keeps its position (default: the "
                "midpoint of their closest points)");
  app->add_option("--direction", o->direction, "Project along dx,dy,dz (both senses, nearest) instead of closest point");
  app->add_option("--max-distance", o->p.max_distance, "Fail when a control point is farther than this (model units)");
  app->add_option("--rings", o->p.rings, "Ring radius r_def of the deformation neighbourhood")->default_val(8);
  app->add_flag("--adaptive-rings", o->p.adaptive_rings, "Grow the ring radius with the line-to-mesh distance");
  app->add_option("--adaptive-factor", o->p.adaptive_factor, "Extra rings per mean edge length of distance")
      ->default_val(1.0);
  app->add_option("--energy", o->energy, "laplacian or bilaplacian")->default_val("laplacian")
      ->check(CLI::IsMember({"laplacian", "bilaplacian"}));
  app->add_option("--weights", o->weights, "cotangent or uniform")->default_val("cotangent")
      ->check(CLI::IsMember({"cotangent", "uniform"}));
  app->add_option("--simplify", o->p.simplify_ratio,
                  "After updating, simplify to this fraction of the faces, control polylines locked (1: no)")
      ->default_val(1.0);
  app->add_option("--simplify-lock-distance", o->p.simplify_lock_distance,
                  "Lock vertices this close to the control polylines when simplifying, model units (negative: 2 mean edges)")
      ->default_val(-1.0);
  app->add_option("--reconstruct", o->reconstruct_edge,
                  "Rebuild the mesh at facet side l_rec (model units) before updating, as the paper does (0: no)")
      ->default_val(0.0);
  app->add_option("--snap-fraction", o->p.snap_fraction,
                  "Fraction of the local edge length within which points snap to existing vertices")
      ->default_val(0.15);
  app->add_flag("--no-self-intersections", [o](std::int64_t) { o->p.check_self_intersections = false; },
                "Skip the self-intersection check (and repair) of the ROI");
  app->add_flag("--no-remesh", [o](std::int64_t) { o->p.remesh = false; },
                "Deform the ROI as the embedding leaves it (no local remesh before and after the solve)");
  app->add_flag("--no-collapse", [o](std::int64_t) { o->p.remesh_collapse = false; },
                "Keep the needles the embedding makes beside the control lines (no collapses in the local remesh)");
  app->add_option("--repair-rounds", o->p.repair_rounds,
                  "Relaxation rounds to undo self-intersections in the ROI (0: only report them)")
      ->default_val(6);
  add_common_options(*app, common);
  add_element_option(*app, common);
  return {app, [o, &common]() {
            check_outputs({o->out, o->report, o->view}, {o->mesh, o->lines});
            const io::Format out_format = io::format_of(o->out);
            if (o->displacement_field && out_format != io::Format::vtp && out_format != io::Format::vtu)
              throw InvalidInput("--displacement-field needs a VTK output (.vtp or .vtu), not " + o->out);
            check_view_output(o->view);
            if (!o->direction.empty()) o->p.direction = parse_vector(o->direction, "--direction");
            o->p.energy = o->energy == "bilaplacian" ? Energy::bilaplacian : Energy::laplacian;
            o->p.weights = o->weights == "uniform" ? Weights::uniform : Weights::cotangent;
            Mesh mesh = read_mesh_input(o->mesh, common);
            const Polylines lines = read_lines_input(o->lines, common);
            check_elements(common);
            o->p.control = common.control;
            check_memory(common, mesh.num_vertices(), mesh.num_faces(), "update");
            if (o->reconstruct_edge > 0) {
              ReconstructParams rp;
              rp.edge = o->reconstruct_edge;
              rp.control = common.control;
              ReconstructResult rr = reconstruct(mesh, rp);
              say(common, o->mesh + ": reconstructed at l_rec " + std::to_string(rp.edge) + " " + units(common) + ": " +
                              std::to_string(rr.report.output_faces) + " faces, Hausdorff " +
                              std::to_string(rr.report.hausdorff) + " " + units(common));
              mesh = std::move(rr.mesh);
            }
            Mesh input;  // the ghost of the view: the mesh as read (or as reconstructed)
            if (!o->view.empty() || o->displacement_field) input = mesh;
            UpdateResult r = update(std::move(mesh), lines, o->p);
            if (common.control.cancel && common.control.cancel->load()) throw Cancelled("update: interrupted");
            Json j;
            j["command"] = "update";
            j["units"] = units(common);
            j["mesh"] = o->mesh;
            j["lines"] = o->lines;
            j["out"] = o->out;
            j.update(update_report_json(r.report, report_units(common)));
            std::string page;
            if (!o->view.empty())
              page = view_page({&r.mesh, &input, {{std::filesystem::path(o->lines).filename().string(), &lines}}, nullptr,
                                j.dump(), std::filesystem::path(o->mesh).filename().string() + " -> " +
                                              std::filesystem::path(o->out).filename().string()},
                               common);
            io::WriteOptions w;
            if (o->displacement_field) w.point_data.push_back({"displacement", signed_displacement(input, r.mesh)});
            io::write_mesh(r.mesh, o->out, w);
            if (!o->report.empty()) write_report(o->report, j);
            if (!o->view.empty()) {
              io::write_file_atomically(o->view, page);
              say(common, "view: " + o->view);
            }
            say(common, o->out + ": " + update_summary(r.report, units(common)));
            if (!o->report.empty()) say(common, "report: " + o->report);
            return r.report.output_valid && r.report.snap_ratio == 1.0 ? kExitOk : kExitDefects;
          }};
}

}  // namespace lode::cli
