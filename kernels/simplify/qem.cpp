// Constrained quadric-error edge collapse; the method, the rules and the parallel scheme are
// described in qem.hpp. This file keeps its own corner table (opp, vcorner over the kernel's copy
// of the faces), patched by every collapse, and a uniform grid of face boxes kept current.
#include "kernels/simplify/qem.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cassert>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <tuple>
#include <type_traits>
#include <utility>

#include "kernels/core/huge_page_allocator.hpp"
#include "kernels/core/parallel.hpp"
#include "kernels/core/radix_sort.hpp"
#include "kernels/geometry/predicates.hpp"
#include "kernels/geometry/tri_tri_intersect.hpp"
#include "kernels/geometry/vec3.hpp"
#include "kernels/spatial/self_intersection.hpp"
#include "kernels/topology/components.hpp"
#include "kernels/topology/corner_table.hpp"

namespace lode::kernels {
namespace {

constexpr uint32_t kNone = 0xFFFFFFFFu;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr float kInfF = std::numeric_limits<float>::infinity();
constexpr uint32_t kMaxFan = 1u << 16;  // bound on fan walks, so corrupt input can never loop
constexpr std::size_t kGrain = 2048;

// Vertex flags.
constexpr uint8_t kLocked = 1;   // never moves, never removed; may be a collapse target
constexpr uint8_t kFrozen = 2;   // never moves, never removed, never a target
constexpr uint8_t kBorder = 4;   // on a border edge
constexpr uint8_t kRemoved = 8;  // collapsed away (or in no face)

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// ---------------------------------------------------------------------------------------------
// Quadrics (Garland & Heckbert 1997): Q(p) = p^T A p + 2 b.p + c, plus the area w they cover.

struct Quadric {
  double a00 = 0, a01 = 0, a02 = 0, a11 = 0, a12 = 0, a22 = 0, b0 = 0, b1 = 0, b2 = 0, c = 0, w = 0;

  /// Adds weight * (n.p + d)^2 for a unit normal n.
  void add_plane(const Vec3d& n, double d, double weight) noexcept {
    a00 += weight * n.x * n.x;
    a01 += weight * n.x * n.y;
    a02 += weight * n.x * n.z;
    a11 += weight * n.y * n.y;
    a12 += weight * n.y * n.z;
    a22 += weight * n.z * n.z;
    b0 += weight * d * n.x;
    b1 += weight * d * n.y;
    b2 += weight * d * n.z;
    c += weight * d * d;
  }
  Quadric& operator+=(const Quadric& o) noexcept {
    a00 += o.a00, a01 += o.a01, a02 += o.a02, a11 += o.a11, a12 += o.a12, a22 += o.a22;
    b0 += o.b0, b1 += o.b1, b2 += o.b2, c += o.c, w += o.w;
    return *this;
  }
  [[nodiscard]] double eval(const Vec3d& p) const noexcept {
    const double x = p.x, y = p.y, z = p.z;
    return x * (a00 * x + 2.0 * (a01 * y + a02 * z + b0)) + y * (a11 * y + 2.0 * (a12 * z + b1)) +
           z * (a22 * z + 2.0 * b2) + c;
  }
  /// A p + b (half the gradient).
  [[nodiscard]] Vec3d half_gradient(const Vec3d& p) const noexcept {
    return {a00 * p.x + a01 * p.y + a02 * p.z + b0, a01 * p.x + a11 * p.y + a12 * p.z + b1,
            a02 * p.x + a12 * p.y + a22 * p.z + b2};
  }
  /// d^T A d.
  [[nodiscard]] double form(const Vec3d& d) const noexcept {
    return d.x * (a00 * d.x + 2.0 * (a01 * d.y + a02 * d.z)) + d.y * (a11 * d.y + 2.0 * a12 * d.z) + a22 * d.z * d.z;
  }
  /// The minimiser of Q when A is well conditioned: det A > 1e-3 (trace A / 3)^3 (A is
  /// positive semi-definite, so this bounds the smallest eigenvalue away from zero).
  [[nodiscard]] bool optimum(Vec3d& p) const noexcept {
    const double c00 = a11 * a22 - a12 * a12, c01 = a02 * a12 - a01 * a22, c02 = a01 * a12 - a02 * a11;
    const double det = a00 * c00 + a01 * c01 + a02 * c02;
    const double t = (a00 + a11 + a22) / 3.0;
    if (!(t > 0) || !(det > 1e-3 * t * t * t)) return false;
    const double c11 = a00 * a22 - a02 * a02, c12 = a01 * a02 - a00 * a12, c22 = a00 * a11 - a01 * a01;
    const double inv = 1.0 / det;
    p = {-(c00 * b0 + c01 * b1 + c02 * b2) * inv, -(c01 * b0 + c11 * b1 + c12 * b2) * inv,
         -(c02 * b0 + c12 * b1 + c22 * b2) * inv};
    return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
  }
};

// ---------------------------------------------------------------------------------------------
// Small geometry helpers.

// Coordinate projection dropping axis `drop`, cyclic so that the orientation of a projected
// triangle is the sign of component `drop` of its normal (as in tri_tri_intersect.cpp).
inline int orient_projected(const Vec3d& a, const Vec3d& b, const Vec3d& c, int drop) noexcept {
  switch (drop) {
    case 0:
      return orient2d(a.y, a.z, b.y, b.z, c.y, c.z);
    case 1:
      return orient2d(a.z, a.x, b.z, b.x, c.z, c.x);
    default:
      return orient2d(a.x, a.y, b.x, b.y, c.x, c.y);
  }
}
inline double second_coord(const Vec3d& p, int drop) noexcept {
  // The second kept coordinate of the projection above: (y, z) -> z, (z, x) -> x, (x, y) -> y.
  return drop == 0 ? p.z : (drop == 1 ? p.x : p.y);
}

/// Which way a triangle faces along each axis, exactly: bit k when its projection dropping axis
/// k (orient_projected) is positive, bit 3 + k when negative (neither: edge-on).
inline uint8_t facing(const Vec3d& a, const Vec3d& b, const Vec3d& c) noexcept {
  uint8_t m = 0;
  for (int k = 0; k < 3; ++k) {
    const int o = orient_projected(a, b, c, k);
    m = static_cast<uint8_t>(m | (o > 0 ? 1u << k : (o < 0 ? 8u << k : 0u)));
  }
  return m;
}

inline bool exactly_collinear(const Vec3d& a, const Vec3d& b, const Vec3d& c) noexcept {
  return orient_projected(a, b, c, 0) == 0 && orient_projected(a, b, c, 1) == 0 && orient_projected(a, b, c, 2) == 0;
}

/// Quality 4 sqrt(3) area / (sum of squared edge lengths): 1 equilateral, 0 degenerate.
inline double quality(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& n) noexcept {
  const double s = squared_norm(b - a) + squared_norm(c - b) + squared_norm(a - c);
  return s > 0 ? 2.0 * std::numbers::sqrt3 * norm(n) / s : 0.0;
}

struct FBox {
  float lo[3], hi[3];
};
// Branch-free (half the entries a query scans miss: a short-circuit test mispredicts).
inline bool overlap(const FBox& a, const FBox& b) noexcept {
  return static_cast<bool>(static_cast<int>(a.lo[0] <= b.hi[0]) & static_cast<int>(b.lo[0] <= a.hi[0]) &
                           static_cast<int>(a.lo[1] <= b.hi[1]) & static_cast<int>(b.lo[1] <= a.hi[1]) &
                           static_cast<int>(a.lo[2] <= b.hi[2]) & static_cast<int>(b.lo[2] <= a.hi[2]));
}
// The neighbouring floats of a finite f.
inline float step_down(float f) noexcept {
  uint32_t b;
  std::memcpy(&b, &f, sizeof(b));
  b = f == 0.0f ? 0x80000001u : (f > 0 ? b - 1 : b + 1);
  std::memcpy(&f, &b, sizeof(b));
  return f;
}
inline float step_up(float f) noexcept {
  uint32_t b;
  std::memcpy(&b, &f, sizeof(b));
  b = f == 0.0f ? 1u : (f > 0 ? b + 1 : b - 1);
  std::memcpy(&f, &b, sizeof(b));
  return f;
}
// Float bounds below and above v, with one more float of margin for the rounding of v itself
// (v is a world coordinate minus the origin, rounded once in double).
inline float down(double v) noexcept {
  float f = static_cast<float>(v);
  if (static_cast<double>(f) > v) f = step_down(f);
  return step_down(f);
}
inline float up(double v) noexcept {
  float f = static_cast<float>(v);
  if (static_cast<double>(f) < v) f = step_up(f);
  return step_up(f);
}
inline void grow(FBox& b, const FBox& o) noexcept {
  for (int k = 0; k < 3; ++k) b.lo[k] = std::min(b.lo[k], o.lo[k]), b.hi[k] = std::max(b.hi[k], o.hi[k]);
}
constexpr FBox kEmptyBox{{kInfF, kInfF, kInfF}, {-kInfF, -kInfF, -kInfF}};

uint32_t float_key(float f) noexcept {
  uint32_t k;
  static_assert(sizeof(k) == sizeof(f));
  std::memcpy(&k, &f, sizeof(k));
  return k;  // f >= 0: the bit pattern orders like the value
}

// deferred: valid, but the round's goal was reached by better-ranked collapses.
enum class Verdict : uint8_t { ok = 0, link, flip, quality, self_intersection, error, deferred };

// A collapse as planned: `removed` goes into `survivor`, which moves to p (world).
struct Plan {
  double cost = kInf;
  uint32_t removed = kNone, survivor = kNone;
  Vec3d p{0, 0, 0};
  bool moves = false;
};

// A picked collapse of the current round and what its checks found.
struct Job {
  uint32_t u = kNone, w = kNone;    // holder (whose candidate it is) and the other end
  uint32_t e0 = kNone, e1 = kNone;  // the corners opposite the edge in its one or two faces
  Plan plan;
  Verdict verdict = Verdict::ok;
  bool sv_star = false;       // the survivor's new star embeds (StarTest)
  uint8_t sv_cert = 0;        // and its certificate (see star_cert)
  uint32_t renamed = 0;       // corners of the removed vertex in surviving faces
  uint32_t offset = 0;        // where they are listed in the round's corner buffer
  uint32_t moved = 0;         // faces whose geometry changes
  uint32_t moved_offset = 0;  // where they are in the round's face buffer
  FBox reach{};               // a box holding every face the collapse removes, moves or keeps around its ends
  bool proved = false;        // free of self-intersections by the one-sheet proof (see one_sheet)
  uint32_t rank = 0;          // its place in the round's pick order
};

static_assert(std::is_trivially_destructible_v<Job>);  // kept in raw room (Simplifier::planned_)

// A face as it will be after a collapse (48 bytes: the round's buffer of them is tens of
// megabytes). Its corners are where they are now, but the survivor's, which is at the job's p
// (points_of).
struct NewFace {
  uint32_t id;
  uint32_t job;  // the job moving it (set when the round's grid is built)
  uint32_t v[3];
  FBox box;
  uint8_t facing;  // see facing()
};

// A grid entry, 16 bytes (queries scan some 200 per collapse, so their size is the scan's
// cost): the box quantised to 16 bits relative to its cell, rounded outwards (see quantise),
// and `ref`: a live face id, or with kPending the index of a face in the round's moved faces.
// A box narrower than 0.9 cell on every axis (nearly all) has one entry, in the cell of its low
// corner; a wider one has kWide and an entry in every cell it meets, with kBelow << k where it
// starts in an earlier cell on axis k.
struct GEntry {
  uint16_t lo[3], hi[3];
  uint32_t ref;
};
constexpr uint32_t kPending = 1u << 31;
constexpr uint32_t kWide = 1u << 30;
constexpr uint32_t kBelow = 1u << 27;
constexpr uint32_t kRefIndex = kBelow - 1;

struct Scratch {
  std::vector<uint32_t> cr, cs, nr, ns;
  struct Cert {
    uint32_t v, other;
    bool ok;
  };
  std::vector<Cert> cert;  // star certification cache for pairs with another collapse
  // Per vertex: (job stamp << 8) | (slot << 2) | state for the rim vertices (those of the moved
  // faces but the survivor) of the job being tested; state 1 unknown, 2 certified, 3 not
  // certified; slot 0-62 its bit in rim masks, kNoSlot for the rim vertices past 63.
  std::vector<uint32_t, HugePageAllocator<uint32_t>> mark;  // 2 MB at 1M faces
  std::vector<uint64_t> fmask;  // per moved face: the slots of its rim vertices
  std::vector<FBox> fbox;       // per moved face: its box (packed)
  std::vector<uint32_t> hits;   // the entries a query found
  std::vector<Vec3d> pts;       // the points a collapse's reach holds (check_local)
  uint32_t stamp = 0;
};

class Simplifier {
 public:
  Simplifier(const MeshView& m, std::span<const uint8_t> locked, const QemParams& p, const QemTopology* topo)
      : params_(p) {
    const auto t0 = Clock::now();
    nv_ = m.num_vertices();
    nf_ = m.num_faces();
    stats_.input_vertices = nv_;
    stats_.input_faces = nf_;
    x_.assign(m.x.begin(), m.x.end());
    y_.assign(m.y.begin(), m.y.end());
    z_.assign(m.z.begin(), m.z.end());
    tri_.assign(m.tri.begin(), m.tri.end());
    {
      double lo[3] = {kInf, kInf, kInf}, hi[3] = {-kInf, -kInf, -kInf};
      for (std::size_t v = 0; v < nv_; ++v) {
        lo[0] = std::min(lo[0], x_[v]), hi[0] = std::max(hi[0], x_[v]);
        lo[1] = std::min(lo[1], y_[v]), hi[1] = std::max(hi[1], y_[v]);
        lo[2] = std::min(lo[2], z_[v]), hi[2] = std::max(hi[2], z_[v]);
      }
      for (int k = 0; k < 3; ++k) origin_[k] = nv_ ? 0.5 * (lo[k] + hi[k]) : 0.0;
    }
    cos_turn_ = std::cos(std::clamp(params_.max_normal_turn_deg, 0.0, 180.0) * std::numbers::pi / 180.0);
    cos_feature_ = std::cos(std::clamp(params_.feature_angle_deg, 0.0, 180.0) * std::numbers::pi / 180.0);
    bound2_ = params_.max_error >= 0 && std::isfinite(params_.max_error) ? params_.max_error * params_.max_error : kInf;
    if (params_.target_faces > 0) {
      target_ = params_.target_faces;
    } else if (params_.target_ratio >= 0 && params_.target_ratio < 1) {
      target_ = static_cast<std::size_t>(std::llround(params_.target_ratio * static_cast<double>(nf_)));
    } else {
      target_ = 0;
      no_target_ = true;
    }
    stats_.target_faces = no_target_ ? 0 : target_;
    poll();  // the setup's first passes are copies and first-touch allocations: ~0.2 s each at 1M

    VertexCorners own_vc;
    CornerTable own_ct;
    if (!topo) {
      own_vc = build_vertex_corners(tri_, nv_);
      own_ct = build_corner_table(tri_, own_vc);
    }
    const VertexCorners& vc = topo ? *topo->vertex_corners : own_vc;
    const CornerTable& ct = topo ? *topo->corner_table : own_ct;
    if (topo && topo->spent == topo->corner_table) {
      opp_ = std::move(topo->spent->opp);  // 14 MB at 1M faces not copied
      vcorner_ = std::move(topo->spent->vcorner);
    } else if (topo) {
      opp_ = ct.opp;
      vcorner_ = ct.vcorner;
    } else {
      opp_ = std::move(own_ct.opp);
      vcorner_ = std::move(own_ct.vcorner);
    }
    const auto& status = ct.edge_status;
    poll();

    vflag_.assign(nv_, 0);
    blocked_.assign(nv_, 0);
    deg_.resize(nv_);
    fdead_.assign(nf_, 0);
    q_.resize(nv_);
    parent_.resize(nv_);
    touch_.assign(nv_, 0);
    apex_.assign(nv_, 0);
    stale_.assign(nv_, 0);
    poll();
    cert_.assign(nv_, 0);
    skip_.assign(nv_, {kNone, kNone, kNone});
    ecost_.assign(tri_.size(), kInfF);
    ccost_.assign(nv_, kInfF);
    cother_.assign(nv_, kNone);
    cslot_.assign(nv_, kNone);
    alive_faces_ = nf_;

    // Unit normal and area of every face.
    poll();
    std::vector<std::array<double, 4>, HugePageNoInitAllocator<std::array<double, 4>>> plane(nf_);  // written whole next
    parallel_blocks(nf_, kGrain, [&](std::size_t lo, std::size_t hi) {
      poll();
      for (std::size_t f = lo; f < hi; ++f) {
        const Vec3d A = pos(tri_[3 * f]), B = pos(tri_[3 * f + 1]), C = pos(tri_[3 * f + 2]);
        const Vec3d n = cross(B - A, C - A);
        const double len = norm(n);
        const Vec3d un = len > 0 ? n / len : Vec3d{0, 0, 0};
        plane[f] = {un.x, un.y, un.z, 0.5 * len};
      }
    });
    // Flags and quadrics, per vertex over its corners in increasing order (deterministic sums).
    const auto bad = [](EdgeStatus s) {
      return s == EdgeStatus::non_manifold || s == EdgeStatus::flipped || s == EdgeStatus::degenerate;
    };
    parallel_blocks(nv_, kGrain, [&](std::size_t lo, std::size_t hi) {
      poll();
      for (std::size_t vi = lo; vi < hi; ++vi) {
        const auto v = static_cast<uint32_t>(vi);
        parent_[v] = v;
        const uint32_t r0 = vc.offset[v], r1 = vc.offset[v + 1];
        deg_[v] = r1 - r0;
        uint8_t flags = (!locked.empty() && locked[v]) ? kLocked : 0;
        Quadric q;
        if (r0 == r1) {
          vflag_[v] = flags | kRemoved;
          q_[v] = q;
          continue;
        }
        bool defect = false, border = false;
        for (uint32_t k = r0; k < r1; ++k) {
          const uint32_t c = vc.corners[k];
          const EdgeStatus s1 = status[prev_corner(c)], s2 = status[next_corner(c)];
          defect = defect || bad(s1) || bad(s2);
          border = border || s1 == EdgeStatus::border || s2 == EdgeStatus::border;
        }
        if (!defect && fan_size(v) != r1 - r0) defect = true;  // a pinched (non-manifold) vertex
        if (defect) flags |= kFrozen;
        if (border) flags |= kBorder;
        vflag_[v] = flags;
        for (uint32_t k = r0; k < r1; ++k) {
          const uint32_t c = vc.corners[k];
          const auto& fp = plane[face_of(c)];
          if (!(fp[3] > 0)) continue;
          const uint32_t b = tri_[next_corner(c)], cc = tri_[prev_corner(c)];
          const Vec3d A = pos(v), B = pos(b), C = pos(cc);
          const Vec3d un{fp[0], fp[1], fp[2]};
          const Vec3d la = local(A);
          q.add_plane(un, -dot(un, la), fp[3]);
          q.w += fp[3];
          // Constraint planes through the edges v -> b (and, for a border, cc -> v).
          const auto constrain = [&](const Vec3d& e, const Vec3d& dir) {
            const Vec3d cm = cross(e, dir);
            const double ml = norm(cm);
            if (!(ml > 0)) return;
            const Vec3d um = cm / ml;
            q.add_plane(um, -dot(um, la), params_.constraint_weight * squared_norm(e));
          };
          const EdgeStatus s1 = status[prev_corner(c)], s2 = status[next_corner(c)];
          if (s1 == EdgeStatus::border) {
            constrain(B - A, un);
          } else if (s1 == EdgeStatus::manifold) {
            const auto& op = plane[face_of(opp_[prev_corner(c)])];
            const Vec3d n2{op[0], op[1], op[2]};
            if (op[3] > 0 && dot(un, n2) < cos_feature_) constrain(B - A, un + n2);
          }
          if (s2 == EdgeStatus::border) constrain(A - C, un);
        }
        q_[v] = q;
      }
    });
    for (std::size_t v = 0; v < nv_; ++v) {
      if (!(vflag_[v] & kRemoved)) ++alive_vertices_;
      area3_ += q_[v].w;  // each face's area three times
      if ((vflag_[v] & kFrozen) && !(vflag_[v] & kLocked)) ++stats_.frozen_vertices;
      if (vflag_[v] & kLocked) ++stats_.locked_vertices;
    }
    if (params_.check_self_intersections && params_.one_sheet_proof) find_sheets(m, vc);

    // Edge costs, one per undirected edge, stored at both of its corners.
    poll();
    parallel_blocks(tri_.size(), kGrain, [&](std::size_t lo, std::size_t hi) {
      poll();
      for (std::size_t ei = lo; ei < hi; ++ei) {
        const auto e = static_cast<uint32_t>(ei);
        const uint32_t o = opp_[e];
        if (o != kNone && o < e) continue;
        store_edge_cost(e);
      }
    });
    poll();
    parallel_blocks(nv_, kGrain, [&](std::size_t lo, std::size_t hi) {
      poll();
      for (std::size_t v = lo; v < hi; ++v) compute_candidate(static_cast<uint32_t>(v));
    });
    stats_.seconds_setup = seconds_since(t0);
  }

