// Control polyline preprocessing (kernels/polyline): repeated points, duplicate polylines (also
// on the real GOCAD file), Douglas-Peucker within tolerance keeping key nodes, resampling at
// d_sam, crossings as shared nodes (X, touch, self, tiny angle, triple, at mine coordinates), a
// brute-force check of the crossing search, degenerate input, and determinism across threads.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <cstdio>
#include <map>
#include <numbers>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "kernels/polyline/crossings.hpp"
#include "kernels/polyline/dedupe.hpp"
#include "kernels/polyline/preprocess.hpp"
#include "kernels/polyline/resample.hpp"
#include "kernels/polyline/simplify.hpp"
#include "support/test_support.hpp"

using namespace lode::kernels;

namespace {

constexpr double kX0 = 500000, kY0 = 7000000, kZ0 = 300;

struct P3 {
  double x, y, z;
};

// A polyline set being built by a test.
struct Lines {
  std::vector<double> x, y, z;
  std::vector<uint32_t> start{0};
  std::vector<uint8_t> closed;

  Lines& add(const std::vector<P3>& pts, bool is_closed = false) {
    for (const P3& p : pts) x.push_back(p.x), y.push_back(p.y), z.push_back(p.z);
    start.push_back(static_cast<uint32_t>(x.size()));
    closed.push_back(is_closed ? 1 : 0);
    return *this;
  }
  [[nodiscard]] PolylinesView view() const { return {x, y, z, start, closed}; }
};

// Mine-coordinate point from local offsets.
P3 at(double dx, double dy, double dz = 0) { return {kX0 + dx, kY0 + dy, kZ0 + dz}; }

std::vector<P3> points_of(const ControlPolylines& c, std::size_t i) {
  std::vector<P3> out;
  for (uint32_t k = c.start[i]; k < c.start[i + 1]; ++k) out.push_back({c.x[k], c.y[k], c.z[k]});
  return out;
}
std::vector<P3> points_of(const Lines& l, std::size_t i) {
  std::vector<P3> out;
  for (uint32_t k = l.start[i]; k < l.start[i + 1]; ++k) out.push_back({l.x[k], l.y[k], l.z[k]});
  return out;
}
bool same_bits(const P3& a, const P3& b) { return a.x == b.x && a.y == b.y && a.z == b.z; }

// Reference point-segment distance in long double, relative to the segment start.
long double dist_point_segment(const P3& p, const P3& a, const P3& b) {
  using L = long double;
  const L ux = L(b.x) - a.x, uy = L(b.y) - a.y, uz = L(b.z) - a.z;
  const L px = L(p.x) - a.x, py = L(p.y) - a.y, pz = L(p.z) - a.z;
  const long double l2 = ux * ux + uy * uy + uz * uz;
  long double t = l2 > 0 ? (px * ux + py * uy + pz * uz) / l2 : 0;
  t = std::clamp<long double>(t, 0, 1);
  const long double dx = px - t * ux, dy = py - t * uy, dz = pz - t * uz;
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

long double dist_point_polyline(const P3& p, const std::vector<P3>& line, bool closed) {
  long double best = INFINITY;
  if (line.size() == 1) return dist_point_segment(p, line[0], line[0]);
  for (std::size_t i = 0; i + 1 < line.size(); ++i) best = std::min(best, dist_point_segment(p, line[i], line[i + 1]));
  if (closed) best = std::min(best, dist_point_segment(p, line.back(), line.front()));
  return best;
}

// Reference segment-segment distance: the distance from a point moving along one segment to the
// other is convex in the parameter, so a golden-section search finds its minimum.
long double dist_segments(const P3& a0, const P3& a1, const P3& b0, const P3& b1) {
  auto f = [&](long double s) {
    using L = long double;
    const P3 p{a0.x + static_cast<double>(s * (L(a1.x) - a0.x)), a0.y + static_cast<double>(s * (L(a1.y) - a0.y)),
               a0.z + static_cast<double>(s * (L(a1.z) - a0.z))};
    return dist_point_segment(p, b0, b1);
  };
  long double lo = 0, hi = 1;
  const long double g = (std::sqrt(5.0L) - 1) / 2;
  for (int i = 0; i < 200; ++i) {
    const long double m1 = hi - g * (hi - lo), m2 = lo + g * (hi - lo);
    if (f(m1) < f(m2)) {
      hi = m2;
    } else {
      lo = m1;
    }
  }
  return std::min({f(lo), f(0), f(1), dist_point_segment(b0, a0, a1), dist_point_segment(b1, a0, a1)});
}

// True when every point of `sub` appears in `full` in the same order with the same bits
// (cyclically for closed polylines).
bool is_ordered_subset(const std::vector<P3>& sub, const std::vector<P3>& full, bool closed) {
  if (sub.empty()) return true;
  std::vector<std::size_t> starts;
  for (std::size_t s = 0; s < full.size(); ++s)
    if (same_bits(full[s], sub[0])) starts.push_back(s);
  for (const std::size_t s : starts) {
    std::size_t j = 0;
    for (std::size_t k = 0; k < full.size() && j < sub.size(); ++k) {
      const std::size_t idx = closed ? (s + k) % full.size() : s + k;
      if (idx >= full.size()) break;
      if (same_bits(full[idx], sub[j])) ++j;
    }
    if (j == sub.size()) return true;
  }
  return false;
}

// Tiny GOCAD PLine reader for the test data only: VRTX/PVRTX id x y z, SEG a b, ILINE starts a
// part; a part is closed when a SEG joins its last vertex back to its first.
Lines read_gocad_pline(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  struct Part {
    std::vector<P3> pts;
    std::vector<long> ids;
    std::vector<std::pair<long, long>> segs;
  };
  std::vector<Part> parts;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string tag;
    ss >> tag;
    if (tag == "ILINE") {
      parts.emplace_back();
    } else if (tag == "VRTX" || tag == "PVRTX") {
      if (parts.empty()) parts.emplace_back();
      long id;
      P3 p;
      ss >> id >> p.x >> p.y >> p.z;
      parts.back().ids.push_back(id);
      parts.back().pts.push_back(p);
    } else if (tag == "SEG") {
      long a, b;
      ss >> a >> b;
      if (!parts.empty()) parts.back().segs.emplace_back(a, b);
    }
  }
  Lines out;
  for (const Part& part : parts) {
    if (part.pts.empty()) continue;
    bool closed = false;
    for (const auto& [a, b] : part.segs)
      if (a == part.ids.back() && b == part.ids.front()) closed = true;
    out.add(part.pts, closed);
  }
  return out;
}

ControlPolylines control(const Lines& l) { return make_control_polylines(l.view()); }

// Points of polyline i with node id `node`.
std::size_t count_node(const ControlPolylines& c, std::size_t i, uint32_t node) {
  std::size_t n = 0;
  for (uint32_t k = c.start[i]; k < c.start[i + 1]; ++k) n += c.node[k] == node;
  return n;
}

std::vector<P3> straight(const P3& a, const P3& b, int pieces) {
  std::vector<P3> out;
  for (int i = 0; i <= pieces; ++i) {
    const double t = static_cast<double>(i) / pieces;
    out.push_back({a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t, a.z + (b.z - a.z) * t});
  }
  return out;
}

}  // namespace

