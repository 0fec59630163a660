// slicing.cpp — the slicing contact search (Algorithm 1 of the paper).
//
// Every stage of the search is a minimum (the advance, each joint's first
// touch) or a membership (the points on a link) over the points of the slice
// region. Each is answered by one depth-first branch-and-bound traversal of
// the octree: a node is entered only when a lower bound of the stage's value
// over the node's box (its oriented frame when the octree has a tighter one,
// else its object-frame AABB, mapped to an enclosing box in the gripper frame
// G) can still reach the best value found so far; children are
// entered best bound first, as in knn. Leaves apply the same closed forms to
// each point as a linear scan would, and ties go to the smaller point index, so
// the answer does not depend on the traversal order.
//
// The points on the links (the contact stage) are not searched for again: the
// advance and each closing phase also set aside every point that can lie within
// the contact tolerance of their link in the final pose (nodes that may hold
// one are entered whatever their bound), and the contact stage measures those.
// The superset test is a band beside the stage's current cut-off: tol wide at
// first (plus a few ulps), and the patch tolerance (at most tol) once the link
// itself has touched a point (its closest point is then on it, so only points
// within the patch tolerance can join its patch). The contact stage runs its
// own traversal instead when a band would have to widen again, when a link's
// buffer fills with points that still pass, when the gripper starts inside
// the object by less than tol (the palm's distances are then |gap|, not the
// gap the advance sets aside by), or when the palm is thinner than tol
// (points behind its back, which the advance never visits, can touch it).
//
// All finger geometry is computed for finger 0 in "canonical" finger-plane
// coordinates (x, z of G); finger 1 is handled by mirroring x. A link at
// absolute angle phi has direction d = (sin phi, cos phi) and closes along
// m = (cos phi, -sin phi).
#include "slicegrasp/slicing.hpp"

#include <cmath>
#include <limits>

#include "slicegrasp/normals.hpp"

namespace slicegrasp {
namespace {

constexpr Real kBig = std::numeric_limits<Real>::max();
constexpr Real kPi = Real(3.14159265358979323846);
// Arc length (m) below which a first touch counts as "no motion": the joint is blocked.
constexpr Real kBlockedArc = Real(1e-6);
// Added to a pseudo-angle cut-off that comes from an angle, so rounding in
// the cut-off never prunes a point the linear scan would keep.
constexpr Real kPseudoSlack = Real(1e-5);
// The same margin as an angle (rad): a pseudo-angle step of 1e-5 is at most
// 2e-5 rad, so a cut-off line this far past the mid-plane or the joint limit
// contains every point such a cut-off keeps.
constexpr Real kTurnSlack = Real(1e-4);
// Depth (m) by which the closed fingers' links must cross to collide.
constexpr Real kCrossSlack = Real(1e-6);
// Depth-first traversal: at most 8 entries pushed per level.
constexpr std::size_t kSearchStack = 8 * kOctreeMaxDepth + 1;

inline Real cross_phi(Real wx, Real wz, Real vx, Real vz) noexcept { return wz * vx - wx * vz; }

// Monotone stand-in for the closing rotation from w to v (b >= 0 half-plane):
// 0 at 0 rad, 1 at pi/2, 2 at pi.
inline Real pseudo_angle(Real a, Real b) noexcept {
  const Real s = std::abs(a) + b;
  return s > Real(0) ? Real(1) - a / s : Real(0);
}

// Pseudo-angle limit of a rotation span in [0, pi]; spans >= pi accept every b >= 0.
inline Real pseudo_limit(Real span) noexcept {
  if (span >= kPi) return Real(2);
  if (span <= Real(0)) return Real(0);
  return pseudo_angle(std::cos(span), std::sin(span));
}

// An object-frame box seen in G: its centre m, the ranges of x, y, z, and
// the finger-plane (x, z) images of its three half-axes, whose sum with
// signs is the box's projection (a hexagon), so the box's extent along any
// finger-plane direction u is sum_k |u . e_k| without visiting corners.
struct GBox {
  Real lo[3], hi[3];
  Real mx, mz;
  Real ex[3], ez[3];

  // Largest |u . (p - m)| over the box's points p, for (ux, uz) in the plane.
  Real support(Real ux, Real uz) const noexcept {
    return std::abs(ux * ex[0] + uz * ez[0]) + std::abs(ux * ex[1] + uz * ez[1]) +
           std::abs(ux * ex[2] + uz * ez[2]);
  }
};

// Maps object-frame points and boxes into G (origin t, axes the columns of R).
struct GFrame {
  Real r[3][3];  // r[k]: axis k of G in the object frame
  Real a[3][3];  // |r[k]|, for box half-extents
  Vec3 t;

  GFrame(const Mat3& R, const Vec3& origin) noexcept : t(origin) {
    for (int k = 0; k < 3; ++k) {
      for (int j = 0; j < 3; ++j) {
        r[k][j] = R(j, k);
        a[k][j] = std::abs(R(j, k));
      }
    }
  }
  // G coordinates of p; false (x, z not computed) when |y| > ymax.
  bool point(const Eigen::Map<const Vec3>& p, Real ymax, Real* g) const noexcept {
    const Real d0 = p.x() - t.x(), d1 = p.y() - t.y(), d2 = p.z() - t.z();
    g[1] = r[1][0] * d0 + r[1][1] * d1 + r[1][2] * d2;
    if (std::abs(g[1]) > ymax) return false;
    g[0] = r[0][0] * d0 + r[0][1] * d1 + r[0][2] * d2;
    g[2] = r[2][0] * d0 + r[2][1] * d1 + r[2][2] * d2;
    return true;
  }
  // The G box of an oriented frame: its centre and three half-axes mapped.
  GBox box(const NodeFrame& o) const noexcept {
    const Vec3 d = o.centre - t;
    Real pa[3][3];  // pa[k][j] = (axis k of G) . (half-axis j)
    Real m[3], e[3];
    for (int k = 0; k < 3; ++k) {
      for (int j = 0; j < 3; ++j) {
        pa[k][j] = r[k][0] * o.axis[j].x() + r[k][1] * o.axis[j].y() + r[k][2] * o.axis[j].z();
      }
      m[k] = r[k][0] * d.x() + r[k][1] * d.y() + r[k][2] * d.z();
      e[k] = std::abs(pa[k][0]) + std::abs(pa[k][1]) + std::abs(pa[k][2]);
    }
    return assemble(m, e, pa[0], pa[2]);
  }
  // A node's G box: from its oriented frame when the octree has one that is
  // tighter, else from its axis-aligned box.
  GBox node_box(const OctreeBase& tree, NodeIndex i) const noexcept {
    if (tree.has_frames()) {
      const NodeFrame& f = tree.frame(i);
      if (f.oriented) return box(f);
    }
    return box(tree.node(i).box);
  }
  GBox box(const Aabb& b) const noexcept {
    const Real c[3] = {(b.lo.x() + b.hi.x()) * Real(0.5) - t.x(),
                       (b.lo.y() + b.hi.y()) * Real(0.5) - t.y(),
                       (b.lo.z() + b.hi.z()) * Real(0.5) - t.z()};
    const Real h[3] = {(b.hi.x() - b.lo.x()) * Real(0.5), (b.hi.y() - b.lo.y()) * Real(0.5),
                       (b.hi.z() - b.lo.z()) * Real(0.5)};
    Real m[3], e[3], ex[3], ez[3];
    for (int k = 0; k < 3; ++k) {
      m[k] = r[k][0] * c[0] + r[k][1] * c[1] + r[k][2] * c[2];
      e[k] = a[k][0] * h[0] + a[k][1] * h[1] + a[k][2] * h[2];
    }
    for (int j = 0; j < 3; ++j) {
      ex[j] = r[0][j] * h[j];
      ez[j] = r[2][j] * h[j];
    }
    return assemble(m, e, ex, ez);
  }

