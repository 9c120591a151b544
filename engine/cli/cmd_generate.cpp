// `lode generate`: deterministic synthetic orebody and control polylines from a seed.
#include "engine/cli/cli.hpp"
#include "lode/error.hpp"
#include "lode/generate.hpp"
#include "lode/io.hpp"

namespace lode::cli {

Command add_generate(CLI::App& root, Common& common) {
  auto* app = root.add_subcommand("generate", "Make a synthetic lens-shaped orebody at mine coordinates and control "
                                              "polylines at a known offset from it");
  struct Opts {
    GenerateParams body;
    GenerateLinesParams lines;
    std::string out, lines_out;
  };
  auto o = std::make_shared<Opts>();
  app->add_option("--out", o->out, "Output mesh (.obj .ply .stl .off)")->required();
  app->add_option("--lines-out", o->lines_out, "Also write control polylines here (.csv .obj)");
  app->add_option("--seed", o->body.seed, "Random seed")->default_val(1);
  app->add_option("--triangles", o->body.triangles, "Requested triangle count (result: nearest 12 n^2)")
      ->default_val(100000)
      ->check(at_least(12));
  app->add_option("--centre", [o](const CLI::results_t& r) {
        if (r.size() != 3) return false;
        o->body.centre_x = std::stod(r[0]), o->body.centre_y = std::stod(r[1]), o->body.centre_z = std::stod(r[2]);
        return true;
      }, "Centre X Y Z in metres (default 500000.37 7000000.81 250)")->expected(3);
  app->add_option("--semi-axes", [o](const CLI::results_t& r) {
        if (r.size() != 3) return false;
        o->body.semi_x = std::stod(r[0]), o->body.semi_y = std::stod(r[1]), o->body.semi_z = std::stod(r[2]);
        return true;
      }, "Lens semi-axes in metres (default 600 350 90)")->expected(3);
  app->add_option("--bump", o->body.bump, "Relative amplitude of the surface bumps, in [0, 0.5)")->default_val(0.08);
  app->add_option("--sections", o->lines.sections, "Closed section loops")->default_val(4);
  app->add_option("--open-lines", o->lines.open_lines, "Open long-section lines")->default_val(4);
  app->add_option("--crossing-pairs", o->lines.crossing_pairs, "Pairs of open lines that cross")->default_val(1);
  app->add_option("--offset", o->lines.offset, "Metres the lines lie outside the surface (negative: inside)")
      ->default_val(5.0);
  app->add_option("--points-per-line", o->lines.points_per_line, "Points per control polyline")->default_val(200);
  add_common_options(*app, common);
  return {app, [o, &common]() {
            check_outputs({o->out, o->lines_out}, {});
            const Mesh m = generate_orebody(o->body);
            io::write_mesh(m, o->out);
            say(common, o->out + ": " + std::to_string(m.num_vertices()) + " vertices, " +
                            std::to_string(m.num_faces()) + " faces");
            if (!o->lines_out.empty()) {
              const Polylines p = generate_control_lines(o->body, o->lines);
              io::write_polylines(p, o->lines_out);
              say(common, o->lines_out + ": " + std::to_string(p.num_polylines()) + " polylines, " +
                              std::to_string(p.num_points()) + " points");
            }
            return kExitOk;
          }};
}

}  // namespace lode::cli
