// lode::implicit_model and `lode model`: RBF partition-of-unity modelling, the narrow-band
// iso-surface kernel (implicit_surface), snapping to the data; real section loops; bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <set>
#include <sstream>

#include <tbb/global_control.h>

#include "kernels/field/level_set.hpp"
#include "kernels/field/rbf_pou.hpp"
#include "lode/check.hpp"
#include "lode/error.hpp"
#include "lode/io.hpp"
#include "lode/model.hpp"
#include "support/test_support.hpp"

namespace {

using lode::ImplicitModelInput;
using lode::ImplicitModelParams;
using lode::Mesh;

constexpr double kX0 = 500000, kY0 = 7000000, kZ0 = 250;  // mine coordinates

// Distance from p to the ellipsoid (x/a)^2 + (y/b)^2 + (z/c)^2 = 1 centred at the origin:
// the closest point is e_i^2 y_i / (t + e_i^2) for the root t of sum (e_i y_i / (t + e_i^2))^2 = 1.
double ellipsoid_distance(std::array<double, 3> q, const std::array<double, 3>& e) {
  for (double& v : q) v = std::max(std::fabs(v), 1e-12);
  auto g = [&](double t) {
    double s = 0;
    for (int i = 0; i < 3; ++i) {
      const double r = e[i] * q[i] / (t + e[i] * e[i]);
      s += r * r;
    }
    return s - 1;
  };
  const double emin = std::min({e[0], e[1], e[2]});
  double lo = -emin * emin + 1e-12, hi = 1;
  while (g(hi) > 0) hi *= 2;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (g(mid) > 0 ? lo : hi) = mid;
  }
  const double t = 0.5 * (lo + hi);
  double d2 = 0;
  for (int i = 0; i < 3; ++i) {
    const double c = e[i] * e[i] * q[i] / (t + e[i] * e[i]);
    d2 += (c - q[i]) * (c - q[i]);
  }
  return std::sqrt(d2);
}

// n points on the ellipsoid (a spiral in the parameter sphere) with outward unit normals.
lode::PointSet ellipsoid_points(std::size_t n, const std::array<double, 3>& e) {
  lode::PointSet p;
  const double golden = std::numbers::pi * (3 - std::sqrt(5.0));
  for (std::size_t i = 0; i < n; ++i) {
    const double zz = 1 - 2 * (static_cast<double>(i) + 0.5) / static_cast<double>(n);
    const double r = std::sqrt(1 - zz * zz), th = golden * static_cast<double>(i);
    const double ux = r * std::cos(th), uy = r * std::sin(th), uz = zz;
    const double x = e[0] * ux, y = e[1] * uy, z = e[2] * uz;
    p.x.push_back(kX0 + x), p.y.push_back(kY0 + y), p.z.push_back(kZ0 + z);
    double nx = x / (e[0] * e[0]), ny = y / (e[1] * e[1]), nz = z / (e[2] * e[2]);
    const double l = std::sqrt(nx * nx + ny * ny + nz * nz);
    p.nx.push_back(nx / l), p.ny.push_back(ny / l), p.nz.push_back(nz / l);
  }
  return p;
}

std::set<std::array<uint64_t, 3>> vertex_keys(const Mesh& m) {
  std::set<std::array<uint64_t, 3>> keys;
  for (std::size_t v = 0; v < m.num_vertices(); ++v)
    keys.insert({std::bit_cast<uint64_t>(m.x[v]), std::bit_cast<uint64_t>(m.y[v]), std::bit_cast<uint64_t>(m.z[v])});
  return keys;
}

// Generalized winding number of a closed mesh at q (sum of signed solid angles / 4 pi).
double winding(const Mesh& m, const std::array<double, 3>& q) {
  double sum = 0;
  for (std::size_t f = 0; f < m.num_faces(); ++f) {
    double a[3], b[3], c[3];
    const uint32_t i = m.tri[3 * f], j = m.tri[3 * f + 1], k = m.tri[3 * f + 2];
    a[0] = m.x[i] - q[0], a[1] = m.y[i] - q[1], a[2] = m.z[i] - q[2];
    b[0] = m.x[j] - q[0], b[1] = m.y[j] - q[1], b[2] = m.z[j] - q[2];
    c[0] = m.x[k] - q[0], c[1] = m.y[k] - q[1], c[2] = m.z[k] - q[2];
    const double la = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]), lb = std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]),
                 lc = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    const double det = a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]);
    const double ab = a[0] * b[0] + a[1] * b[1] + a[2] * b[2], bc = b[0] * c[0] + b[1] * c[1] + b[2] * c[2],
                 ca = c[0] * a[0] + c[1] * a[1] + c[2] * a[2];
    sum += 2 * std::atan2(det, la * lb * lc + ab * lc + bc * la + ca * lb);
  }
  return sum / (4 * std::numbers::pi);
}