  void poll() const {
    if (params_.checkpoint) params_.checkpoint->poll("quadric simplification");
  }

  ~Simplifier() {
    if (planned_) HugePageAllocator<Job>().deallocate(planned_, planned_cap_);
  }
  Simplifier(const Simplifier&) = delete;
  Simplifier& operator=(const Simplifier&) = delete;

  QemResult run() {
    const auto t0 = Clock::now();
    loop();
    stats_.seconds_rounds = seconds_since(t0);
    const auto t1 = Clock::now();
    QemResult r = output();
    stats_.seconds_output = seconds_since(t1);
    stats_.seconds_grid = time_grid_;
    stats_.seconds_select = time_select_;
    stats_.seconds_check = time_check_;
    stats_.seconds_self_intersection = time_si_;
    stats_.seconds_apply = time_apply_;
    r.stats = stats_;
    return r;
  }

 private:
  // ---- sheets (the one-sheet proof, see one_sheet) ----
  /// fkey_: per face, its sheet (the index of its connected component when that component is a
  /// closed, consistently oriented manifold without self-intersections, else kNoSheet) << 6 |
  /// facing(). Such a component bounds a solid, so along any line the faces it crosses alternate
  /// in facing; collapses keep it so (they never break the manifold nor make an intersection).
  static constexpr uint32_t kNoSheet = (1u << 26) - 2, kEmptyCell = 0xFFFFFFFFu, kWideHome = 0xFFFFFFFFu;
  void find_sheets(const MeshView& m, const VertexCorners& vc) {
    const Components comp = connected_components(tri_, nv_);
    std::vector<uint8_t> dirty(comp.count, 0);
    for (std::size_t f = 0; f < nf_; ++f)
      for (int k = 0; k < 3; ++k)
        if (vflag_[tri_[3 * f + static_cast<std::size_t>(k)]] & (kBorder | kFrozen)) dirty[comp.face_component[f]] = 1;
    SelfIntersectionOptions so;
    so.vertex_corners = &vc;
    for (const auto& [f, g] : self_intersections(m, so)) dirty[comp.face_component[f]] = dirty[comp.face_component[g]] = 1;
    fkey_.resize(nf_);
    parallel_blocks(nf_, kGrain, [&](std::size_t lo, std::size_t hi) {
      poll();
      for (std::size_t f = lo; f < hi; ++f) {
        const uint32_t c = comp.face_component[f];
        const uint32_t sheet = dirty[c] || c >= kNoSheet ? kNoSheet : c;
        fkey_[f] = sheet << 6 | facing(pos(tri_[3 * f]), pos(tri_[3 * f + 1]), pos(tri_[3 * f + 2]));
      }
    });
  }