 private:
  // The G box with centre coordinates m, half-extents e along G's axes, and
  // the (x, z) images ex, ez of the box's three half-axes.
  static GBox assemble(const Real m[3], const Real e[3], const Real ex[3],
                       const Real ez[3]) noexcept {
    GBox g;
    for (int k = 0; k < 3; ++k) {
      g.lo[k] = m[k] - e[k];
      g.hi[k] = m[k] + e[k];
    }
    g.mx = (g.lo[0] + g.hi[0]) * Real(0.5);
    g.mz = (g.lo[2] + g.hi[2]) * Real(0.5);
    for (int j = 0; j < 3; ++j) {
      g.ex[j] = ex[j];
      g.ez[j] = ez[j];
    }
    return g;
  }
};

// A node's bound, and whether it must be entered whatever the bound (it may
// hold points a stage sets aside for the contact stage).
struct Key {
  Real bound;
  bool keep;
};
inline Key as_key(Real b) noexcept { return Key{b, false}; }
inline Key as_key(Key k) noexcept { return k; }

// Depth-first branch and bound over the octree. bound(box) is a lower bound of
// the stage's value over the points inside `box` (kBig when none can count),
// as a Real or as a Key; a node is entered while its bound is <= `cutoff`,
// which visit(point, x, y, z) may lower (to -kBig to stop), or while it is
// marked keep. A keep node popped after `cutoff` fell below its bound is
// entered only if rekeep(box) still says it may hold points to set aside (its
// bound cannot have come back under the cut-off, which only falls). Points
// with |y| > ymax are skipped unvisited. Adds the number of points in the
// leaves entered to *tested.
template <typename Bound, typename Visit, typename Rekeep>
void search(const OctreeBase& tree, const GFrame& fr, Real ymax, const Real& cutoff,
            Bound&& bound, Visit&& visit, std::uint32_t* tested, Rekeep&& rekeep) noexcept {
  struct Entry {  // 16 bytes with a double Real: the bound first
    Real bound;
    NodeIndex node;
    bool keep;
  };
  Entry stack[kSearchStack];
  std::size_t top = 0;
  const Key k0 = as_key(bound(fr.node_box(tree, 0)));
  if (!(k0.bound <= cutoff) && !k0.keep) return;
  stack[top++] = Entry{k0.bound, 0, k0.keep};
  const PointSet& pts = tree.points();
  while (top > 0) {
    const Entry en = stack[--top];
    if (!(en.bound <= cutoff)) {
      // Entered only for the points it may hold for the contact stage: ask
      // again, the stage's band may have narrowed since.
      if (!en.keep || !rekeep(fr.node_box(tree, en.node))) continue;
    }
    const OctreeNode& nd = tree.node(en.node);
    if (nd.num_children == 0) {
      const PointIndex end = nd.begin + nd.count;
      for (PointIndex s = nd.begin; s < end; ++s) {
        const PointIndex i = tree.slot(s);
        Real g[3];
        if (fr.point(pts.point(i), ymax, g)) visit(i, g[0], g[1], g[2]);
      }
      *tested += nd.count;
      continue;
    }
    // Push the children worst bound first, so the best is entered first.
    Entry ch[8];
    int nc = 0;
    for (int c = 0; c < nd.num_children; ++c) {
      const NodeIndex ci = nd.first_child + static_cast<NodeIndex>(c);
      const Key k = as_key(bound(fr.node_box(tree, ci)));
      if (!(k.bound <= cutoff) && !k.keep) continue;
      const Real b = k.bound;
      int pos = nc++;
      while (pos > 0 && ch[pos - 1].bound < b) {
        ch[pos] = ch[pos - 1];
        --pos;
      }
      ch[pos] = Entry{b, ci, k.keep};
    }
    for (int c = 0; c < nc; ++c) stack[top++] = ch[c];
  }
}

// The same for a stage that marks no node keep.
template <typename Bound, typename Visit>
void search(const OctreeBase& tree, const GFrame& fr, Real ymax, const Real& cutoff,
            Bound&& bound, Visit&& visit, std::uint32_t* tested) noexcept {
  search(tree, fr, ymax, cutoff, bound, visit, tested, [](const GBox&) { return false; });
}

// The slice region in the start pose: the slab |y| <= Y around the finger
// plane, |x| <= X (what the fingers can reach), z from just behind the palm's
// back to the farthest the fingertips can reach after the longest advance.
struct Region {
  Real X, Y, z_lo, z_hi;
  // z_start = z + dz for a frame advanced by dz.
  bool has(Real x, Real y, Real z, Real dz) const noexcept {
    const Real zs = z + dz;
    return std::abs(x) <= X && std::abs(y) <= Y && zs >= z_lo && zs <= z_hi;
  }
  bool meets(const GBox& b, Real dz) const noexcept {
    return b.lo[0] <= X && b.hi[0] >= -X && b.lo[1] <= Y && b.hi[1] >= -Y &&
           b.lo[2] + dz <= z_hi && b.hi[2] + dz >= z_lo;
  }
};

// Smallest |y| over [lo, hi].
inline Real min_abs(Real lo, Real hi) noexcept {
  return lo > Real(0) ? lo : (hi < Real(0) ? -hi : Real(0));
}

// The first touch of a rotating link. Keeps the smallest (pseudo-angle,
// not-behind, point index), so the answer is independent of visiting order.
struct Touch {
  Real pseudo = kBig;
  Real a = 0, b = 0;
  Real vx = 0, vz = 0;  // the point relative to the pivot (canonical)
  bool behind = false;  // within tolerance on the closing side already
  PointIndex point = 0;
  bool found = false;
  bool carried = false;  // the touch is the carried distal link's (proximal phase)

  // Considers the rotation from a link point w onto the point v (|w| == |v|),
  // given a = w.v and b = w x v scaled by any positive factor k; b / k_perp is
  // the point's distance from the link on the closing side (k_perp = 1 when
  // w, v are unit-free as for the proximal link, |v| for the carried distal).
  void consider(Real a_, Real b_, Real k_perp, Real tol, Real plimit, PointIndex i, Real vx_,
                Real vz_, bool carried_ = false) noexcept {
    Real p = 0;
    bool bh = false;
    if (b_ < Real(0)) {
      // Behind the closing side: touching now if within tol of the link, else unreachable.
      if (!(a_ > Real(0) && -b_ <= tol * k_perp)) return;
      bh = true;
    } else {
      p = pseudo_angle(a_, b_);
      if (p > plimit) return;
    }
    if (found) {
      if (p > pseudo) return;
      if (p == pseudo && ((behind && !bh) || (behind == bh && i >= point))) return;
    }
    pseudo = p;
    a = a_;
    b = bh ? Real(0) : b_;
    vx = vx_;
    vz = vz_;
    behind = bh;
    point = i;
    found = true;
    carried = carried_;
  }
  Real angle() const noexcept { return behind ? Real(0) : std::atan2(b, a); }
};

// Smallest closing rotation (rad, >= 0) that brings a point at distance r from
// a pivot at x = px < 0, now at polar angle psi (from +z toward +x), onto the
// mid-plane x = 0; kBig when it never gets there. 0 when it is already past.
Real midline_rotation(Real px, Real r, Real psi) noexcept {
  if (px >= Real(0)) return Real(0);
  if (r <= -px) return kBig;
  const Real star = std::asin(-px / r);  // in (0, pi/2]
  if (psi <= star) return star - psi;
  if (psi < kPi - star) return Real(0);  // already beyond the mid-plane
  return kBig;
}

// The gripper front for the approach: at (x, y) of G, the highest z of the
// palm face, the knuckle tops and the open fingers' segments above that point.
struct Front {
  Real W2, pd2, lw2, s2, kw2, hk;
  // open finger polyline of finger 0 (canonical): J1 -> J2 -> tip
  Real px[3], pz[3];

  // *zf = the front's height above (x, y); *palm_part: that part is the palm
  // face or a knuckle top. False when no part is above (x, y).
  bool at(Real x, Real y, Real* zf, bool* palm_part) const noexcept {
    bool any = false;
    Real best = -kBig;
    bool palm = false;
    const Real ay = std::abs(y);
    if (ay <= pd2 && std::abs(x) <= W2) {
      best = 0;
      any = true;
      palm = true;
    }
    if (ay > lw2) {
      *zf = best;
      *palm_part = palm;
      return any;
    }
    for (int f = 0; f < 2; ++f) {
      const Real xc = f == 0 ? x : -x;
      if (std::abs(xc + s2) <= kw2 && hk > best) {
        best = hk;
        any = true;
        palm = true;
      }
      for (int k = 0; k < 2; ++k) {
        const Real ax = px[k], bx = px[k + 1];
        const Real lo = ax < bx ? ax : bx, hi = ax < bx ? bx : ax;
        if (xc < lo || xc > hi || hi - lo <= Real(0)) continue;
        const Real zs = pz[k] + (xc - ax) / (bx - ax) * (pz[k + 1] - pz[k]);
        if (zs > best) {
          best = zs;
          any = true;
          palm = false;
        }
      }
    }
    *zf = best;
    *palm_part = palm;
    return any;
  }