// ---- the narrow-band kernel on an analytic field ----

TEST(ImplicitSurface, SphereFieldGivesAClosedManifoldSphere) {
  const double r = 10, voxel = 0.5;
  const lode::kernels::FieldBatch f = [&](std::span<const double> x, std::span<const double> y, std::span<const double> z,
                                          std::span<double> out) {
    for (std::size_t i = 0; i < x.size(); ++i) out[i] = std::sqrt(x[i] * x[i] + y[i] * y[i] + z[i] * z[i]) - r;
  };
  const std::array<double, 3> origin{kX0, kY0, kZ0};
  const std::vector<std::array<double, 3>> seeds{{r, 0, 0}};  // one seed: the band must grow round the sphere
  const auto fs = lode::kernels::implicit_surface(f, seeds, origin, voxel, 2);
  Mesh m;
  m.x = fs.x, m.y = fs.y, m.z = fs.z, m.tri = fs.tri;
  ASSERT_GT(m.num_faces(), 1000u);
  const lode::CheckReport c = lode::check(m);
  EXPECT_TRUE(c.closed);
  EXPECT_TRUE(c.manifold);
  EXPECT_TRUE(c.outward);
  EXPECT_EQ(c.self_intersecting_pairs, 0u);
  EXPECT_EQ(c.components, 1u);
  double worst = 0;
  for (std::size_t v = 0; v < m.num_vertices(); ++v)
    worst = std::max(worst, std::fabs(std::hypot(m.x[v] - kX0, m.y[v] - kY0, m.z[v] - kZ0) - r));
  EXPECT_LT(worst, 0.1 * voxel);
  EXPECT_NEAR(c.volume, 4.0 / 3 * std::numbers::pi * r * r * r, 0.01 * 4.0 / 3 * std::numbers::pi * r * r * r);
  // The band is narrow: a shell, not the ball.
  EXPECT_LT(fs.active_voxels, 4 * std::numbers::pi * r * r / (voxel * voxel) * 8);
}

TEST(ImplicitSurface, SteepFieldStillGivesAClosedSurface) {
  // A field 100 times steeper than a distance: neighbours on either side of the surface are both
  // outside the band's value range, so only the sign changes can carry the band round.
  const lode::kernels::FieldBatch f = [](std::span<const double> x, std::span<const double> y, std::span<const double> z,
                                         std::span<double> out) {
    for (std::size_t i = 0; i < x.size(); ++i) out[i] = 100 * (std::sqrt(x[i] * x[i] + 4 * y[i] * y[i] + z[i] * z[i]) - 8);
  };
  const std::vector<std::array<double, 3>> seeds{{8, 0, 0}};
  const auto fs = lode::kernels::implicit_surface(f, seeds, {kX0, kY0, kZ0}, 0.5, 2);
  Mesh m;
  m.x = fs.x, m.y = fs.y, m.z = fs.z, m.tri = fs.tri;
  const lode::CheckReport c = lode::check(m);
  EXPECT_TRUE(fs.complete);
  EXPECT_TRUE(c.closed) << c.border_edges << " border edges";
  EXPECT_TRUE(c.manifold);
  EXPECT_EQ(c.components, 1u);
  EXPECT_EQ(c.self_intersecting_pairs, 0u);
  const double v = 4.0 / 3 * std::numbers::pi * 8 * 4 * 8;
  EXPECT_NEAR(c.volume, v, 0.03 * v);
}