  // ---- positions ----
  [[nodiscard]] Vec3d pos(uint32_t v) const noexcept { return {x_[v], y_[v], z_[v]}; }
  [[nodiscard]] Vec3d local(const Vec3d& p) const noexcept {
    return {p.x - origin_[0], p.y - origin_[1], p.z - origin_[2]};
  }
  [[nodiscard]] FBox box_of(const Vec3d* t, int n) const noexcept {
    double lo[3] = {kInf, kInf, kInf}, hi[3] = {-kInf, -kInf, -kInf};
    for (int i = 0; i < n; ++i) {
      lo[0] = std::min(lo[0], t[i].x), hi[0] = std::max(hi[0], t[i].x);
      lo[1] = std::min(lo[1], t[i].y), hi[1] = std::max(hi[1], t[i].y);
      lo[2] = std::min(lo[2], t[i].z), hi[2] = std::max(hi[2], t[i].z);
    }
    FBox b;
    for (int k = 0; k < 3; ++k) b.lo[k] = down(lo[k] - origin_[k]), b.hi[k] = up(hi[k] - origin_[k]);
    return b;
  }
  // ---- fans on the kernel's corner table ----
  /// f(c) for the corners of v's fan from vcorner[v]; stops when f returns false.
  template <class F>
  void for_fan(uint32_t v, F&& f) const {
    const uint32_t first = vcorner_[v];
    if (first == kNone) return;
    uint32_t c = first, n = 0;
    do {
      if (!f(c)) return;
      const uint32_t o = opp_[prev_corner(c)];
      if (o == kNone) return;
      c = prev_corner(o);
    } while (c != first && ++n < kMaxFan);
  }
  [[nodiscard]] uint32_t fan_size(uint32_t v) const {
    uint32_t n = 0;
    for_fan(v, [&](uint32_t) { return ++n, true; });
    return n;
  }
  /// f(w, e) for every neighbour w of v, e = a corner opposite the edge (v, w); stops when f
  /// returns false, and then returns false.
  template <class F>
  bool for_edges(uint32_t v, F&& f) const {
    const uint32_t first = vcorner_[v];
    if (first == kNone) return true;
    bool go = true;
    for_fan(v, [&](uint32_t c) { return go = f(tri_[next_corner(c)], prev_corner(c)); });
    if (go && opp_[next_corner(first)] == kNone) go = f(tri_[prev_corner(first)], next_corner(first));
    return go;
  }

  // ---- costs ----
  /// The survivor of collapsing edge (u, w), or kNone when the rules forbid the collapse.
  [[nodiscard]] uint32_t survivor_of(uint32_t u, uint32_t w, bool border_edge) const noexcept {
    const uint8_t fu = vflag_[u], fw = vflag_[w];
    if (((fu | fw) & (kFrozen | kRemoved)) || u == w) return kNone;
    const bool lu = fu & kLocked, lw = fw & kLocked;
    if (lu && lw) return kNone;
    const bool bu = fu & kBorder, bw = fw & kBorder;
    if (bu && bw && !border_edge) return kNone;  // would pinch the surface
    if (bu != bw) {
      const uint32_t b = bu ? u : w, i = bu ? w : u;
      if (vflag_[i] & kLocked) return kNone;  // the border end would have to move inside
      return b;
    }
    if (lu) return u;
    if (lw) return w;
    return std::min(u, w);
  }

  [[nodiscard]] Plan plan_edge(uint32_t u, uint32_t w, bool border_edge) const noexcept {
    Plan pl;
    const uint32_t s = survivor_of(u, w, border_edge);
    if (s == kNone) return pl;
    pl.survivor = s;
    pl.removed = s == u ? w : u;
    Quadric q = q_[u];
    q += q_[w];
    const Vec3d pu = pos(u), pw = pos(w);
    const Vec3d lu = local(pu), lw = local(pw);
    double val;
    // A locked survivor, or the border end of an edge with one end on a border, stays exactly.
    const bool fixed = (vflag_[s] & kLocked) || ((vflag_[u] ^ vflag_[w]) & kBorder);
    if (fixed) {
      pl.p = pos(s);
      val = q.eval(s == u ? lu : lw);
    } else {
      // The optimum of the quadric when well conditioned and near the edge...
      Vec3d opt;
      const Vec3d d = lw - lu;
      if (q.optimum(opt) && squared_norm(opt - 0.5 * (lu + lw)) <= 4.0 * squared_norm(d)) {
        val = q.eval(opt);
        pl.p = {opt.x + origin_[0], opt.y + origin_[1], opt.z + origin_[2]};
      } else {
        // ...else the minimum on the segment [u, w] (endpoints exact when it is there).
        const double dad = q.form(d);
        const double g = dot(q.half_gradient(lu), d);
        const double t = dad > 0 ? std::clamp(-g / dad, 0.0, 1.0) : (q.eval(lu) <= q.eval(lw) ? 0.0 : 1.0);
        Vec3d best;
        if (t == 0.0) {
          best = lu, pl.p = pu;
        } else if (t == 1.0) {
          best = lw, pl.p = pw;
        } else {
          best = lu + t * d;
          pl.p = {best.x + origin_[0], best.y + origin_[1], best.z + origin_[2]};
        }
        val = q.eval(best);
      }
    }
    val = std::max(val, 0.0);
    pl.cost = q.w > 0 ? val / q.w : (val > 0 ? kInf : 0.0);
    pl.moves = !(pl.p == pos(s));
    return pl;
  }

  void store_edge_cost(uint32_t e) {
    const uint32_t u = tri_[next_corner(e)], w = tri_[prev_corner(e)];
    const uint32_t o = opp_[e];
    const Plan pl = plan_edge(u, w, o == kNone);
    const float c = pl.cost < kInf ? static_cast<float>(std::min(pl.cost, 1e38)) : kInfF;
    ecost_[e] = c;
    if (o != kNone) ecost_[o] = c;
  }

  /// The cheapest allowed collapse that removes v: ccost_[v], cother_[v].
  void compute_candidate(uint32_t v) {
    ccost_[v] = kInfF;
    cother_[v] = kNone;
    if ((vflag_[v] & (kRemoved | kFrozen | kLocked)) || blocked_[v]) return;
    float best = kInfF;
    uint32_t bw = kNone, be = kNone;
    const auto& sk = skip_[v];
    for_edges(v, [&](uint32_t w, uint32_t e) {
      const float c = ecost_[e];
      if (!(c < best || (c == best && c < kInfF && w < bw))) return true;
      if (w == sk[0] || w == sk[1] || w == sk[2]) return true;
      if (survivor_of(v, w, opp_[e] == kNone) != w) return true;
      best = c;
      bw = w;
      be = e;
      return true;
    });
    ccost_[v] = best;
    cother_[v] = bw;
    cslot_[v] = be;
  }
  /// The corner opposite candidate u's edge (u, cother_[u]) in one of its faces, as remembered
  /// with the candidate. Always current at the pick: a collapse changes only the faces around
  /// its removed vertex (renamed corners) and its two removed faces, whose vertices are all
  /// neighbours of its ends, so stale, and recomputed at the end of the round (the holders of
  /// refused collapses right away); no other collapse of the round touches a face around
  /// those holders, whose neighbours are never an end of another picked collapse. (Checking
  /// it cost a sixth of the pick: two cache misses per candidate.)
  [[nodiscard]] uint32_t edge_slot(uint32_t u) const noexcept {
    const uint32_t e = cslot_[u];
    assert(e != kNone && !fdead_[face_of(e)]);
    assert((tri_[next_corner(e)] == u && tri_[prev_corner(e)] == cother_[u]) ||
           (tri_[next_corner(e)] == cother_[u] && tri_[prev_corner(e)] == u));
    return e;
  }
  void clear_skips(uint32_t v) {
    skip_[v] = {kNone, kNone, kNone};
    blocked_[v] = 0;
  }
  void add_skip(uint32_t v, uint32_t w) {
    auto& sk = skip_[v];
    for (auto& s : sk) {
      if (s == kNone) {
        s = w;
        return;
      }
    }
    blocked_[v] = 1;
  }

  [[nodiscard]] FBox face_box(uint32_t f) const noexcept {
    const Vec3d t[3] = {pos(tri_[3 * f]), pos(tri_[3 * f + 1]), pos(tri_[3 * f + 2])};
    return box_of(t, 3);
  }

