// The one-shot calls: check, update, snap, clip, reconstruct, model, simplify, repair, section.
// Each converts its arguments with the GIL held, runs the engine's pipeline with the GIL released
// (TBB capped at threads=), and returns the result with the report the `lode` command writes
// (lode/report.hpp) as a dict, without the command's own fields (command name, file paths).
// Keyword arguments are the command's long options with underscores, with its defaults.
#include <pybind11/stl.h>

#include "binding.hpp"
#include "lode/check.hpp"
#include "lode/model.hpp"
#include "lode/reconstruct.hpp"
#include "lode/repair.hpp"
#include "lode/report.hpp"
#include "lode/section.hpp"
#include "lode/simplify.hpp"
#include "lode/snap.hpp"
#include "update_args.hpp"

namespace lode::python {

namespace {

py::tuple mesh_and_report(Mesh mesh, const std::string& report) {
  return py::make_tuple(own(std::move(mesh)), report_dict(report));
}

Polylines optional_lines(const py::object& lines, const std::string& what) {
  return lines.is_none() ? Polylines{} : polylines_from_list(lines, what);
}

}  // namespace

void bind_operations(py::module_& m) {
  static const std::string update_doc = std::string(kUpdateDoc) + kUpdateKeywords;
  m.def(
      "check",
      [](const PyMesh& mesh, bool self_intersections, std::size_t max_listed, const std::string& units, int threads, const py::object& cancel) {
        const CallOptions call = call_options(threads, cancel, units);
        CheckParams p;
        p.self_intersections = self_intersections;
        p.max_listed = max_listed;
        p.control = call.control();
        const MeshReadLock lock(mesh);
        const CheckReport r = run_released(call, [&] { return check(*mesh.mesh, p); });
        return report_dict(report_json(r, call.units));
      },
      py::arg("mesh"), py::kw_only(), py::arg("self_intersections") = true, py::arg("max_listed") = 100,
      py::arg("units") = "m", py::arg("threads") = 0, py::arg("cancel") = py::none(),
      R"(Verifies a wireframe (`lode check`): closure, manifoldness, orientation, degenerate and duplicate
elements, self-intersections (exact; self_intersections=False skips the search), volume (model
units cubed), area, bounding box; up to max_listed offending elements per defect. Returns the
dict `lode check --report` writes; "valid" says whether it bounds a solid.)");

  m.def(
      "update",
      [](const PyMesh& mesh, const py::handle& lines, const py::kwargs& kwargs) {
        UpdateArgs a = update_args(kwargs, true);
        const Polylines polylines = polylines_from_list(lines, "update: lines");
        const MeshReadLock lock(mesh);
        UpdateResult r = run_released(a.call, [&] {
          if (!(a.reconstruct > 0)) return update(*mesh.mesh, polylines, a.params);
          // As `lode update --reconstruct L`: rebuild at facet side L first, then update.
          ReconstructParams rp;
          rp.edge = a.reconstruct;
          rp.control = a.params.control;
          return update(reconstruct(*mesh.mesh, rp).mesh, polylines, a.params);
        });
        return mesh_and_report(std::move(r.mesh), report_json(r.report, a.call.units));
      },
      py::arg("mesh"), py::arg("lines"), update_doc.c_str());

  m.def(
      "snap",
      [](const PyMesh& mesh, const py::object& points, const py::object& lines, const py::object& boundary,
         double tolerance, uint32_t rings, bool keep_left, bool clip, const std::string& units, int threads, const py::object& cancel) {
        const CallOptions call = call_options(threads, cancel, units);
        SnapInput in;
        if (!points.is_none()) in.points = points_from_array(points, "snap: points");
        in.lines = optional_lines(lines, "snap: lines");
        in.boundaries = optional_lines(boundary, "snap: boundary");
        SnapParams p;
        p.tolerance = tolerance;
        p.rings = rings;
        p.keep_left = keep_left;
        p.clip = clip;
        p.control = call.control();
        const MeshReadLock lock(mesh);
        SnapResult r = run_released(call, [&] { return snap(*mesh.mesh, in, p); });
        return mesh_and_report(std::move(r.mesh), report_json(r.report, call.units));
      },
      py::arg("mesh"), py::arg("points") = py::none(), py::arg("lines") = py::none(), py::arg("boundary") = py::none(),
      py::kw_only(), py::arg("tolerance") = -1.0, py::arg("rings") = 2, py::arg("keep_left") = false,
      py::arg("clip") = true, py::arg("units") = "m", py::arg("threads") = 0, py::arg("cancel") = py::none(),
      R"(Snaps a mesh exactly to constraint points ((n, 3), or (n, 6) with normals), lines and boundary
polylines (lists of (k, 3) arrays), then clips at the boundaries unless clip=False (`lode snap`,
Zhong et al. 2022). tolerance: d_max in model units (negative: half the mean edge length);
rings: relaxation rings around snapped vertices; keep_left: keep the left side of each boundary.
Returns (Mesh, report dict).)");

  m.def(
      "clip",
      [](const PyMesh& mesh, const py::handle& boundary, double tolerance, bool keep_left, const std::string& units, int threads,
         const py::object& cancel) {
        const CallOptions call = call_options(threads, cancel, units);
        SnapInput in;
        in.boundaries = polylines_from_list(boundary, "clip: boundary");
        SnapParams p;
        p.tolerance = tolerance;
        p.keep_left = keep_left;
        p.control = call.control();
        const MeshReadLock lock(mesh);
        SnapResult r = run_released(call, [&] { return snap(*mesh.mesh, in, p); });
        // `lode clip` refuses a boundary it could not snap (clipping would keep the wrong part).
        if (!r.report.boundaries_left.empty())
          throw ConstraintError("clip: boundary " + std::to_string(r.report.boundaries_left.front()) +
                                " lies farther than the tolerance " + std::to_string(r.report.tolerance) +
                                " from the mesh; nothing was clipped or written");
        return mesh_and_report(std::move(r.mesh), report_json(r.report, call.units));
      },
      py::arg("mesh"), py::arg("boundary"), py::kw_only(), py::arg("tolerance") = -1.0, py::arg("keep_left") = false,
      py::arg("units") = "m", py::arg("threads") = 0, py::arg("cancel") = py::none(),
      R"(Snaps boundary polylines (closed, or open from border to border) into a mesh and keeps one side
(`lode clip`): the right walking along each boundary seen from outside, or the left with
keep_left=True. tolerance: d_max, model units (negative: half the mean edge length). Raises
ConstraintError when a boundary lies farther than that. Returns (Mesh, report dict).)");

  m.def(
      "reconstruct",
      [](const PyMesh& mesh, double edge, double feature_angle, const py::object& features, int relax, const std::string& units, int threads,
         const py::object& cancel) {
        const CallOptions call = call_options(threads, cancel, units);
        ReconstructParams p;
        p.edge = edge;
        p.feature_angle_deg = feature_angle;
        p.features = optional_lines(features, "reconstruct: features");
        p.relax_iterations = relax;
        p.control = call.control();
        if (!(edge > 0)) throw InvalidInput("reconstruct: edge must be greater than 0");
        const MeshReadLock lock(mesh);
        ReconstructResult r = run_released(call, [&] { return reconstruct(*mesh.mesh, p); });
        py::dict report;
        report[py::str("edge_" + call.units)] = edge;  // the command writes its --edge first
        for (const auto& [k, v] : report_dict(report_json(r.report, call.units))) report[k] = v;
        return py::make_tuple(own(std::move(r.mesh)), report);
      },
      py::arg("mesh"), py::arg("edge"), py::kw_only(), py::arg("feature_angle") = 40.0,
      py::arg("features") = py::none(), py::arg("relax") = 4, py::arg("units") = "m", py::arg("threads") = 0, py::arg("cancel") = py::none(),
      R"(Rebuilds a wireframe into a uniform mesh of facet side edge = l_rec (model units), keeping creases
sharper than feature_angle degrees and the feature polylines given (`lode reconstruct`, Li et al.
2021 section 2.2); relax: remeshing iterations. Returns (Mesh, report dict).)");

  m.def(
      "model",
      [](const py::object& points, const py::object& lines, const py::object& boundary, double cell, double offset,
         double tolerance, int band, uint32_t leaf_points, bool snap, bool keep_left, const std::string& units, int threads,
         const py::object& cancel) {
        const CallOptions call = call_options(threads, cancel, units);
        if (points.is_none() && lines.is_none())
          throw InvalidInput("model: give points or lines (the data to interpolate)");
        ImplicitModelInput in;
        if (!points.is_none()) in.points = points_from_array(points, "model: points");
        in.lines = optional_lines(lines, "model: lines");
        in.boundaries = optional_lines(boundary, "model: boundary");
        ImplicitModelParams p;
        p.cell = cell;
        p.offset = offset;
        p.snap_tolerance = tolerance;
        p.band_half_width = band;
        p.leaf_points = leaf_points;
        p.snap = snap;
        p.keep_left = keep_left;
        p.control = call.control();
        if (!(cell > 0)) throw InvalidInput("model: cell must be greater than 0");
        ImplicitModelResult r = run_released(call, [&] { return implicit_model(in, p); });
        return mesh_and_report(std::move(r.mesh), report_json(r.report, call.units));
      },
      py::arg("points") = py::none(), py::arg("lines") = py::none(), py::arg("boundary") = py::none(), py::kw_only(),
      py::arg("cell"), py::arg("offset") = -1.0, py::arg("tolerance") = -1.0, py::arg("band") = 2,
      py::arg("leaf_points") = 40, py::arg("snap") = true, py::arg("keep_left") = false, py::arg("units") = "m", py::arg("threads") = 0,
      py::arg("cancel") = py::none(),
      R"(Builds an orebody from constraint points ((n, 3), or (n, 6) with outward normals), section loops and
lines, and boundaries by RBF interpolation (partition of unity) on a band of voxels of side cell
(model units), then snaps it to them (`lode model`, Zhong et al. 2022). offset: off-surface
constraint offset (negative: half a cell); tolerance: snap d_max (negative: two cells); band:
half width in voxels; leaf_points: octree leaf capacity. Returns (Mesh, report dict).)");

  m.def(
      "simplify",
      [](const PyMesh& mesh, std::optional<double> ratio, std::optional<std::size_t> faces,
         std::optional<double> max_error, const py::object& lock_lines, std::optional<double> lock_distance,
         double feature_angle, bool free_borders, double normal_turn, double min_quality, bool self_intersections,
         const std::string& units, int threads, const py::object& cancel) {
        const CallOptions call = call_options(threads, cancel, units);
        if (!ratio && !faces && !max_error) throw InvalidInput("simplify: give ratio or faces, and/or max_error");
        if (ratio && faces) throw InvalidInput("simplify: give ratio or faces, not both");
        if (ratio && *ratio >= 1) throw InvalidInput("simplify: ratio must be below 1");
        if (lock_lines.is_none() != !lock_distance)
          throw InvalidInput("simplify: lock_lines and lock_distance go together");
        SimplifyParams p;
        if (faces) p.target_faces = *faces;
        if (ratio) p.ratio = *ratio;
        if (max_error) p.max_error = *max_error;
        p.lock_borders = !free_borders;
        p.feature_angle_deg = feature_angle;
        p.max_normal_turn_deg = normal_turn;
        p.min_quality = min_quality;
        p.check_self_intersections = self_intersections;
        if (!lock_lines.is_none()) {
          p.lock_lines = polylines_from_list(lock_lines, "simplify: lock_lines");
          p.lock_distance = *lock_distance;
        }
        p.control = call.control();
        const MeshReadLock lock(mesh);
        auto [r, out] = run_released(call, [&] {
          SimplifyResult s = simplify(*mesh.mesh, p);
          CheckReport c = check(s.mesh);
          return std::pair{std::move(s), std::move(c)};
        });
        // The command's own fields first (its limits as given), then the report.
        py::dict report;
        const std::string len = "_" + call.units;  // the lengths' key suffix, as the command's
        if (lock_distance) report[py::str("lock_distance" + len)] = *lock_distance;
        report["ratio"] = ratio ? py::cast(*ratio) : py::none();
        report["faces"] = faces ? py::cast(*faces) : py::none();
        report[py::str("max_error_limit" + len)] = max_error ? py::cast(*max_error) : py::none();
        report["feature_angle_deg"] = feature_angle;
        for (const auto& [k, v] : report_dict(report_json(r.report, out, call.units))) report[k] = v;
        return py::make_tuple(own(std::move(r.mesh)), report);
      },
      py::arg("mesh"), py::kw_only(), py::arg("ratio") = py::none(), py::arg("faces") = py::none(),
      py::arg("max_error") = py::none(), py::arg("lock_lines") = py::none(), py::arg("lock_distance") = py::none(),
      py::arg("feature_angle") = 60.0, py::arg("free_borders") = false, py::arg("normal_turn") = 90.0,
      py::arg("min_quality") = 0.1, py::arg("self_intersections") = true, py::arg("units") = "m", py::arg("threads") = 0,
      py::arg("cancel") = py::none(),
      R"(Simplifies by quadric-error edge collapses (`lode simplify`, Li et al. 2021 section 2.5) to ratio
(output / input faces, in [0, 1)) or faces (a face count), and/or until a collapse would err more
than max_error (model units). Vertices within lock_distance (model units) of lock_lines, on
features (dihedral above feature_angle degrees) and on borders (unless free_borders) keep their
exact positions. normal_turn (degrees) and min_quality (1: equilateral) refuse bad collapses.
Returns (Mesh, report dict); the report's output_check is lode.check of the result.)");

  m.def(
      "repair",
      [](const PyMesh& mesh, double merge_tolerance, std::size_t max_hole_edges, bool fill_holes,
         bool self_intersections, const std::string& units, int threads, const py::object& cancel) {
        const CallOptions call = call_options(threads, cancel, units);
        RepairParams p;
        p.merge_tolerance = merge_tolerance;
        p.max_hole_edges = max_hole_edges;
        p.fill_holes = fill_holes;
        p.resolve_self_intersections = self_intersections;
        p.control = call.control();
        const MeshReadLock lock(mesh);
        RepairResult r = run_released(call, [&] { return repair(*mesh.mesh, p); });
        return mesh_and_report(std::move(r.mesh), report_json(r.report, call.units));
      },
      py::arg("mesh"), py::kw_only(), py::arg("merge_tolerance") = -1.0, py::arg("max_hole_edges") = 200,
      py::arg("fill_holes") = true, py::arg("self_intersections") = true, py::arg("units") = "m", py::arg("threads") = 0,
      py::arg("cancel") = py::none(),
      R"(Repairs a wireframe (`lode repair`): welds vertices closer than merge_tolerance (model units;
negative: 1e-7 of the bounding-box diagonal), drops degenerate and duplicate faces, splits
non-manifold elements, unifies face order, fills holes of up to max_hole_edges edges, resolves
self-intersections. Returns (Mesh, report dict); "valid" says whether the result is a solid.)");

  m.def(
      "section",
      [](const PyMesh& mesh, const py::object& axis, double at, std::optional<std::vector<double>> plane,
         double spacing, double offset, double step, const std::string& units, int threads, const py::object& cancel) {
        const CallOptions call = call_options(threads, cancel, units);
        SectionParams p;
        p.at = at;
        p.spacing = spacing;
        p.offset = offset;
        p.step = step;
        if (plane) {
          if (plane->size() != 6)
            throw InvalidInput("section: plane needs six numbers px,py,pz,nx,ny,nz, got " + std::to_string(plane->size()));
          const auto& v = *plane;
          p.plane = SectionPlane{{v[0], v[1], v[2]}, {v[3], v[4], v[5]}};
        } else if (!axis.is_none()) {
          const std::string a = py::str(axis);
          if (a == "x" || a == "0") p.axis = 0;
          else if (a == "y" || a == "1") p.axis = 1;
          else if (a == "z" || a == "2") p.axis = 2;
          else throw InvalidInput("section: axis must be 'x', 'y' or 'z', got '" + a + "'");
        } else {
          throw InvalidInput("section: give axis 'x'|'y'|'z' (with at) or plane (px, py, pz, nx, ny, nz)");
        }
        p.control = call.control();
        const MeshReadLock lock(mesh);
        SectionResult r = run_released(call, [&] { return section(*mesh.mesh, p); });
        return py::make_tuple(polylines_to_list(r.lines), report_dict(report_json(r.report, p, call.units)));
      },
      py::arg("mesh"), py::kw_only(), py::arg("axis") = py::none(), py::arg("at") = 0.5, py::arg("plane") = py::none(),
      py::arg("spacing") = 0.0, py::arg("offset") = 0.0, py::arg("step") = 0.0, py::arg("units") = "m", py::arg("threads") = 0,
      py::arg("cancel") = py::none(),
      R"(Cuts a mesh by planes (`lode section`): axis 'x', 'y' or 'z' at `at` (a fraction 0..1 of the mesh's
extent), or plane = (px, py, pz, nx, ny, nz) in model units; spacing > 0 adds parallel planes that
far apart. offset pushes each line within its plane along its outward normal (model units;
negative: inward); step > 0 resamples at that arc length. Returns (list of (k, 3) arrays, closed
loops ending on their first point; report dict).)");
}

}  // namespace lode::python