  // The highest front over x in [xa, xb], y in [ya, yb]: an upper bound of
  // at() over that rectangle. False when no part lies above it.
  bool max_over(Real xa, Real xb, Real ya, Real yb, Real* zf) const noexcept {
    bool any = false;
    Real best = -kBig;
    const Real ay = min_abs(ya, yb);
    if (ay <= pd2 && xa <= W2 && xb >= -W2) {
      best = 0;
      any = true;
    }
    if (ay <= lw2) {
      for (int f = 0; f < 2; ++f) {
        const Real lo = f == 0 ? xa : -xb, hi = f == 0 ? xb : -xa;  // canonical interval
        if (hi >= -s2 - kw2 && lo <= -s2 + kw2 && hk > best) {
          best = hk;
          any = true;
        }
        for (int k = 0; k < 2; ++k) {
          const Real ax = px[k], bx = px[k + 1];
          const Real slo = ax < bx ? ax : bx, shi = ax < bx ? bx : ax;
          if (shi - slo <= Real(0)) continue;
          const Real u0 = std::max(lo, slo), u1 = std::min(hi, shi);
          if (u0 > u1) continue;
          const Real k_slope = (pz[k + 1] - pz[k]) / (bx - ax);
          const Real z0 = pz[k] + (u0 - ax) * k_slope, z1 = pz[k] + (u1 - ax) * k_slope;
          best = std::max(best, std::max(z0, z1));
          any = true;
        }
      }
    }
    *zf = best;
    return any;
  }
};

// A node relative to a pivot, canonical x: its bounding box and its
// projection (mirrored for finger 1).
struct Rel {
  const GBox& g;
  Real sg;
  Real mx, mz;  // centre relative to the pivot
  Real x0, x1, z0, z1;

  Rel(const GBox& b, Real sg_, Real px, Real pz) noexcept
      : g(b), sg(sg_), mx(sg_ * b.mx - px), mz(b.mz - pz),
        x0((sg_ > 0 ? b.lo[0] : -b.hi[0]) - px), x1((sg_ > 0 ? b.hi[0] : -b.lo[0]) - px),
        z0(b.lo[2] - pz), z1(b.hi[2] - pz) {}
  Real min_r2() const noexcept {
    const Real dx = min_abs(x0, x1), dz = min_abs(z0, z1);
    return dx * dx + dz * dz;
  }
  Real max_r2() const noexcept {
    const Real dx = std::max(std::abs(x0), std::abs(x1)), dz = std::max(std::abs(z0), std::abs(z1));
    return dx * dx + dz * dz;
  }
  // Extent along the canonical direction (ux, uz).
  Real support(Real ux, Real uz) const noexcept { return g.support(sg * ux, uz); }
};

// The node seen along the unit direction u from the pivot: the ranges of
// a = u.v and b = u x v (the signed distance from u's line, closing side > 0)
// over its points v, and a lower bound of the pseudo-angle of its points
// when b > 0 on all of them. pseudo_angle falls with a; it grows with b
// where a >= 0 (up to 90 degrees) but falls with b where a < 0 (past 90).
struct Sector {
  Real minb, maxb, maxa, minp;

  // above: the caller needs minp only when it is at most this; a cheaper
  // lower bound above it is returned as it is.
  Sector(const Rel& r, Real ux, Real uz, Real above = kBig) noexcept {
    const Real a = ux * r.mx + uz * r.mz, b = cross_phi(ux, uz, r.mx, r.mz);
    const Real ha = r.support(ux, uz), hb = r.support(uz, -ux);
    minb = b - hb;
    maxb = b + hb;
    maxa = a + ha;
    minp = 0;
    if (minb > Real(0)) {
      // No point of the node has a larger a than maxa, nor a smaller b than
      // minb or a larger one than maxb: the pseudo-angle at (maxa, minb) bounds
      // the node's from below when maxa >= 0, that at (maxa, maxb) otherwise.
      minp = pseudo_angle(maxa, maxa >= Real(0) ? minb : maxb);
      if (minp > above) return;
      // The projection is convex and on the closing side: its smallest angle
      // is at one of the corners m +- e0 +- e1 +- e2.
      const GBox& g = r.g;
      const Real ea[3] = {ux * r.sg * g.ex[0] + uz * g.ez[0], ux * r.sg * g.ex[1] + uz * g.ez[1],
                          ux * r.sg * g.ex[2] + uz * g.ez[2]};
      const Real eb[3] = {uz * r.sg * g.ex[0] - ux * g.ez[0], uz * r.sg * g.ex[1] - ux * g.ez[1],
                          uz * r.sg * g.ex[2] - ux * g.ez[2]};
      minp = kBig;
      for (int k = 0; k < 8; ++k) {
        const Real s0 = (k & 1) ? Real(1) : Real(-1), s1 = (k & 2) ? Real(1) : Real(-1),
                   s2 = (k & 4) ? Real(1) : Real(-1);
        const Real ca = a + s0 * ea[0] + s1 * ea[1] + s2 * ea[2];
        const Real cb = b + s0 * eb[0] + s1 * eb[1] + s2 * eb[2];
        minp = std::min(minp, pseudo_angle(ca, cb));
      }
    }
  }
};

// Lower bound of the pseudo-angle by which a link along the unit direction u,
// rotating about the pivot toward its closing side, reaches a point of the
// node: Sector::minp when the node lies wholly on the closing side; kBig when it lies wholly behind, farther than `tol` (a point within tol
// behind the link touches it at once); otherwise 0, or 1 when all of it lies
// behind the pivot (a <= 0: at least 90 degrees away).
Real closing_bound(const Rel& r, Real ux, Real uz, Real tol, Real above = kBig) noexcept {
  const Sector s(r, ux, uz, above);
  if (s.minb > Real(0)) return s.minp;
  if (s.maxb < -tol) return kBig;
  return s.maxa > Real(0) ? Real(0) : Real(1);
}

// True when every point of the node lies behind the line of the unit
// direction u (opposite its closing side) by more than tol: closing_bound()
// would be kBig. Needs no corner.
bool wholly_behind(const Rel& r, Real ux, Real uz, Real tol) noexcept {
  const Real b = cross_phi(ux, uz, r.mx, r.mz), hb = r.support(uz, -ux);
  return b + hb < -tol;
}

// A stage's cut-off as a rotation from the link's start direction: (c, s) =
// (cos, sin) of the angle beyond which no touch can matter; inactive when that
// angle reaches pi.
struct Turn {
  Real c = 1, s = 0;
  bool active = false;
  void set_angle(Real alpha) noexcept {
    active = alpha < kPi;
    c = std::cos(alpha);
    s = std::sin(alpha);
  }
  void set(Real a, Real b) noexcept {
    const Real n = std::sqrt(a * a + b * b);
    if (!(n > Real(0))) return;
    c = a / n;
    s = b / n;
    active = true;
  }
  // The unit direction u turned by this angle toward its closing side.
  void turn(Real ux, Real uz, Real* wx, Real* wz) const noexcept {
    *wx = ux * c + uz * s;
    *wz = uz * c - ux * s;
  }
};

// A buffer of at most kCap entries. When it is full, the entries still(e)
// rejects (made stale since they were added) are dropped first; if it is
// still full, `overflow` is set and nothing more is kept.
template <typename T>
struct Capped {
  static constexpr int kCap = 32;
  T item[kCap];
  int n = 0;
  bool overflow = false;
  template <typename Still>
  void add(T e, Still&& still) noexcept {
    if (overflow) return;
    if (n == kCap) {
      int k = 0;
      for (int j = 0; j < n; ++j) {
        if (still(item[j])) item[k++] = item[j];
      }
      n = k;
      if (n == kCap) {
        overflow = true;
        return;
      }
    }
    item[n++] = e;
  }
};

// The points a stage sets aside for the contact stage: every point that can
// lie within the contact tolerance of its link in the final pose (a superset;
// the contact stage measures them). When full, the points the stage's cut-off
// has since ruled out are dropped; if it is still full, `overflow` sends the
// contact stage back to its own traversal.
using Collect = Capped<PointIndex>;

// A closing phase's set-aside points for its own link (pivot (px, pz),
// canonical start direction u, radius at most sqrt(r2max)): those behind the
// start line by at most sig and past the cut-off line (u turned by the
// current cut-off angle, w) by at most sig; the final link lies between the
// two lines. sig is tol until the link itself touches the point that sets
// the cut-off; that point then lies on the final link (within the mid-plane
// slack) and only points within the patch tolerance can join its patch.
struct Band {
  const OctreeBase& tree;
  const GFrame& fr;
  Real sg, px, pz, ux, uz, r2max;
  Collect& coll;
  Turn turn;
  Real wx = 0, wz = 0;
  // The band's width before and after the link's own touch. A patch
  // tolerance (plus slack) above tol is capped at tol: every point the
  // contact stage can keep lies within tol of the link anyway, and the band
  // must not count that as a widening.
  Real tol, ptol_s;
  Real sig;