  // ---- the face grid, built whole for every round: each live face with its current box, and a
  // ---- pending entry for each face a checked collapse of the round would move.
  [[nodiscard]] double edge_estimate() const noexcept {
    return 1.52 * std::sqrt(area3_ / 3.0 / static_cast<double>(std::max<std::size_t>(alive_faces_, 1)));
  }
  /// Rebuilding every round costs a pass over the live faces' boxes (kept current in gbox_),
  /// but the cells stay contiguous, sized to the current faces and free of superseded entries:
  /// appending each round's entries to per-cell lists instead left half of every query's scan
  /// in scattered, mostly stale list nodes.
  /// Part one, run while the round's collapses are picked (it reads only the mesh as the last
  /// round left it, which the pick does not change, and the pick reads none of the grid): the
  /// live faces, the cells and, with proofs, the live faces' keys.
  void build_grid_live() {
    Big<FBox>& box = gbox_;
    // The live faces, in id order (dropping the dead ones costs a pass over the live ones only).
    if (!box.empty()) {
      std::erase_if(live_, [&](uint32_t f) { return fdead_[f] != 0; });
    } else {
      live_.reserve(nf_);
      for (std::size_t f = 0; f < nf_; ++f)
        if (!fdead_[f]) live_.push_back(static_cast<uint32_t>(f));
      // The extent is taken once: faces that move out later are clamped into the border cells.
      box.resize(nf_);
      parallel_blocks(nf_, kGrain, [&](std::size_t lo, std::size_t hi) {
        poll();
        for (std::size_t f = lo; f < hi; ++f)
          if (!fdead_[f]) box[f] = face_box(static_cast<uint32_t>(f));
      });
      const FBox all = deterministic_reduce(
          nf_, 65536, kEmptyBox,
          [&](std::size_t lo, std::size_t hi) {
            FBox b = kEmptyBox;
            for (std::size_t f = lo; f < hi; ++f)
              if (!fdead_[f]) grow(b, box[f]);
            return b;
          },
          [](FBox x, const FBox& y) {
            grow(x, y);
            return x;
          });
      for (int k = 0; k < 3; ++k) {
        glo_[k] = all.lo[k];
        gext_[k] = std::max(0.0, static_cast<double>(all.hi[k]) - static_cast<double>(all.lo[k]));
      }
    }
    const double faces = static_cast<double>(std::max<std::size_t>(alive_faces_, 1));
    const double vol = std::max(gext_[0], 1e-9) * std::max(gext_[1], 1e-9) * std::max(gext_[2], 1e-9);
    // Cells of about 3 edge lengths (measured best between 1 and 6 with entries in every cell a
    // box meets; with one entry per narrow box, 2.5-5 read within the noise), at most about 4
    // per face.
    const double h = std::max({3.0 * edge_estimate(), std::cbrt(vol / (4.0 * faces)), 1e-9});
    std::size_t cells = 1;
    for (int k = 0; k < 3; ++k) {
      gn_[k] = static_cast<uint32_t>(std::min(gext_[k] / h, 2048.0)) + 1;
      gtop_[k] = static_cast<float>(gn_[k] - 1);
      cells *= gn_[k];
    }
    ginv_ = static_cast<float>(1.0 / h);
    gmargin_ = static_cast<float>((kNarrow + 0.05) * h);
    gstart_.resize(cells + 1);
    gcursor_.resize(cells);
    if (fkey_.empty()) return;
    gcell_.resize(cells);
    gneed_.resize(cells);
    parallel_blocks(cells, 65536, [&](std::size_t lo, std::size_t hi) {
      poll();
      std::fill(gcell_.begin() + static_cast<std::ptrdiff_t>(lo), gcell_.begin() + static_cast<std::ptrdiff_t>(hi), kEmptyCell);
      std::fill(gneed_.begin() + static_cast<std::ptrdiff_t>(lo), gneed_.begin() + static_cast<std::ptrdiff_t>(hi), uint8_t{0});
    });
    ghome_.resize(nf_);
    parallel_blocks(live_.size(), kGrain, [&](std::size_t lo, std::size_t hi) {
      poll();
      for (std::size_t i = lo; i < hi; ++i) {
        const uint32_t f = live_[i];
        ghome_[f] = stamp_face(box[f], fkey_[f]);
      }
    });
  }
  /// A cell's key joined with key k (by compare-and-swap: the join is order-free).
  void stamp(std::size_t c, uint32_t k) noexcept {
    std::atomic_ref<uint32_t> cell(gcell_[c]);
    uint32_t old = cell.load(std::memory_order_relaxed);
    for (;;) {
      const uint32_t now = join_keys(old, k);
      if (now == old || cell.compare_exchange_weak(old, now, std::memory_order_relaxed)) break;
    }
  }
  /// Key k stamped on the cells a face with box b has entries in; returns its one cell, or
  /// kWideHome.
  uint32_t stamp_face(const FBox& b, uint32_t k) noexcept {
    if (narrow(b)) {
      const auto c = static_cast<uint32_t>(home_cell(b));
      stamp(c, k);
      return c;
    }
    for_cells(b, [&](std::size_t c, const uint32_t*) { stamp(c, k); });
    return kWideHome;
  }
  /// Part two, once the collapses are checked: the pending faces' keys, the proofs, and the
  /// entries (with proofs, only in the cells the queries of the unproved collapses scan).
  void build_grid(std::span<Job> jobs) {
    const Big<FBox>& box = gbox_;
    const std::size_t nlive = live_.size(), cells = gstart_.size() - 1;
    const auto pending = [&](auto&& f) {
      parallel_blocks(jobs.size(), 256, [&](std::size_t lo, std::size_t hi) {
        poll();
        for (std::size_t q = lo; q < hi; ++q) {
          const auto i = static_cast<uint32_t>(q);
          const Job& j = jobs[i];
          if (j.verdict != Verdict::ok) continue;
          for (uint32_t k = 0; k < j.moved; ++k) f(i, j.moved_offset + k);
        }
      });
    };
    // With proofs: first the cells' keys (every live and pending face stamps the cells its
    // entries would go to), then the proofs, and entries only in the cells that the queries
    // of the collapses left unproved scan.
    const bool proofs = !fkey_.empty();
    bool any_needed = !proofs;
    if (proofs) {
      mhome_.resize(mf_.size());
      pending([&](uint32_t, uint32_t m) { mhome_[m] = stamp_face(mf_[m].box, (fkey_[mf_[m].id] & ~63u) | mf_[m].facing); });
      std::atomic<bool> unproved{false};
      parallel_blocks(jobs.size(), 256, [&](std::size_t lo, std::size_t hi) {
        poll();
        for (std::size_t q = lo; q < hi; ++q) {
          Job& j = jobs[q];
          j.proved = j.verdict == Verdict::ok && one_sheet(j);
          if (j.verdict != Verdict::ok || j.proved || j.moved == 0) continue;
          unproved.store(true, std::memory_order_relaxed);
          for_query_cells(moved_box(j), [&](std::size_t c, const uint32_t*) {
            std::atomic_ref<uint8_t>(gneed_[c]).store(1, std::memory_order_relaxed);
            return true;
          });
        }
      });
      any_needed = unproved.load();
    }
    const auto needed = [&](std::size_t c) { return !proofs || gneed_[c] != 0; };
    // A pending face gets entries when it is wide or its one cell is needed.
    const auto has_entries = [&](uint32_t m) { return !proofs || mhome_[m] == kWideHome || gneed_[mhome_[m]] != 0; };
    std::fill(gstart_.begin(), gstart_.end(), 0u);
    const auto count = [&](const FBox& b) {
      if (narrow(b)) {
        const std::size_t c = home_cell(b);
        if (needed(c)) std::atomic_ref<uint32_t>(gstart_[c + 1]).fetch_add(1, std::memory_order_relaxed);
        return;
      }
      for_cells(b, [&](std::size_t c, const uint32_t*) {
        if (needed(c)) std::atomic_ref<uint32_t>(gstart_[c + 1]).fetch_add(1, std::memory_order_relaxed);
      });
    };
    const auto put = [&](const FBox& b, uint32_t ref) {
      uint32_t first[3];
      for (int k = 0; k < 3; ++k) first[k] = cell_of(b.lo[k], k);
      if (narrow(b)) {
        const std::size_t c = cell_index(first[0], first[1], first[2]);
        if (!needed(c)) return;
        GEntry e;
        e.ref = ref;
        for (int k = 0; k < 3; ++k) e.lo[k] = quantise(b.lo[k], k, first[k], false), e.hi[k] = quantise(b.hi[k], k, first[k], true);
        gitems_[std::atomic_ref<uint32_t>(gcursor_[c]).fetch_add(1, std::memory_order_relaxed)] = e;
        return;
      }
      ref |= kWide;
      for_cells(b, [&](std::size_t c, const uint32_t* at) {
        if (!needed(c)) return;
        GEntry e;
        e.ref = ref;
        for (int k = 0; k < 3; ++k) {
          e.lo[k] = quantise(b.lo[k], k, at[k], false);
          e.hi[k] = quantise(b.hi[k], k, at[k], true);
          if (first[k] < at[k]) e.ref |= kBelow << k;
        }
        gitems_[std::atomic_ref<uint32_t>(gcursor_[c]).fetch_add(1, std::memory_order_relaxed)] = e;
      });
    };
    // With proofs, only the live faces whose one cell is needed (or that are wide).
    std::span<const uint32_t> with_entries = live_;
    if (proofs && any_needed) {
      parallel_filter(
          nlive, [&](std::size_t i) { return ghome_[live_[i]] == kWideHome || gneed_[ghome_[live_[i]]] != 0; },
          [&](std::size_t i) { return live_[i]; }, gsel_);
      with_entries = gsel_;
    }
    if (any_needed) {
      parallel_blocks(with_entries.size(), kGrain, [&](std::size_t lo, std::size_t hi) {
        poll();
        for (std::size_t i = lo; i < hi; ++i) count(box[with_entries[i]]);
      });
      pending([&](uint32_t, uint32_t m) {
        if (has_entries(m)) count(mf_[m].box);
      });
    }
    for (std::size_t c = 1; c <= cells; ++c) gstart_[c] += gstart_[c - 1];
    gitems_.resize(gstart_[cells]);
    std::copy(gstart_.begin(), gstart_.end() - 1, gcursor_.begin());
    if (any_needed)
      parallel_blocks(with_entries.size(), kGrain, [&](std::size_t lo, std::size_t hi) {
        poll();
        for (std::size_t i = lo; i < hi; ++i) put(box[with_entries[i]], with_entries[i]);
      });
    // The order inside a cell varies with scheduling; every use of a cell is order-free.
    if (any_needed)
      pending([&](uint32_t i, uint32_t m) {
        if (!has_entries(m)) return;
        mf_[m].job = i;
        put(mf_[m].box, kPending | m);
      });
  }
  /// Two cell keys joined (sheet << 6 | facing bits): the common sheet or kNoSheet, the facing
  /// bits both have. Commutative and associative, so the keys do not depend on the order.
  static uint32_t join_keys(uint32_t a, uint32_t b) noexcept {
    if (a == kEmptyCell) return b;
    const uint32_t facing = a & b & 63u;
    return ((a >> 6) == (b >> 6) ? a & ~63u : kNoSheet << 6) | facing;
  }
  [[nodiscard]] FBox moved_box(const Job& j) const noexcept {
    FBox all = kEmptyBox;
    for (uint32_t i = 0; i < j.moved; ++i) grow(all, mf_[j.moved_offset + i].box);
    return all;
  }
  /// The one-sheet proof that collapse j makes no self-intersection, in place of testing its
  /// moved faces against the grid. It holds when every cell that a query of j.reach scans
  /// (so every face, live or pending, whose box meets the reach) belongs to j's sheet and faces
  /// the way the survivor's new star does along the axis its certificate projects on. Then,
  /// whichever of the round's other collapses are applied before it (their moved faces are in
  /// the keys too), the sheet is still closed and embedded and every face of it that meets the
  /// reach faces that way; two crossings of one line in the
  /// reach would face the same way, which a closed embedded surface cannot do (they alternate),
  /// so the surface inside the reach projects one to one. The faces around the ends project onto
  /// a polygon that the new star tiles exactly (it embeds: one orientation, winding one), and any
  /// other face meeting the new star away from its link would meet the old faces at the same
  /// point in the interior of their polygon, which the embedded surface rules out; on the link,
  /// the contacts are those the old faces had (shared vertices and edges). Collapses proved so
  /// and collapses tested against the better-ranked ones of their round compose, taken in rank
  /// order; the verdict is the one the grid test would give.
  [[nodiscard]] bool one_sheet(const Job& j) const {
    if (!j.sv_star || fkey_.empty()) return false;
    const uint32_t sheet = fkey_[face_of(j.e0)] >> 6;
    if (sheet >= kNoSheet) return false;
    const uint32_t want = facing_of(j.sv_cert);
    return for_query_cells(j.reach, [&](std::size_t c, const uint32_t*) {
      const uint32_t key = gcell_[c];
      return key == kEmptyCell || ((key >> 6) == sheet && (key & want) != 0);
    });
  }
  /// The cell coordinate of v on axis k: monotone in v (float rounding is), clamped.
  [[nodiscard]] uint32_t cell_of(float v, int k) const noexcept {
    const float t = (v - glo_[k]) * ginv_;
    if (!(t > 0)) return 0;  // also NaN
    return t >= gtop_[k] ? gn_[k] - 1 : static_cast<uint32_t>(t);  // truncation is floor for t > 0
  }
  /// Coordinate v on axis k relative to cell `cell`, in 16 bits spanning one cell below to one
  /// cell above it (values past that clamp), rounded down (up when `up`). Every step is
  /// monotone in v, so quantised boxes overlap whenever the boxes do (possibly more often).
  [[nodiscard]] uint16_t quantise(float v, int k, uint32_t cell, bool up) const noexcept {
    const float t = ((v - glo_[k]) * ginv_ - static_cast<float>(cell) + 1.0f) * 21845.0f;
    if (!(t > 0)) return 0;  // also NaN
    if (!(t < 65535.0f)) return 65535;
    const auto q = static_cast<uint32_t>(t);  // floor for t >= 0
    return static_cast<uint16_t>(up ? std::min<uint32_t>(q + 1, 65535) : q);
  }
  /// Narrower than 0.9 cell on every axis: one entry, which queries find by starting a cell
  /// early (the margin covers the rounding of lo - cell size).
  // At most 0.95: a narrow box's top must stay within the quantised range (two cells above
  // its cell's start). 0.5 made more boxes wide and cost more than the smaller scan saved.
  static constexpr float kNarrow = 0.9f;
  [[nodiscard]] bool narrow(const FBox& b) const noexcept {
    return (b.hi[0] - b.lo[0]) * ginv_ < kNarrow && (b.hi[1] - b.lo[1]) * ginv_ < kNarrow && (b.hi[2] - b.lo[2]) * ginv_ < kNarrow;
  }
  [[nodiscard]] std::size_t cell_index(uint32_t i, uint32_t j, uint32_t k) const noexcept {
    return (static_cast<std::size_t>(k) * gn_[1] + j) * gn_[0] + i;
  }
  [[nodiscard]] std::size_t home_cell(const FBox& b) const noexcept {
    return cell_index(cell_of(b.lo[0], 0), cell_of(b.lo[1], 1), cell_of(b.lo[2], 2));
  }
  template <class F>
  void for_cells(const FBox& b, F&& f) const {
    uint32_t lo[3], hi[3];
    for (int k = 0; k < 3; ++k) lo[k] = cell_of(b.lo[k], k), hi[k] = cell_of(b.hi[k], k);
    uint32_t at[3];
    for (at[2] = lo[2]; at[2] <= hi[2]; ++at[2])
      for (at[1] = lo[1]; at[1] <= hi[1]; ++at[1])
        for (at[0] = lo[0]; at[0] <= hi[0]; ++at[0])
          f(cell_index(at[0], at[1], at[2]), static_cast<const uint32_t*>(at));
  }
  /// f(cell, at) for the cells a query of box b scans (from a cell before b's on each axis, for
  /// the narrow entries); stops when f returns false, and then returns false.
  template <class F>
  bool for_query_cells(const FBox& b, F&& f) const {
    uint32_t from[3], hi[3];
    for (int k = 0; k < 3; ++k) from[k] = cell_of(b.lo[k] - gmargin_, k), hi[k] = cell_of(b.hi[k], k);
    for (uint32_t k = from[2]; k <= hi[2]; ++k)
      for (uint32_t j = from[1]; j <= hi[1]; ++j)
        for (uint32_t i = from[0]; i <= hi[0]; ++i) {
          const uint32_t at[3] = {i, j, k};
          if (!f(cell_index(i, j, k), static_cast<const uint32_t*>(at))) return false;
        }
    return true;
  }
  /// f(ref) once for every entry whose (quantised) box meets box b: a narrow entry in its one
  /// cell (from a cell before b's on each axis), a wide one in the cell holding the low corner
  /// of the two boxes' intersection; stops when f returns false.
  template <class F>
  bool query(const FBox& b, F&& f) const {
    uint32_t lo[3];
    for (int k = 0; k < 3; ++k) lo[k] = cell_of(b.lo[k], k);
    return for_query_cells(b, [&](std::size_t c, const uint32_t* at) {
      const uint32_t i = at[0], j = at[1], k = at[2];
      uint16_t qlo[3], qhi[3];
      for (int a = 0; a < 3; ++a) qlo[a] = quantise(b.lo[a], a, at[a], false), qhi[a] = quantise(b.hi[a], a, at[a], true);
      // A wide entry starting in an earlier cell on an axis is reported only in b's first
      // cell on that axis (cell_of is monotone: the intersection starts there), and none in
      // the cells before b's.
      const uint32_t later = (i != lo[0] ? kBelow : 0u) | (j != lo[1] ? kBelow << 1 : 0u) |
                             (k != lo[2] ? kBelow << 2 : 0u) | (i < lo[0] || j < lo[1] || k < lo[2] ? kWide : 0u);
      for (uint32_t t = gstart_[c]; t < gstart_[c + 1]; ++t) {
        const GEntry& e = gitems_[t];
        // Branch-free: most entries miss.
        const bool hit = static_cast<bool>(
            static_cast<int>(e.lo[0] <= qhi[0]) & static_cast<int>(qlo[0] <= e.hi[0]) &
            static_cast<int>(e.lo[1] <= qhi[1]) & static_cast<int>(qlo[1] <= e.hi[1]) &
            static_cast<int>(e.lo[2] <= qhi[2]) & static_cast<int>(qlo[2] <= e.hi[2]) &
            static_cast<int>((e.ref & later) == 0));
        if (hit && !f(e.ref)) return false;
      }
      return true;
    });
  }

