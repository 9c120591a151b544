// Plane sections of a mesh; see lode/section.hpp. This file turns the parameters into planes,
// validates them, and gathers the kernel's lines into one polyline set.
#include "lode/section.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "engine/src/mesh_view.hpp"
#include "engine/src/stage_clock.hpp"
#include "kernels/geometry/measures.hpp"
#include "kernels/polyline/plane_section.hpp"
#include "lode/check.hpp"
#include "lode/error.hpp"

namespace lode {

using namespace kernels;

namespace {

bool finite3(const std::array<double, 3>& a) { return std::isfinite(a[0]) && std::isfinite(a[1]) && std::isfinite(a[2]); }

}  // namespace

SectionResult section(const Mesh& mesh, const SectionParams& params) {
  validate_mesh(mesh);
  if (mesh.num_faces() == 0) throw InvalidInput("mesh: no triangles");
  SectionResult res;
  SectionReport& rep = res.report;
  StageClock clock(rep.timings_s, params.control, "section");
  if (!std::isfinite(params.offset)) throw InvalidInput("section: --offset must be a finite distance");
  if (!(params.step >= 0) || !std::isfinite(params.step)) throw InvalidInput("section: --step must be >= 0");
  if (!(params.spacing >= 0) || !std::isfinite(params.spacing)) throw InvalidInput("section: --spacing must be >= 0");

  // The first plane.
  Plane first;
  const Box3 box = face_bounding_box(view(mesh));
  const std::array<double, 3> lo = box.lo, hi = box.hi;
  if (params.plane) {
    first.point = params.plane->point;
    first.normal = params.plane->normal;
    if (!finite3(first.point) || !finite3(first.normal))
      throw InvalidInput("section: --plane must be six finite numbers px,py,pz,nx,ny,nz");
    const auto& nn = first.normal;
    if (nn[0] == 0 && nn[1] == 0 && nn[2] == 0) throw InvalidInput("section: --plane: the normal is zero");
    for (int k = 0; k < 3; ++k)
      if (nn[(k + 1) % 3] == 0 && nn[(k + 2) % 3] == 0) first.axis = k;
  } else {
    if (params.axis < 0 || params.axis > 2) throw InvalidInput("section: give --axis x|y|z or --plane");
    if (!(params.at >= 0 && params.at <= 1)) throw InvalidInput("section: --at must be a fraction of the extent in [0, 1]");
    const auto k = static_cast<std::size_t>(params.axis);
    first.axis = params.axis;
    first.normal = {0, 0, 0};
    first.normal[k] = 1;
    first.point = box.centre();
    first.point[k] = lo[k] + params.at * (hi[k] - lo[k]);
    if (params.at == 1) first.point[k] = hi[k];
  }
  // The series: through the first plane, `spacing` apart, strictly inside the extent along the
  // normal (the extent of the box's corners projected on the unit normal).
  const double nlen = std::hypot(first.normal[0], first.normal[1], first.normal[2]);
  const std::array<double, 3> un{first.normal[0] / nlen, first.normal[1] / nlen, first.normal[2] / nlen};
  std::vector<Plane> planes{first};
  if (params.spacing > 0) {
    double pmin = INFINITY, pmax = -INFINITY;
    for (int c = 0; c < 8; ++c) {
      const double px = (c & 1 ? hi : lo)[0], py = (c & 2 ? hi : lo)[1], pz = (c & 4 ? hi : lo)[2];
      const double d = (px - first.point[0]) * un[0] + (py - first.point[1]) * un[1] + (pz - first.point[2]) * un[2];
      pmin = std::min(pmin, d), pmax = std::max(pmax, d);
    }
    const double kmin = std::ceil(pmin / params.spacing), kmax = std::floor(pmax / params.spacing);
    if (kmax - kmin > 100000)
      throw InvalidInput("section: --spacing " + std::to_string(params.spacing) + " gives more than 100,000 planes");
    planes.clear();
    for (double k = kmin; k <= kmax; k += 1) {
      Plane p = first;
      const double d = k * params.spacing;
      if (!(d > pmin && d < pmax)) continue;
      for (std::size_t i = 0; i < 3; ++i) p.point[i] = first.point[i] + d * un[i];
      if (first.axis >= 0) {
        const auto a = static_cast<std::size_t>(first.axis);
        p.point[a] = first.point[a] + (first.normal[a] < 0 ? -d : d);
      }
      planes.push_back(p);
    }
  }
  rep.planes = planes.size();
  clock.stage("planes", 0.1);

  SectionLines lines;
  std::size_t vanished = 0;  // loops pushed in farther than they are wide
  for (std::size_t i = 0; i < planes.size(); ++i) {
    const std::size_t before = lines.num_polylines();
    const SectionStats st = plane_section(view(mesh), planes[i], lines);
    rep.faces_cut += st.faces_cut;
    rep.branching_nodes += st.branching_nodes;
    rep.loops += st.loops;
    rep.open_lines += st.open_lines;
    if (lines.num_polylines() > before) ++rep.planes_cutting;
    if (params.offset != 0) vanished += offset_section_lines(lines, before, planes[i], params.offset);
    if (params.step > 0) resample_section_lines(lines, before, params.step);
    if (params.offset != 0 || params.step > 0) vanished += remove_spikes(lines, before);
    double d = 0;
    for (std::size_t k = 0; k < 3; ++k) d += (planes[i].point[k] - first.point[k]) * un[k];
    rep.plane_offsets.push_back(d);
    if (params.control.progress) params.control.progress("cut", 0.1 + 0.9 * static_cast<double>(i + 1) / static_cast<double>(planes.size()));
    if (params.control.cancel && params.control.cancel->load(std::memory_order_relaxed))
      throw Cancelled("section: cancelled after plane " + std::to_string(i));
  }
  clock.stage("cut", 1.0);
  if (lines.num_polylines() == 0 && vanished > 0) {
    std::ostringstream s;
    s.precision(12);
    s << "section: every line the planes cut (" << vanished << ") vanishes when pushed in by " << -params.offset
      << ": each is narrower than twice that";
    throw InvalidInput(s.str());
  }
  if (lines.num_polylines() == 0) {
    std::ostringstream s;
    s.precision(12);
    s << "section: no plane cuts the mesh (" << planes.size() << " plane(s) tried; the first through (" << first.point[0]
      << ", " << first.point[1] << ", " << first.point[2] << ") with normal (" << first.normal[0] << ", " << first.normal[1]
      << ", " << first.normal[2] << "))";
    throw InvalidInput(s.str());
  }
  res.lines.x = std::move(lines.x);
  res.lines.y = std::move(lines.y);
  res.lines.z = std::move(lines.z);
  res.lines.start = std::move(lines.start);
  res.lines.closed = std::move(lines.closed);
  rep.polylines = res.lines.num_polylines();
  rep.vanished = vanished;
  rep.points = res.lines.num_points();
  clock.finish();
  return res;
}

}  // namespace lode