  Band(const OctreeBase& t, const GFrame& f, Real sg_, Real px_, Real pz_, Real ux_, Real uz_,
       Real r2max_, Real alpha0, Real tol_, Real ptol_s_, Collect& c) noexcept
      : tree(t), fr(f), sg(sg_), px(px_), pz(pz_), ux(ux_), uz(uz_), r2max(r2max_), coll(c),
        tol(tol_), ptol_s(std::min(ptol_s_, tol_)), sig(tol_) {
    turn.set_angle(alpha0);
    turn.turn(ux, uz, &wx, &wz);
  }
  bool holds(Real vx, Real vz) const noexcept {
    return cross_phi(ux, uz, vx, vz) >= -sig && (!turn.active || cross_phi(wx, wz, vx, vz) <= sig);
  }
  // False only when no point of the node can be in the band.
  bool may_hold(const Rel& r) const noexcept {
    return !wholly_behind(r, ux, uz, sig) &&
           (!turn.active || cross_phi(wx, wz, r.mx, r.mz) - r.support(wz, -wx) <= sig);
  }
  // Point i at (vx, vz) from the pivot, squared distance r2.
  void add(PointIndex i, Real vx, Real vz, Real r2) noexcept {
    if (r2 > r2max || !holds(vx, vz)) return;
    coll.add(i, [this](PointIndex j) {
      Real g[3] = {0, 0, 0};
      fr.point(tree.points().point(j), kBig, g);
      return holds(sg * g[0] - px, g[2] - pz);
    });
  }
  // After a point was considered: `cutoff` has been lowered to best.pseudo
  // when that was smaller; `own` says the touch is this link's.
  void follow(const Touch& best, bool lowered, Real cutoff, bool own) noexcept {
    if (!best.found) return;
    if (lowered) {
      turn.set(best.a, best.b);
      turn.turn(ux, uz, &wx, &wz);
    }
    const Real s = (best.pseudo <= cutoff && own && !best.behind) ? ptol_s : tol;
    if (s > sig) coll.overflow = true;  // points outside the narrower band were dropped
    sig = s;
  }
};

struct FingerState {
  Real theta1, theta2;
  JointStop stop1, stop2;
  // The points that stopped the proximal and the distal phase (when found):
  // they lie on a link in the final pose, so they seed the contact stage.
  PointIndex seed[2];
  bool has_seed[2];
};

struct Ctx {
  const GripperModel& g;
  const SliceParams& prm;
  const OctreeBase& tree;
  const GFrame& fr;     // G after the advance
  const Region& region;
  Real advance;         // z_start = z + advance
  bool empty;           // the region holds no point: nothing to search
  std::uint32_t* tested;
  Collect* coll;        // per link (kNumLinks)
  Real tol_s;           // contact tolerance plus rounding slack, for the set-aside points
  Real ptol_s;          // patch tolerance plus the mid-plane slack
};

// Ends a joint's rotation at the first of: the mid-plane (rotation `mid`), the
// first touch `best`, or the upper limit `hi`.
void settle(const Touch& best, Real mid, Real hi, Real* theta, JointStop* stop) noexcept {
  Real delta = kBig, r = Real(1);
  if (best.found) {
    delta = best.angle();
    r = std::sqrt(best.vx * best.vx + best.vz * best.vz);
  }
  if (mid < delta && mid <= hi - *theta) {
    *theta += mid;
    *stop = JointStop::kMetOtherFinger;
  } else if (best.found) {
    *stop = (best.behind || delta * r < kBlockedArc) ? JointStop::kBlocked : JointStop::kTouched;
    *theta += delta;
  } else {
    *theta = hi;
    *stop = JointStop::kReachedLimit;
  }
}

// The pseudo-angle beyond which no touch can matter: the joint limit, or the
// mid-plane when the joint meets it before its limit.
Real closing_cutoff(Real plim, Real mid, Real span) noexcept {
  if (mid <= span) return std::min(plim, pseudo_limit(mid) + kPseudoSlack);
  return plim;
}

// Proximal phase for finger with mirror sign `sg` (x_c = sg * x).
void close_proximal(const Ctx& c, Real sg, FingerState& st) noexcept {
  const FingerModel& f = c.g.finger;
  const Real jx = -c.g.finger_spacing * Real(0.5), jz = f.knuckle_height;
  const Real Lp = f.proximal_length, Ld = f.distal_length, reach = Lp + Ld;
  const Real hw = f.link_width * Real(0.5), tol = c.prm.contact_tolerance;
  const Real span = f.proximal_limits.hi - st.theta1;
  const Real plim = pseudo_limit(span);
  const Real s1 = std::sin(st.theta1), c1 = std::cos(st.theta1);
  const Real s12 = std::sin(st.theta1 + st.theta2), c12 = std::cos(st.theta1 + st.theta2);
  const Real s2 = std::sin(st.theta2), c2 = std::cos(st.theta2);
  const Real J2x = Lp * s1, J2z = Lp * c1;  // relative to J1
  const Real tipx = J2x + Ld * s12, tipz = J2z + Ld * c12;
  const Real Lp2 = Lp * Lp, reach2 = reach * reach, Lps2 = Lp2 * s2 * s2;
  // The mid-plane, met first by the distal joint or the fingertip.
  const Real mid = std::min(midline_rotation(jx, Lp, st.theta1),
                            midline_rotation(jx, std::sqrt(tipx * tipx + tipz * tipz),
                                             std::atan2(tipx, tipz)));
  Touch best;
  if (!c.empty) {
    // The carried distal link's points lie between the directions of J2 and
    // of the tip (it turns one way along the link): the one nearer the closing
    // side bounds how early it can reach a box, the other which boxes it can
    // never reach. r_d2: its smallest squared distance from J1.
    const bool tip_ahead = cross_phi(s1, c1, tipx, tipz) >= Real(0);
    const Real tip_r = std::sqrt(tipx * tipx + tipz * tipz);
    const Real ux = tipx / tip_r, uz = tipz / tip_r;  // unit, toward the tip
    const Real lead_x = tip_ahead ? ux : s1, lead_z = tip_ahead ? uz : c1;
    const Real trail_x = tip_ahead ? s1 : ux, trail_z = tip_ahead ? c1 : uz;
    const Real s_near = c2 >= Real(0) ? Real(0) : std::min(Ld, -Lp * c2);
    const Real r_d2 = Lp2 + Real(2) * Lp * s_near * c2 + s_near * s_near;
    Real cutoff = closing_cutoff(plim, mid, span);
    const Real Lpt2 = (Lp + c.tol_s) * (Lp + c.tol_s);
    Band band(c.tree, c.fr, sg, jx, jz, s1, c1, Lpt2, std::min(span, mid) + kTurnSlack, c.tol_s,
              c.ptol_s, c.coll[sg > 0 ? 1 : 3]);
    auto bound = [&](const GBox& b) {
      if (!c.region.meets(b, c.advance) || b.lo[1] > hw || b.hi[1] < -hw) return Key{kBig, false};
      const Rel r(b, sg, jx, jz);
      const Real rmin2 = r.min_r2();
      if (rmin2 > reach2 && rmin2 > Lpt2) return Key{kBig, false};
      Real lb = kBig;
      if (rmin2 <= Lp2) lb = closing_bound(r, s1, c1, tol, cutoff);
      if (lb > Real(0) && r.max_r2() >= r_d2 && !wholly_behind(r, trail_x, trail_z, tol)) {
        const Sector lead(r, lead_x, lead_z, std::min(lb, cutoff));
        lb = std::min(lb, lead.minb > Real(0) ? lead.minp : Real(0));
      }
      const bool keep = rmin2 <= Lpt2 && (lb <= cutoff || band.may_hold(r));
      return Key{lb, keep};
    };
    auto visit = [&](PointIndex i, Real x, Real y, Real z) {
      if (std::abs(y) > hw || !c.region.has(x, y, z, c.advance)) return;
      const Real vx = sg * x - jx, vz = z - jz;
      const Real r2 = vx * vx + vz * vz;
      band.add(i, vx, vz, r2);
      if (r2 > reach2 || r2 <= Real(0)) return;
      if (r2 <= Lp2) {
        // The proximal link (direction d): a = d.v, b = d x v is the signed
        // distance from the link line, so no square root is needed.
        const Real b = cross_phi(s1, c1, vx, vz);
        if (b >= -tol) best.consider(s1 * vx + c1 * vz, b, Real(1), tol, plim, i, vx, vz);
      }
      // The distal link, carried rigidly: s* with |J2 + s u| = r (it reaches
      // r < Lp only past 90 deg).
      if (r2 > Lp2 || c2 < Real(0)) {
        const Real rad = r2 - Lps2;
        const Real s = rad >= Real(0) ? -Lp * c2 + std::sqrt(rad) : Real(-1);
        if (s >= Real(0) && s <= Ld) {
          const Real wx = J2x + s * s12, wz = J2z + s * c12;
          const Real b = cross_phi(wx, wz, vx, vz);
          best.consider(wx * vx + wz * vz, b, b < Real(0) ? std::sqrt(r2) : Real(1), tol, plim, i,
                        vx, vz, true);
        }
      }
      const bool lowered = best.found && best.pseudo < cutoff;
      if (lowered) cutoff = best.pseudo;
      band.follow(best, lowered, cutoff, !best.carried);
    };
    // A keep node's static tests (region, slab, reach) passed when it was pushed.
    auto rekeep = [&](const GBox& b) { return band.may_hold(Rel(b, sg, jx, jz)); };
    search(c.tree, c.fr, hw, cutoff, bound, visit, c.tested, rekeep);
  }
  settle(best, mid, f.proximal_limits.hi, &st.theta1, &st.stop1);
  st.has_seed[0] = best.found;
  st.seed[0] = best.point;
}

void close_distal(const Ctx& c, Real sg, FingerState& st) noexcept {
  const FingerModel& f = c.g.finger;
  const Real Lp = f.proximal_length, Ld = f.distal_length;
  const Real j2x = -c.g.finger_spacing * Real(0.5) + Lp * std::sin(st.theta1);
  const Real j2z = f.knuckle_height + Lp * std::cos(st.theta1);
  const Real hw = f.link_width * Real(0.5), tol = c.prm.contact_tolerance;
  const Real span = f.distal_limits.hi - st.theta2;
  const Real plim = pseudo_limit(span);
  const Real phi = st.theta1 + st.theta2;
  const Real sp = std::sin(phi), cp = std::cos(phi);
  const Real mid = midline_rotation(j2x, Ld, phi);
  Touch best;
  if (!c.empty) {
    const Real Ld2 = Ld * Ld, Ldt2 = (Ld + c.tol_s) * (Ld + c.tol_s);
    Real cutoff = closing_cutoff(plim, mid, span);
    Band band(c.tree, c.fr, sg, j2x, j2z, sp, cp, Ldt2, std::min(span, mid) + kTurnSlack, c.tol_s,
              c.ptol_s, c.coll[sg > 0 ? 2 : 4]);
    auto bound = [&](const GBox& b) {
      if (!c.region.meets(b, c.advance) || b.lo[1] > hw || b.hi[1] < -hw) return Key{kBig, false};
      const Rel r(b, sg, j2x, j2z);
      const Real rmin2 = r.min_r2();
      if (rmin2 > Ldt2) return Key{kBig, false};
      const Real lb = rmin2 <= Ld2 ? closing_bound(r, sp, cp, tol, cutoff) : kBig;
      const bool keep = lb <= cutoff || band.may_hold(r);
      return Key{lb, keep};
    };
    auto visit = [&](PointIndex i, Real x, Real y, Real z) {
      if (std::abs(y) > hw || !c.region.has(x, y, z, c.advance)) return;
      const Real vx = sg * x - j2x, vz = z - j2z;
      const Real r2 = vx * vx + vz * vz;
      band.add(i, vx, vz, r2);
      if (r2 > Ld2 || r2 <= Real(0)) return;
      const Real b = cross_phi(sp, cp, vx, vz);
      if (b >= -tol) best.consider(sp * vx + cp * vz, b, Real(1), tol, plim, i, vx, vz);
      const bool lowered = best.found && best.pseudo < cutoff;
      if (lowered) cutoff = best.pseudo;
      band.follow(best, lowered, cutoff, true);
    };
    auto rekeep = [&](const GBox& b) { return band.may_hold(Rel(b, sg, j2x, j2z)); };
    search(c.tree, c.fr, hw, cutoff, bound, visit, c.tested, rekeep);
  }
  settle(best, mid, f.distal_limits.hi, &st.theta2, &st.stop2);
  st.has_seed[1] = best.found;
  st.seed[1] = best.point;
}

// Distance from (px, pz) to segment A-B and the parameter (m from A) of the foot.
inline Real seg_dist(Real ax, Real az, Real bx, Real bz, Real px, Real pz, Real* along) noexcept {
  const Real dx = bx - ax, dz = bz - az;
  const Real L2 = dx * dx + dz * dz;
  Real t = L2 > Real(0) ? ((px - ax) * dx + (pz - az) * dz) / L2 : Real(0);
  t = t < Real(0) ? Real(0) : (t > Real(1) ? Real(1) : t);
  const Real qx = ax + t * dx - px, qz = az + t * dz - pz;
  *along = t * std::sqrt(L2);
  return std::sqrt(qx * qx + qz * qz);
}

// True when segments a0-a1 and b0-b1 (2-D) cross by more than kCrossSlack:
// the ends of each lie on opposite sides of the other's line, each farther
// than kCrossSlack from it. Segments that only touch do not cross: the
// fingers' closing stops where a link meets the mid-plane, so the two fingers
// may meet there, and rounding (a few float roundings with Real = float) can
// put each a hair past it.
bool segments_cross(const Vec2& a0, const Vec2& a1, const Vec2& b0, const Vec2& b1) noexcept {
  // (q - p) x (r - p): |q - p| times the signed distance of r from the line pq.
  auto orient = [](const Vec2& p, const Vec2& q, const Vec2& r) {
    return (q.x() - p.x()) * (r.y() - p.y()) - (q.y() - p.y()) * (r.x() - p.x());
  };
  auto side = [](Real d, Real slack) { return d > slack ? 1 : (d < -slack ? -1 : 0); };
  const Real sa = kCrossSlack * (a1 - a0).norm(), sb = kCrossSlack * (b1 - b0).norm();
  return side(orient(b0, b1, a0), sb) * side(orient(b0, b1, a1), sb) < 0 &&
         side(orient(a0, a1, b0), sa) * side(orient(a0, a1, b1), sa) < 0;
}

// A link in G (finger-plane coordinates x, z): the segment A-B, its range
// along x and z, its normal (length |AB|) and that length, so that the box
// test below needs no square root.
struct Seg {
  Real ax, az, bx, bz;
  Real lo_x, hi_x, lo_z, hi_z;
  Real nx, nz, len;