// ---------------------------------------------------------------- repeated points

TEST(RemoveRepeats, DropsExactConsecutiveRepeatsAndClosingPoint) {
  Lines l;
  l.add({at(0, 0), at(0, 0), at(1, 0), at(1, 0), at(1, 0), at(2, 1)});
  l.add({at(0, 5), at(1, 5), at(1, 6), at(0, 5)}, true);  // closed, last repeats the first
  const RepeatsResult r = remove_repeats(control(l));
  ASSERT_EQ(r.lines.num_polylines(), 2u);
  EXPECT_EQ(r.points_removed, 4u);
  EXPECT_TRUE(r.degenerate.empty());
  EXPECT_EQ(points_of(r.lines, 0).size(), 3u);
  EXPECT_EQ(points_of(r.lines, 1).size(), 3u);
  // End points stay key nodes.
  EXPECT_EQ(r.lines.key[0], 1);
  EXPECT_EQ(r.lines.key[2], 1);
  EXPECT_EQ(r.lines.key_kind[0], kKeyEnd);
}

TEST(RemoveRepeats, ToleranceKeepsTheDrawnEndPoint) {
  Lines l;
  l.add({at(0, 0), at(0.0004, 0), at(1, 0), at(2, 0), at(2.9996, 0), at(3, 0)});
  const ControlPolylines in = control(l);
  const RepeatsResult exact = remove_repeats(in, 0.0);
  EXPECT_EQ(exact.points_removed, 0u);  // close, but not equal
  const RepeatsResult r = remove_repeats(in, 0.001);
  EXPECT_EQ(r.points_removed, 2u);
  const std::vector<P3> pts = points_of(r.lines, 0);
  ASSERT_EQ(pts.size(), 4u);
  EXPECT_TRUE(same_bits(pts.front(), at(0, 0)));
  EXPECT_TRUE(same_bits(pts.back(), at(3, 0)));  // the drawn end, not the point before it
}

TEST(RemoveRepeats, DropsDegeneratePolylines) {
  Lines l;
  l.add({at(1, 1), at(1, 1), at(1, 1)});          // all one point
  l.add({at(0, 0), at(1, 0), at(0, 0)}, true);    // closed with two distinct points
  l.add({at(0, 0), at(5, 5)});                    // fine
  l.add({});                                      // empty
  l.add({at(7, 7)});                              // a single point
  const RepeatsResult r = remove_repeats(control(l));
  EXPECT_EQ(r.lines.num_polylines(), 1u);
  EXPECT_EQ(r.degenerate, (std::vector<uint32_t>{0, 1, 3, 4}));
  EXPECT_EQ(r.lines.source, (std::vector<uint32_t>{2}));
}

// ---------------------------------------------------------------- duplicate polylines

TEST(RemoveDuplicates, ForwardReversedAndCyclicShifts) {
  const std::vector<P3> open{at(0, 0), at(1, 0, 1), at(2, 1), at(3, 3)};
  std::vector<P3> open_rev(open.rbegin(), open.rend());
  const std::vector<P3> loop{at(0, 0), at(4, 0), at(4, 3, 1), at(2, 5), at(0, 3)};
  std::vector<P3> shifted, shifted_rev;
  for (std::size_t k = 0; k < loop.size(); ++k) shifted.push_back(loop[(k + 2) % loop.size()]);
  for (std::size_t k = 0; k < loop.size(); ++k) shifted_rev.push_back(loop[(loop.size() + 3 - k) % loop.size()]);
  std::vector<P3> nearly = loop;
  nearly[2].x = std::nextafter(nearly[2].x, 1e9);  // one ulp off: not a duplicate

  Lines l;
  l.add(open);               // 0
  l.add(loop, true);         // 1
  l.add(open);               // 2: same as 0
  l.add(open_rev);           // 3: 0 reversed
  l.add(shifted, true);      // 4: 1 shifted
  l.add(shifted_rev, true);  // 5: 1 reversed and shifted
  l.add(nearly, true);       // 6: different
  l.add(loop, false);        // 7: same points as 1 but open: different
  l.add(loop, true);         // 8: same as 1
  const DedupeResult r = remove_duplicate_polylines(control(l));
  EXPECT_EQ(r.lines.source, (std::vector<uint32_t>{0, 1, 6, 7}));
  ASSERT_EQ(r.duplicates.size(), 5u);
  const std::vector<std::pair<uint32_t, uint32_t>> want{{2, 0}, {3, 0}, {4, 1}, {5, 1}, {8, 1}};
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(r.duplicates[i].removed, want[i].first);
    EXPECT_EQ(r.duplicates[i].kept, want[i].second);
  }
  // The first occurrence is kept as it was.
  EXPECT_EQ(points_of(r.lines, 1).size(), loop.size());
  EXPECT_TRUE(same_bits(points_of(r.lines, 1)[0], loop[0]));
}

TEST(RemoveDuplicates, PalindromesAndRepeatedPatternsInLoops) {
  // A loop whose points repeat a pattern (a square visited twice is not simple, but must not
  // confuse the least-rotation scan) and an open palindrome.
  const std::vector<P3> pattern{at(0, 0), at(1, 0), at(0, 0), at(1, 0), at(0, 1)};
  std::vector<P3> pattern_shift;
  for (std::size_t k = 0; k < pattern.size(); ++k) pattern_shift.push_back(pattern[(k + 3) % pattern.size()]);
  const std::vector<P3> pal{at(0, 0), at(1, 1), at(0, 0)};
  Lines l;
  l.add(pattern, true).add(pattern_shift, true).add(pal).add(pal);
  const DedupeResult r = remove_duplicate_polylines(control(l));
  EXPECT_EQ(r.lines.source, (std::vector<uint32_t>{0, 2}));
}

