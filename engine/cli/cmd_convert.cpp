// `lode convert IN OUT`: convert a mesh or polylines between formats, chosen by extension.
#include "engine/cli/cli.hpp"
#include "lode/error.hpp"
#include "lode/io.hpp"

namespace lode::cli {

Command add_convert(CLI::App& root, Common& common) {
  auto* app = root.add_subcommand("convert", "Convert a mesh (.obj .ply .stl .off .ts .dxf .dtm .omf) or polylines (.obj .csv "
                                             ".pl .dxf .str .gmt .utm .omf) by extension");
  struct Opts {
    std::string in, out;
    bool ascii = false, lines = false;
  };
  auto o = std::make_shared<Opts>();
  app->add_option("input", o->in, "Input file")->required();
  app->add_option("output", o->out, "Output file")->required();
  app->add_flag("--ascii", o->ascii, "Write the ASCII variant of PLY or STL (default: binary)");
  app->add_flag("--lines", o->lines,
                "Treat the input as polylines (default for .csv, and for an .omf holding line sets but no surface)");
  add_common_options(*app, common);
  add_element_option(*app, common);
  return {app, [o, &common]() {
            // A Surpac DTM output also writes its string file beside it.
            std::vector<std::filesystem::path> outs{o->out};
            if (io::format_of(o->out) == io::Format::dtm) outs.push_back(std::filesystem::path(o->out).replace_extension(".str"));
            check_outputs(outs, {o->in});
            bool as_lines =
                o->lines || !io::holds_meshes(io::format_of(o->in)) || !io::holds_meshes(io::format_of(o->out));
            // An OMF input converts as polylines without --lines when --element names a line set and
            // no surface, or, without --element, when it holds line sets but no surface.
            if (!as_lines) as_lines = io::ElementPicker(common.elements).holds_only_polylines(o->in);
            if (as_lines) {
              Polylines p = read_lines_input(o->in, common);
              check_elements(common);
              if (io::format_of(o->out) == io::Format::omf) {
                // OMF keeps the unit: --units, else what the input says.
                io::OmfProject project;
                project.name = std::filesystem::path(o->out).stem().string();
                project.units = common.units.empty() ? common.file_units : common.units;
                project.line_sets.push_back({project.name, "", std::move(p)});
                io::write_omf(project, o->out);
                p = std::move(project.line_sets[0].lines);
              } else {
                io::write_polylines(p, o->out);
              }
              say(common, o->in + " -> " + o->out + ": " + std::to_string(p.num_polylines()) + " polylines, " +
                              std::to_string(p.num_points()) + " points");
            } else {
              Mesh m = read_mesh_input(o->in, common);
              check_elements(common);
              io::WriteOptions w;
              w.binary = !o->ascii;
              if (io::format_of(o->out) == io::Format::omf) {
                io::OmfProject project;
                project.name = std::filesystem::path(o->out).stem().string();
                project.units = common.units.empty() ? common.file_units : common.units;
                project.surfaces.push_back({project.name, "", std::move(m)});
                io::write_omf(project, o->out);
                m = std::move(project.surfaces[0].mesh);
              } else {
                io::write_mesh(m, o->out, w);
              }
              say(common, o->in + " -> " + o->out + ": " + std::to_string(m.num_vertices()) + " vertices, " +
                              std::to_string(m.num_faces()) + " faces");
            }
            return kExitOk;
          }};
}

}  // namespace lode::cli