  // ---- stars ----
  // The star of a vertex c with link edges (n1, n2), one per face (c, n1, n2) in face order
  // and forming a closed polygon, embeds in the coordinate projection dropping axis `drop`
  // when every face has the same strict orientation sigma there and the link winds once
  // around c: the projected faces then fill disjoint angular sectors around c, so no two faces
  // of the star meet outside their shared edges and vertex. Exact (orient2d and comparisons).
  struct StarTest {
    Vec3d c;
    int drop = 2, sigma = 1;
    int winding = 0;
    bool ok = true;
    StarTest(const Vec3d& centre, const Vec3d& normal) : c(centre) {
      const double ax = std::fabs(normal.x), ay = std::fabs(normal.y), az = std::fabs(normal.z);
      drop = (ax >= ay && ax >= az) ? 0 : (ay >= az ? 1 : 2);
      const double comp = drop == 0 ? normal.x : (drop == 1 ? normal.y : normal.z);
      sigma = comp > 0 ? 1 : -1;
      ok = comp != 0;
    }
    void add(const Vec3d& a, const Vec3d& b) noexcept {
      if (!ok) return;
      const int o = orient_projected(c, a, b, drop);
      if (o != sigma) {
        ok = false;
        return;
      }
      // Crossing rule (Sunday): link edges crossing the ray from c along the first kept axis.
      const double cv = second_coord(c, drop), av = second_coord(a, drop), bv = second_coord(b, drop);
      if (av <= cv) {
        if (bv > cv && o > 0) ++winding;
      } else if (bv <= cv && o < 0) {
        --winding;
      }
    }
    [[nodiscard]] bool embeds() const noexcept { return ok && (winding == 1 || winding == -1); }
  };

  // ---- one collapse, checked in three parallel phases against the mesh as it is ----
  /// Phase 1: the plan and how many faces it moves.
  Verdict prepare(Job& j) const {
    const uint32_t u = j.u, w = j.w;
    assert(w == cother_[u]);
    const uint32_t slot = edge_slot(u);
    j.plan = plan_edge(u, w, opp_[slot] == kNone);
    const Plan& pl = j.plan;
    if (pl.survivor == kNone) return Verdict::link;
    if (!(pl.cost <= bound2_)) return Verdict::error;
    j.e0 = slot;
    j.e1 = opp_[slot];
    if (j.e1 != kNone && tri_[j.e0] == tri_[j.e1]) return Verdict::link;
    const uint32_t k = j.e1 != kNone ? 2 : 1;
    const uint32_t r = pl.removed, sv = pl.survivor;
    if (deg_[r] < k || deg_[sv] < k) return Verdict::link;
    j.renamed = deg_[r] - k;
    j.moved = j.renamed + (pl.moves ? deg_[sv] - k : 0);
    return Verdict::ok;
  }

  /// Phase 2: topology (link condition), normal turn and quality; writes the moved faces to
  /// mf_ and decides whether the survivor's new star embeds (else tests the moved faces
  /// against each other).
  Verdict check_local(Job& j, Scratch& s) {
    const Plan& pl = j.plan;
    const uint32_t r = pl.removed, sv = pl.survivor;
    const uint32_t f0 = face_of(j.e0), f1 = j.e1 == kNone ? kNone : face_of(j.e1);
    const uint32_t a = tri_[j.e0], b = j.e1 == kNone ? kNone : tri_[j.e1];

    // Link condition: the ends' common neighbours are exactly the opposite vertices.
    const auto gather = [&](uint32_t v, std::vector<uint32_t>& corners, std::vector<uint32_t>& nbrs) {
      corners.clear();
      nbrs.clear();
      for_fan(v, [&](uint32_t c) {
        corners.push_back(c);
        nbrs.push_back(tri_[next_corner(c)]);
        return true;
      });
      if (!corners.empty() && opp_[next_corner(corners.front())] == kNone)
        nbrs.push_back(tri_[prev_corner(corners.front())]);
    };
    gather(r, s.cr, s.nr);
    gather(sv, s.cs, s.ns);
    std::size_t common = 0;
    for (uint32_t x : s.nr) {
      if (x == sv || std::find(s.ns.begin(), s.ns.end(), x) == s.ns.end()) continue;
      if (x != a && x != b) return Verdict::link;
      ++common;
    }
    if (common != (b == kNone ? 1u : 2u)) return Verdict::link;
    const auto lone = [&](uint32_t e) { return opp_[next_corner(e)] == kNone && opp_[prev_corner(e)] == kNone; };
    if (lone(j.e0) || (j.e1 != kNone && lone(j.e1))) return Verdict::link;
    for (uint32_t apex : {a, b})
      if (apex != kNone && deg_[apex] < ((vflag_[apex] & kBorder) ? 2u : 4u)) return Verdict::link;

    // Geometry of the faces that change: normal turn and quality.
    const Vec3d p = pl.p;
    const auto q_of = [&](uint32_t f) {
      const Vec3d A = pos(tri_[3 * f]), B = pos(tri_[3 * f + 1]), C = pos(tri_[3 * f + 2]);
      return quality(A, B, C, cross(B - A, C - A));
    };
    double q_old = q_of(f0), q_new = kInf;
    if (f1 != kNone) q_old = std::min(q_old, q_of(f1));
    NewFace* out = mf_.data() + j.moved_offset;
    uint32_t n = 0;
    Vec3d normal_sum{0, 0, 0};
    const auto visit = [&](uint32_t x, const std::vector<uint32_t>& corners) -> Verdict {
      for (uint32_t c : corners) {
        const uint32_t f = face_of(c);
        if (f == f0 || f == f1) continue;
        const uint32_t n1 = tri_[next_corner(c)], n2 = tri_[prev_corner(c)];
        const Vec3d X = pos(x), N1 = pos(n1), N2 = pos(n2);
        const Vec3d n_old = cross(N1 - X, N2 - X);
        const Vec3d n_new = cross(N1 - p, N2 - p);
        q_old = std::min(q_old, quality(X, N1, N2, n_old));
        const double qn = quality(p, N1, N2, n_new);
        q_new = std::min(q_new, qn);
        if (qn < 1e-6 && (qn == 0 || exactly_collinear(p, N1, N2))) return Verdict::quality;
        const double lo = norm(n_old);
        if (lo > 0 && dot(n_old, n_new) < cos_turn_ * lo * norm(n_new)) return Verdict::flip;
        if (n == j.moved) return Verdict::link;  // a fan that disagrees with the face counts
        NewFace& nf = out[n++];
        nf.id = f;
        const uint32_t k = c % 3;
        Vec3d t[3];
        for (uint32_t i = 0; i < 3; ++i) {
          const uint32_t cc = 3 * f + i;
          nf.v[i] = i == k ? sv : tri_[cc];
          t[i] = i == k ? p : pos(tri_[cc]);
        }
        nf.box = box_of(t, 3);
        nf.facing = params_.check_self_intersections ? facing(t[0], t[1], t[2]) : 0;
        normal_sum += n_new;
      }
      return Verdict::ok;
    };
    Verdict v = visit(r, s.cr);
    if (v == Verdict::ok && pl.moves) v = visit(sv, s.cs);
    if (v != Verdict::ok) return v;
    if (n != j.moved) return Verdict::link;
    if (q_new < params_.min_quality && q_new < q_old) return Verdict::quality;
    if (!params_.check_self_intersections) return Verdict::ok;

    // The survivor's new star (projection from the moved faces' summed normal); without a
    // certificate, its moved faces pairwise.
    j.sv_star = false;
    if (!((vflag_[r] | vflag_[sv]) & (kBorder | kFrozen))) {
      const auto at = [&](uint32_t x) { return x == r || x == sv ? p : pos(x); };
      StarTest st(p, normal_sum);
      for (const auto* corners : {&s.cr, &s.cs})
        for (uint32_t c : *corners) {
          const uint32_t f = face_of(c);
          if (f != f0 && f != f1) st.add(at(tri_[next_corner(c)]), at(tri_[prev_corner(c)]));
        }
      j.sv_star = st.embeds();
      if (j.sv_star) j.sv_cert = static_cast<uint8_t>(kCertValid | (st.sigma > 0 ? kCertPositive : 0) | st.drop);
      if (j.sv_star && !fkey_.empty()) {
        // Every vertex of the faces around the two ends, before and after.
        s.pts.assign({pos(r), pos(sv), p});
        for (const auto* nbrs : {&s.nr, &s.ns})
          for (uint32_t x : *nbrs) s.pts.push_back(pos(x));
        j.reach = box_of(s.pts.data(), static_cast<int>(s.pts.size()));
      }
    }
    if (!j.sv_star) {
      for (uint32_t i = 0; i < n; ++i)
        for (uint32_t k = i + 1; k < n; ++k)
          if (overlap(out[i].box, out[k].box)) {
            Vec3d ti[3], tk[3];
            points_of(out[i], j, ti);
            points_of(out[k], j, tk);
            if (faces_intersect_improperly(ti, out[i].v, tk, out[k].v)) return Verdict::self_intersection;
          }
    }
    return Verdict::ok;
  }