TEST(ImplicitSurface, TwoSeparateBodiesNeedSeedsOnBoth) {
  const lode::kernels::FieldBatch f = [](std::span<const double> x, std::span<const double> y, std::span<const double> z,
                                         std::span<double> out) {
    for (std::size_t i = 0; i < x.size(); ++i)
      out[i] = std::min(std::hypot(x[i] + 20, y[i], z[i]) - 5, std::hypot(x[i] - 20, y[i], z[i]) - 5);
  };
  const std::vector<std::array<double, 3>> one{{-15, 0, 0}}, both{{-15, 0, 0}, {25, 0, 0}};
  Mesh a, b;
  auto fa = lode::kernels::implicit_surface(f, one, {0, 0, 0}, 0.5, 2);
  auto fb = lode::kernels::implicit_surface(f, both, {0, 0, 0}, 0.5, 2);
  a.x = fa.x, a.y = fa.y, a.z = fa.z, a.tri = fa.tri;
  b.x = fb.x, b.y = fb.y, b.z = fb.z, b.tri = fb.tri;
  EXPECT_EQ(lode::check(a).components, 1u);
  EXPECT_EQ(lode::check(b).components, 2u);
  EXPECT_TRUE(lode::check(b).closed);
}

// ---- the partition-of-unity field ----

TEST(RbfPou, InterpolatesItsCentresAndALinearField) {
  // Values of a linear function at scattered points: eq. 1's polynomial term reproduces it.
  std::vector<double> x, y, z, v;
  uint64_t s = 12345;
  auto rnd = [&] {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(s >> 11) / 9007199254740992.0;
  };
  for (int i = 0; i < 3000; ++i) {
    x.push_back(100 * rnd()), y.push_back(100 * rnd()), z.push_back(100 * rnd());
    v.push_back(2 * x.back() - y.back() + 0.5 * z.back() + 3);
  }
  const lode::kernels::RbfPou f(x, y, z, v);
  EXPECT_GT(f.stats().patches, 10u);
  for (int i = 0; i < 3000; i += 37) EXPECT_NEAR(f.evaluate(x[i], y[i], z[i]), v[i], 1e-6 * 100);
  for (int i = 0; i < 100; ++i) {
    const double px = 10 + 80 * rnd(), py = 10 + 80 * rnd(), pz = 10 + 80 * rnd();
    EXPECT_NEAR(f.evaluate(px, py, pz), 2 * px - py + 0.5 * pz + 3, 1e-5 * 100);
  }
}

// ---- lode::implicit_model ----

TEST(ImplicitModel, EllipsoidAtMineCoordinatesWithinOneCell) {
  const std::array<double, 3> e{120, 80, 50};
  ImplicitModelInput in;
  in.points = ellipsoid_points(3000, e);
  ImplicitModelParams p;
  p.cell = 4;
  const auto r = lode::implicit_model(in, p);
  const auto& rep = r.report;
  EXPECT_TRUE(rep.closed);
  EXPECT_TRUE(rep.manifold);
  EXPECT_EQ(rep.self_intersecting_pairs, 0u);
  EXPECT_GT(rep.patches, 20u);
  EXPECT_EQ(rep.point_snap_ratio, 1.0);
  EXPECT_TRUE(lode::check(r.mesh).outward);  // faces counter-clockwise seen from outside
  double worst = 0;
  for (std::size_t v = 0; v < r.mesh.num_vertices(); ++v)
    worst = std::max(worst, ellipsoid_distance({r.mesh.x[v] - kX0, r.mesh.y[v] - kY0, r.mesh.z[v] - kZ0}, e));
  EXPECT_LT(worst, p.cell) << "max deviation " << worst;
  // Every constraint point is a vertex at its exact coordinates.
  const auto keys = vertex_keys(r.mesh);
  std::size_t missing = 0;
  for (std::size_t i = 0; i < in.points.size(); ++i)
    missing += keys.count({std::bit_cast<uint64_t>(in.points.x[i]), std::bit_cast<uint64_t>(in.points.y[i]),
                           std::bit_cast<uint64_t>(in.points.z[i])}) == 0;
  EXPECT_EQ(missing, 0u);
  const double volume = 4.0 / 3 * std::numbers::pi * e[0] * e[1] * e[2];
  EXPECT_NEAR(rep.volume, volume, 0.03 * volume);
}