  void set(Real ax_, Real az_, Real bx_, Real bz_) noexcept {
    ax = ax_;
    az = az_;
    bx = bx_;
    bz = bz_;
    lo_x = std::min(ax, bx);
    hi_x = std::max(ax, bx);
    lo_z = std::min(az, bz);
    hi_z = std::max(az, bz);
    nx = az - bz;
    nz = bx - ax;
    len = std::sqrt(nx * nx + nz * nz);
  }
  // The segment's x-z range grown by e holds (x, z): most points fail this.
  bool near(Real x, Real z, Real e) const noexcept {
    return x >= lo_x - e && x <= hi_x + e && z >= lo_z - e && z <= hi_z + e;
  }
  // False only when no point of the box lies within e of the segment
  // (separating axes: x, z, and the segment's normal).
  bool meets(const GBox& b, Real e) const noexcept {
    if (b.hi[0] + e < lo_x || b.lo[0] - e > hi_x || b.hi[2] + e < lo_z || b.lo[2] - e > hi_z) {
      return false;
    }
    const Real d = nx * (b.mx - ax) + nz * (b.mz - az);
    return std::abs(d) <= b.support(nx, nz) + e * len;
  }
};

// Corners of one link's patch: the points extreme along the four diagonals
// (+-along +-y), so a rectangular patch yields its four corners, a line across
// the link its two ends, and a single touching point itself. Ties go to the
// smaller point index.
struct Patch {
  PointIndex point[4] = {0, 0, 0, 0};
  Real key[4] = {-kBig, -kBig, -kBig, -kBig};
  Real along[4] = {0, 0, 0, 0};
  Real y[4] = {0, 0, 0, 0};
  bool any = false;