TEST(RemoveDuplicates, RealGocadFile74LoopsIn34DuplicatesOut40) {
  const Lines l = read_gocad_pline(lode::test::real_path("geode/closed_lines.pl").string());
  ASSERT_EQ(l.closed.size(), 74u);
  EXPECT_EQ(l.x.size(), 9395u);
  for (const uint8_t c : l.closed) EXPECT_EQ(c, 1);

  const PreprocessResult r = preprocess_polylines(l.view(), {});
  EXPECT_EQ(r.report.input_polylines, 74u);
  EXPECT_EQ(r.report.input_points, 9395u);
  EXPECT_EQ(r.report.duplicate_polylines_removed, 34u);
  EXPECT_EQ(r.report.duplicates.size(), 34u);
  EXPECT_EQ(r.report.degenerate_polylines_dropped, 0u);
  EXPECT_EQ(r.report.output_polylines, 40u);
  ASSERT_EQ(r.lines.num_polylines(), 40u);
  // Each removed loop really repeats the kept one (as a set of points), and the kept one is earlier.
  for (const DuplicatePolyline& d : r.report.duplicates) {
    EXPECT_LT(d.kept, d.removed);
    const std::vector<P3> a = points_of(l, d.removed), b = points_of(l, d.kept);
    ASSERT_EQ(a.size(), b.size());
    EXPECT_TRUE(is_ordered_subset(a, b, true) || is_ordered_subset(std::vector<P3>(a.rbegin(), a.rend()), b, true));
  }
  // Nothing left is a duplicate.
  EXPECT_TRUE(remove_duplicate_polylines(r.lines).duplicates.empty());
  // Simplified to 1 mm: every drawn point of each kept loop is within 1 mm of the output.
  for (std::size_t i = 0; i < r.lines.num_polylines(); ++i) {
    const std::vector<P3> drawn = points_of(l, r.lines.source[i]), out = points_of(r.lines, i);
    EXPECT_TRUE(r.lines.closed[i]);
    for (const P3& p : drawn) ASSERT_LE(dist_point_polyline(p, out, true), 0.001 + 1e-9);
  }
}

// A closed line within the crossing tolerance of its first point (a 2 cm loop, a section
// through a bump that small) beside a 1.5 m loop: joined to it, it pinched the big loop into a
// spike that turned straight back (the update refused the line; found by the long soak). It is
// left out as degenerate, and the big loop goes through as drawn.
TEST(Preprocess, LoopWithinTheCrossingToleranceIsDegenerate) {
  Lines l;
  l.add({at(0.0, 0, 0.0), at(0.2734, 0, 1.4629), at(-0.9699, 0, 1.1120)}, true);
  l.add({at(-0.0814, 0, 0.5929), at(-0.0714, 0, 0.6040), at(-0.0658, 0, 0.6031)}, true);
  PreprocessParams prm;
  prm.crossing_tolerance = 0.398;
  prm.sample_interval = 19.9;
  const PreprocessResult r = preprocess_polylines(l.view(), prm);
  ASSERT_EQ(r.lines.num_polylines(), 1u);
  EXPECT_EQ(r.report.degenerate, (std::vector<uint32_t>{1}));
  EXPECT_EQ(r.report.crossings.size(), 0u);
  EXPECT_EQ(r.lines.num_points(), 3u);
  // A loop wider than the tolerance stays.
  prm.crossing_tolerance = 0.01;
  EXPECT_EQ(preprocess_polylines(l.view(), prm).lines.num_polylines(), 2u);
}

TEST(RemoveDuplicates, RealGocadFileWithCrossingsAndResampling) {
  // The same file through the whole stage with a crossing tolerance and d_sam: loops on cross
  // sections and long sections meet; every crossing is one node shared by both loops.
  const Lines l = read_gocad_pline(lode::test::real_path("geode/closed_lines.pl").string());
  PreprocessParams prm;
  prm.crossing_tolerance = 0.05;
  prm.sample_interval = 5.0;
  const PreprocessResult r = preprocess_polylines(l.view(), prm);
  EXPECT_EQ(r.lines.num_polylines(), 40u);
  for (const Crossing& c : r.report.crossings) {
    ASSERT_NE(c.node, kNoNode);
    EXPECT_GE(count_node(r.lines, c.a, c.node), 1u);
    EXPECT_GE(count_node(r.lines, c.b, c.node), 1u);
    EXPECT_LE(c.gap, 0.05);
  }
  for (std::size_t i = 0; i < r.lines.num_polylines(); ++i) {
    const std::vector<P3> pts = points_of(r.lines, i);
    for (std::size_t k = 0; k < pts.size(); ++k) {
      const P3& a = pts[k];
      const P3& b = pts[(k + 1) % pts.size()];
      ASSERT_LE(std::hypot(b.x - a.x, b.y - a.y, b.z - a.z), 5.0);
    }
  }
  std::printf("real file: %zu crossings, %zu groups, %zu points out\n", r.report.crossings.size(),
              r.report.crossing_groups, r.report.output_points);
}

// ---------------------------------------------------------------- key nodes and Douglas-Peucker