TEST(ImplicitModel, BoundaryIsSnappedAndClippedAt) {
  // A closed boundary on the ellipsoid (its section at z = 20 above the centre), counter-
  // clockwise seen from above: walking along it seen from outside, the right side is below, so
  // the cap above is clipped away (Zhong et al. 2022 section 3.5).
  const std::array<double, 3> e{120, 80, 50};
  ImplicitModelInput in;
  in.points = ellipsoid_points(3000, e);
  const double zc = 20, k = std::sqrt(1 - (zc / e[2]) * (zc / e[2]));
  in.boundaries.begin_polyline(true);
  for (int i = 0; i < 120; ++i) {
    const double t = 2 * std::numbers::pi * (i + 0.37) / 120;
    in.boundaries.add_point(kX0 + e[0] * k * std::cos(t), kY0 + e[1] * k * std::sin(t), kZ0 + zc);
  }
  ImplicitModelParams p;
  p.cell = 4;
  const auto r = lode::implicit_model(in, p);
  const auto& rep = r.report;
  EXPECT_TRUE(rep.boundaries_left.empty());
  EXPECT_GT(rep.faces_clipped, 0u);
  EXPECT_FALSE(rep.closed);  // open along the boundary
  EXPECT_TRUE(rep.manifold);
  EXPECT_EQ(rep.self_intersecting_pairs, 0u);
  double top = -INFINITY;
  for (std::size_t v = 0; v < r.mesh.num_vertices(); ++v) top = std::max(top, r.mesh.z[v] - kZ0);
  EXPECT_LT(top, zc + 0.05 * p.cell);  // nothing of the cap (up to 50) is left; the snap may bulge a little
  const auto keys = vertex_keys(r.mesh);
  for (std::size_t i = 0; i < in.boundaries.num_points(); ++i)
    EXPECT_EQ(keys.count({std::bit_cast<uint64_t>(in.boundaries.x[i]), std::bit_cast<uint64_t>(in.boundaries.y[i]),
                          std::bit_cast<uint64_t>(in.boundaries.z[i])}),
              1u)
        << "boundary point " << i;
}

TEST(ImplicitModel, LoopInsideALoopOfTheSamePlaneIsAHole) {
  // A thick tube from five horizontal sections, each an outer circle (r = 30) and an inner one
  // (r = 12), both drawn counter-clockwise: the inner loop's normals must point into the hole.
  ImplicitModelInput in;
  for (int sec = 0; sec < 5; ++sec)
    for (const double rad : {30.0, 12.0}) {
      in.lines.begin_polyline(true);
      for (int i = 0; i < 60; ++i) {
        const double t = 2 * std::numbers::pi * (i + 0.25) / 60;
        in.lines.add_point(kX0 + rad * std::cos(t), kY0 + rad * std::sin(t), kZ0 + 15.0 * sec);
      }
    }
  ImplicitModelParams p;
  p.cell = 2;
  const auto r = lode::implicit_model(in, p);
  EXPECT_EQ(r.report.loops, 10u);
  EXPECT_EQ(r.report.hole_loops, 5u);
  EXPECT_TRUE(r.report.closed && r.report.manifold);
  EXPECT_EQ(r.report.self_intersecting_pairs, 0u);
  EXPECT_TRUE(r.report.lines_left.empty());
  for (const double z : {7.5, 22.5, 37.5, 52.5}) {
    EXPECT_GT(winding(r.mesh, {kX0 + 21, kY0, kZ0 + z}), 0.5) << "in the wall at z " << z;
    EXPECT_LT(winding(r.mesh, {kX0, kY0, kZ0 + z}), 0.5) << "in the hole at z " << z;
    EXPECT_LT(winding(r.mesh, {kX0 + 40, kY0, kZ0 + z}), 0.5) << "outside at z " << z;
  }
}

TEST(ImplicitModel, DeterministicAcrossThreadCounts) {
  const std::array<double, 3> e{60, 40, 30};
  ImplicitModelInput in;
  in.points = ellipsoid_points(800, e);
  ImplicitModelParams p;
  p.cell = 3;
  Mesh one, many;
  {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
    one = lode::implicit_model(in, p).mesh;
  }
  many = lode::implicit_model(in, p).mesh;
  EXPECT_EQ(one, many);
  double worst = 0;  // a second density: 800 points about 5 m apart, cell 3
  for (std::size_t v = 0; v < many.num_vertices(); ++v)
    worst = std::max(worst, ellipsoid_distance({many.x[v] - kX0, many.y[v] - kY0, many.z[v] - kZ0}, e));
  EXPECT_LT(worst, p.cell);
}