  /// A certificate that the current star of x embeds (StarTest in the projection of its summed
  /// normal): 0 when it does not (or x is on a border or frozen), else kCertValid | sign | axis.
  /// Computed lazily and cached in cert_ until the star changes (see refresh_boxes_and_certificates); the
  /// value depends only on the current mesh, so concurrent computations store the same byte.
  static constexpr uint8_t kCertValid = 0x80, kCertPositive = 0x04;
  uint8_t star_cert(uint32_t x) const {
    std::atomic_ref<uint8_t> slot(cert_[x]);
    const uint8_t cached = slot.load(std::memory_order_relaxed);
    if (cached != 0 || (vflag_[x] & (kBorder | kFrozen))) return cached;
    const Vec3d c = pos(x);
    Vec3d sum{0, 0, 0};
    for_fan(x, [&](uint32_t k) {
      sum += cross(pos(tri_[next_corner(k)]) - c, pos(tri_[prev_corner(k)]) - c);
      return true;
    });
    StarTest st(c, sum);
    for_fan(x, [&](uint32_t k) {
      st.add(pos(tri_[next_corner(k)]), pos(tri_[prev_corner(k)]));
      return st.ok;
    });
    if (!st.embeds()) return 0;
    const auto v = static_cast<uint8_t>(kCertValid | (st.sigma > 0 ? kCertPositive : 0) | st.drop);
    slot.store(v, std::memory_order_relaxed);
    return v;
  }
  /// The facing() bit of a face that keeps certificate `cert`: its sign along its axis.
  static uint32_t facing_of(uint8_t cert) noexcept { return ((cert & kCertPositive) ? 1u : 8u) << (cert & 3); }
  /// Whether collapse j keeps a star of x certified by `cert` embedded: its moved faces at x keep
  /// the certificate's strict orientation. (Each collapse replaces a stretch of x's link by a
  /// new one with the same ends; with every face positive the angles swept before and after are
  /// equal modulo 2 pi and both below 2 pi, so the link still winds once.)
  bool keeps(uint32_t x, uint8_t cert, const Job& j) const {
    const uint32_t want = facing_of(cert);
    const NewFace* mine = mf_.data() + j.moved_offset;
    for (uint32_t i = 0; i < j.moved; ++i) {
      const NewFace& f = mine[i];
      if (f.v[0] != x && f.v[1] != x && f.v[2] != x) continue;
      if (!(f.facing & want)) return false;
    }
    return true;
  }
  /// The corners of a face as collapse j would leave it.
  void points_of(const NewFace& f, const Job& j, Vec3d t[3]) const noexcept {
    for (int k = 0; k < 3; ++k) t[k] = f.v[k] == j.plan.survivor ? j.plan.p : pos(f.v[k]);
  }

  /// Whether the star of vertex x (not a survivor) embeds after collapse j and, when `other`
  /// is set, also collapse *other of the same round: their changes touch different faces of
  /// the star, and an embedding of any star holding two faces proves that pair proper. First
  /// from x's certificate, else by a full StarTest of that star (in the projection of j's
  /// moved face at x, then of the summed normal). Border and frozen stars are never certified.
  /// Cached per (x, other) in s.cert.
  bool certify(uint32_t x, const Job& j, const Job* other, uint32_t other_id, Scratch& s) const {
    for (const auto& c : s.cert)
      if (c.v == x && c.other == other_id) return c.ok;
    bool ok = false;
    if (!(vflag_[x] & (kBorder | kFrozen))) {
      const uint8_t cert = star_cert(x);
      ok = cert != 0 && keeps(x, cert, j) && (!other || keeps(x, cert, *other));
      if (!ok) ok = full_star_test(x, j, other);
    }
    s.cert.push_back({x, other_id, ok});
    return ok;
  }
  bool certify_rim(uint32_t x, const Job& j) const {
    if (vflag_[x] & (kBorder | kFrozen)) return false;
    const uint8_t cert = star_cert(x);
    return (cert != 0 && keeps(x, cert, j)) || full_star_test(x, j, nullptr);
  }
  bool full_star_test(uint32_t x, const Job& j, const Job* other) const {
    const Job* js[2] = {&j, other};
    const int nj = other ? 2 : 1;
    const auto at = [&](uint32_t v) {
      for (int i = 0; i < nj; ++i)
        if (v == js[i]->plan.removed || v == js[i]->plan.survivor) return js[i]->plan.p;
      return pos(v);
    };
    const auto gone = [&](uint32_t f) {
      for (int i = 0; i < nj; ++i)
        if (f == face_of(js[i]->e0) || (js[i]->e1 != kNone && f == face_of(js[i]->e1))) return true;
      return false;
    };
    const Vec3d c = pos(x);
    const auto run = [&](const Vec3d& normal) {
      StarTest st(c, normal);
      for_fan(x, [&](uint32_t k) {
        if (!gone(face_of(k))) st.add(at(tri_[next_corner(k)]), at(tri_[prev_corner(k)]));
        return st.ok;
      });
      return st.embeds();
    };
    const NewFace* mine = mf_.data() + j.moved_offset;
    for (uint32_t i = 0; i < j.moved; ++i)
      if (mine[i].v[0] == x || mine[i].v[1] == x || mine[i].v[2] == x) {
        Vec3d t[3];
        points_of(mine[i], j, t);
        if (run(cross(t[1] - t[0], t[2] - t[0]))) return true;
        break;
      }
    Vec3d sum{0, 0, 0};
    for_fan(x, [&](uint32_t k) {
      if (!gone(face_of(k))) sum += cross(at(tri_[next_corner(k)]) - c, at(tri_[prev_corner(k)]) - c);
      return true;
    });
    return run(sum);
  }

  /// Phase 3: the moved faces of job j against every face near them (as it is, or as a
  /// better-ranked collapse of this round would move it). Exact; pairs sharing a vertex whose
  /// new star embeds are proper and skipped.
  bool self_intersection_free(const Job& j, Scratch& s) const {
    if (j.moved == 0) return true;
    s.cert.clear();
    const uint32_t r = j.plan.removed, sv = j.plan.survivor;
    const bool moves = j.plan.moves;
    const NewFace* mine = mf_.data() + j.moved_offset;
    if (s.mark.size() != nv_) s.mark.assign(nv_, 0);
    if (++s.stamp >= (1u << 24)) {
      std::fill(s.mark.begin(), s.mark.end(), 0u);
      s.stamp = 1;
    }
    constexpr uint32_t kNoSlot = 63;
    const uint32_t tag = s.stamp << 8;
    FBox all = kEmptyBox;
    uint32_t slots = 0;
    s.fmask.resize(j.moved);
    s.fbox.resize(j.moved);
    for (uint32_t i = 0; i < j.moved; ++i) {
      grow(all, mine[i].box);
      s.fbox[i] = mine[i].box;
      uint64_t fm = 0;
      for (uint32_t v : mine[i].v) {
        if (v == sv) continue;
        uint32_t& m = s.mark[v];
        if ((m & ~255u) != tag) m = tag | ((slots < kNoSlot ? slots++ : kNoSlot) << 2) | 1u;
        const uint32_t slot = (m >> 2) & 63u;
        if (slot != kNoSlot) fm |= uint64_t{1} << slot;
      }
      s.fmask[i] = fm;
    }
    // The entries first, each one's face prefetched, then their tests: the face look-ups of a
    // query's some 50 entries are cache misses, and this way they overlap.
    s.hits.clear();
    query(all, [&](uint32_t ref) {
      if (ref & kPending) {
        __builtin_prefetch(&mf_[ref & kRefIndex]);
      } else {
        __builtin_prefetch(&tri_[3 * std::size_t{ref & kRefIndex}]);
        __builtin_prefetch(&gbox_[ref & kRefIndex]);
      }
      s.hits.push_back(ref);
      return true;
    });
    const FBox* fbox = s.fbox.data();
    const uint64_t* fmask = s.fmask.data();
    return std::all_of(s.hits.begin(), s.hits.end(), [&](uint32_t ref) {
      if (ref & kPending) {
        // A face as another collapse of this round would move it: only better-ranked ones count.
        const NewFace& o = mf_[ref & kRefIndex];
        const uint32_t b = o.job;
        if (jobs_[b].rank >= j.rank) return true;
        for (uint32_t i = 0; i < j.moved; ++i) {
          if (!overlap(fbox[i], o.box)) continue;
          const NewFace& f = mine[i];
          bool proper = false;
          for (uint32_t v : o.v)
            if ((v == f.v[0] || v == f.v[1] || v == f.v[2]) && certify(v, j, &jobs_[b], b, s)) proper = true;
          if (proper) continue;
          Vec3d ft[3], ot[3];
          points_of(f, j, ft);
          points_of(o, jobs_[b], ot);
          if (faces_intersect_improperly(ft, f.v, ot, o.v)) return false;
        }
        return true;
      }
      const uint32_t g = ref & kRefIndex;
      const uint32_t gv[3] = {tri_[3 * g], tri_[3 * g + 1], tri_[3 * g + 2]};
      const FBox& gb = gbox_[g];
      // Which of g's vertices have a certified new star (pairs through them are proper): the
      // survivor's is in every moved face; the rim vertices' as a mask of their slots.
      uint64_t proper = 0;
      bool has_sv = false;
      for (int k = 0; k < 3; ++k) {
        const uint32_t v = gv[k];
        if (v == r || (moves && v == sv)) return true;  // replaced or moved: tested already
        if (v == sv) {
          has_sv = true;
          continue;
        }
        uint32_t& m = s.mark[v];
        if ((m & ~255u) != tag) continue;  // not a vertex of the moved faces
        if ((m & 3u) == 1u) m = (m & ~3u) | (certify_rim(v, j) ? 2u : 3u);
        if ((m & 3u) == 2u && ((m >> 2) & 63u) != kNoSlot) proper |= uint64_t{1} << ((m >> 2) & 63u);
      }
      if (has_sv && j.sv_star) return true;
      bool have = false;
      Vec3d gt[3];
      for (uint32_t i = 0; i < j.moved; ++i) {
        if ((fmask[i] & proper) || !overlap(fbox[i], gb)) continue;
        const NewFace& f = mine[i];
        if (!have) {
          for (int k = 0; k < 3; ++k) gt[k] = pos(gv[k]);
          have = true;
        }
        Vec3d ft[3];
        points_of(f, j, ft);
        if (faces_intersect_improperly(ft, f.v, gt, gv)) return false;
      }
      return true;
    });
  }

  // ---- one collapse: apply. Collapses of one round are at least two edges apart, so their
  // ---- writes never overlap except at a shared opposite vertex (atomic below).
  void apply(const Job& j) {
    const uint32_t r = j.plan.removed, sv = j.plan.survivor;
    const uint32_t f0 = face_of(j.e0), f1 = j.e1 == kNone ? kNone : face_of(j.e1);
    const uint32_t a = tri_[j.e0], b = j.e1 == kNone ? kNone : tri_[j.e1];
    // Rename the removed vertex's corners.
    uint32_t* ren = renamed_.data() + j.offset;
    uint32_t n = 0;
    for_fan(r, [&](uint32_t c) {
      const uint32_t f = face_of(c);
      if (f != f0 && f != f1) ren[n++] = c;
      return true;
    });
    assert(n == j.renamed);
    for (uint32_t k = 0; k < n; ++k) tri_[ren[k]] = sv;
    // Join the two edges of each removed face that become one.
    uint32_t alive_corner = kNone;
    const auto unlink = [&](uint32_t e, uint32_t apex) {
      const uint32_t c1 = next_corner(e), c2 = prev_corner(e);
      const uint32_t X = opp_[c1], Y = opp_[c2];
      if (X != kNone) opp_[X] = Y;
      if (Y != kNone) opp_[Y] = X;
      // A border apex whose fan started at e starts after it (X is then a border).
      std::atomic_ref<uint32_t> vc(vcorner_[apex]);
      if (vc.load(std::memory_order_relaxed) == e)
        vc.store(X != kNone ? next_corner(X) : prev_corner(Y), std::memory_order_relaxed);
      std::atomic_ref<uint32_t>(deg_[apex]).fetch_sub(1, std::memory_order_relaxed);
      if (alive_corner == kNone) alive_corner = X != kNone ? prev_corner(X) : next_corner(Y);
    };
    unlink(j.e0, a);
    if (j.e1 != kNone) unlink(j.e1, b);
    fdead_[f0] = 1;
    if (f1 != kNone) fdead_[f1] = 1;
    vflag_[r] |= kRemoved;
    ccost_[r] = kInfF;
    parent_[r] = sv;
    x_[sv] = j.plan.p.x, y_[sv] = j.plan.p.y, z_[sv] = j.plan.p.z;
    q_[sv] += q_[r];
    deg_[sv] += deg_[r] - (f1 != kNone ? 4 : 2);
    if (vflag_[r] & kBorder) vflag_[sv] |= kBorder;
    const uint32_t vs = vcorner_[sv];
    if (face_of(vs) == f0 || face_of(vs) == f1) vcorner_[sv] = alive_corner;
    if (vflag_[sv] & kBorder) {
      // The fan start: walk back to the border.
      const uint32_t from = vcorner_[sv];
      uint32_t c = from;
      for (uint32_t steps = 0; steps < kMaxFan; ++steps) {
        const uint32_t o = opp_[next_corner(c)];
        if (o == kNone) break;
        const uint32_t pc = next_corner(o);
        if (pc == from) break;
        c = pc;
      }
      vcorner_[sv] = c;
    }
  }