TEST(Simplify, StaysWithinToleranceAndKeepsKeyNodes) {
  // A wobbly 3D line at mine coordinates with some sharp corners.
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0, 0.002);
  std::vector<P3> pts;
  for (int i = 0; i < 3000; ++i) {
    const double s = i * 0.05;
    double dy = 5 * std::sin(s * 0.2) + noise(rng);
    if (i % 700 == 350) dy += 3;  // a spike: two sharp corners... three, with its tip
    pts.push_back(at(s, dy, 2 * std::cos(s * 0.13) + noise(rng)));
  }
  Lines l;
  l.add(pts);
  ControlPolylines c = control(l);
  const std::size_t corners = mark_key_nodes(c, 30.0);
  EXPECT_GE(corners, 12u);
  for (const double tol : {0.001, 0.01, 0.1}) {
    const SimplifyResult s = simplify_keep_keys(c, tol);
    const std::vector<P3> out = points_of(s.lines, 0);
    EXPECT_LT(out.size(), pts.size());
    EXPECT_EQ(s.points_removed, pts.size() - out.size());
    EXPECT_TRUE(is_ordered_subset(out, pts, false));  // every output point is an input point
    long double worst = 0;
    for (const P3& p : pts) worst = std::max(worst, dist_point_polyline(p, out, false));
    EXPECT_LE(worst, tol * (1 + 1e-9)) << "tolerance " << tol;
    // Every key node survives, bit-identical, with its flags.
    std::size_t keys_in = 0, keys_out = 0;
    for (uint32_t k = 0; k < c.num_points(); ++k) keys_in += c.key[k];
    for (uint32_t k = 0; k < s.lines.num_points(); ++k) keys_out += s.lines.key[k];
    EXPECT_EQ(keys_in, keys_out);
    std::vector<P3> key_pts;
    for (uint32_t k = 0; k < c.num_points(); ++k)
      if (c.key[k]) key_pts.push_back({c.x[k], c.y[k], c.z[k]});
    EXPECT_TRUE(is_ordered_subset(key_pts, out, false));
  }
}

TEST(Simplify, ClosedLoopWithoutKeysIsAnchoredAndThinLoopKeepsThreePoints) {
  // A smooth circle (no corner above 30 degrees): anchored at its first point and the point
  // farthest from it.
  std::vector<P3> circle;
  for (int i = 0; i < 400; ++i) {
    const double a = 2 * std::numbers::pi * i / 400;
    circle.push_back(at(50 * std::cos(a), 50 * std::sin(a), 0));
  }
  // A loop thinner than the tolerance.
  std::vector<P3> thin{at(0, 100), at(10, 100.0001), at(20, 100), at(10, 99.9999)};
  Lines l;
  l.add(circle, true).add(thin, true);
  ControlPolylines c = control(l);
  EXPECT_EQ(mark_key_nodes(c, 30.0), 2u);  // the two tips of the thin loop; none on the circle
  const SimplifyResult s = simplify_keep_keys(c, 0.05);
  const std::vector<P3> out = points_of(s.lines, 0);
  EXPECT_TRUE(same_bits(out[0], circle[0]));
  EXPECT_TRUE(std::any_of(out.begin(), out.end(), [&](const P3& p) { return same_bits(p, circle[200]); }));
  for (const P3& p : circle) EXPECT_LE(dist_point_polyline(p, out, true), 0.05 + 1e-12);
  EXPECT_LT(out.size(), circle.size());
  EXPECT_EQ(points_of(s.lines, 1).size(), 3u);
  EXPECT_EQ(s.lines.closed[1], 1);
}

TEST(Simplify, CornersAreFoundByTurningAngle) {
  Lines l;
  // 0 degrees, 20 degrees, 45 degrees, 90 degrees, 179 degrees turns.
  auto dir = [](double deg) { return std::array<double, 2>{std::cos(deg * std::numbers::pi / 180), std::sin(deg * std::numbers::pi / 180)}; };
  std::vector<P3> pts{at(0, 0)};
  double heading = 0;
  for (const double turn : {0.0, 20.0, 45.0, 90.0, 179.0}) {
    const auto d = dir(heading);
    pts.push_back({pts.back().x + 10 * d[0], pts.back().y + 10 * d[1], kZ0});
    heading += turn;
  }
  const auto d = dir(heading);
  pts.push_back({pts.back().x + 10 * d[0], pts.back().y + 10 * d[1], kZ0});
  l.add(pts);
  ControlPolylines c = control(l);
  EXPECT_EQ(mark_key_nodes(c, 30.0), 3u);
  EXPECT_EQ(c.key_kind, (std::vector<uint8_t>{kKeyEnd, 0, 0, kKeyCorner, kKeyCorner, kKeyCorner, kKeyEnd}));
}

// ---------------------------------------------------------------- resampling

TEST(Resample, SpacingAtMostDsamAndKeyNodesBitIdentical) {
  std::vector<P3> pts{at(0, 0), at(10.3, 0.2, 1), at(10.35, 7, 1), at(-3, 20, 4), at(-3, 20.01, 4)};
  Lines l;
  l.add(pts).add({at(100, 0), at(130, 0), at(115, 25.981)}, true);
  ControlPolylines c = control(l);
  mark_key_nodes(c, 30.0);
  for (const double d : {0.7, 1.0, 3.3, 25.0}) {
    const ResampleResult r = resample_keep_keys(c, d);
    for (std::size_t i = 0; i < 2; ++i) {
      const std::vector<P3> out = points_of(r.lines, i);
      const std::vector<P3> in = points_of(c, i);
      EXPECT_TRUE(is_ordered_subset(in, out, c.closed[i]));  // every input point kept, bit-identical
      const std::size_t nseg = c.closed[i] ? out.size() : out.size() - 1;
      for (std::size_t k = 0; k < nseg; ++k) {
        const P3& a = out[k];
        const P3& b = out[(k + 1) % out.size()];
        EXPECT_LE(std::hypot(b.x - a.x, b.y - a.y, b.z - a.z), d) << "interval " << d;
      }
      // New points lie on the input segments and are not key nodes.
      for (const P3& p : out) EXPECT_LE(dist_point_polyline(p, in, c.closed[i]), 1e-9);
    }
    std::size_t keys = 0;
    for (const uint8_t k : r.lines.key) keys += k;
    std::size_t keys_in = 0;
    for (const uint8_t k : c.key) keys_in += k;
    EXPECT_EQ(keys, keys_in);
  }
  // Exactly ceil(length / d) pieces per segment on a clean case.
  Lines s;
  s.add({at(0, 0), at(10, 0)});
  const ResampleResult r = resample_keep_keys(control(s), 3.0);
  EXPECT_EQ(r.lines.num_points(), 5u);  // ceil(10 / 3) = 4 pieces
  EXPECT_EQ(r.points_added, 3u);
  EXPECT_EQ(resample_keep_keys(control(s), 0.0).lines.num_points(), 2u);
}

// ---------------------------------------------------------------- crossings

