// `lode reconstruct --mesh M --edge L --out O [--feature-angle DEG] [--features F] [--report R]`.
#include <sstream>

#include "engine/cli/cli.hpp"
#include "lode/error.hpp"
#include "lode/io.hpp"
#include "lode/reconstruct.hpp"

namespace lode::cli {

Command add_reconstruct(CLI::App& root, Common& common) {
  auto* app = root.add_subcommand("reconstruct", "Rebuild a wireframe into a uniform mesh of facet side l_rec, keeping "
                                                 "its creases (Li et al. 2021, section 2.2)");
  struct Opts {
    std::string mesh, out, report, features, view;
    ReconstructParams p;
  };
  auto o = std::make_shared<Opts>();
  app->add_option("--mesh", o->mesh, "Input mesh")->required();
  app->add_option("--edge", o->p.edge, "Facet side l_rec, model units")->required()->check(positive());
  app->add_option("--feature-angle", o->p.feature_angle_deg, "Dihedral angle (degrees) above which an edge is a crease")
      ->default_val(40.0);
  app->add_option("--features", o->features, "Extra feature lines to keep (polyline file)");
  app->add_option("--feature-tolerance", o->p.feature_tolerance,
                  "Detected feature lines are thinned to within this many l_rec, their corners kept (0: every vertex kept)")
      ->default_val(0.05)
      ->check(CLI::NonNegativeNumber);
  app->add_option("--relax", o->p.relax_iterations, "Remeshing iterations (relaxation, flips, projection)")->default_val(4);
  app->add_flag("--no-distances{false}", o->p.report_distances,
                "Leave out the sampled distances to the input (Hausdorff; about a fifth of the time at 1M faces)");
  app->add_option("--out", o->out, "Output mesh")->required();
  app->add_option("--report", o->report, "Write the JSON report here");
  add_view_option(*app, o->view);
  add_common_options(*app, common);
  add_element_option(*app, common);
  return {app, [o, &common]() {
            check_outputs({o->out, o->report, o->view}, {o->mesh, o->features});
            (void)io::format_of(o->out);
            check_view_output(o->view);
            const Mesh mesh = read_mesh_input(o->mesh, common);
            if (!o->features.empty()) o->p.features = read_lines_input(o->features, common);
            check_elements(common);
            o->p.control = common.control;
            check_memory(common, mesh.num_vertices(), mesh.num_faces(), "reconstruct");
            const ReconstructResult r = reconstruct(mesh, o->p);
            if (common.control.cancel && common.control.cancel->load()) throw Cancelled("reconstruct: interrupted");
            Json j;
            j["command"] = "reconstruct";
            j["units"] = units(common);
            j["mesh"] = o->mesh;
            j["out"] = o->out;
            j[report_units(common).len("edge")] = o->p.edge;
            j.update(reconstruct_report_json(r.report, report_units(common)));
            std::string page;
            if (!o->view.empty()) {
              ViewInput v{&r.mesh, &mesh, {}, nullptr, j.dump(),
                          std::filesystem::path(o->mesh).filename().string() + " -> " +
                              std::filesystem::path(o->out).filename().string()};
              if (!o->features.empty()) v.lines.push_back({std::filesystem::path(o->features).filename().string(), &o->p.features});
              page = view_page(v, common);
            }
            io::write_mesh(r.mesh, o->out);
            if (!o->report.empty()) write_report(o->report, j);
            if (!o->view.empty()) io::write_file_atomically(o->view, page);
            std::ostringstream s;
            s.precision(6);
            const std::string unit = units(common);
            s << o->out << ": " << r.report.output_faces << " faces, edge " << r.report.edge_mean << ' ' << unit
              << " (min angle " << r.report.min_angle_deg << " deg), ";
            if (o->p.report_distances)
              s << "Hausdorff " << r.report.hausdorff << ' ' << unit << " (" << r.report.hausdorff / o->p.edge << " l_rec; "
                << r.report.far_samples_input_to_output + r.report.far_samples_output_to_input << " of "
                << r.report.samples_input + r.report.samples_output << " samples beyond l_rec/2)";
            else
              s << "distances not measured";
            s << ", volume " << r.report.volume_before << " -> " << r.report.volume_after << ' ' << unit << "^3; "
              << 100 * r.report.share_min_angle_20 << "% of faces >= 20 deg, " << r.report.faces_under_5
              << " under 5 deg; " << (r.report.valid ? "valid" : "HAS DEFECTS: " + r.report.defects);
            say(common, s.str());
            return r.report.valid ? kExitOk : kExitDefects;
          }};
}

}  // namespace lode::cli