  /// Right after the collapse is applied (while its neighbourhood is in cache): edge costs
  /// around the survivor, whose candidate and its neighbours' are marked stale (the round's
  /// number; a neighbour of two survivors is marked by both, with the same value). Other
  /// collapses of the round being applied meanwhile change nothing this reads: the survivor's
  /// fan, its neighbours' flags, quadrics and positions are theirs only if an end of theirs
  /// were next to the survivor, which the picking rules out.
  void refresh_costs(const Job& j, uint32_t round) {
    stale_[j.plan.survivor] = round;
    for_edges(j.plan.survivor, [&](uint32_t x, uint32_t e) {
      store_edge_cost(e);
      std::atomic_ref<uint32_t>(stale_[x]).store(round, std::memory_order_relaxed);
      return true;
    });
  }
  /// Then the moved faces' boxes and keys for the next round's grid, and the certificates.
  /// Still in the apply pass: the grid and the certificates are not read there, and the moved
  /// faces and the survivor are this collapse's alone.
  void refresh_boxes_and_certificates(const Job& j) {
    const NewFace* mine = mf_.data() + j.moved_offset;
    if (!gbox_.empty())
      for (uint32_t k = 0; k < j.moved; ++k) gbox_[mine[k].id] = mine[k].box;
    if (!fkey_.empty())
      for (uint32_t k = 0; k < j.moved; ++k) fkey_[mine[k].id] = (fkey_[mine[k].id] & ~63u) | mine[k].facing;
    // Star certificates: the survivor's new star was tested; a neighbour's stays valid only if
    // every collapse that changed its star kept it (others clear it; clearing is order-free).
    // Every moved face holds the survivor, so its other corners are the neighbours whose stars
    // change; each face is looked at once (keeps() per neighbour looked at all of them).
    const uint32_t sv = j.plan.survivor;
    cert_[sv] = j.sv_cert;
    for (uint32_t k = 0; k < j.moved; ++k)
      for (const uint32_t x : mine[k].v) {
        if (x == sv) continue;
        std::atomic_ref<uint8_t> slot(cert_[x]);
        const uint8_t c = slot.load(std::memory_order_relaxed);
        if (c != 0 && !(mine[k].facing & facing_of(c))) slot.store(0, std::memory_order_relaxed);
      }
  }

  // ---- rounds ----
  /// Job indices sorted by the holder vertex (each vertex holds at most one job).
  void by_vertex(const std::vector<std::pair<uint32_t, uint32_t>>& picked, std::vector<uint32_t>& out) {
    out.resize(picked.size());
    for (std::size_t i = 0; i < picked.size(); ++i) out[i] = static_cast<uint32_t>(i);
    stable_radix_sort(out, sort_tmp_, [&](uint32_t i) { return uint64_t{picked[i].first}; }, radix_key_bits(nv_));
  }
  /// The candidates (cost key, vertex) within the bound, in vertex order, collected in parallel.
  using Ranked = std::vector<std::pair<uint32_t, uint32_t>, HugePageNoInitAllocator<std::pair<uint32_t, uint32_t>>>;
  void collect_candidates(float bound, Ranked& order) const {
    parallel_filter(
        nv_, [&](std::size_t v) { return ccost_[v] < kInfF && ccost_[v] <= bound; },
        [&](std::size_t v) { return std::pair<uint32_t, uint32_t>{float_key(ccost_[v]), static_cast<uint32_t>(v)}; }, order);
  }

  void loop() {
    const bool si = params_.check_self_intersections;
    tbb::enumerable_thread_specific<Scratch> scratch;
    Ranked order, tmp;  // written whole by collect_candidates and the sort
    auto& jobs = jobs_;
    std::vector<uint32_t> vorder;
    for (uint32_t round = 1;; ++round) {
      if (!no_target_ && alive_faces_ <= target_) break;
      if (round > params_.max_rounds) break;
      if (params_.cancel && params_.cancel->load(std::memory_order_relaxed)) {
        stats_.cancelled = true;
        break;
      }
      poll();
      if (params_.checkpoint && !no_target_ && nf_ > target_)
        params_.checkpoint->report(static_cast<double>(nf_ - std::min(nf_, alive_faces_)) / static_cast<double>(nf_ - target_));

      // Rank the candidates by (cost, vertex id).
      auto t = Clock::now();
      collect_candidates(bound2_ < kInf ? static_cast<float>(std::min(bound2_, 1e38)) : kInfF, order);
      if (order.empty()) break;
      stats_.rounds = round;
      // Stable on the cost: ties stay in vertex order.
      stable_radix_sort(order, tmp, [](const std::pair<uint32_t, uint32_t>& e) { return uint64_t{e.first}; }, 32);

      // Pick, cheapest first, collapses whose ends are not in the one-rings of the ends of
      // those already picked and that share no opposite vertex with them, up to the error goal
      // (1.5x the cost at the goal's rank, after meshoptimizer) while short of the face goal,
      // then spares (see qem.hpp).
      const std::size_t goal = no_target_ ? alive_faces_ : alive_faces_ - target_;
      const std::size_t goal_collapses = std::max<std::size_t>(1, goal / 2);
      float error_goal = kInfF;
      if (goal_collapses < order.size()) {
        float f;
        std::memcpy(&f, &order[goal_collapses].first, sizeof(f));
        error_goal = 1.5f * f;
      }
      // Picks go on past the goal (twice it, and at least 512 collapses more): near the end many
      // picks are refused, and the valid ones past the goal are only deferred (see below), so
      // the last faces do not take a round each.
      const std::size_t pick_goal = goal + std::max<std::size_t>(goal, 1024);
      // Meanwhile the other threads, which the serial pick leaves idle, start the round's grid
      // and plan the picked collapses (prepare), a chunk at a time: both read only the mesh as
      // the last round left it, which the pick does not change. The plans land in rank order
      // (raw room for every candidate: picked_ never reallocates under them).
      tbb::task_group meanwhile;
      if (si) meanwhile.run([this] { build_grid_live(); });
      picked_.clear();
      picked_.reserve(order.size());
      if (planned_cap_ < order.size()) {
        if (planned_) HugePageAllocator<Job>().deallocate(planned_, planned_cap_);
        planned_ = nullptr, planned_cap_ = 0;
        planned_ = HugePageAllocator<Job>().allocate(order.size());
        planned_cap_ = order.size();
      }
      std::size_t chunk_from = 0;
      const auto plan_chunk = [&](std::size_t to) {
        if (to == chunk_from) return;
        meanwhile.run([this, lo = chunk_from, to] {
          for (std::size_t i = lo; i < to; ++i) {
            Job& j = *::new (static_cast<void*>(planned_ + i)) Job{};
            std::tie(j.u, j.w) = picked_[i];
            j.rank = static_cast<uint32_t>(i);
            j.verdict = prepare(j);
          }
        });
        chunk_from = to;
      };
      std::size_t removing = 0;
      for (const auto& [key, u] : order) {
        if (removing >= pick_goal) break;
        float c;
        std::memcpy(&c, &key, sizeof(c));
        // (Spares past the goal are taken whatever their cost: only refusals above make them count.)
        if (c > error_goal && removing > goal / 6 && removing < goal) break;
        const uint32_t w = cother_[u];
        if (touch_[u] == round || touch_[w] == round) continue;
        const uint32_t slot = edge_slot(u);
        const uint32_t a = tri_[slot], o = opp_[slot], b = o == kNone ? kNone : tri_[o];
        if (apex_[a] == round || (b != kNone && apex_[b] == round)) continue;
        apex_[a] = round;
        if (b != kNone) apex_[b] = round;
        const auto stamp = [&](uint32_t x, uint32_t) { return touch_[x] = round, true; };
        touch_[u] = touch_[w] = round;
        for_edges(u, stamp);
        for_edges(w, stamp);
        picked_.emplace_back(u, w);
        removing += o == kNone ? 1 : 2;
        if (picked_.size() - chunk_from == kPlanChunk) plan_chunk(picked_.size());
      }
      plan_chunk(picked_.size());
      time_select_ += seconds_since(t);
      t = Clock::now();
      meanwhile.wait();
      time_grid_ += seconds_since(t);  // what the grid and the plans had left after the pick
      if (picked_.empty()) break;

      // Check in parallel against the mesh as it is: plans, local rules, self-intersections.
      // The jobs are put in vertex order (nearby in memory, read in sequence by the parallel
      // passes), each keeping its rank; every decision uses the rank order.
      t = Clock::now();
      by_vertex(picked_, vorder);
      jobs.resize(picked_.size());
      byrank_.resize(picked_.size());
      for (std::size_t k = 0; k < vorder.size(); ++k) {
        jobs[k] = planned_[vorder[k]];
        byrank_[vorder[k]] = static_cast<uint32_t>(k);
      }
      const auto for_jobs = [&](std::size_t grain, auto&& f) {
        parallel_blocks(jobs.size(), grain, [&](std::size_t lo, std::size_t hi) {
          poll();
          for (std::size_t k = lo; k < hi; ++k) f(static_cast<uint32_t>(k));
        });
      };
      uint32_t moved = 0;
      for (Job& j : jobs) {
        if (j.verdict != Verdict::ok) continue;
        j.moved_offset = moved;
        moved += j.moved;
      }
      mf_.resize(moved);
      for_jobs(32, [&](uint32_t i) {
        if (jobs[i].verdict == Verdict::ok) jobs[i].verdict = check_local(jobs[i], scratch.local());
      });
      time_check_ += seconds_since(t);
      if (si) {
        t = Clock::now();
        build_grid(jobs);
        time_grid_ += seconds_since(t);
        t = Clock::now();
        std::atomic<std::size_t> proved{0};
        for_jobs(16, [&](uint32_t i) {
          if (jobs[i].verdict != Verdict::ok) return;
          if (jobs[i].proved) {
            proved.fetch_add(1, std::memory_order_relaxed);
            return;
          }
          if (!self_intersection_free(jobs[i], scratch.local())) jobs[i].verdict = Verdict::self_intersection;
        });
        stats_.one_sheet_proofs += proved.load();
        time_si_ += seconds_since(t);
      }

      // Refusals (serial, in rank order), then apply the rest in parallel.
      t = Clock::now();
      std::size_t removed = 0;
      for (const uint32_t at : byrank_) {
        Job& j = jobs[at];
        // Every check of a job reads only the mesh and the moves of better-ranked jobs, so the
        // valid jobs past the goal can be left out (they are picked again, unrefused, if needed).
        if (j.verdict == Verdict::ok && removed >= goal) j.verdict = Verdict::deferred;
        switch (j.verdict) {
          case Verdict::ok:
            removed += j.e1 != kNone ? 2 : 1;
            continue;
          case Verdict::deferred:
            continue;
          case Verdict::link:
            ++stats_.refused_link;
            break;
          case Verdict::flip:
            ++stats_.refused_flip;
            break;
          case Verdict::quality:
            ++stats_.refused_quality;
            break;
          case Verdict::self_intersection:
            ++stats_.refused_self_intersection;
            break;
          case Verdict::error:
            break;
        }
        add_skip(j.u, j.w);
        compute_candidate(j.u);
      }
      // The kept jobs are applied where they are, in vertex order (nothing from here on depends
      // on the rank order); their renamed corners are listed in that order.
      std::size_t kept = 0;
      uint32_t offset = 0;
      for (Job& j : jobs) {
        if (j.verdict != Verdict::ok) continue;
        j.offset = offset;
        offset += j.renamed;
        ++kept;
        alive_faces_ -= j.e1 != kNone ? 2 : 1;
        stats_.max_error = std::max(stats_.max_error, std::sqrt(j.plan.cost));
      }
      renamed_.resize(offset);
      for_jobs(64, [&](uint32_t i) {
        if (jobs[i].verdict != Verdict::ok) return;
        apply(jobs[i]);
        refresh_costs(jobs[i], round);
        refresh_boxes_and_certificates(jobs[i]);
      });
      // The stale candidates, in vertex order, with no atomics (the per-collapse refresh this
      // replaced counted the survivors next to each neighbour to spare some of them and
      // claimed the shared ones: measured the same, with more code).
      parallel_blocks(nv_, kGrain, [&](std::size_t lo, std::size_t hi) {
        poll();
        for (std::size_t v = lo; v < hi; ++v)
          if (stale_[v] == round) {
            clear_skips(static_cast<uint32_t>(v));
            compute_candidate(static_cast<uint32_t>(v));
          }
      });
      stats_.collapses += kept;
      alive_vertices_ -= kept;
      // Dense again when most vertex slots are dead (and another round will run).
      if (params_.compact && 2 * alive_vertices_ < nv_ && (no_target_ || alive_faces_ > target_)) compact();
      time_apply_ += seconds_since(t);
    }
    // Vertices held back by the error bound.
    for (std::size_t v = 0; v < nv_; ++v) {
      if (vflag_[v] & (kRemoved | kFrozen | kLocked)) continue;
      const float c = ccost_[v];
      if (c < kInfF && bound2_ < kInf && c > static_cast<float>(bound2_)) ++stats_.refused_error;
    }
  }