TEST(Crossings, XCrossingIn3DAtMineCoordinatesGivesOneSharedNode) {
  // Two lines in 3D passing 0.4 mm apart, each with several segments.
  Lines l;
  l.add(straight(at(-50, -30, -10), at(50, 30, 10), 7));
  l.add(straight(at(-40, 35, 5.0004), at(40, -35, -4.9996), 5));  // through (0, 0, 0.0004)
  PreprocessParams prm;
  prm.crossing_tolerance = 0.001;
  prm.simplify_tolerance = 0;
  const PreprocessResult r = preprocess_polylines(l.view(), prm);
  ASSERT_EQ(r.report.crossings.size(), 1u);
  const Crossing& c = r.report.crossings[0];
  EXPECT_EQ(c.a, 0u);
  EXPECT_EQ(c.b, 1u);
  EXPECT_EQ(c.source_a, 0u);
  EXPECT_EQ(c.source_b, 1u);
  EXPECT_GT(c.gap, 0.0);
  EXPECT_LE(c.gap, 0.0004);
  EXPECT_EQ(c.reuses_vertex, 0);
  ASSERT_NE(c.node, kNoNode);
  // The node is in both polylines with bit-identical coordinates, one node id, flagged key.
  for (uint32_t i = 0; i < 2; ++i) {
    ASSERT_EQ(count_node(r.lines, i, c.node), 1u);
    for (uint32_t k = r.lines.start[i]; k < r.lines.start[i + 1]; ++k) {
      if (r.lines.node[k] != c.node) continue;
      EXPECT_EQ(r.lines.x[k], c.x);
      EXPECT_EQ(r.lines.y[k], c.y);
      EXPECT_EQ(r.lines.z[k], c.z);
      EXPECT_EQ(r.lines.key[k], 1);
      EXPECT_TRUE(r.lines.key_kind[k] & kKeyCrossing);
    }
  }
  // Near the true crossing (the origin of the local offsets, up to the 0.2 mm half-gap).
  EXPECT_LT(std::hypot(c.x - kX0, c.y - kY0, c.z - kZ0), 0.001);
  EXPECT_EQ(r.report.crossing_points_inserted, 2u);
  EXPECT_EQ(r.report.output_points, 8u + 6u + 2u);
  // Node ids: the shared node counts once.
  EXPECT_EQ(r.lines.num_nodes, r.lines.num_points() - 1);
}

TEST(Crossings, TouchWithinToleranceReusesTheEndPoint) {
  // b ends 0.3 mm short of a (a T-junction): the node is b's end point, inserted into a.
  Lines l;
  l.add({at(0, 0), at(100, 0)});
  l.add({at(40, 30, 2), at(40, 0.0003, 0)});
  const std::vector<Crossing> found = find_crossings(l.view(), 0.001);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].reuses_vertex, 1);
  EXPECT_TRUE(same_bits({found[0].x, found[0].y, found[0].z}, at(40, 0.0003, 0)));
  // Not found with a smaller tolerance.
  EXPECT_TRUE(find_crossings(l.view(), 0.0002).empty());

  std::vector<Crossing> crossings = found;
  ControlPolylines c = control(l);
  const InsertResult ins = insert_crossing_nodes(c, crossings, 0.001);
  EXPECT_EQ(ins.points_inserted, 1u);
  EXPECT_EQ(ins.points_snapped, 1u);  // b's own end point is the node
  const std::vector<P3> a = points_of(ins.lines, 0), b = points_of(ins.lines, 1);
  ASSERT_EQ(a.size(), 3u);
  EXPECT_TRUE(same_bits(a[1], at(40, 0.0003, 0)));
  EXPECT_TRUE(same_bits(b[1], at(40, 0.0003, 0)));
  EXPECT_EQ(ins.lines.node[1], ins.lines.node[4]);
  EXPECT_EQ(ins.lines.key_kind[4], kKeyEnd | kKeyCrossing);
  EXPECT_EQ(crossings[0].node, ins.lines.node[1]);
}

TEST(Crossings, ExistingVertexWithinToleranceIsReusedNotDuplicated) {
  // The lines cross 0.2 mm from a vertex of a: that vertex becomes the node; b gets it inserted.
  Lines l;
  l.add({at(0, 0), at(10, 0.0002), at(20, 0)});
  l.add({at(10, -5, 1), at(10, 5, -1)});
  PreprocessParams prm;
  prm.crossing_tolerance = 0.001;
  const PreprocessResult r = preprocess_polylines(l.view(), prm);
  ASSERT_EQ(r.report.crossings.size(), 1u);
  EXPECT_EQ(r.report.crossings[0].reuses_vertex, 1);
  EXPECT_EQ(r.lines.num_points(), 3u + 3u);
  EXPECT_TRUE(same_bits(points_of(r.lines, 0)[1], at(10, 0.0002)));
  EXPECT_TRUE(same_bits(points_of(r.lines, 1)[1], at(10, 0.0002)));
  EXPECT_EQ(r.lines.node[1], r.lines.node[4]);
}

TEST(Crossings, LineCrossingItself) {
  // An open line that loops over itself once (crossing at x = 0), plus a closed figure eight.
  std::vector<P3> loop;
  for (int i = 0; i <= 120; ++i) {
    const double t = -1.5 + 3.0 * i / 120;
    loop.push_back(at(20 * (t * t * t - t) * 0.5, 20 * (t * t - 1), 1e-5 * i));
  }
  std::vector<P3> eight;
  for (int i = 0; i < 200; ++i) {
    const double a = 2 * std::numbers::pi * i / 200 + 0.01;
    eight.push_back(at(300 + 30 * std::sin(a), 30 * std::sin(a) * std::cos(a), 0));
  }
  Lines l;
  l.add(loop).add(eight, true);
  PreprocessParams prm;
  prm.crossing_tolerance = 0.01;
  const PreprocessResult r = preprocess_polylines(l.view(), prm);
  ASSERT_EQ(r.report.crossings.size(), 2u);
  for (uint32_t i = 0; i < 2; ++i) {
    const Crossing& c = r.report.crossings[i];
    EXPECT_EQ(c.a, i);
    EXPECT_EQ(c.b, i);
    EXPECT_LT(c.seg_a, c.seg_b);
    ASSERT_NE(c.node, kNoNode);
    EXPECT_EQ(count_node(r.lines, i, c.node), 2u);  // the node is visited twice by its polyline
  }
  EXPECT_LT(std::hypot(r.report.crossings[0].x - kX0, r.report.crossings[0].y - kY0), 0.05);
  EXPECT_LT(std::hypot(r.report.crossings[1].x - (kX0 + 300), r.report.crossings[1].y - kY0), 0.05);
}