TEST(ImplicitModel, RealSectionLoopsGiveAClosedOrebodyThroughEveryLoopVertex) {
  ImplicitModelInput in;
  in.lines = lode::io::read_polylines(lode::test::real_path("geode/closed_lines.pl"));
  ASSERT_EQ(in.lines.num_polylines(), 74u);
  ImplicitModelParams p;
  p.cell = 8;
  const auto r = lode::implicit_model(in, p);
  const auto& rep = r.report;
  EXPECT_EQ(rep.duplicate_lines, 34u);
  ASSERT_EQ(r.lines.num_polylines(), 40u);
  EXPECT_EQ(rep.loops, 40u);
  EXPECT_TRUE(rep.closed);
  EXPECT_TRUE(rep.manifold);
  EXPECT_EQ(rep.self_intersecting_pairs, 0u);
  EXPECT_GT(rep.volume, 0);
  EXPECT_TRUE(rep.lines_left.empty());
  const auto keys = vertex_keys(r.mesh);
  std::size_t missing = 0;
  for (std::size_t i = 0; i < r.lines.num_points(); ++i)
    missing += keys.count({std::bit_cast<uint64_t>(r.lines.x[i]), std::bit_cast<uint64_t>(r.lines.y[i]),
                           std::bit_cast<uint64_t>(r.lines.z[i])}) == 0;
  EXPECT_EQ(missing, 0u) << "of " << r.lines.num_points() << " loop vertices";
  // Each loop's inside is inside the orebody and its outside outside: half a metre off the
  // middle of its longest segment, in the loop's plane, on either side.
  std::size_t wrong = 0;
  for (std::size_t l = 0; l < r.lines.num_polylines(); ++l) {
    const uint32_t s0 = r.lines.start[l], e0 = r.lines.start[l + 1];
    std::array<double, 3> area{0, 0, 0};
    uint32_t longest = s0;
    double best = 0;
    for (uint32_t i = s0; i < e0; ++i) {
      const uint32_t j = i + 1 < e0 ? i + 1 : s0;
      const double ax = r.lines.x[i] - r.lines.x[s0], ay = r.lines.y[i] - r.lines.y[s0], az = r.lines.z[i] - r.lines.z[s0];
      const double bx = r.lines.x[j] - r.lines.x[s0], by = r.lines.y[j] - r.lines.y[s0], bz = r.lines.z[j] - r.lines.z[s0];
      area[0] += ay * bz - az * by, area[1] += az * bx - ax * bz, area[2] += ax * by - ay * bx;
      const double len = std::hypot(r.lines.x[j] - r.lines.x[i], r.lines.y[j] - r.lines.y[i], r.lines.z[j] - r.lines.z[i]);
      if (len > best) best = len, longest = i;
    }
    const uint32_t i = longest, j = i + 1 < e0 ? i + 1 : s0;
    const std::array<double, 3> t{r.lines.x[j] - r.lines.x[i], r.lines.y[j] - r.lines.y[i], r.lines.z[j] - r.lines.z[i]};
    std::array<double, 3> out{t[1] * area[2] - t[2] * area[1], t[2] * area[0] - t[0] * area[2], t[0] * area[1] - t[1] * area[0]};
    const double lo = std::hypot(out[0], out[1], out[2]);
    const std::array<double, 3> mid{0.5 * (r.lines.x[i] + r.lines.x[j]), 0.5 * (r.lines.y[i] + r.lines.y[j]),
                                    0.5 * (r.lines.z[i] + r.lines.z[j])};
    const double w_in = winding(r.mesh, {mid[0] - 0.5 * out[0] / lo, mid[1] - 0.5 * out[1] / lo, mid[2] - 0.5 * out[2] / lo});
    const double w_out = winding(r.mesh, {mid[0] + 0.5 * out[0] / lo, mid[1] + 0.5 * out[1] / lo, mid[2] + 0.5 * out[2] / lo});
    if (!(w_in > 0.5 && w_out < 0.5)) {
      ++wrong;
      ADD_FAILURE() << "loop " << l << ": winding inside " << w_in << ", outside " << w_out;
    }
  }
  EXPECT_EQ(wrong, 0u);
}

// ---- bad input ----

std::string message_of(const ImplicitModelInput& in, double cell = 5) {
  ImplicitModelParams p;
  p.cell = cell;
  try {
    (void)lode::implicit_model(in, p);
  } catch (const lode::InvalidInput& e) {
    return e.what();
  }
  return "no InvalidInput";
}