  /// The vertex that x was collapsed into, through every collapse since the last compaction.
  [[nodiscard]] uint32_t root(uint32_t x) const noexcept {
    for (std::size_t steps = 0; parent_[x] != x && steps < nv_; ++steps) x = parent_[x];
    return x;
  }

  // ---- compaction: the live vertices and faces renumbered densely, in their order ----
  // Every rule that compares ids (ties in the rank and the candidates, the survivor of an
  // edge, the vertex order of the jobs, the output's order) sees the same order, so the
  // collapses and the output are the same bits; only the scattered reads of the later rounds
  // hit fewer cache lines (per collapse they cost twice those of a fresh mesh of the same size).

  /// a[map[i] * group + k] = f(a[i * group + k]) for the kept i, then a cut to n_new: in place,
  /// in increasing i (map[i] <= i, so nothing is overwritten before it is read), one streaming
  /// pass; the arrays go in parallel with each other (a scratch copy per array, in parallel
  /// over elements, moved every byte twice and took 50-60 ms at 1M faces). Empty arrays
  /// (features not in use) stay empty.
  template <class Arr, class F>
  static void gather(Arr& a, std::span<const uint32_t> map, std::size_t group, std::size_t n_new, F f) {
    if (a.empty()) return;
    for (std::size_t i = 0; i < map.size(); ++i) {
      const uint32_t m = map[i];
      if (m == kNone) continue;
      for (std::size_t k = 0; k < group; ++k) a[m * group + k] = f(a[i * group + k]);
    }
    a.resize(n_new);
  }
  void compact() {
    std::vector<uint32_t, HugePageNoInitAllocator<uint32_t>> vmap(nv_), fmap(nf_);
    const auto nv = static_cast<uint32_t>(parallel_ranks(nv_, [&](std::size_t v) { return !(vflag_[v] & kRemoved); }, vmap, kNone));
    const auto nf = static_cast<uint32_t>(parallel_ranks(nf_, [&](std::size_t f) { return fdead_[f] == 0; }, fmap, kNone));
    // Each input vertex's place: the live vertex it is or went into, renumbered.
    if (orig_.empty()) {
      orig_.resize(nv_);
      parallel_blocks(nv_, kGrain, [&](std::size_t lo, std::size_t hi) {
        poll();
        for (std::size_t v = lo; v < hi; ++v) orig_[v] = vmap[root(static_cast<uint32_t>(v))];
      });
    } else {
      parallel_blocks(orig_.size(), kGrain, [&](std::size_t lo, std::size_t hi) {
        poll();
        for (std::size_t v = lo; v < hi; ++v)
          if (orig_[v] != kNone) orig_[v] = vmap[root(orig_[v])];
      });
    }
    const auto vid = [&](uint32_t v) { return v == kNone ? kNone : vmap[v]; };
    const auto corner = [&](uint32_t c) {
      return c == kNone || fmap[c / 3] == kNone ? kNone : 3 * fmap[c / 3] + c % 3;
    };
    const auto same = [](auto x) { return x; };
    const std::span<const uint32_t> vm(vmap.data(), nv_), fm(fmap.data(), nf_);
    tbb::task_group arrays;
    const auto per_vertex = [&](auto& a, auto f) { arrays.run([&a, f, vm, nv] { gather(a, vm, 1, nv, f); }); };
    const auto per_face = [&](auto& a, std::size_t group, auto f) {
      arrays.run([&a, f, fm, group, nf] { gather(a, fm, group, group * nf, f); });
    };
    per_vertex(q_, same);  // the largest first
    per_face(tri_, 3, vid);
    per_face(opp_, 3, corner);
    per_face(ecost_, 3, same);
    per_face(gbox_, 1, same);
    per_face(fkey_, 1, same);
    per_vertex(x_, same);
    per_vertex(y_, same);
    per_vertex(z_, same);
    per_vertex(deg_, same);
    per_vertex(vcorner_, corner);
    per_vertex(vflag_, same);
    per_vertex(blocked_, same);
    per_vertex(cert_, same);
    per_vertex(ccost_, same);
    per_vertex(cother_, vid);
    per_vertex(cslot_, corner);
    per_vertex(touch_, same);
    per_vertex(apex_, same);
    per_vertex(stale_, same);
    // Skips name live vertices only: a vertex with skips whose neighbour goes is next to the
    // survivor, so stale, and its skips are cleared.
    per_vertex(skip_, [vid](std::array<uint32_t, 3> sk) {
      for (auto& w : sk) {
        [[maybe_unused]] const uint32_t was = w;
        w = vid(w);
        assert(was == kNone || w != kNone);
      }
      return sk;
    });
    arrays.wait();
    parent_.resize(nv);
    parallel_blocks(nv, kGrain, [&](std::size_t lo, std::size_t hi) {
      poll();
      for (std::size_t v = lo; v < hi; ++v) parent_[v] = static_cast<uint32_t>(v);
    });
    fdead_.assign(nf, 0);
    if (!live_.empty()) {
      live_.resize(nf);
      parallel_blocks(nf, kGrain, [&](std::size_t lo, std::size_t hi) {
        poll();
        for (std::size_t f = lo; f < hi; ++f) live_[f] = static_cast<uint32_t>(f);
      });
    }
    nv_ = nv;
    nf_ = nf;
    ++stats_.compactions;
  }

  QemResult output() {
    QemResult out;
    std::vector<uint32_t> newid(nv_, kNone);
    std::vector<uint8_t> used(nv_, 0);
    std::size_t faces = 0;
    for (std::size_t f = 0; f < nf_; ++f) {
      if (fdead_[f]) continue;
      ++faces;
      for (int k = 0; k < 3; ++k) used[tri_[3 * f + static_cast<std::size_t>(k)]] = 1;
    }
    uint32_t n = 0;
    for (std::size_t v = 0; v < nv_; ++v)
      if (used[v]) newid[v] = n++;
    out.x.resize(n), out.y.resize(n), out.z.resize(n);
    for (std::size_t v = 0; v < nv_; ++v) {
      if (!used[v]) continue;
      out.x[newid[v]] = x_[v], out.y[newid[v]] = y_[v], out.z[newid[v]] = z_[v];
    }
    out.tri.reserve(3 * faces);
    for (std::size_t f = 0; f < nf_; ++f) {
      if (fdead_[f]) continue;
      for (int k = 0; k < 3; ++k) out.tri.push_back(newid[tri_[3 * f + static_cast<std::size_t>(k)]]);
    }
    // Each input vertex through the compactions (orig_), then along the collapses since.
    const std::size_t nin = orig_.empty() ? nv_ : orig_.size();
    out.vertex_map.resize(nin);
    parallel_blocks(nin, kGrain, [&](std::size_t lo, std::size_t hi) {
      poll();
      for (std::size_t v = lo; v < hi; ++v) {
        const uint32_t x = orig_.empty() ? static_cast<uint32_t>(v) : orig_[v];
        out.vertex_map[v] = x == kNone ? kNone : newid[root(x)];
      }
    });
    stats_.output_vertices = n;
    stats_.output_faces = faces;
    return out;
  }

  QemParams params_;
  QemStats stats_;
  std::size_t nv_ = 0, nf_ = 0, alive_faces_ = 0, target_ = 0;
  bool no_target_ = false;
  double origin_[3] = {0, 0, 0};
  double cos_turn_ = 0, cos_feature_ = 0, bound2_ = kInf, area3_ = 0;
  double time_grid_ = 0, time_si_ = 0, time_select_ = 0, time_check_ = 0, time_apply_ = 0;
  // The per-vertex and per-face state: written whole at setup, so on huge pages (a million-face
  // mesh has ~300 MB of it; 4 KiB first-touch faults were a good part of the setup).
  template <class T>
  using State = std::vector<T, HugePageAllocator<T>>;
  State<double> x_, y_, z_;
  State<uint32_t> tri_, deg_;
  CornerTable::Array<uint32_t> opp_, vcorner_;  // taken over from the corner table (moved, not copied)
  State<uint8_t> vflag_, fdead_;
  // Per vertex: every edge it tried was refused; it waits for its neighbourhood to change. Not
  // a vflag_ bit: the candidate pass clears it while neighbours read their flags.
  State<uint8_t> blocked_;
  mutable State<uint8_t> cert_;  // star certificates (star_cert)
  State<Quadric> q_;
  State<float> ecost_, ccost_;
  State<uint32_t> cother_, cslot_, parent_, touch_, apex_, stale_;
  State<std::array<uint32_t, 3>> skip_;
  std::size_t alive_vertices_ = 0;
  // Per input vertex once compacted (empty before): the live vertex it is or went into.
  State<uint32_t> orig_;
  // The round's buffers, each a few megabytes in the first rounds at 1M faces: on huge pages
  // (the project's VM takes ~12 us per 4 KiB first-touch fault).
  std::vector<uint32_t, HugePageNoInitAllocator<uint32_t>> renamed_;  // the round's renamed corners, per job
  // The round's moved faces (36 MB in the first round at 1M faces): each slot is written by
  // check_local before anything reads it, so it is neither zeroed nor on 4 KiB pages.
  std::vector<NewFace, HugePageNoInitAllocator<NewFace>> mf_;
  std::vector<Job, HugePageAllocator<Job>> jobs_;  // the round's picked collapses (in rank order when picked, then in vertex order)
  // The round's picks as planned during the pick, in rank order: raw room for every candidate
  // (a Job is trivially destructible; only the picked ones are written).
  static constexpr std::size_t kPlanChunk = 512;
  Job* planned_ = nullptr;
  std::size_t planned_cap_ = 0;
  std::vector<uint32_t> byrank_;  // the jobs' places in vertex order, in rank order
  std::vector<std::pair<uint32_t, uint32_t>> picked_;  // the round's picks (holder, other end), in rank order
  std::vector<uint32_t> sort_tmp_;
  // The face grid.
  float glo_[3] = {0, 0, 0}, gtop_[3] = {0, 0, 0}, ginv_ = 1, gmargin_ = 1;
  double gext_[3] = {0, 0, 0};
  uint32_t gn_[3] = {1, 1, 1};
  // Tens of megabytes rebuilt and appended to each round: huge pages (the first round's
  // entries took ~0.9 s of first-touch faults on 4 KiB pages at 1M faces).
  template <class T>
  using Big = std::vector<T, HugePageAllocator<T>>;
  Big<uint32_t> gstart_, gcursor_;
  Big<GEntry> gitems_;
  Big<FBox> gbox_;
  Big<uint32_t> gcell_;   // per cell, for the one-sheet proof (see build_grid)
  Big<uint8_t> gneed_;    // per cell: scanned by a query of an unproved collapse
  Big<uint32_t> ghome_;   // per live face: the cell of its one entry, or kWideHome
  std::vector<uint32_t, HugePageNoInitAllocator<uint32_t>> live_, gsel_;  // the live faces; those with entries (with proofs)
  Big<uint32_t> mhome_;   // per moved face of the round: the cell of its one entry, or kWideHome
  State<uint32_t> fkey_;  // per face: sheet << 6 | facing (see find_sheets); empty: no proofs
};

}  // namespace

QemResult simplify_qem(const MeshView& mesh, std::span<const uint8_t> locked, const QemParams& params,
                       const QemTopology* topology) {
  assert(locked.empty() || locked.size() == mesh.num_vertices());
  assert(mesh.num_faces() < (std::size_t{1} << 27));
  assert(!topology || (topology->corner_table && topology->vertex_corners &&
                       topology->corner_table->opp.size() == mesh.tri.size() &&
                       (!topology->spent || topology->spent == topology->corner_table)));
  Simplifier s(mesh, locked, params, topology);
  return s.run();
}

}  // namespace lode::kernels