TEST(Crossings, NearlyParallelLinesAtTinyAnglesGiveOneNode) {
  for (const double angle : {1e-3, 1e-4, 1e-6}) {
    for (const int pieces : {1, 40, 400}) {
      // Both lines pass through the local origin (shifted by dz = 0.1 mm in z), at `angle`.
      const double c = std::cos(angle), s = std::sin(angle);
      Lines l;
      l.add(straight(at(-200, 0), at(200, 0), pieces));
      l.add(straight(at(-200 * c, -200 * s, 0.0001), at(200 * c, 200 * s, 0.0001), pieces + 3));
      PreprocessParams prm;
      prm.crossing_tolerance = 0.001;
      prm.simplify_tolerance = 0;
      const PreprocessResult r = preprocess_polylines(l.view(), prm);
      ASSERT_EQ(r.report.crossings.size(), 1u) << "angle " << angle << " pieces " << pieces;
      const Crossing& x = r.report.crossings[0];
      EXPECT_EQ(count_node(r.lines, 0, x.node), 1u);
      EXPECT_EQ(count_node(r.lines, 1, x.node), 1u);
      // Where the lines are within 0.1 mm + the rounding of the gap, i.e. near the origin along
      // the contact stretch.
      EXPECT_LE(x.gap, 0.0001 + 1e-9);
      EXPECT_LT(std::abs(x.y - kY0), 0.001);
      if (angle >= 1e-4) {
        EXPECT_LT(std::abs(x.x - kX0), 0.0001 / angle + 1.0);
      }
    }
  }
}

TEST(Crossings, ThreeLinesThroughOnePointShareOneNode) {
  Lines l;
  l.add({at(-10, 0), at(10, 0)});
  l.add({at(0, -10, 0.0001), at(0, 10, -0.0001)});
  l.add({at(-7, -7, 0.0002), at(7, 7.0002, -0.0002)});
  PreprocessParams prm;
  prm.crossing_tolerance = 0.001;
  const PreprocessResult r = preprocess_polylines(l.view(), prm);
  ASSERT_EQ(r.report.crossings.size(), 3u);
  EXPECT_EQ(r.report.crossing_groups, 1u);
  const uint32_t node = r.report.crossings[0].node;
  for (const Crossing& c : r.report.crossings) EXPECT_EQ(c.node, node);
  for (uint32_t i = 0; i < 3; ++i) EXPECT_EQ(count_node(r.lines, i, node), 1u);
  EXPECT_EQ(r.lines.num_points(), 9u);
}

TEST(Crossings, TwoLoopsCrossTwiceAndExactSharedVertex) {
  Lines l;
  l.add({at(0, 0), at(10, 0), at(10, 10), at(0, 10)}, true);
  l.add({at(5, 5, 0.0001), at(15, 5), at(15, 15), at(5, 15)}, true);
  // An exact contact with tolerance 0: a line through a vertex of the first loop.
  l.add({at(10, 10), at(20, 20)});
  const std::vector<Crossing> cr = find_crossings(l.view(), 0.001);
  // Loop 0 and 1 cross twice; line 2 starts on the shared corner region of loops 0 and 1.
  std::map<std::pair<uint32_t, uint32_t>, int> per_pair;
  for (const Crossing& c : cr) ++per_pair[{c.a, c.b}];
  EXPECT_EQ((per_pair[{0, 1}]), 2);
  EXPECT_EQ((per_pair[{0, 2}]), 1);
  EXPECT_EQ((per_pair[{1, 2}]), 1);
  // Tolerance 0: only the exact touches, line 2 through the corners (10, 10) of loop 0 and
  // (15, 15) of loop 1; the loops pass 0.05 mm apart in z.
  const std::vector<Crossing> exact = find_crossings(l.view(), 0.0);
  ASSERT_EQ(exact.size(), 2u);
  EXPECT_EQ(exact[0].a, 0u);
  EXPECT_EQ(exact[0].b, 2u);
  EXPECT_EQ(exact[0].gap, 0.0);
  EXPECT_TRUE(same_bits({exact[0].x, exact[0].y, exact[0].z}, at(10, 10)));
  EXPECT_EQ(exact[1].a, 1u);
  EXPECT_EQ(exact[1].b, 2u);
  EXPECT_TRUE(same_bits({exact[1].x, exact[1].y, exact[1].z}, at(15, 15)));
}

TEST(Crossings, DenseLinesAndSpikesAreNotSelfCrossings) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> jitter(-0.0005, 0.0005);
  std::vector<P3> dense;  // 1 mm spacing with 0.5 mm jitter, tolerance 5 mm
  for (int i = 0; i < 2000; ++i) dense.push_back(at(i * 0.001, jitter(rng), jitter(rng)));
  // A spike whose base is 4 mm wide: the line comes back past its own vertex (10, 50).
  std::vector<P3> spike{at(0, 50), at(10, 50), at(20, 50.5), at(10, 50.004), at(0, 50.01)};
  Lines l;
  l.add(dense).add(spike);
  EXPECT_TRUE(find_crossings(l.view(), 0.005).empty());
}