  void add(PointIndex i, Real al, Real yi) noexcept {
    const Real k[4] = {al + yi, al - yi, -al + yi, -al - yi};
    for (int e = 0; e < 4; ++e) {
      if (k[e] > key[e] || (k[e] == key[e] && any && i < point[e])) {
        key[e] = k[e];
        point[e] = i;
        along[e] = al;
        y[e] = yi;
      }
    }
    any = true;
  }
};

}  // namespace

const char* to_string(Link l) noexcept {
  switch (l) {
    case Link::kPalm: return "palm";
    case Link::kProximal0: return "proximal0";
    case Link::kDistal0: return "distal0";
    case Link::kProximal1: return "proximal1";
    case Link::kDistal1: return "distal1";
  }
  return "unknown";
}

const char* to_string(JointStop s) noexcept {
  switch (s) {
    case JointStop::kTouched: return "touched";
    case JointStop::kReachedLimit: return "reached limit";
    case JointStop::kBlocked: return "blocked";
    case JointStop::kMetOtherFinger: return "met other finger";
  }
  return "unknown";
}

const char* to_string(GraspType t) noexcept {
  switch (t) {
    case GraspType::kNone: return "none";
    case GraspType::kEnveloping: return "enveloping";
    case GraspType::kFingertip: return "fingertip";
  }
  return "unknown";
}

const char* to_string(Outcome o) noexcept {
  switch (o) {
    case Outcome::kBothFingers: return "both fingers";
    case Outcome::kOneFinger: return "one finger";
    case Outcome::kNoFingerContact: return "no finger contact";
    case Outcome::kEmptySlice: return "empty slice";
    case Outcome::kStartCollision: return "start collision";
    case Outcome::kFingersCollide: return "fingers collide";
  }
  return "unknown";
}

Status find_contacts(const OctreeBase& tree, const GripperModel& g, const GraspCandidate& cand,
                     const SliceParams& prm, GraspContacts* out) noexcept {
  if (out == nullptr) return Status::kInvalidArgument;
  if (!tree.built()) return Status::kEmptyInput;
  if (!ok(g.validate()) || !(prm.contact_tolerance > Real(0)) ||
      !std::isfinite(prm.contact_tolerance) || !(prm.patch_tolerance >= Real(0)) ||
      !(prm.patch_tolerance <= prm.contact_tolerance) || prm.normal_k < 3 || prm.normal_k > kMaxKnn ||
      !(prm.edge_angle >= Real(0) && prm.edge_angle <= kMaxEdgeAngle) ||
      !is_rotation(cand.start.R) || !cand.start.t.allFinite() || !(cand.max_advance >= Real(0)) ||
      !std::isfinite(cand.max_advance) ||
      !g.finger.proximal_limits.contains(cand.theta1_open) ||
      !g.finger.distal_limits.contains(cand.theta2_open)) {
    // The pose maps the gripper frame to the object's: a rotation (a scaled or
    // singular R used to give outcomes computed in a distorted frame, as kOk).
    // The joints close from the open angles toward their upper limits; an
    // open angle outside its limits has no closing span (and NaN none at all).
    return Status::kInvalidArgument;
  }
  GraspContacts& res = *out;
  res = GraspContacts{};
  res.pose = cand.start;
  for (int f = 0; f < 2; ++f) {
    res.theta[f][0] = cand.theta1_open;
    res.theta[f][1] = cand.theta2_open;
  }
  const FingerModel& fm = g.finger;
  const Real tol = prm.contact_tolerance;
  const Mat3& R = cand.start.R;
  const Vec3 ez = R.col(2);
  const Vec3 t0 = cand.start.t;
  std::uint32_t tested = 0;

  // 1. The slice region.
  const Real reach = fm.proximal_length + fm.distal_length;
  Region region;
  region.Y = std::max(g.palm_depth, fm.link_width) * Real(0.5);
  region.X = std::max(g.palm_width * Real(0.5),
                      g.finger_spacing * Real(0.5) + std::max(fm.knuckle_width * Real(0.5), reach));
  region.z_lo = -(g.palm_thickness + tol);
  region.z_hi = cand.max_advance + fm.knuckle_height + reach;

  // 2. Palm / knuckles: advance until the front touches.
  Front front;
  front.W2 = g.palm_width * Real(0.5);
  front.pd2 = g.palm_depth * Real(0.5);
  front.lw2 = fm.link_width * Real(0.5);
  front.s2 = g.finger_spacing * Real(0.5);
  front.kw2 = fm.knuckle_width * Real(0.5);
  front.hk = fm.knuckle_height;
  {
    const FingerPoints op = finger_points(g, 0, cand.theta1_open, cand.theta2_open);
    front.px[0] = op.proximal_joint.x(); front.pz[0] = op.proximal_joint.y();
    front.px[1] = op.distal_joint.x();   front.pz[1] = op.distal_joint.y();
    front.px[2] = op.tip.x();            front.pz[2] = op.tip.y();
  }
  // Per point the gap z - front (kBig when no part of the front is above the
  // point, or the point lies behind the palm's back); the smallest gap is the
  // advance, and one below -tol means the gripper starts inside the object. A
  // fixed standoff needs only that collision test.
  const Real pt = g.palm_thickness;
  const GFrame f0(R, t0);
  Real gap_min = kBig;
  PointIndex gap_point = 0;
  Real gap_cut = cand.fixed_standoff ? -tol : cand.max_advance;
  // The advance also sets aside the points that can touch the palm face or a
  // knuckle top in the final pose. When the gripper advances, their distance
  // there is gap - advance (advance <= every gap unless the smallest gap is
  // below 0, which sends the contact stage back to its traversal), so they are
  // the palm points with a gap within tol of gap_cut (the advance, once found)
  // and within the patch tolerance of the smallest palm gap. At a fixed
  // standoff (no advance; the palm may start inside by less than tol, and the
  // closest points are then those of the smallest |gap|) they are the palm
  // points with a gap of at most tol. That limit is the search's cut-off
  // adv_cut; it never falls below gap_cut (the smallest palm gap is at least
  // the smallest gap), so the advance still finds its smallest gap.
  Collect coll[kNumLinks];
  // A touch inside the mid-plane's slack lies within reach x 2e-5 rad of
  // the final link: the bands of set-aside points get reach x kTurnSlack more.
  const Real ptol_s = prm.patch_tolerance + (fm.proximal_length + fm.distal_length + tol) * kTurnSlack;
  // The set-aside tests compute a point's distance from its link otherwise
  // than the contact stage does (from the start pose, or from the pivot and
  // the cut-off line), so a point lying within rounding of tol could fall on
  // different sides of it: they use tol plus a few ulps of the coordinates.
  const Real tol_s = tol + Real(64) * std::numeric_limits<Real>::epsilon() *
                               (reach + tol + cand.start.t.cwiseAbs().maxCoeff() + cand.max_advance);
  Real palm_min = kBig;  // smallest gap of a palm-face or knuckle-top point so far
  Real adv_cut = 0;
  auto set_adv_cut = [&] {
    if (gap_cut == -kBig) {
      adv_cut = -kBig;  // the gripper starts inside the object: stop
    } else {
      adv_cut = cand.fixed_standoff ? tol_s : std::min(gap_cut + tol_s, palm_min + ptol_s);
    }
  };
  set_adv_cut();
  // Whether a palm point with this gap is (still) one to set aside.
  auto palm_keeps = [&](Real gap) { return gap <= adv_cut; };
  auto still0 = [&](PointIndex i) {
    Real g0[3] = {0, 0, 0};
    f0.point(tree.points().point(i), kBig, g0);
    Real zf;
    bool palm;
    front.at(g0[0], g0[1], &zf, &palm);
    return palm_keeps(g0[2] - zf);
  };
  search(
      tree, f0, region.Y, adv_cut,
      [&](const GBox& b) {
        if (!region.meets(b, 0)) return kBig;
        Real zf;
        if (!front.max_over(std::max(b.lo[0], -region.X), std::min(b.hi[0], region.X),
                            std::max(b.lo[1], -region.Y), std::min(b.hi[1], region.Y), &zf)) {
          return kBig;
        }
        if (zf <= Real(0) && b.hi[2] < -pt) return kBig;
        return std::max(b.lo[2], region.z_lo) - zf;
      },
      [&](PointIndex i, Real x, Real y, Real z) {
        if (!region.has(x, y, z, 0)) return;
        Real zf;
        bool palm;
        if (!front.at(x, y, &zf, &palm)) return;
        if (zf <= Real(0) && z < -pt) return;  // behind the palm's back
        const Real gap = z - zf;
        if (gap < gap_min || (gap == gap_min && i < gap_point)) {
          gap_point = i;
          gap_min = gap;
          gap_cut = gap < -tol ? -kBig : std::min(gap_cut, gap);
        }
        if (palm) palm_min = std::min(palm_min, gap);
        set_adv_cut();
        if (palm && palm_keeps(gap)) coll[0].add(i, still0);
      },
      &tested);
  bool empty = false;
  if (gap_min == kBig) {  // nothing under the front within reach: is the region empty?
    Real any_cut = 0;
    search(
        tree, f0, region.Y, any_cut, [&](const GBox& b) { return region.meets(b, 0) ? Real(0) : kBig; },
        [&](PointIndex, Real x, Real y, Real z) {
          if (region.has(x, y, z, 0)) any_cut = -kBig;
        },
        &tested);
    empty = any_cut == Real(0);
  }
  if (gap_min < -tol) {
    res.outcome = Outcome::kStartCollision;
    res.points_tested = tested;
    return Status::kOk;
  }
  Real advance = 0;
  if (!cand.fixed_standoff && !empty) {
    advance = gap_min > cand.max_advance ? cand.max_advance : std::max(Real(0), gap_min);
  }
  res.advance = advance;
  res.pose.t = t0 + ez * advance;

  // 3. Fingers: proximal, then distal.
  const GFrame f1(R, res.pose.t);
  // With the gripper started inside by less than tol, the palm's distances
  // are |gap| and the palm's collection (by gap) does not hold its patch. A
  // palm thinner than tol could touch points behind its back, which the
  // advance never visits.
  if ((gap_min < Real(0) && !cand.fixed_standoff) || pt < tol) coll[0].overflow = true;
  const Ctx ctx{g, prm, tree, f1, region, advance, empty, &tested, coll, tol_s, ptol_s};
  FingerState st[2];
  for (int f = 0; f < 2; ++f) {
    st[f] = FingerState{cand.theta1_open, cand.theta2_open, JointStop::kReachedLimit,
                        JointStop::kReachedLimit, {0, 0}, {false, false}};
    const Real sg = f == 0 ? Real(1) : Real(-1);
    close_proximal(ctx, sg, st[f]);
    close_distal(ctx, sg, st[f]);
    res.theta[f][0] = st[f].theta1;
    res.theta[f][1] = st[f].theta2;
    res.stop[f][0] = st[f].stop1;
    res.stop[f][1] = st[f].stop2;
  }
  if (empty) {
    res.outcome = Outcome::kEmptySlice;
    res.points_tested = tested;
    return Status::kOk;
  }

  // 4. Contacts in the final pose.
  Patch patch[kNumLinks];
  FingerPoints fp[2];
  for (int f = 0; f < 2; ++f) fp[f] = finger_points(g, 0, st[f].theta1, st[f].theta2);
  // The four links in G (finger 1 mirrored back).
  Seg seg[4];
  for (int f = 0; f < 2; ++f) {
    const Real sg = f == 0 ? Real(1) : Real(-1);
    const Vec2 p2[3] = {fp[f].proximal_joint, fp[f].distal_joint, fp[f].tip};
    for (int k = 0; k < 2; ++k) {
      seg[2 * f + k].set(sg * p2[k].x(), p2[k].y(), sg * p2[k + 1].x(), p2[k + 1].y());
    }
  }
  const Real palm_top = std::max(Real(0), fm.knuckle_height) + tol;
  // A link touches when a point lies within `tol`; its patch is the points
  // within patch_tolerance of the closest one, so a curved surface gives its
  // touching point and a flat face its whole extent. Once some point is known
  // to lie within tol of link l, only points within dmin[l] + ptol of it can
  // still matter (they lower dmin or join the patch): thr(l) is that reach,
  // kept in band[l] and shrunk whenever a closer point lowers dmin[l]. When
  // the contact stage runs its own traversal (below), the points that stopped
  // the approach and the joints, which lie on their links, seed dmin first,
  // so most links start with a band of ptol instead of tol.
  const Real ptol = prm.patch_tolerance;
  Real dmin[kNumLinks], band[kNumLinks];
  for (Real& d : dmin) d = kBig;
  for (Real& r : band) r = tol;
  auto thr = [&](int l) { return band[l]; };
  auto lower = [&](int l, Real d) {
    if (d < dmin[l]) {
      dmin[l] = d;
      band[l] = d < tol ? std::min(tol, d + ptol) : tol;
    }
  };
  // Whether the point (x, y, z) of G lies within e of link l in the final
  // pose (0: the palm face or a knuckle top; 1-4: a finger link), with its
  // distance *d and the position *al of its foot along the link (along x for
  // the palm). The point is in the slice region.
  auto link_within = [&](int l, Real x, Real y, Real z, Real e, Real* d, Real* al) {
    if (l == 0) {
      Real zf;
      bool palm;
      if (!(z <= palm_top && front.at(x, y, &zf, &palm) && palm)) return false;
      *d = std::abs(z - zf);
      *al = x;
      return *d <= e;
    }
    const Seg& s = seg[l - 1];
    if (std::abs(y) > front.lw2 || !s.near(x, z, e)) return false;
    *d = seg_dist(s.ax, s.az, s.bx, s.bz, x, z, al);
    return *d <= e;
  };
  // Calls visit(link, distance, along) for each part of the gripper the point
  // (G coordinates) lies within thr of.
  auto measure = [&](Real xi, Real yi, Real zi, auto&& visit) {
    if (!region.has(xi, yi, zi, advance)) return;
    for (int l = 0; l < static_cast<int>(kNumLinks); ++l) {
      Real d, al;
      if (link_within(l, xi, yi, zi, thr(l), &d, &al)) visit(l, d, al);
    }
  };
  // A point within thr of a link: which, how far, where along it, and its y.
  struct Near {
    PointIndex point;
    int link;
    Real d, along, y;
  };
  // Whether a point within thr of its link can still join the link's patch
  // (no closer point has lowered dmin past it).
  auto fresh = [&](const Near& e) { return e.d <= dmin[e.link] + ptol; };
  bool fused = true;
  for (const Collect& cl : coll) fused = fused && !cl.overflow;
  res.contact_traversal = !fused;
  if (fused) {
    // The stages set aside every point that can lie within tol of its link:
    // measure those, one link at a time, then keep its patch.
    const PointSet& spts = tree.points();
    Near hit[Collect::kCap];
    for (int l = 0; l < static_cast<int>(kNumLinks); ++l) {
      int nh = 0;
      for (int j = 0; j < coll[l].n; ++j) {
        const PointIndex i = coll[l].item[j];
        Real gc[3], d, al;
        if (!f1.point(spts.point(i), region.Y, gc) || !region.has(gc[0], gc[1], gc[2], advance) ||
            !link_within(l, gc[0], gc[1], gc[2], tol, &d, &al)) {
          continue;
        }
        lower(l, d);
        hit[nh++] = Near{i, l, d, al, gc[1]};
      }
      for (int k = 0; k < nh; ++k) {
        if (fresh(hit[k])) patch[l].add(hit[k].point, hit[k].along, hit[k].y);
      }
    }
  } else {
    {
      const PointSet& spts = tree.points();
      auto seed = [&](PointIndex i) {
        Real gc[3];
        if (!f1.point(spts.point(i), region.Y, gc)) return;
        measure(gc[0], gc[1], gc[2], [&](int l, Real d, Real) { lower(l, d); });
      };
      if (gap_min != kBig) seed(gap_point);
      for (const FingerState& fs : st) {
        for (int k = 0; k < 2; ++k) {
          if (fs.has_seed[k]) seed(fs.seed[k]);
        }
      }
    }
    // A node can hold a point that matters when it meets the band |z| <= thr(0)
    // over the palm face or |z - knuckle_height| <= thr(0) over a knuckle top,
    // or link l grown by thr(l). The boxes get the set-aside tests' rounding
    // slack on top: thr(l) falls to dmin[l] when the patch tolerance is 0, and
    // a box test rounded otherwise than the points' distances must not lose
    // the box of the closest point (measure() then decides with thr itself).
    const Real box_slack = tol_s - tol;
    auto touch_bound = [&](const GBox& b) {
      if (!region.meets(b, advance)) return kBig;
      const Real e0 = thr(0) + box_slack;
      if (b.lo[2] <= e0 && b.hi[2] >= -e0 && b.lo[0] <= front.W2 && b.hi[0] >= -front.W2 &&
          b.lo[1] <= front.pd2 && b.hi[1] >= -front.pd2) {
        return Real(0);
      }
      if (b.lo[1] > front.lw2 || b.hi[1] < -front.lw2) return kBig;
      if (b.lo[2] <= front.hk + e0 && b.hi[2] >= front.hk - e0) {
        for (int f = 0; f < 2; ++f) {
          const Real lo = f == 0 ? b.lo[0] : -b.hi[0], hi = f == 0 ? b.hi[0] : -b.lo[0];
          if (hi >= -front.s2 - front.kw2 && lo <= -front.s2 + front.kw2) return Real(0);
        }
      }
      for (int l = 0; l < 4; ++l) {
        if (seg[l].meets(b, thr(1 + l) + box_slack)) return Real(0);
      }
      return kBig;
    };
    // Calls visit(link, point, distance, along, y) for every point within thr of a link.
    auto each_touch = [&](auto&& visit) {
      const Real zero = 0;
      search(
          tree, f1, region.Y, zero, touch_bound,
          [&](PointIndex i, Real xi, Real yi, Real zi) {
            measure(xi, yi, zi, [&](int l, Real d, Real al) { visit(l, i, d, al, yi); });
          },
          &tested);
    };
    // One pass keeps the candidates (within ptol of the closest so far) in a
    // small buffer; only when a flat face puts more on the links than it holds
    // does a second pass run, with the final (tightest) thresholds.
    Capped<Near> near;
    each_touch([&](int l, PointIndex i, Real d, Real al, Real y) {
      lower(l, d);
      if (d <= dmin[l] + ptol) near.add(Near{i, l, d, al, y}, fresh);
    });
    if (!near.overflow) {
      for (int j = 0; j < near.n; ++j) {
        const Near& e = near.item[j];
        if (fresh(e)) patch[e.link].add(e.point, e.along, e.y);
      }
    } else {
      each_touch([&](int l, PointIndex i, Real d, Real al, Real y) {
        if (d <= dmin[l] + ptol) patch[l].add(i, al, y);
      });
    }
  }
  res.points_tested = tested;

  const PointSet& pts = tree.points();
  const bool edges = prm.edge_angle < kMaxEdgeAngle;
  const Real cos_edge = edges ? std::cos(prm.edge_angle) : Real(0);
  std::size_t nc = 0;
  bool finger_touch[2] = {false, false};
  bool envelop = false;
  for (std::size_t l = 0; l < kNumLinks; ++l) {
    if (!patch[l].any) continue;
    const Link link = static_cast<Link>(l);
    if (l == 0) {
      res.palm_contact = true;
      envelop = true;
    } else {
      finger_touch[(l - 1) / 2] = true;
      if (l == 1 || l == 3) envelop = true;
    }
    // Closing-side direction of the link in G (object outward normals oppose it).
    Vec3 motion_g = Vec3::UnitZ();
    // The link's contact face in G: a rectangle through the contact, spanning
    // along = a_lo..a_hi in direction u_g and y = -y_hi..y_hi (palm: its front
    // face, along = x, or the knuckle top the contact is on; a finger link:
    // its length from its joint, along the link, perpendicular to its motion).
    Vec3 u_g = Vec3::UnitX();
    Real a_lo = -front.W2, a_hi = front.W2, y_hi = front.pd2;
    if (l != 0) {
      const int f = static_cast<int>((l - 1) / 2);
      const Real phi = (l % 2 == 1) ? st[f].theta1 : st[f].theta1 + st[f].theta2;
      const Real sg = f == 0 ? Real(1) : Real(-1);
      const Real c = std::cos(phi), s = std::sin(phi);
      motion_g = Vec3(sg * c, 0, -s);
      u_g = Vec3(sg * s, 0, c);
      a_lo = 0;
      a_hi = l % 2 == 1 ? fm.proximal_length : fm.distal_length;
      y_hi = front.lw2;
    }
    const Vec3 motion = R * motion_g;
    // How deep the object's tangent plane at a contact (outward unit normal
    // n_unit, object frame) cuts the link's face: the deepest corner of the face
    // behind that plane. A plane the face lies on, or one the link's end or
    // side edge rests on, cuts nothing; one that cuts deeper than the contact
    // tolerance is not the object's surface across the link: the surface ends
    // there in an edge or corner, which presses on the link's face, so the
    // contact normal is the face's (the link pushes along its own normal).
    auto plane_cut = [&](const Vec3& n_unit, Real al, Real yc) {
      Real lo = a_lo, hi = a_hi, yh = y_hi;
      Real zf;
      bool palm_part;
      if (l == 0 && front.at(al, yc, &zf, &palm_part) && zf > Real(0)) {
        // a knuckle top (the palm's link holds them): its own rectangle
        const Real xc = al < Real(0) ? -front.s2 : front.s2;
        lo = xc - front.kw2;
        hi = xc + front.kw2;
        yh = front.lw2;
      }
      const Vec3 ng = R.transpose() * n_unit;
      const Real nu = ng.dot(u_g), nv = ng.y();
      const Real da = nu < Real(0) ? (hi - al) * -nu : (al - lo) * nu;
      const Real dy = nv < Real(0) ? (yh - yc) * -nv : (yc + yh) * nv;
      return std::max(da, Real(0)) + std::max(dy, Real(0));
    };
    std::size_t kept = 0;
    for (std::size_t e = 0; e < 4 && kept < kMaxContactsPerLink; ++e) {
      const PointIndex p = patch[l].point[e];
      bool dup = false;
      for (std::size_t prev = 0; prev < e; ++prev) dup = dup || patch[l].point[prev] == p;
      if (dup) continue;
      Contact& ct = res.contacts[nc];
      ct.point = p;
      ct.position = pts.point(p);
      ct.link = link;
      ct.along = patch[l].along[e];
      if (pts.has_normals()) {
        ct.normal = pts.normal(p);
        // the caller's normal is passed on to the wrenches: a NaN or zero one is bad input
        if (!has_direction(ct.normal)) return Status::kInvalidArgument;
      } else {
        Vec3 nrm;
        if (!ok(estimate_normal_at(tree, ct.position, prm.normal_k, &nrm))) nrm = -motion;
        ct.normal = nrm.dot(motion) > Real(0) ? Vec3(-nrm) : nrm;
      }
      if (edges) {
        const Vec3 n_unit = unit_direction(ct.normal);
        if (n_unit.dot(-motion) < cos_edge && plane_cut(n_unit, ct.along, patch[l].y[e]) > tol) {
          ct.normal = -motion;
        }
      }
      ++nc;
      ++kept;
    }
  }
  res.num_contacts = static_cast<std::uint8_t>(nc);
  {
    // Finger 1 in G is the mirror image of its canonical points.
    auto mirror = [](const Vec2& p) { return Vec2(-p.x(), p.y()); };
    const Vec2 a[3] = {fp[0].proximal_joint, fp[0].distal_joint, fp[0].tip};
    const Vec2 b[3] = {mirror(fp[1].proximal_joint), mirror(fp[1].distal_joint), mirror(fp[1].tip)};
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 2; ++j) {
        if (segments_cross(a[i], a[i + 1], b[j], b[j + 1])) {
          res.outcome = Outcome::kFingersCollide;
          return Status::kOk;
        }
      }
    }
  }
  const int fingers = (finger_touch[0] ? 1 : 0) + (finger_touch[1] ? 1 : 0);
  res.outcome = fingers == 2 ? Outcome::kBothFingers
                             : (fingers == 1 ? Outcome::kOneFinger : Outcome::kNoFingerContact);
  if (fingers == 2) res.type = envelop ? GraspType::kEnveloping : GraspType::kFingertip;
  return Status::kOk;
}

