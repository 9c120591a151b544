// `lode model`: RBF (partition of unity) field of the constraints, narrow-band iso-surface,
// snapping; see lode/model.hpp.
#include "lode/model.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <unordered_map>

#include "engine/src/mesh_view.hpp"
#include "engine/src/stage_clock.hpp"
#include "kernels/field/level_set.hpp"
#include "kernels/field/rbf_pou.hpp"
#include "kernels/polyline/dedupe.hpp"
#include "lode/check.hpp"
#include "lode/error.hpp"
#include "lode/snap.hpp"

namespace lode {

using namespace kernels;

namespace {

using V3 = std::array<double, 3>;

V3 sub(const V3& a, const V3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
V3 cross(const V3& a, const V3& b) { return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; }
double dot(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double norm(const V3& a) { return std::sqrt(dot(a, a)); }

bool finite3(double x, double y, double z) { return std::isfinite(x) && std::isfinite(y) && std::isfinite(z); }

void validate_polylines(const Polylines& p, const std::string& what) {
  const std::size_t n = p.num_polylines();
  if (n == 0 && p.num_points() == 0) return;
  if (p.start.size() != n + 1 || p.start.front() != 0 || p.start.back() != p.num_points() || p.y.size() != p.x.size() ||
      p.z.size() != p.x.size())
    throw InvalidInput(what + "s: the polyline arrays are inconsistent (start, closed and x/y/z sizes)");
  for (std::size_t l = 0; l < n; ++l) {
    if (p.start[l + 1] < p.start[l]) throw InvalidInput(what + " " + std::to_string(l) + ": start offsets decrease");
    const std::size_t k = p.size(l);
    if (k < (p.closed[l] ? 3u : 2u))
      throw InvalidInput(what + " " + std::to_string(l) + ": " + std::to_string(k) + " point(s); a" +
                         (p.closed[l] ? " closed loop needs 3" : "n open line needs 2"));
    for (uint32_t i = p.start[l]; i < p.start[l + 1]; ++i)
      if (!finite3(p.x[i], p.y[i], p.z[i]))
        throw InvalidInput(what + " " + std::to_string(l) + ", point " + std::to_string(i - p.start[l]) +
                           ": coordinate is not a finite number");
  }
}

// Samples of polyline l: its points and extra points so no gap exceeds `step`, thinned so no two
// consecutive samples are closer than `gap`.
std::vector<V3> samples(const Polylines& p, std::size_t l, double step, double gap) {
  const uint32_t s = p.start[l], e = p.start[l + 1];
  const bool closed = p.closed[l] != 0;
  std::vector<V3> dense;
  const uint32_t segs = closed ? e - s : e - s - 1;
  for (uint32_t k = 0; k < segs; ++k) {
    const uint32_t a = s + k, b = s + (k + 1) % (e - s);
    const V3 pa{p.x[a], p.y[a], p.z[a]}, pb{p.x[b], p.y[b], p.z[b]};
    dense.push_back(pa);
    const double len = norm(sub(pb, pa));
    const int extra = static_cast<int>(std::ceil(len / step)) - 1;
    for (int i = 1; i <= extra; ++i) {
      const double t = static_cast<double>(i) / (extra + 1);
      dense.push_back({pa[0] + t * (pb[0] - pa[0]), pa[1] + t * (pb[1] - pa[1]), pa[2] + t * (pb[2] - pa[2])});
    }
  }
  if (!closed) dense.push_back({p.x[e - 1], p.y[e - 1], p.z[e - 1]});
  std::vector<V3> out;
  for (std::size_t i = 0; i < dense.size(); ++i) {
    const bool last_open = !closed && i + 1 == dense.size();
    if (!out.empty() && norm(sub(dense[i], out.back())) < gap) {
      if (last_open) out.back() = dense[i];  // an open line keeps its end point
      continue;
    }
    out.push_back(dense[i]);
  }
  if (closed) {
    while (out.size() > 3 && norm(sub(out.back(), out.front())) < gap) out.pop_back();
  }
  return out;
}

// Vector area of a closed polyline (its plane normal times twice its area, oriented by its
// direction: counter-clockwise seen from the tip).
V3 vector_area(const Polylines& p, std::size_t l) {
  const uint32_t s = p.start[l], e = p.start[l + 1];
  const V3 o{p.x[s], p.y[s], p.z[s]};
  V3 a{0, 0, 0};
  for (uint32_t i = s; i < e; ++i) {
    const uint32_t j = i + 1 < e ? i + 1 : s;
    const V3 c = cross(sub({p.x[i], p.y[i], p.z[i]}, o), sub({p.x[j], p.y[j], p.z[j]}, o));
    a[0] += c[0], a[1] += c[1], a[2] += c[2];
  }
  return {0.5 * a[0], 0.5 * a[1], 0.5 * a[2]};
}

// Whether q lies inside closed polyline l, projected along its plane normal n (even-odd rule).
bool inside_loop(const Polylines& p, std::size_t l, const V3& n, const V3& q) {
  // A 2D frame (u, v) of the plane.
  const V3 helper = std::fabs(n[0]) < 0.9 ? V3{1, 0, 0} : V3{0, 1, 0};
  V3 u = cross(n, helper);
  const double lu = norm(u);
  u = {u[0] / lu, u[1] / lu, u[2] / lu};
  const V3 v = cross(n, u);
  const uint32_t s = p.start[l], e = p.start[l + 1];
  const V3 o{p.x[s], p.y[s], p.z[s]};
  const V3 dq = sub(q, o);
  const double qu = dot(dq, u), qv = dot(dq, v);
  bool in = false;
  for (uint32_t i = s; i < e; ++i) {
    const uint32_t j = i + 1 < e ? i + 1 : s;
    const V3 a = sub({p.x[i], p.y[i], p.z[i]}, o), b = sub({p.x[j], p.y[j], p.z[j]}, o);
    const double au = dot(a, u), av = dot(a, v), bu = dot(b, u), bv = dot(b, v);
    if ((av > qv) != (bv > qv)) {
      const double xu = au + (qv - av) * (bu - au) / (bv - av);
      if (qu < xu) in = !in;
    }
  }
  return in;
}

struct KeyHash {
  std::size_t operator()(const std::array<int64_t, 3>& k) const noexcept {
    return static_cast<std::size_t>(static_cast<uint64_t>(k[0]) * 0x9E3779B97F4A7C15ull ^
                                    static_cast<uint64_t>(k[1]) * 0xC2B2AE3D27D4EB4Full ^ static_cast<uint64_t>(k[2]));
  }
};

}  // namespace

ImplicitModelResult implicit_model(const ImplicitModelInput& in, const ImplicitModelParams& p) {
  if (!(p.cell > 0) || !std::isfinite(p.cell)) throw InvalidInput("model: --cell must be a positive length");
  if (std::isnan(p.offset) || !std::isfinite(p.offset)) throw InvalidInput("model: --offset must be a finite length");
  if (p.band_half_width < 1 || p.band_half_width > 16) throw InvalidInput("model: the band half width must be 1..16 voxels");
  ImplicitModelResult res;
  ImplicitModelReport& rep = res.report;
  StageClock clock(rep.timings_s, p.control, "model");
  rep.cell = p.cell;
  rep.offset = p.offset > 0 ? p.offset : 0.5 * p.cell;
  const double delta = rep.offset;

  // 1. Validation.
  const PointSet& pts = in.points;
  if (pts.y.size() != pts.size() || pts.z.size() != pts.size())
    throw InvalidInput("model: the point arrays x, y, z differ in size");
  const bool normals = pts.has_normals();
  if (normals && (pts.nx.size() != pts.size() || pts.ny.size() != pts.size() || pts.nz.size() != pts.size()))
    throw InvalidInput("model: the points have normals, but not one per point");
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!finite3(pts.x[i], pts.y[i], pts.z[i]))
      throw InvalidInput("constraint point " + std::to_string(i) + ": coordinate is not a finite number");
    if (normals) {
      if (!finite3(pts.nx[i], pts.ny[i], pts.nz[i]))
        throw InvalidInput("constraint point " + std::to_string(i) + ": normal is not finite");
      if (std::hypot(pts.nx[i], pts.ny[i], pts.nz[i]) < 1e-12)
        throw InvalidInput("constraint point " + std::to_string(i) + ": normal has zero length");
    }
  }
  validate_polylines(in.lines, "line");
  validate_polylines(in.boundaries, "boundary");
  rep.points = pts.size();
  rep.points_with_normals = normals ? pts.size() : 0;
  rep.lines = in.lines.num_polylines();
  rep.boundaries = in.boundaries.num_polylines();
  if (pts.size() + rep.lines + rep.boundaries == 0) throw InvalidInput("model: no constraint points, lines or boundaries");