TEST(Crossings, MatchBruteForceOnRandomSegments) {
  // Random single-segment polylines at mine coordinates, short and long, many near contacts:
  // the grid must find exactly the pairs a brute-force search finds.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, 200), dir(-1, 1), len(0.1, 8);
  Lines l;
  const int n = 1500;
  for (int i = 0; i < n; ++i) {
    // Mostly level segments at heights 0 to 0.1: where they cross in plan, the 3D gap is the
    // height difference, so about half the crossings are within the tolerance and many are close.
    const P3 a = at(u(rng), u(rng), u(rng) * 0.0005);
    double L = len(rng);
    if (i % 100 == 0) L = 300;  // a few long ones
    const double dx = dir(rng), dy = dir(rng), dz = i % 5 == 0 ? dir(rng) * 0.01 : 0.0, m = std::hypot(dx, dy, dz);
    l.add({a, {a.x + L * dx / m, a.y + L * dy / m, a.z + L * dz / m}});
  }
  const double tol = 0.05;
  const std::vector<Crossing> found = find_crossings(l.view(), tol);
  std::set<std::pair<uint32_t, uint32_t>> got, want, borderline;
  for (const Crossing& c : found) got.insert({c.a, c.b});
  EXPECT_EQ(got.size(), found.size());  // one segment each: one crossing per pair at most
  auto box_gap = [](const std::vector<P3>& s, const std::vector<P3>& t) {
    auto gap = [](double a0, double a1, double b0, double b1) {
      return std::max({0.0, std::min(b0, b1) - std::max(a0, a1), std::min(a0, a1) - std::max(b0, b1)});
    };
    return std::hypot(gap(s[0].x, s[1].x, t[0].x, t[1].x), gap(s[0].y, s[1].y, t[0].y, t[1].y),
                      gap(s[0].z, s[1].z, t[0].z, t[1].z));
  };
  for (uint32_t i = 0; i < n; ++i) {
    const std::vector<P3> pi = points_of(l, i);
    for (uint32_t j = i + 1; j < n; ++j) {
      const std::vector<P3> pj = points_of(l, j);
      if (box_gap(pi, pj) > 2 * tol) continue;
      const long double d = dist_segments(pi[0], pi[1], pj[0], pj[1]);
      if (std::abs(d - tol) < 1e-7) borderline.insert({i, j});
      if (d <= tol) want.insert({i, j});
    }
  }
  for (const auto& p : borderline) got.erase(p), want.erase(p);
  EXPECT_GT(want.size(), 100u);
  EXPECT_EQ(got, want);
}

TEST(Crossings, DegenerateInputDoesNotCrash) {
  Lines l;
  l.add({at(0, 0), at(0, 0), at(0, 0)});
  l.add({at(0, 0), at(0, 0)});
  l.add({at(1, 1), at(1, 1), at(1, 1), at(1, 1)}, true);
  l.add({at(5, 5), at(6, 6), at(6, 6), at(7, 5)});
  const double nan = std::nan("");
  l.add({at(0, 0), {nan, kY0, kZ0}, at(3, 3)});
  l.add({{nan, nan, nan}, {nan, nan, nan}}, true);
  l.add({at(0, -1), {INFINITY, kY0, kZ0}, at(0, 1)});
  l.add({});
  for (const double tol : {0.0, 0.001, 10.0}) {
    std::vector<Crossing> c = find_crossings(l.view(), tol);
    ControlPolylines cp = control(l);
    mark_key_nodes(cp, 30);
    const InsertResult ins = insert_crossing_nodes(cp, c, tol);
    EXPECT_EQ(ins.lines.num_polylines(), l.closed.size());
    simplify_keep_keys(ins.lines, 0.01);
    resample_keep_keys(ins.lines, 0.5);
    PreprocessParams prm;
    prm.crossing_tolerance = tol;
    prm.repeat_tolerance = tol;
    prm.sample_interval = 0.5;
    const PreprocessResult r = preprocess_polylines(l.view(), prm);
    EXPECT_GE(r.report.degenerate_polylines_dropped, 3u);
  }
  // Empty input, with and without the leading start entry.
  Lines none;
  const PreprocessResult r = preprocess_polylines(none.view(), {});
  EXPECT_EQ(r.lines.num_polylines(), 0u);
  EXPECT_EQ(r.lines.start.size(), 1u);
  EXPECT_EQ(preprocess_polylines(PolylinesView{}, {}).lines.start.size(), 1u);
}

TEST(Preprocess, RandomLatticeInputsKeepTheInvariants) {
  // Small polylines on a coarse lattice at mine coordinates: exact repeats, duplicates, shared
  // vertices, collinear overlaps, zero-length and doubling-back segments, all at once.
  std::mt19937_64 rng(77);
  std::uniform_int_distribution<int> coord(0, 4), count(0, 7), coin(0, 3);
  std::uniform_real_distribution<double> tol(0, 0.6);
  for (int iter = 0; iter < 300; ++iter) {
    Lines l;
    const int np = 1 + count(rng);
    for (int i = 0; i < np; ++i) {
      std::vector<P3> pts;
      const int n = count(rng);
      for (int k = 0; k < n; ++k) pts.push_back(at(coord(rng), coord(rng), coin(rng) == 0 ? 0.1 * coord(rng) : 0));
      l.add(pts, coin(rng) == 0);
      if (coin(rng) == 0) l.add(pts, l.closed.back() != 0);
    }
    PreprocessParams prm;
    prm.crossing_tolerance = iter % 4 == 0 ? 0.0 : tol(rng);
    prm.repeat_tolerance = iter % 3 == 0 ? 0.0 : 0.1 * tol(rng);
    prm.simplify_tolerance = iter % 5 == 0 ? 0.0 : tol(rng);
    prm.sample_interval = iter % 2 == 0 ? 0.0 : 0.3 + tol(rng);
    const PreprocessResult r = preprocess_polylines(l.view(), prm);
    const ControlPolylines& c = r.lines;
    ASSERT_TRUE(well_formed(c.view())) << "iteration " << iter;
    ASSERT_EQ(c.key.size(), c.num_points());
    ASSERT_EQ(c.node.size(), c.num_points());
    ASSERT_EQ(c.key_kind.size(), c.num_points());
    ASSERT_EQ(c.source.size(), c.num_polylines());
    EXPECT_EQ(r.report.output_polylines + r.report.duplicate_polylines_removed + r.report.degenerate_polylines_dropped,
              r.report.input_polylines);
    for (std::size_t i = 0; i < c.num_polylines(); ++i) {
      const std::size_t n = c.start[i + 1] - c.start[i];
      ASSERT_GE(n, c.closed[i] ? 3u : 2u) << "iteration " << iter;
      if (!c.closed[i]) {
        EXPECT_TRUE(c.key_kind[c.start[i]] & kKeyEnd);
        EXPECT_TRUE(c.key_kind[c.start[i + 1] - 1] & kKeyEnd);
      }
      if (prm.sample_interval > 0) {
        const std::vector<P3> pts = points_of(c, i);
        const std::size_t nseg = c.closed[i] ? n : n - 1;
        for (std::size_t k = 0; k < nseg; ++k) {
          const P3& a = pts[k];
          const P3& b = pts[(k + 1) % n];
          ASSERT_LE(std::hypot(b.x - a.x, b.y - a.y, b.z - a.z), prm.sample_interval) << "iteration " << iter;
        }
      }
    }
    for (const Crossing& x : r.report.crossings) {
      ASSERT_NE(x.node, kNoNode) << "iteration " << iter;
      EXPECT_GE(count_node(c, x.a, x.node), x.a == x.b ? 2u : 1u) << "iteration " << iter;
      EXPECT_GE(count_node(c, x.b, x.node), 1u);
      EXPECT_LE(x.gap, prm.crossing_tolerance);
    }
  }
}