void PoolSummary::add(const GraspContacts& r) noexcept {
  ++candidates;
  max_points_tested = std::max<std::size_t>(max_points_tested, r.points_tested);
  if (r.contact_traversal) ++contact_traversals;
  switch (r.outcome) {
    case Outcome::kBothFingers: ++both_fingers; break;
    case Outcome::kOneFinger: ++one_finger; break;
    case Outcome::kNoFingerContact: ++no_finger_contact; break;
    case Outcome::kEmptySlice: ++empty_slice; break;
    case Outcome::kStartCollision: ++start_collision; break;
    case Outcome::kFingersCollide: ++fingers_collide; break;
  }
  if (r.type == GraspType::kEnveloping) ++enveloping;
  if (r.type == GraspType::kFingertip) ++fingertip;
}

Status find_contacts_for_pool(const OctreeBase& tree, const GripperModel& gripper,
                              Span<const GraspCandidate> pool, const SliceParams& params,
                              Span<GraspContacts> results,
                              PoolSummary* summary) noexcept {
  PoolSummary sum;
  if (results.size < pool.size) return Status::kCapacityExceeded;
  for (std::size_t i = 0; i < pool.size; ++i) {
    const Status s = find_contacts(tree, gripper, pool[i], params, &results[i]);
    if (!ok(s)) {
      if (summary != nullptr) *summary = sum;
      return s;
    }
    sum.add(results[i]);
  }
  if (summary != nullptr) *summary = sum;
  return Status::kOk;
}

}  // namespace slicegrasp