TEST(ImplicitModel, BadInputNamesTheElement) {
  ImplicitModelInput good;
  good.points = ellipsoid_points(200, {30, 20, 10});
  {
    auto in = good;
    in.points.y[17] = std::nan("");
    EXPECT_NE(message_of(in).find("constraint point 17"), std::string::npos) << message_of(in);
  }
  {
    auto in = good;
    in.points.nx[5] = in.points.ny[5] = in.points.nz[5] = 0;
    const std::string m = message_of(in);
    EXPECT_NE(m.find("constraint point 5"), std::string::npos) << m;
    EXPECT_NE(m.find("normal"), std::string::npos) << m;
  }
  {
    auto in = good;  // no normals and no loops: nothing says where the inside is
    in.points.nx.clear(), in.points.ny.clear(), in.points.nz.clear();
    EXPECT_NE(message_of(in).find("inside"), std::string::npos) << message_of(in);
  }
  {
    ImplicitModelInput in;  // a loop of collinear points has no plane and no inside
    in.lines.begin_polyline(true);
    for (int i = 0; i < 5; ++i) in.lines.add_point(kX0 + i, kY0 + 2 * i, kZ0);
    EXPECT_NE(message_of(in).find("line 0"), std::string::npos) << message_of(in);
  }
  {
    ImplicitModelInput in = good;
    in.lines.begin_polyline(false);
    in.lines.add_point(kX0, kY0, kZ0);
    in.lines.begin_polyline(true);
    in.lines.add_point(kX0, kY0, kZ0);
    in.lines.add_point(kX0 + 1, kY0, kZ0);
    in.lines.add_point(kX0 + 1, kY0 + 1, std::numeric_limits<double>::infinity());
    const std::string m = message_of(in);
    EXPECT_NE(m.find("line 0"), std::string::npos) << m;  // one point only
  }
  EXPECT_NE(message_of(good, 0).find("--cell"), std::string::npos);
  EXPECT_NE(message_of(good, 1e-6).find("--cell"), std::string::npos);
}

TEST(ModelCli, WritesTheModelAndItsReport) {
  lode::test::TempDir dir;
  {
    std::ofstream f(dir / "points.csv");
    f.precision(17);
    f << "x,y,z,nx,ny,nz\n";
    const auto p = ellipsoid_points(400, {40, 30, 20});
    for (std::size_t i = 0; i < p.size(); ++i)
      f << p.x[i] << "," << p.y[i] << "," << p.z[i] << "," << p.nx[i] << "," << p.ny[i] << "," << p.nz[i] << "\n";
  }
  const auto r = lode::test::run_lode({"model", "--points", (dir / "points.csv").string(), "--cell", "3", "--out",
                                       (dir / "model.ply").string(), "--report", (dir / "report.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Mesh m = lode::io::read_mesh(dir / "model.ply");
  const lode::CheckReport c = lode::check(m);
  EXPECT_TRUE(c.closed && c.manifold && c.self_intersecting_pairs == 0);
  const std::string rep = lode::test::read_text(dir / "report.json");
  for (const char* key : {"\"patches\"", "\"band_voxels\"", "\"point_snap_ratio\"", "\"max_gap_m\"", "\"timings_s\"",
                          "\"self_intersecting_pairs\""})
    EXPECT_NE(rep.find(key), std::string::npos) << key;
}

TEST(ModelCli, BadInputExitsTwoAndWritesNothing) {
  lode::test::TempDir dir;
  {
    std::ofstream f(dir / "bad.csv");
    f << "x,y,z,nx,ny,nz\n1,2,3,0,0,1\n4,5,nan,0,0,1\n";
  }
  {
    std::ofstream f(dir / "no_normals.csv");
    f << "1,2,3\n4,5,6\n7,8,1\n";
  }
  for (const char* file : {"bad.csv", "no_normals.csv"}) {
    const auto r = lode::test::run_lode({"model", "--points", (dir / file).string(), "--cell", "1", "--out",
                                         (dir / "out.obj").string(), "--report", (dir / "r.json").string()});
    EXPECT_EQ(r.exit_code, 2) << file << ": " << r.err;
    EXPECT_FALSE(r.err.empty());
    EXPECT_FALSE(std::filesystem::exists(dir / "out.obj")) << file;
    EXPECT_FALSE(std::filesystem::exists(dir / "r.json")) << file;
  }
  const auto r = lode::test::run_lode({"model", "--points", (dir / "bad.csv").string(), "--cell", "1", "--out",
                                       (dir / "out.obj").string()});
  EXPECT_NE(r.err.find("bad.csv:3"), std::string::npos) << r.err;  // the reader names file and row
}

}  // namespace