// ---------------------------------------------------------------- the whole stage, determinism

namespace {

// Sections of wavy loops and long open lines crossing them, at mine coordinates.
Lines random_section_data(unsigned seed, int loops, int points) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Lines l;
  for (int i = 0; i < loops; ++i) {
    const double cx = 40 * u(rng), cy = 40 * u(rng), r0 = 15 + 5 * u(rng);
    std::vector<P3> pts;
    for (int k = 0; k < points; ++k) {
      const double a = 2 * std::numbers::pi * k / points;
      const double r = r0 * (1 + 0.2 * std::sin(5 * a + i));
      pts.push_back(at(cx + r * std::cos(a), cy + r * std::sin(a), 0.01 * u(rng)));
    }
    l.add(pts, true);
    if (i % 3 == 0) l.add(pts, true);  // a duplicate
  }
  for (int i = 0; i < loops / 2; ++i) {
    std::vector<P3> pts;
    const double y = 50 * u(rng);
    for (int k = 0; k < points; ++k) pts.push_back(at(-70 + 140.0 * k / (points - 1), y + 3 * std::sin(k * 0.1), 0.01 * u(rng)));
    l.add(pts);
  }
  return l;
}

}  // namespace

TEST(Preprocess, WholeStageInvariants) {
  const Lines l = random_section_data(21, 30, 300);
  PreprocessParams prm;
  prm.crossing_tolerance = 0.02;
  prm.simplify_tolerance = 0.005;
  prm.sample_interval = 1.5;
  const PreprocessResult r = preprocess_polylines(l.view(), prm);
  const PreprocessReport& rep = r.report;
  EXPECT_EQ(rep.duplicate_polylines_removed, 10u);
  EXPECT_EQ(rep.output_polylines, l.closed.size() - 10);
  EXPECT_GT(rep.crossings.size(), 50u);
  EXPECT_EQ(rep.output_points, r.lines.num_points());
  const ControlPolylines& c = r.lines;
  ASSERT_EQ(c.key.size(), c.num_points());
  ASSERT_EQ(c.node.size(), c.num_points());
  ASSERT_EQ(c.source.size(), c.num_polylines());
  // Node ids: crossing points with equal coordinates share an id, all others are unique.
  std::map<std::tuple<double, double, double>, uint32_t> crossing_ids;
  std::map<uint32_t, int> uses;
  for (std::size_t i = 0; i < c.num_points(); ++i) {
    ASSERT_LT(c.node[i], c.num_nodes);
    ++uses[c.node[i]];
    if (c.key_kind[i] & kKeyCrossing) {
      const auto it = crossing_ids.try_emplace({c.x[i], c.y[i], c.z[i]}, c.node[i]).first;
      EXPECT_EQ(it->second, c.node[i]);
    }
  }
  for (std::size_t i = 0; i < c.num_points(); ++i) {
    if (!(c.key_kind[i] & kKeyCrossing)) {
      EXPECT_EQ(uses[c.node[i]], 1);
    }
  }
  EXPECT_EQ(uses.size(), c.num_nodes);
  // Each crossing's node is in both of its polylines; spacing <= d_sam; each output line within
  // crossing + simplify tolerance of its drawn line.
  for (const Crossing& x : rep.crossings) {
    ASSERT_NE(x.node, kNoNode);
    EXPECT_GE(count_node(c, x.a, x.node), 1u);
    EXPECT_GE(count_node(c, x.b, x.node), 1u);
  }
  for (std::size_t i = 0; i < c.num_polylines(); ++i) {
    const std::vector<P3> out = points_of(c, i), drawn = points_of(l, c.source[i]);
    const std::size_t nseg = c.closed[i] ? out.size() : out.size() - 1;
    for (std::size_t k = 0; k < nseg; ++k) {
      const P3& a = out[k];
      const P3& b = out[(k + 1) % out.size()];
      ASSERT_LE(std::hypot(b.x - a.x, b.y - a.y, b.z - a.z), 1.5);
    }
    for (std::size_t k = 0; k < drawn.size(); k += 7)
      ASSERT_LE(dist_point_polyline(drawn[k], out, c.closed[i]), 0.005 + 0.02 * 1.5 + 1e-9);
    if (!c.closed[i]) {
      EXPECT_TRUE(c.key[c.start[i]] && c.key[c.start[i + 1] - 1]);
    }
  }
}

TEST(Preprocess, SameBitsWithOneOrTwoThreads) {
  const Lines l = random_section_data(8, 40, 400);
  PreprocessParams prm;
  prm.crossing_tolerance = 0.05;
  prm.repeat_tolerance = 0.001;
  prm.simplify_tolerance = 0.01;
  prm.sample_interval = 2.0;
  auto run = [&](int threads) {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
    return preprocess_polylines(l.view(), prm);
  };
  const PreprocessResult a = run(1), b = run(2);
  EXPECT_EQ(a.lines.x, b.lines.x);
  EXPECT_EQ(a.lines.y, b.lines.y);
  EXPECT_EQ(a.lines.z, b.lines.z);
  EXPECT_EQ(a.lines.start, b.lines.start);
  EXPECT_EQ(a.lines.closed, b.lines.closed);
  EXPECT_EQ(a.lines.key, b.lines.key);
  EXPECT_EQ(a.lines.key_kind, b.lines.key_kind);
  EXPECT_EQ(a.lines.node, b.lines.node);
  EXPECT_EQ(a.lines.source, b.lines.source);
  ASSERT_EQ(a.report.crossings.size(), b.report.crossings.size());
  EXPECT_GT(a.report.crossings.size(), 0u);
  for (std::size_t i = 0; i < a.report.crossings.size(); ++i) {
    const Crossing &u = a.report.crossings[i], &v = b.report.crossings[i];
    EXPECT_TRUE(u.a == v.a && u.b == v.b && u.seg_a == v.seg_a && u.seg_b == v.seg_b && u.x == v.x && u.y == v.y &&
                u.z == v.z && u.node == v.node && u.group == v.group && u.gap == v.gap);
  }
}