  // 2. Duplicate lines out (repeated consecutive points first, so equal lines compare equal).
  Polylines lines;
  std::vector<uint32_t> line_source;
  if (rep.lines > 0) {
    const RepeatsResult rr = remove_repeats(make_control_polylines(view(in.lines)), 0.0);
    if (!rr.degenerate.empty())
      throw InvalidInput("line " + std::to_string(rr.degenerate.front()) + ": too few distinct points");
    rep.repeated_points_removed = rr.points_removed;
    const DedupeResult dd = remove_duplicate_polylines(rr.lines);
    rep.duplicate_lines = dd.duplicates.size();
    for (std::size_t l = 0; l < dd.lines.num_polylines(); ++l) {
      lines.begin_polyline(dd.lines.closed[l] != 0);
      for (uint32_t i = dd.lines.start[l]; i < dd.lines.start[l + 1]; ++i) lines.add_point(dd.lines.x[i], dd.lines.y[i], dd.lines.z[i]);
      line_source.push_back(dd.lines.source[l]);
    }
  }

  // 3. The local frame (bounding-box centre) and the size check.
  V3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  auto grow = [&](double x, double y, double z) {
    lo = {std::min(lo[0], x), std::min(lo[1], y), std::min(lo[2], z)};
    hi = {std::max(hi[0], x), std::max(hi[1], y), std::max(hi[2], z)};
  };
  for (std::size_t i = 0; i < pts.size(); ++i) grow(pts.x[i], pts.y[i], pts.z[i]);
  for (std::size_t i = 0; i < lines.num_points(); ++i) grow(lines.x[i], lines.y[i], lines.z[i]);
  for (std::size_t i = 0; i < in.boundaries.num_points(); ++i) grow(in.boundaries.x[i], in.boundaries.y[i], in.boundaries.z[i]);
  const V3 origin{0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])};
  const double diag = norm(sub(hi, lo));
  if (diag / p.cell > 20000) throw InvalidInput("model: --cell is too small for the data: more than 20000 cells across");

  // 4. Constraints, in the local frame: on-surface points (value 0) first, then the offsets.
  std::vector<double> zx, zy, zz;           // value 0
  std::vector<double> ox, oy, oz, ov;       // +-delta
  auto on = [&](const V3& q) { zx.push_back(q[0] - origin[0]), zy.push_back(q[1] - origin[1]), zz.push_back(q[2] - origin[2]); };
  auto off = [&](const V3& q, const V3& n) {
    for (const double sgn : {1.0, -1.0}) {
      ox.push_back(q[0] + sgn * delta * n[0] - origin[0]);
      oy.push_back(q[1] + sgn * delta * n[1] - origin[1]);
      oz.push_back(q[2] + sgn * delta * n[2] - origin[2]);
      ov.push_back(sgn * delta);
    }
  };
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const V3 q{pts.x[i], pts.y[i], pts.z[i]};
    on(q);
    if (normals) {
      const double l = std::hypot(pts.nx[i], pts.ny[i], pts.nz[i]);
      off(q, {pts.nx[i] / l, pts.ny[i] / l, pts.nz[i] / l});
    }
  }
  const double step = p.cell, gap = 0.5 * p.cell;
  // Loops: plane normals from their vector areas, holes from containment in the same plane.
  std::vector<V3> plane(lines.num_polylines(), V3{0, 0, 0});
  for (std::size_t l = 0; l < lines.num_polylines(); ++l) {
    if (!lines.closed[l]) {
      ++rep.open_lines;
      continue;
    }
    ++rep.loops;
    const V3 a = vector_area(lines, l);
    double len = 0;
    for (uint32_t i = lines.start[l]; i < lines.start[l + 1]; ++i) {
      const uint32_t j = i + 1 < lines.start[l + 1] ? i + 1 : lines.start[l];
      len += std::hypot(lines.x[j] - lines.x[i], lines.y[j] - lines.y[i], lines.z[j] - lines.z[i]);
    }
    const double area = norm(a);
    if (!(area > 1e-9 * len * len))
      throw InvalidInput("line " + std::to_string(line_source[l]) + ": closed loop encloses no area (its normal cannot be derived)");
    plane[l] = {a[0] / area, a[1] / area, a[2] / area};
  }
  for (std::size_t l = 0; l < lines.num_polylines(); ++l) {
    const std::vector<V3> s = samples(lines, l, step, gap);
    for (const V3& q : s) on(q);
    if (!lines.closed[l] || s.size() < 3) continue;
    const V3& n = plane[l];
    const V3 q0{lines.x[lines.start[l]], lines.y[lines.start[l]], lines.z[lines.start[l]]};
    int containing = 0;
    for (std::size_t k = 0; k < lines.num_polylines(); ++k) {
      if (k == l || !lines.closed[k] || std::fabs(dot(plane[k], n)) < 0.999) continue;
      const V3 r0{lines.x[lines.start[k]], lines.y[lines.start[k]], lines.z[lines.start[k]]};
      if (std::fabs(dot(sub(q0, r0), plane[k])) > 0.01 * p.cell) continue;
      if (inside_loop(lines, k, plane[k], q0)) ++containing;
    }
    const double flip = containing % 2 == 1 ? -1.0 : 1.0;
    if (flip < 0) ++rep.hole_loops;
    for (std::size_t i = 0; i < s.size(); ++i) {
      const V3 t = sub(s[(i + 1) % s.size()], s[(i + s.size() - 1) % s.size()]);
      V3 m = cross(t, n);
      const double lm = norm(m);
      if (!(lm > 0)) continue;
      off(s[i], {flip * m[0] / lm, flip * m[1] / lm, flip * m[2] / lm});
    }
  }
  for (std::size_t l = 0; l < in.boundaries.num_polylines(); ++l)
    for (const V3& q : samples(in.boundaries, l, step, gap)) on(q);
  if (ox.empty())
    throw InvalidInput("model: nothing says where the inside is: give points with normals or closed section loops");

  // Centres closer than a fifth of a cell to an earlier one are merged into it (the fit needs
  // distinct centres; value-0 constraints come first and win).
  std::vector<double> cx, cy, cz, cv;
  {
    const double h = 0.2 * p.cell;
    std::unordered_map<std::array<int64_t, 3>, std::vector<uint32_t>, KeyHash> grid;
    auto try_add = [&](double x, double y, double z, double v) {
      const std::array<int64_t, 3> key{static_cast<int64_t>(std::floor(x / h)), static_cast<int64_t>(std::floor(y / h)),
                                       static_cast<int64_t>(std::floor(z / h))};
      for (int64_t dx = -1; dx <= 1; ++dx)
        for (int64_t dy = -1; dy <= 1; ++dy)
          for (int64_t dz = -1; dz <= 1; ++dz) {
            const auto it = grid.find({key[0] + dx, key[1] + dy, key[2] + dz});
            if (it == grid.end()) continue;
            for (uint32_t c : it->second)
              if (std::hypot(cx[c] - x, cy[c] - y, cz[c] - z) < h) {
                ++rep.constraints_merged;
                return false;
              }
          }
      grid[key].push_back(static_cast<uint32_t>(cx.size()));
      cx.push_back(x), cy.push_back(y), cz.push_back(z), cv.push_back(v);
      return true;
    };
    for (std::size_t i = 0; i < zx.size(); ++i)
      if (try_add(zx[i], zy[i], zz[i], 0.0)) ++rep.constraints_on_surface;
    for (std::size_t i = 0; i < ox.size(); ++i)
      if (try_add(ox[i], oy[i], oz[i], ov[i])) ++rep.constraints_off_surface;
  }
  clock.stage("constraints", 0.05);

  // 5. The partition-of-unity fit.
  RbfPouParams rp;
  rp.leaf_points = p.leaf_points, rp.min_points = p.min_points, rp.max_points = p.max_points, rp.overlap = p.overlap;
  rp.margin = std::max(0.0, p.patch_margin_cells) * p.cell;
  const RbfPou field(cx, cy, cz, cv, rp);
  const RbfPouStats& st = field.stats();
  rep.patches = st.patches, rep.octree_leaves = st.octree_leaves, rep.grown_patches = st.grown_patches;
  rep.strided_patches = st.strided_patches, rep.largest_patch = st.largest_patch, rep.mean_patch = st.mean_patch;
  rep.lu_fallbacks = st.lu_fallbacks;
  clock.stage("fit", 0.3);

  // 6. Narrow band grown from the on-surface constraints, iso-surface.
  std::vector<std::array<double, 3>> seeds;
  seeds.reserve(rep.constraints_on_surface);
  for (std::size_t i = 0; i < cx.size(); ++i)
    if (cv[i] == 0.0) seeds.push_back({cx[i], cy[i], cz[i]});
  // The band's size is not known ahead (it grows until it holds the surface): no fraction to
  // report, but each batch of field values polls the cancel flag (8 s at a 4 m cell here).
  kernels::Checkpoint stop = clock.checkpoint("isosurface", 0.6);
  stop.progress = nullptr;
  const FieldBatch batch = [&field, &stop](std::span<const double> x, std::span<const double> y,
                                           std::span<const double> z, std::span<double> out) {
    stop.poll("field evaluation");
    field.evaluate(x, y, z, out);
  };
  FieldSurface fs = implicit_surface(batch, seeds, origin, p.cell, p.band_half_width, p.max_band_voxels);
  rep.band_voxels = fs.active_voxels;
  rep.band_complete = fs.complete;
  rep.timings_s.emplace_back("band.evaluate", fs.distance_s);
  rep.timings_s.emplace_back("band.extract", fs.extract_s);
  Mesh m;
  m.x = std::move(fs.x), m.y = std::move(fs.y), m.z = std::move(fs.z), m.tri = std::move(fs.tri);
  rep.isosurface_vertices = m.num_vertices();
  rep.isosurface_faces = m.num_faces();
  if (m.num_faces() == 0) throw InvalidInput("model: the field has no zero level near the data at this --cell");
  clock.stage("isosurface", 0.6);

  // 7. Snap to the data.
  if (p.snap) {
    SnapInput si;
    si.points.x = pts.x, si.points.y = pts.y, si.points.z = pts.z;
    si.lines = lines;
    si.boundaries = in.boundaries;
    SnapParams sp;
    sp.tolerance = p.snap_tolerance > 0 ? p.snap_tolerance : 2 * p.cell;
    sp.clip = true;
    sp.keep_left = p.keep_left;
    sp.drop_conflicting = true;
    sp.snap_fraction = p.snap_fraction;
    sp.control = p.control;
    SnapResult sr = snap(m, si, sp);
    const SnapReport& s = sr.report;
    rep.snapped = true;
    rep.snap_tolerance = s.tolerance;
    rep.point_snap_ratio = s.point_snap_ratio, rep.line_snap_ratio = s.line_snap_ratio;
    rep.max_gap = s.max_gap, rep.max_gap_left = s.max_gap_left;
    rep.points_left = s.points_left, rep.boundaries_left = s.boundaries_left;
    for (uint32_t l : s.lines_left) rep.lines_left.push_back(l);
    rep.faces_clipped = s.faces_clipped;
    for (const auto& t : s.timings_s)
      if (t.first != "total") rep.timings_s.push_back({"snap." + t.first, t.second});
    m = std::move(sr.mesh);
    clock.stage("snap", 0.85);
  }

  // 8. What came out.
  const CheckReport c = check(m);
  rep.closed = c.closed, rep.manifold = c.manifold, rep.self_intersecting_pairs = c.self_intersecting_pairs;
  rep.volume = c.volume, rep.area = c.area;
  rep.output_vertices = m.num_vertices(), rep.output_faces = m.num_faces();
  clock.stage("check", 1.0);
  clock.finish();
  res.mesh = std::move(m);
  res.lines = std::move(lines);
  return res;
}

}  // namespace lode
