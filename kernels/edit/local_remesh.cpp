// Local remeshing of a region (split, flip, tangential relaxation with projection); see
// local_remesh.hpp. The work follows the bad triangles: each round lists the region's faces
// once, and splits, flips and moves only around those that are too long, too thin or too
// obtuse, so a well-shaped region costs one scan.
#include "kernels/edit/local_remesh.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <numbers>
#include <limits>
#include <queue>

#include "kernels/core/index_scratch.hpp"
#include "kernels/core/parallel.hpp"
#include "kernels/spatial/scene.hpp"
#include "kernels/topology/neighbourhood.hpp"

namespace lode::kernels {

namespace {

using P3 = std::array<double, 3>;

P3 sub(const P3& a, const P3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
P3 add(const P3& a, const P3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
P3 mul(const P3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
double dot(const P3& a, const P3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
P3 cross(const P3& a, const P3& b) { return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; }
double norm(const P3& a) { return std::sqrt(dot(a, a)); }
uint64_t edge_key(uint32_t a, uint32_t b) { return (uint64_t{std::min(a, b)} << 32) | std::max(a, b); }

double angle_between(const P3& u, const P3& v) {
  const double nu = norm(u), nv = norm(v);
  if (!(nu > 0 && nv > 0)) return 0;
  return std::atan2(norm(cross(u, v)), dot(u, v));
}

double min_angle(const P3& a, const P3& b, const P3& c) {
  const double A = angle_between(sub(b, a), sub(c, a)), B = angle_between(sub(a, b), sub(c, b));
  return std::min({A, B, std::numbers::pi - A - B});
}

// The cosines of a triangle's three angles (no trigonometry: the scan's test).
std::array<double, 3> cosines(const P3& a, const P3& b, const P3& c) {
  const P3 ab = sub(b, a), ac = sub(c, a), bc = sub(c, b);
  const double lab = norm(ab), lac = norm(ac), lbc = norm(bc);
  if (!(lab > 0 && lac > 0 && lbc > 0)) return {1, 1, 1};
  return {dot(ab, ac) / (lab * lac), -dot(ab, bc) / (lab * lbc), dot(ac, bc) / (lac * lbc)};
}

// The cosine of a triangle's smallest angle (the largest of its cosines): comparing these
// compares smallest angles, without trigonometry.
double max_cos(const P3& a, const P3& b, const P3& c) {
  const auto cs = cosines(a, b, c);
  return std::max({cs[0], cs[1], cs[2]});
}

// Well-shaped enough to leave alone: every angle in [20, 135] degrees (the update's quality
// line is 20 degrees; ordinary input meshes have many faces between 20 and 30).
constexpr double kCosMin = 0.9396926207859084;   // cos 20
constexpr double kCosMax = -0.7071067811865476;  // cos 135
// Away from the focus (where the update made its triangles) only needles and caps are worked
// on: the input's own ordinary triangles stay as they were.
constexpr double kCosNeedle = 0.9961946980917455;  // cos 5
constexpr double kCosCap = -0.9396926207859084;    // cos 160

class Remesher {
 public:
  Remesher(EditMesh& m, std::vector<uint32_t>& roi, std::span<const uint32_t> locked, std::vector<uint64_t>& edges,
           std::span<const uint32_t> focus, const LocalRemeshParams& p, std::span<const uint32_t> keep)
      : m_(m), roi_(roi), locked_edges_(edges), p_(p) {
    // The region worked on: the bad triangles among the ROI's and two rings around them, in the
    // ROI (one scan of the ROI; a well-shaped ROI leaves it empty).
    IndexScratch in_roi, in_focus;
    in_roi.ensure(m_.num_vertices());
    in_focus.ensure(m_.num_vertices());
    std::vector<uint32_t> order;
    for (uint32_t v : roi_)
      if (in_roi.get(v) == IndexScratch::kNone) in_roi.set(v, static_cast<uint32_t>(order.size())), order.push_back(v);
    for (uint32_t v : focus)
      if (in_roi.get(v) != IndexScratch::kNone) in_focus.set(v, 1);
    const bool all_focus = focus.empty();
    std::vector<uint32_t> seeds;
    auto consider = [&](uint32_t f) {
      const uint32_t t[3] = {m_.tri[3 * f], m_.tri[3 * f + 1], m_.tri[3 * f + 2]};
      bool near = all_focus;
      for (uint32_t v : t) near = near || in_focus.get(v) != IndexScratch::kNone;
      bool long_edge = false;
      if (p_.target_edge > 0)
        for (int k = 0; k < 3; ++k)
          if (norm(sub(pos(t[k]), pos(t[(k + 1) % 3]))) > 2.0 * std::min(p_.max_edge, p_.target_edge)) long_edge = true;
      // An edge of a vertex an earlier update made, shorter than half the target: that
      // update's line left the mesh denser than this one needs (coarsen_pass).
      bool short_made = false;
      if (p_.first_removable < p_.first_new && p_.collapse && p_.target_edge > 0)
        for (int k = 0; k < 3; ++k)
          if ((made_before(t[k]) || made_before(t[(k + 1) % 3])) &&
              norm(sub(pos(t[k]), pos(t[(k + 1) % 3]))) < p_.coarsen_ratio * p_.target_edge)
            short_made = true;
      if ((near || !p_.focus_only) && (long_edge || short_made || shape_bad(t, near)))
        for (uint32_t v : t)
          if (in_roi.get(v) != IndexScratch::kNone) seeds.push_back(v);
    };
    if (p_.focus_only && !all_focus) {
      // Only faces at the focus can be seeds: their fans are all that is scanned (a face at
      // two focus vertices is looked at twice; its vertices are seeds once).
      for (uint32_t v : focus)
        if (in_roi.get(v) != IndexScratch::kNone) for_each_fan_corner(m_.ct, v, [&](uint32_t c) { consider(face_of(c)); });
    } else {
      for (uint32_t i = 0; i < order.size(); ++i)
        for_each_fan_corner(m_.ct, order[i], [&](uint32_t c) {
          const uint32_t a = m_.tri[next_corner(c)], b = m_.tri[prev_corner(c)];
          const uint32_t ia = in_roi.get(a), ib = in_roi.get(b);
          if ((ia == IndexScratch::kNone || ia > i) && (ib == IndexScratch::kNone || ib > i)) consider(face_of(c));
        });
    }
    local_.ensure(m_.num_vertices());
    std::vector<uint32_t> frontier;
    for (uint32_t v : seeds)
      if (local_.get(v) == IndexScratch::kNone) local_.set(v, static_cast<uint32_t>(region_.size())), region_.push_back(v), frontier.push_back(v);
    std::vector<uint32_t> ring;
    for (int r = 0; r < p_.rings; ++r) {
      std::vector<uint32_t> next;
      for (uint32_t v : frontier) {
        ring.clear();
        one_ring(m_.ct, m_.tri, v, ring);
        for (uint32_t u : ring)
          if (in_roi.get(u) != IndexScratch::kNone && local_.get(u) == IndexScratch::kNone)
            local_.set(u, static_cast<uint32_t>(region_.size())), region_.push_back(u), next.push_back(u);
      }
      frontier = std::move(next);
    }
    locked_.assign(region_.size(), 0);
    chain_.ensure(m_.num_vertices());
    for (uint32_t v : locked) {
      chain_.set(v, 1);
      const uint32_t i = local_.get(v);
      if (i != IndexScratch::kNone) locked_[i] = 1;
    }
    keep_.ensure(m_.num_vertices());
    for (uint32_t v : keep) keep_.set(v, 1);
    min_start_ = p_.target_edge;
    for (uint32_t v : locked)
      if (in(v)) min_start_ = std::min(min_start_, start_size(v));
    focus_.assign(region_.size(), all_focus ? 1 : 0);
    for (uint32_t i = 0; i < region_.size(); ++i)
      if (in_focus.get(region_[i]) != IndexScratch::kNone) focus_[i] = 1;
    // The target field is computed when a long edge first needs it (most updates split
    // nothing).
  }

  // Outside [20, 135] degrees near the focus, a needle or a cap elsewhere.
  bool shape_bad(const uint32_t t[3], bool near) const {
    const auto cs = cosines(pos(t[0]), pos(t[1]), pos(t[2]));
    const double hi = std::max({cs[0], cs[1], cs[2]}), lo = std::min({cs[0], cs[1], cs[2]});
    return near ? (hi > kCosMin || lo < kCosMax) : (hi > kCosNeedle || lo < kCosCap);
  }

  LocalRemeshStats run() {
    if (region_.empty()) return st_;
    std::vector<uint32_t> faces = region_faces();
    st_.region_faces = faces.size();
    if (p_.relax && p_.project) build_reference(faces);
    for (int it = 0; it < p_.iterations; ++it) {
      const std::size_t before = work();
      std::vector<uint32_t> bad_long, bad_shape;
      classify(faces, bad_long, bad_shape);
      if (bad_long.empty() && bad_shape.empty()) break;
      if (p_.split && p_.target_edge > 0 && !bad_long.empty()) split_pass(bad_long);
      if (p_.collapse && !bad_shape.empty()) collapse_pass(bad_shape);
      if (p_.collapse && p_.first_removable < p_.first_new) coarsen_pass(faces);
      if (work() != before) {
        faces = region_faces();
        bad_long.clear(), bad_shape.clear();
        classify(faces, bad_long, bad_shape);
      }
      // Apex snaps flip and move, never remove: the ids just listed stay valid.
      if (p_.collapse) apex_pass(bad_shape);
      if (p_.slide) slide_pass(bad_shape);
      if (p_.flip) flip_passes(bad_shape);
      if (p_.relax) {
        std::vector<uint32_t> movers = movers_of(bad_shape);
        for (int s = 0; s < p_.relax_sweeps; ++s) relax_sweep(movers);
      }
      if (p_.flip) flip_passes(bad_shape);
      if (work() == before) break;
      faces = region_faces();
    }
    return st_;
  }

 private:
  EditMesh& m_;
  std::vector<uint32_t>& roi_;  // the caller's ROI: new vertices join it
  std::vector<uint32_t> region_;  // the vertices worked on
  std::vector<uint64_t>& locked_edges_;  // sorted
  IndexScratch keep_;  // never removed
  const LocalRemeshParams& p_;
  LocalRemeshStats st_;
  IndexScratch local_;  // vertex -> index in region_
  IndexScratch chain_;  // the locked vertices
  std::vector<uint8_t> locked_, focus_, dead_;
  std::vector<double> size_;  // the target edge length at each region vertex
  bool have_size_ = false;
  double min_start_ = 0;  // the smallest target at a locked vertex
  std::size_t old_removed_ = 0, new_removed_ = 0;  // collapsed away: made before this edit, by it
  std::vector<double> rx_, ry_, rz_;  // the surface at the start, for projection
  std::vector<uint32_t> rtri_;
  std::unique_ptr<Scene> ref_;

  P3 pos(uint32_t v) const { return {m_.x[v], m_.y[v], m_.z[v]}; }
  std::size_t work() const { return st_.splits + st_.flips + st_.moves + st_.collapses + st_.apex_snaps + st_.slides; }
  uint32_t idx(uint32_t v) const { return local_.get(v); }
  bool in(uint32_t v) const { return local_.get(v) != IndexScratch::kNone; }
  bool edge_locked(uint32_t a, uint32_t b) const {
    return std::binary_search(locked_edges_.begin(), locked_edges_.end(), edge_key(a, b));
  }
  double size_at(uint32_t v) const { return size_[idx(v)]; }
  double target(uint32_t a, uint32_t b) const { return std::min(p_.max_edge, 0.5 * (size_at(a) + size_at(b))); }

  // The target at a locked vertex: target_edge, or the length of a shorter chain edge to
  // another kept vertex (two control points closer than the target: the triangles beside that
  // segment are made that small, not needles), never under grade_floor of target_edge.
  double start_size(uint32_t v) const {
    double s = p_.target_edge;
    if (keep_.get(v) == IndexScratch::kNone) return s;
    const P3 V = pos(v);
    for_each_fan_corner(m_.ct, v, [&](uint32_t c) {
      const uint32_t u = m_.tri[next_corner(c)];
      if (keep_.get(u) != IndexScratch::kNone && edge_locked(v, u)) s = std::min(s, norm(sub(pos(u), V)));
    });
    return std::max(s, p_.target_edge * p_.grade_floor);
  }

  void add_region(uint32_t v, double d) {
    local_.ensure(static_cast<std::size_t>(v) + 1);
    local_.set(v, static_cast<uint32_t>(region_.size()));
    region_.push_back(v);
    roi_.push_back(v);
    locked_.push_back(0);
    focus_.push_back(1);
    if (!dead_.empty()) dead_.push_back(0);
    keep_.ensure(static_cast<std::size_t>(v) + 1);
    chain_.ensure(static_cast<std::size_t>(v) + 1);
    size_.push_back(d);
  }

  // The target length field: from each locked vertex's start size, growing by the gradation
  // per unit of geodesic distance along edges, the smallest over the locked vertices, never
  // above max_edge: the search stops where the field reaches it (a band around the chains,
  // not the whole region; the vertices beyond, or with no locked vertex to reach, get max_edge).
  void sizes() {
    size_.assign(region_.size(), p_.max_edge);
    using Item = std::pair<double, uint32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
    for (uint32_t i = 0; i < region_.size(); ++i)
      if (locked_[i]) size_[i] = start_size(region_[i]), q.push({size_[i], i});
    if (q.empty()) {
      std::fill(size_.begin(), size_.end(), p_.target_edge);
      return;
    }
    std::vector<uint32_t> ring;
    while (!q.empty()) {
      const auto [d, i] = q.top();
      q.pop();
      if (d > size_[i]) continue;
      ring.clear();
      one_ring(m_.ct, m_.tri, region_[i], ring);
      for (uint32_t u : ring) {
        const uint32_t j = idx(u);
        if (j == IndexScratch::kNone) continue;
        const double nd = d + p_.gradation * norm(sub(pos(u), pos(region_[i])));
        if (nd < size_[j]) size_[j] = nd, q.push({nd, j});
      }
    }
    for (double& d : size_)
      if (!std::isfinite(d)) d = p_.target_edge;  // no max_edge, and no locked vertex reached
  }

  // Faces with a region vertex, each once (from its first region vertex in region order).
  std::vector<uint32_t> region_faces() const {
    return gather(region_.size(), [&](std::size_t i, std::vector<uint32_t>& out, std::vector<uint32_t>&) {
      for_each_fan_corner(m_.ct, region_[i], [&](uint32_t c) {
        const uint32_t a = m_.tri[next_corner(c)], b = m_.tri[prev_corner(c)];
        const uint32_t ia = idx(a), ib = idx(b);
        if ((ia == IndexScratch::kNone || ia > i) && (ib == IndexScratch::kNone || ib > i)) out.push_back(face_of(c));
      });
    });
  }

  // Faces with an edge longer than twice its target (between two region vertices, not
  // locked), and faces with an angle outside [20, 135] degrees. The scan runs in parallel; the
  // few faces with an edge long enough to need the distances are decided after it.
  void classify(const std::vector<uint32_t>& faces, std::vector<uint32_t>& too_long, std::vector<uint32_t>& bad) {
    const double floor = 2.0 * std::min(p_.max_edge, min_start_);  // below any target
    std::vector<uint32_t> maybe_long;
    bad = gather(
        faces.size(),
        [&](std::size_t i, std::vector<uint32_t>& out, std::vector<uint32_t>& out2) {
          const uint32_t f = faces[i];
          const uint32_t t[3] = {m_.tri[3 * f], m_.tri[3 * f + 1], m_.tri[3 * f + 2]};
          bool near = false;
          for (uint32_t v : t)
            if (in(v) && focus_[idx(v)]) near = true;
          if (shape_bad(t, near)) out.push_back(f);
          if (p_.target_edge > 0)
            for (int k = 0; k < 3; ++k) {
              const uint32_t a = t[k], b = t[(k + 1) % 3];
              if (in(a) && in(b) && norm(sub(pos(a), pos(b))) > floor) {
                out2.push_back(f);
                break;
              }
            }
        },
        &maybe_long);
    for (uint32_t f : maybe_long) {
      const uint32_t t[3] = {m_.tri[3 * f], m_.tri[3 * f + 1], m_.tri[3 * f + 2]};
      ensure_sizes();
      for (int k = 0; k < 3; ++k) {
        const uint32_t a = t[k], b = t[(k + 1) % 3];
        if (!in(a) || !in(b)) continue;
        if (norm(sub(pos(a), pos(b))) > 2.0 * target(a, b)) {
          too_long.push_back(f);
          break;
        }
      }
    }
  }

  // emit(i, out, out2) for i in [0, n), in parallel over fixed chunks; the outputs joined in
  // chunk order, so the lists are the same whatever the thread count.
  template <class F>
  static std::vector<uint32_t> gather(std::size_t n, F&& emit, std::vector<uint32_t>* second = nullptr) {
    constexpr std::size_t kChunk = 2048;
    const std::size_t chunks = (n + kChunk - 1) / kChunk;
    std::vector<std::vector<uint32_t>> parts(chunks), parts2(chunks);
    parallel_blocks(chunks, 1, [&](std::size_t c0, std::size_t c1) {
      for (std::size_t c = c0; c < c1; ++c)
        for (std::size_t i = c * kChunk; i < std::min(n, (c + 1) * kChunk); ++i) emit(i, parts[c], parts2[c]);
    });
    std::vector<uint32_t> out;
    for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
    if (second)
      for (const auto& p : parts2) second->insert(second->end(), p.begin(), p.end());
    return out;
  }

  void build_reference(const std::vector<uint32_t>& faces) {
    // Vertex -> its id in the reference copy (a scratch map: a hash map cost ~10 ms at 1M).
    IndexScratch id;
    id.ensure(m_.num_vertices());
    for (uint32_t f : faces)
      for (int k = 0; k < 3; ++k) {
        const uint32_t v = m_.tri[3 * f + k];
        uint32_t r = id.get(v);
        if (r == IndexScratch::kNone) {
          r = static_cast<uint32_t>(rx_.size());
          id.set(v, r);
          rx_.push_back(m_.x[v]), ry_.push_back(m_.y[v]), rz_.push_back(m_.z[v]);
        }
        rtri_.push_back(r);
      }
    if (!rtri_.empty()) ref_ = std::make_unique<Scene>(MeshView{rx_, ry_, rz_, rtri_}, SceneBuild::fast_build);
  }

  void ensure_sizes() {
    if (!have_size_) sizes(), have_size_ = true;
  }

  void split_pass(const std::vector<uint32_t>& faces) {
    ensure_sizes();
    struct Cand {
      double len;
      uint32_t b, d;
    };
    std::vector<Cand> cand;
    for (uint32_t f : faces)
      for (uint32_t k = 0; k < 3; ++k) {
        const uint32_t c = 3 * f + k;
        const uint32_t b = m_.tri[next_corner(c)], d = m_.tri[prev_corner(c)];
        if (!in(b) || !in(d) || edge_locked(b, d)) continue;
        const EdgeStatus s = m_.ct.edge_status[c];
        if (s != EdgeStatus::manifold && s != EdgeStatus::border) continue;
        const double len = norm(sub(pos(b), pos(d)));
        if (len > 2.0 * target(b, d)) cand.push_back({len, std::min(b, d), std::max(b, d)});
      }
    std::sort(cand.begin(), cand.end(), [](const Cand& x, const Cand& y) {
      return x.len != y.len ? x.len > y.len : std::tie(x.b, x.d) < std::tie(y.b, y.d);
    });
    cand.erase(std::unique(cand.begin(), cand.end(), [](const Cand& x, const Cand& y) { return x.b == y.b && x.d == y.d; }),
               cand.end());
    for (const Cand& e : cand) {
      uint32_t c = find_halfedge(m_, e.b, e.d);
      c = c != kNoCorner ? prev_corner(c) : kNoCorner;
      if (c == kNoCorner) {
        const uint32_t c2 = find_halfedge(m_, e.d, e.b);
        c = c2 != kNoCorner ? prev_corner(c2) : kNoCorner;
      }
      if (c == kNoCorner) continue;
      const EdgeStatus s = m_.ct.edge_status[c];
      if (s != EdgeStatus::manifold && s != EdgeStatus::border) continue;
      const P3 mid = mul(add(pos(e.b), pos(e.d)), 0.5);
      const double d = 0.5 * (size_at(e.b) + size_at(e.d));
      const uint32_t w = split_edge(m_, c, mid[0], mid[1], mid[2]);
      add_region(w, d);
      ++st_.splits;
    }
  }

  // ---- collapses (new vertices only) ----

  bool on_chain(uint32_t v) const { return chain_.get(v) != IndexScratch::kNone; }
  // Made by an earlier edit of a resident model (LocalRemeshParams::first_removable).
  bool made_before(uint32_t v) const { return v >= p_.first_removable && v < p_.first_new; }
  bool removable(uint32_t v) const { return v >= p_.first_new || made_before(v); }
  // Every vertex removed below first_new takes one of this edit's vertices into its id at the
  // compaction, so that the mesh never holds fewer vertices than when the edit began: at most
  // as many of those go as this edit has made and kept. (Without this bound the soak's 1,000
  // edits had 93 refused, with it none, at the same growth.)
  bool within_budget() const {
    if (!(p_.first_removable < p_.first_new)) return true;
    const std::size_t alive_new = m_.num_vertices() - p_.first_new - new_removed_;
    return old_removed_ + 1 <= alive_new;
  }

  // No edge around v is sharper than the feature angle: moving v's faces onto a neighbour
  // cannot cut a crease or a corner off.
  bool smooth(uint32_t v) const {
    const double crease_cos = std::cos(p_.feature_angle_deg * std::numbers::pi / 180);
    const P3 V = pos(v);
    bool ok = true;
    uint32_t n = 0;
    P3 first{0, 0, 0}, prev{0, 0, 0};
    auto sharp = [&](const P3& a, const P3& b) {
      const double la = norm(a), lb = norm(b);
      return la > 0 && lb > 0 && dot(a, b) < crease_cos * la * lb;
    };
    for_each_fan_corner(m_.ct, v, [&](uint32_t c) {
      const P3 fn = cross(sub(pos(m_.tri[next_corner(c)]), V), sub(pos(m_.tri[prev_corner(c)]), V));
      if (n == 0) first = fn;
      else if (sharp(prev, fn)) ok = false;
      prev = fn;
      ++n;
    });
    return ok && n >= 3 && !sharp(prev, first);
  }

  // u lies on a crease that runs straight through it along u-w: exactly two of its edges are
  // sharper than the feature angle, u-w and u-x, and x, u, w are within 10 degrees of a line.
  // Collapsed into w, u's faces go to w and the crease runs w-x, where it ran w-u-x.
  bool on_straight_crease(uint32_t u, uint32_t w) const {
    const double crease_cos = std::cos(p_.feature_angle_deg * std::numbers::pi / 180);
    const P3 U = pos(u);
    std::vector<uint32_t> sharp;
    bool ok = true;
    for_each_fan_corner(m_.ct, u, [&](uint32_t c) {
      // The edge u -> next(c)'s vertex, between this face and the one across it.
      if (m_.ct.edge_status[prev_corner(c)] != EdgeStatus::manifold) {
        ok = false;
        return;
      }
      const uint32_t p = m_.tri[next_corner(c)], q = m_.tri[prev_corner(c)];
      const uint32_t o = m_.ct.opp[prev_corner(c)];
      const uint32_t r = m_.tri[o];
      const P3 n0 = cross(sub(pos(p), U), sub(pos(q), U)), n1 = cross(sub(pos(r), U), sub(pos(p), U));
      const double l0 = norm(n0), l1 = norm(n1);
      if (l0 > 0 && l1 > 0 && dot(n0, n1) < crease_cos * l0 * l1) sharp.push_back(p);
    });
    if (!ok || sharp.size() != 2 || (sharp[0] != w && sharp[1] != w)) return false;
    const uint32_t x = sharp[0] == w ? sharp[1] : sharp[0];
    const P3 a = sub(U, pos(w)), b = sub(pos(x), U);
    return dot(a, b) > std::cos(10 * std::numbers::pi / 180) * norm(a) * norm(b);
  }

  void set_edge(uint32_t a, uint32_t b, bool on) {
    const uint64_t k = edge_key(a, b);
    auto it = std::lower_bound(locked_edges_.begin(), locked_edges_.end(), k);
    const bool there = it != locked_edges_.end() && *it == k;
    if (on && !there) locked_edges_.insert(it, k);
    if (!on && there) locked_edges_.erase(it);
  }

  // u's neighbours across chain edges.
  std::vector<uint32_t> chain_neighbours(uint32_t u) const {
    std::vector<uint32_t> ring, out;
    one_ring(m_.ct, m_.tri, u, ring);
    for (uint32_t p : ring)
      if (edge_locked(u, p)) out.push_back(p);
    return out;
  }

  // Collapses u into w when that is allowed and raises the worst angle around them: u made by
  // this edit and not kept; a chain vertex only along its chain (w keeps its place) or into a
  // free smooth w, which moves onto u's place on the chain; a free u anywhere (w stays).
  // `coarsen`: a short edge of a vertex an earlier edit made (coarsen_pass), which may also
  // go when the worst angle stays above 25 degrees.
  bool try_collapse(uint32_t u, uint32_t w, bool coarsen = false) {
    if (!in(u) || !in(w) || dead_[idx(u)] || dead_[idx(w)]) return false;
    if (!removable(u) || keep_.get(u) != IndexScratch::kNone || !within_budget()) return false;
    const bool uc = on_chain(u), wc = on_chain(w);
    std::vector<uint32_t> along;
    bool take_place = false;  // w moves onto u's place on the chain
    if (uc) {
      along = chain_neighbours(u);
      if (along.size() != 2) return false;  // a node where chains meet stays
      if (!edge_locked(u, w)) {
        if (wc || locked_[idx(w)] || !smooth(w)) return false;
        take_place = true;
      }
    } else if (!smooth(u) && !on_straight_crease(u, w)) {
      return false;
    }
    const P3 P = take_place ? pos(u) : pos(w);
    // The faces that change: the two on the edge (removed), u's others with u -> P, and w's
    // others with w -> P when w moves; their worst angle before and after. Faces that stay as
    // they are do not count: an input sliver beside w that no collapse can mend must not
    // block the removal of a needle next to it.
    const double tilt_cos = std::cos(p_.collapse_tilt_deg * std::numbers::pi / 180);
    double before = -1, after = -1;
    bool ok = true;
    const bool merged_chain = uc || wc;
    auto visit = [&](uint32_t v, uint32_t other, bool moves) {
      const P3 V = pos(v);
      for_each_fan_corner(m_.ct, v, [&](uint32_t c) {
        const uint32_t a = m_.tri[next_corner(c)], b = m_.tri[prev_corner(c)];
        const P3 A = pos(a), B = pos(b);
        if (a == other || b == other) {  // removed with the edge
          before = std::max(before, max_cos(V, A, B));
          return;
        }
        if (!moves) return;  // stays as it is
        before = std::max(before, max_cos(V, A, B));
        const P3 Q = P;
        after = std::max(after, max_cos(Q, A, B));
        const P3 n0 = cross(sub(A, V), sub(B, V)), n1 = cross(sub(A, Q), sub(B, Q));
        const double l0 = norm(n0), l1 = norm(n1);
        if (!(l1 > 0) || !(dot(n0, n1) > tilt_cos * l0 * l1)) ok = false;
        // A face of three chain vertices would be flattened onto the control lines.
        if (merged_chain && on_chain(a) && on_chain(b)) ok = false;
      });
    };
    visit(u, w, true);
    if (!ok) return false;
    visit(w, u, take_place);
    // A coarsening collapse (Botsch & Kobbelt's) makes no edge longer than 4/3 of its target
    // (so no split undoes it) and leaves no angle under 15 degrees that was not there: the
    // flips and the relaxation after it shape the triangles.
    constexpr double kCos15 = 0.9659258262890683;
    if (coarsen && ok && !(after < before - 1e-12)) {
      if (after > std::max(before, kCos15)) return false;
      ensure_sizes();
      std::vector<uint32_t> ring;
      one_ring(m_.ct, m_.tri, u, ring);
      for (uint32_t a : ring)
        if (a != w && in(a) && norm(sub(pos(a), P)) > (4.0 / 3.0) * target(a, take_place ? u : w)) return false;
      return finish_collapse(u, w, take_place, uc, along, P);
    }
    if (!ok || !(after < before - 1e-12)) return false;
    return finish_collapse(u, w, take_place, uc, along, P);
  }

  bool finish_collapse(uint32_t u, uint32_t w, bool take_place, bool uc, const std::vector<uint32_t>& along, const P3& P) {
    if (!collapse_edge(m_, u, w)) return false;
    if (take_place) move_vertex(m_, w, P[0], P[1], P[2]);
    ++st_.collapses;
    ++(u < p_.first_new ? old_removed_ : new_removed_);
    dead_[idx(u)] = 1;
    st_.removed.push_back(u);
    if (uc) {
      for (uint32_t p : along) set_edge(u, p, false);
      if (take_place) {
        for (uint32_t p : along) set_edge(w, p, true);
        chain_.set(w, 1);
        locked_[idx(w)] = 1;
        st_.chain_events.push_back({LocalRemeshStats::ChainEvent::Kind::took_place, {u, w}, {}});
      } else {
        for (uint32_t p : along)
          if (p != w) set_edge(w, p, true);
      }
      chain_.set(u, IndexScratch::kNone);
    }
    return true;
  }

  // The short edges of the thin faces (the needles' short sides, the caps' apex edges), worst
  // face first; each tried both ways.
  void collapse_pass(const std::vector<uint32_t>& bad) {
    dead_.resize(region_.size(), 0);
    struct Cand {
      double worst;
      uint32_t a, b;
    };
    std::vector<Cand> cand;
    for (uint32_t f : bad) {
      const uint32_t t[3] = {m_.tri[3 * f], m_.tri[3 * f + 1], m_.tri[3 * f + 2]};
      const double mc = max_cos(pos(t[0]), pos(t[1]), pos(t[2]));
      if (!(mc > kCosMin)) continue;  // only thin faces; an obtuse one is the flips' work
      double len[3], longest = 0;
      for (int k = 0; k < 3; ++k) len[k] = norm(sub(pos(t[k]), pos(t[(k + 1) % 3]))), longest = std::max(longest, len[k]);
      for (int k = 0; k < 3; ++k) {
        const uint32_t a = t[k], b = t[(k + 1) % 3];
        if (len[k] < p_.collapse_ratio * longest && in(a) && in(b) && (removable(a) || removable(b)))
          cand.push_back({mc, std::min(a, b), std::max(a, b)});
      }
    }
    std::sort(cand.begin(), cand.end(), [](const Cand& x, const Cand& y) {
      return x.worst != y.worst ? x.worst > y.worst : std::tie(x.a, x.b) < std::tie(y.a, y.b);
    });
    for (const Cand& c : cand) {
      if (dead_[idx(c.a)] || dead_[idx(c.b)]) continue;
      // The later-made vertex goes first (it is the one the edit made).
      if (!try_collapse(c.b, c.a)) try_collapse(c.a, c.b);
    }
  }

  // Edges of vertices earlier edits of a resident model made, shorter than coarsen_ratio of the
  // target, shortest first: the vertex collapses into its neighbour (Botsch & Kobbelt's
  // collapse of short edges, limited to those vertices), so a part edited again and again
  // keeps about the density the target asks for instead of every edit's vertices.
  void coarsen_pass(const std::vector<uint32_t>& faces) {
    dead_.resize(region_.size(), 0);
    ensure_sizes();
    struct Cand {
      double len;
      uint32_t a, b;
    };
    std::vector<Cand> cand;
    for (uint32_t f : faces)
      for (int k = 0; k < 3; ++k) {
        const uint32_t a = m_.tri[3 * f + k], b = m_.tri[3 * f + (k + 1) % 3];
        if (!in(a) || !in(b) || !(made_before(a) || made_before(b))) continue;
        const double len = norm(sub(pos(a), pos(b)));
        if (len < p_.coarsen_ratio * target(a, b)) cand.push_back({len, std::min(a, b), std::max(a, b)});
      }
    std::sort(cand.begin(), cand.end(), [](const Cand& x, const Cand& y) {
      return x.len != y.len ? x.len < y.len : std::tie(x.a, x.b) < std::tie(y.a, y.b);
    });
    cand.erase(std::unique(cand.begin(), cand.end(), [](const Cand& x, const Cand& y) { return x.a == y.a && x.b == y.b; }),
               cand.end());
    for (const Cand& c : cand) {
      if (dead_[idx(c.a)] || dead_[idx(c.b)]) continue;
      // The earlier edit's vertex first; the other way when it is removable too.
      const uint32_t u = made_before(c.a) ? c.a : c.b, w = u == c.a ? c.b : c.a;
      if (!try_collapse(u, w, true)) try_collapse(w, u, true);
    }
  }

  // A cap whose long edge is a chain edge (a, b) and whose apex n is free: n moves onto the
  // edge at its foot and the edge flips to n-y (y across it), so the chain runs a -> n -> b and
  // the cap is gone. Made when it raises the worst angle of the faces it changes and tilts none
  // more than collapse_tilt_deg.
  bool try_apex(uint32_t f) {
    for (uint32_t k = 0; k < 3; ++k) {
      const uint32_t c = 3 * f + k;  // corner at the apex n, opposite a -> b
      const uint32_t n = m_.tri[c], a = m_.tri[next_corner(c)], b = m_.tri[prev_corner(c)];
      if (!in(n) || !in(a) || !in(b) || !edge_locked(a, b) || on_chain(n) || locked_[idx(n)]) continue;
      if (!dead_.empty() && dead_[idx(n)]) continue;
      if (m_.ct.edge_status[c] != EdgeStatus::manifold) continue;
      const uint32_t o = m_.ct.opp[c];
      const uint32_t y = m_.tri[o];
      if (on_chain(y) || y == n || !smooth(n)) continue;
      const P3 A = pos(a), B = pos(b), N = pos(n), Y = pos(y);
      const P3 ab = sub(B, A);
      const double t = dot(sub(N, A), ab) / dot(ab, ab);
      if (!(t > 0.15 && t < 0.85)) continue;  // the chain's new edges not too short
      const P3 P = add(A, mul(ab, t));
      const double tilt_cos = std::cos(p_.collapse_tilt_deg * std::numbers::pi / 180);
      auto tilted = [&](const P3& n0, const P3& n1) {
        const double l0 = norm(n0), l1 = norm(n1);
        return !(l1 > 0) || !(dot(n0, n1) > tilt_cos * l0 * l1);
      };
      double before = std::max(max_cos(N, A, B), max_cos(Y, B, A)), after = -1;
      bool ok = true;
      for_each_fan_corner(m_.ct, n, [&](uint32_t q) {
        const uint32_t p1 = m_.tri[next_corner(q)], p2 = m_.tri[prev_corner(q)];
        if (face_of(q) == f) return;
        const P3 Q1 = pos(p1), Q2 = pos(p2);
        before = std::max(before, max_cos(N, Q1, Q2));
        after = std::max(after, max_cos(P, Q1, Q2));
        if (tilted(cross(sub(Q1, N), sub(Q2, N)), cross(sub(Q1, P), sub(Q2, P)))) ok = false;
      });
      if (!ok) continue;
      // The two faces the flip makes, (n, a, y) and (y, b, n), against (y, b, a) they replace.
      const P3 was = cross(sub(B, Y), sub(A, Y));
      if (tilted(was, cross(sub(A, P), sub(Y, P))) || tilted(was, cross(sub(B, Y), sub(P, Y)))) continue;
      after = std::max({after, max_cos(P, A, Y), max_cos(Y, B, P)});
      if (!(after < before - 1e-12)) continue;
      if (!flip_edge(m_, c)) continue;
      move_vertex(m_, n, P[0], P[1], P[2]);
      set_edge(a, b, false);
      set_edge(a, n, true);
      set_edge(n, b, true);
      chain_.set(n, 1);
      locked_[idx(n)] = 1;
      st_.chain_events.push_back({LocalRemeshStats::ChainEvent::Kind::inserted, {}, {n, a, b, t}});
      ++st_.apex_snaps;
      return true;
    }
    return false;
  }

  void apex_pass(const std::vector<uint32_t>& bad) {
    dead_.resize(region_.size(), 0);
    for (uint32_t f : bad) {
      const uint32_t t[3] = {m_.tri[3 * f], m_.tri[3 * f + 1], m_.tri[3 * f + 2]};
      bool near = false;
      for (uint32_t v : t) near = near || (in(v) && focus_[idx(v)]);
      if (near && shape_bad(t, true)) try_apex(f);
    }
  }

  // Slides chain vertex u (not a control point; an input vertex the chain passes through too:
  // it is in the ROI, so the solve moves it anyway) along one of its two chain edges, toward the neighbour where its
  // fan's worst angle is largest (sampled at sixteenths of the edge, then refined once), when
  // that raises it and tilts no face more than collapse_tilt_deg. The chain edge lies on the
  // surface and on the control segment's image, so the chain stays where it was laid.
  bool try_slide(uint32_t u) {
    if (!in(u) || (!dead_.empty() && dead_[idx(u)])) return false;
    if (keep_.get(u) != IndexScratch::kNone || !on_chain(u)) return false;
    const std::vector<uint32_t> along = chain_neighbours(u);
    if (along.size() != 2) return false;  // a node where chains meet stays
    const P3 U = pos(u);
    const double tilt_cos = std::cos(p_.collapse_tilt_deg * std::numbers::pi / 180);
    struct Face {
      P3 a, b, n;
    };
    std::vector<Face> fan;
    double before = -1;
    for_each_fan_corner(m_.ct, u, [&](uint32_t c) {
      const P3 A = pos(m_.tri[next_corner(c)]), B = pos(m_.tri[prev_corner(c)]);
      fan.push_back({A, B, cross(sub(A, U), sub(B, U))});
      before = std::max(before, max_cos(U, A, B));
    });
    // The fan's worst cosine with u at P; 2 when a face would turn over or tilt too far.
    auto worst_at = [&](const P3& P) {
      double w = -1;
      for (const Face& f : fan) {
        const P3 n1 = cross(sub(f.a, P), sub(f.b, P));
        const double l0 = norm(f.n), l1 = norm(n1);
        if (!(l1 > 0) || !(dot(f.n, n1) > tilt_cos * l0 * l1)) return 2.0;
        w = std::max(w, max_cos(P, f.a, f.b));
      }
      return w;
    };
    double best = before;
    uint32_t best_w = kNoVertex;
    double best_s = 0;
    for (uint32_t w : along) {
      const P3 d = sub(pos(w), U);
      for (int k = 1; k <= 12; ++k) {
        const double s = k / 16.0;
        const double q = worst_at(add(U, mul(d, s)));
        if (q < best - 1e-12) best = q, best_w = w, best_s = s;
      }
    }
    if (best_w == kNoVertex) return false;
    {
      const P3 d = sub(pos(best_w), U);
      const double s0 = best_s;
      for (double s : {s0 - 1.0 / 32, s0 + 1.0 / 32}) {
        if (!(s > 0 && s < 0.8)) continue;
        const double q = worst_at(add(U, mul(d, s)));
        if (q < best - 1e-12) best = q, best_s = s;
      }
    }
    const P3 P = add(U, mul(sub(pos(best_w), U), best_s));
    move_vertex(m_, u, P[0], P[1], P[2]);
    st_.chain_events.push_back({LocalRemeshStats::ChainEvent::Kind::slid, {u, best_w}, {u, best_w, kNoVertex, best_s}});
    ++st_.slides;
    return true;
  }

  // The chain vertices of the bad faces, in id order.
  void slide_pass(const std::vector<uint32_t>& bad) {
    std::vector<uint32_t> cand;
    for (uint32_t f : bad)
      for (int k = 0; k < 3; ++k) {
        const uint32_t v = m_.tri[3 * f + k];
        if (in(v) && on_chain(v)) cand.push_back(v);
      }
    std::sort(cand.begin(), cand.end());
    cand.erase(std::unique(cand.begin(), cand.end()), cand.end());
    for (uint32_t v : cand) try_slide(v);
  }

  uint32_t valence(uint32_t v) const { return for_each_fan_corner(m_.ct, v, [](uint32_t) {}); }

  // Flips b-d (the edge opposite corner c, whose face is (a, b, d)) when that raises the smaller
  // of the two faces' minimum angles, the two faces are nearly coplanar and the new faces keep
  // their orientation.
  bool try_flip(uint32_t c) {
    if (m_.ct.edge_status[c] != EdgeStatus::manifold) return false;
    const uint32_t o = m_.ct.opp[c];
    const uint32_t a = m_.tri[c], b = m_.tri[next_corner(c)], d = m_.tri[prev_corner(c)], e = m_.tri[o];
    if (!in(b) || !in(d) || edge_locked(b, d) || a == e) return false;
    // A face of three chain vertices would be flattened onto the control lines.
    auto fixed = [&](uint32_t v) { return chain_.get(v) != IndexScratch::kNone; };
    if (fixed(a) && fixed(e) && (fixed(b) || fixed(d))) return false;
    const P3 A = pos(a), B = pos(b), D = pos(d), E = pos(e);
    const P3 n1 = cross(sub(B, A), sub(D, A)), n2 = cross(sub(D, E), sub(B, E));
    const double crease = p_.flip_crease_deg * std::numbers::pi / 180;
    // Angles against the crease by cosines (no trigonometry in the hot loop): the angle between
    // u and v exceeds the crease when u.v < cos(crease) |u| |v|.
    const double cc = std::cos(crease);
    auto wider = [cc](const P3& u, const P3& v) {
      const double uu = dot(u, u), vv = dot(v, v);
      if (!(uu > 0 && vv > 0)) return false;
      return dot(u, v) < cc * std::sqrt(uu * vv);
    };
    if (wider(n1, n2)) return false;
    const P3 n3 = cross(sub(B, A), sub(E, A)), n4 = cross(sub(D, E), sub(A, E));
    const P3 navg = add(n1, n2);
    if (!(dot(n3, navg) > 0 && dot(n4, navg) > 0) || wider(n3, n4)) return false;
    const double before = std::max(max_cos(A, B, D), max_cos(E, D, B));
    const double after = std::max(max_cos(A, B, E), max_cos(E, D, A));
    if (!(after < before - 1e-12)) return false;
    if (valence(b) <= 3 || valence(d) <= 3) return false;
    return flip_edge(m_, c);
  }

  void flip_passes(const std::vector<uint32_t>& faces) {
    std::vector<std::pair<uint32_t, uint32_t>> edges;
    for (uint32_t f : faces)
      for (uint32_t k = 0; k < 3; ++k) {
        const uint32_t b = m_.tri[3 * f + k], d = m_.tri[3 * f + (k + 1) % 3];
        if (in(b) && in(d)) edges.emplace_back(std::min(b, d), std::max(b, d));
      }
    // Later passes try only the edges of the quads a flip changed: an edge whose two faces
    // did not change gives the same answer again.
    for (int pass = 0; pass < 3 && !edges.empty(); ++pass) {
      std::sort(edges.begin(), edges.end());
      edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
      std::vector<std::pair<uint32_t, uint32_t>> next;
      auto again = [&](uint32_t x, uint32_t y) {
        if (in(x) && in(y)) next.emplace_back(std::min(x, y), std::max(x, y));
      };
      for (const auto& [b, d] : edges) {
        const uint32_t h = find_halfedge(m_, b, d);
        if (h == kNoCorner) continue;
        const uint32_t c = prev_corner(h);
        if (m_.ct.edge_status[c] != EdgeStatus::manifold) continue;
        const uint32_t a = m_.tri[c], e = m_.tri[m_.ct.opp[c]];
        const uint32_t fb = m_.tri[next_corner(c)], fd = m_.tri[prev_corner(c)];
        if (!try_flip(c)) continue;
        ++st_.flips;
        again(a, fb), again(fb, e), again(e, fd), again(fd, a);
      }
      edges = std::move(next);
    }
  }

  // The free region vertices of the bad faces and their free neighbours, in region order.
  std::vector<uint32_t> movers_of(const std::vector<uint32_t>& faces) const {
    std::vector<uint32_t> ids;
    std::vector<uint32_t> ring;
    for (uint32_t f : faces)
      for (int k = 0; k < 3; ++k) {
        const uint32_t v = m_.tri[3 * f + k];
        if (!in(v)) continue;
        ids.push_back(idx(v));
        ring.clear();
        one_ring(m_.ct, m_.tri, v, ring);
        for (uint32_t u : ring)
          if (in(u)) ids.push_back(idx(u));
      }
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    std::vector<uint32_t> out;
    for (uint32_t i : ids)
      if (!locked_[i]) out.push_back(region_[i]);
    return out;
  }

  // Where v would go: a tangential step toward its fan's area-weighted centroid; false when v
  // stays (a border, a degenerate fan, or a vertex on a crease or at a corner: moved off it,
  // its faces would cut the edge of the solid off).
  bool proposal(uint32_t v, P3& now) const {
    const P3 V = pos(v);
    P3 normal{0, 0, 0}, centroid{0, 0, 0};
    double area = 0;
    bool keep = false;
    uint32_t n = 0;
    P3 first_n{0, 0, 0}, prev_n{0, 0, 0};
    const double crease_cos = std::cos(p_.feature_angle_deg * std::numbers::pi / 180);
    auto sharp = [&](const P3& a, const P3& b) {
      const double la = norm(a), lb = norm(b);
      return la > 0 && lb > 0 && dot(a, b) < crease_cos * la * lb;
    };
    for_each_fan_corner(m_.ct, v, [&](uint32_t c) {
      {
        const P3 Q1 = pos(m_.tri[next_corner(c)]), Q2 = pos(m_.tri[prev_corner(c)]);
        const P3 fn = cross(sub(Q1, V), sub(Q2, V));
        if (n == 0) first_n = fn;
        else if (sharp(prev_n, fn)) keep = true;
        prev_n = fn;
      }
      const EdgeStatus s1 = m_.ct.edge_status[next_corner(c)], s2 = m_.ct.edge_status[prev_corner(c)];
      if (s1 != EdgeStatus::manifold || s2 != EdgeStatus::manifold) keep = true;
      const P3 P1 = pos(m_.tri[next_corner(c)]), P2 = pos(m_.tri[prev_corner(c)]);
      const P3 fn = cross(sub(P1, V), sub(P2, V));
      normal = add(normal, fn);
      const double w = 0.5 * norm(fn) + 1e-300;
      centroid = add(centroid, mul(add(add(V, P1), P2), w / 3));
      area += w;
      ++n;
    });
    if (n >= 3 && sharp(prev_n, first_n)) keep = true;
    if (keep || n < 3) return false;
    const double nl = norm(normal);
    if (!(nl > 0)) return false;
    normal = mul(normal, 1 / nl);
    P3 delta = sub(mul(centroid, 1 / area), V);
    delta = sub(delta, mul(normal, dot(delta, normal)));
    now = add(V, mul(delta, p_.relax_lambda));
    return true;
  }

  // One sweep: proposals for all movers (projected onto the start surface in one batch), then
  // each kept in region order when no face around it turns over and its fan's worst angle does
  // not get worse (or stays above 30 degrees).
  void relax_sweep(const std::vector<uint32_t>& movers) {
    // A move its own fan refuses before projection (projection moves it by far less than the
    // step) is not projected: most refused moves are refused there.
    std::vector<uint32_t> who;
    std::vector<double> qx, qy, qz;
    for (uint32_t v : movers) {
      P3 now;
      if (!proposal(v, now)) continue;
      if (!acceptable(v, now)) {
        ++st_.rejected_moves;
        continue;
      }
      who.push_back(v);
      qx.push_back(now[0]), qy.push_back(now[1]), qz.push_back(now[2]);
    }
    if (who.empty()) return;
    std::vector<SurfacePoint> proj;
    if (ref_) {
      proj.resize(who.size());
      QueryOptions qo;
      qo.coherent = true;
      ref_->closest_points(MeshView{rx_, ry_, rz_, rtri_}, qx, qy, qz, proj, qo);
    }
    for (std::size_t k = 0; k < who.size(); ++k) {
      const uint32_t v = who[k];
      P3 now{qx[k], qy[k], qz[k]};
      if (ref_ && proj[k].where != Location::none) now = proj[k].point;
      if (now == pos(v)) continue;
      if (!acceptable(v, now)) {
        ++st_.rejected_moves;
        continue;
      }
      move_vertex(m_, v, now[0], now[1], now[2]);
      ++st_.moves;
    }
  }

  // v may go to `now` when no face around it turns over or tilts more than 60 degrees from the
  // fan's normal, and its fan's worst angle does not get worse (or stays above 30 degrees).
  bool acceptable(uint32_t v, const P3& now) const {
    const double good = 0.8660254037844387;  // cos 30: a fan this good may get a little worse
    const P3 V = pos(v);
    double worst = -1, worst_now = -1;  // the largest cosine: the smallest angle
    bool ok = true;
    P3 normal{0, 0, 0};
    for_each_fan_corner(m_.ct, v, [&](uint32_t c) {
      normal = add(normal, cross(sub(pos(m_.tri[next_corner(c)]), V), sub(pos(m_.tri[prev_corner(c)]), V)));
    });
    for_each_fan_corner(m_.ct, v, [&](uint32_t c) {
      if (!ok) return;
      const P3 P1 = pos(m_.tri[next_corner(c)]), P2 = pos(m_.tri[prev_corner(c)]);
      const P3 before = cross(sub(P1, V), sub(P2, V)), after = cross(sub(P1, now), sub(P2, now));
      if (!(dot(before, after) > 0) || dot(after, normal) < 0.5 * norm(after) * norm(normal)) ok = false;
      worst = std::max(worst, max_cos(V, P1, P2));
      worst_now = std::max(worst_now, max_cos(now, P1, P2));
    });
    return ok && (worst_now <= worst + 1e-12 || worst_now <= good);
  }
};

}  // namespace

double triangle_max_cos(const double* a, const double* b, const double* c) {
  return max_cos({a[0], a[1], a[2]}, {b[0], b[1], b[2]}, {c[0], c[1], c[2]});
}

double triangle_min_angle_deg(const double* a, const double* b, const double* c) {
  return min_angle({a[0], a[1], a[2]}, {b[0], b[1], b[2]}, {c[0], c[1], c[2]}) * 180 / std::numbers::pi;
}

LocalRemeshStats remesh_region(EditMesh& m, std::vector<uint32_t>& region, std::span<const uint32_t> locked,
                               std::vector<uint64_t>& locked_edges, std::span<const uint32_t> focus,
                               const LocalRemeshParams& params, std::span<const uint32_t> keep) {
  Remesher r(m, region, locked, locked_edges, focus, params, keep);
  return r.run();
}

}  // namespace lode::kernels
