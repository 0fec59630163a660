// slicing.cpp — the slicing contact search (Algorithm 1 of the paper).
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
// Arc length (m) below which a first touch counts as "no motion": the joint is blocked.
constexpr Real kBlockedArc = Real(1e-6);

inline Real cross_phi(Real wx, Real wz, Real vx, Real vz) noexcept { return wz * vx - wx * vz; }

// Monotone stand-in for the closing rotation from w to v (b >= 0 half-plane):
// 0 at 0 rad, 1 at pi/2, 2 at pi.
inline Real pseudo_angle(Real a, Real b) noexcept {
  const Real s = std::abs(a) + b;
  return s > Real(0) ? Real(1) - a / s : Real(0);
}

// Pseudo-angle limit of a rotation span in [0, pi]; spans >= pi accept every b >= 0.
inline Real pseudo_limit(Real span) noexcept {
  if (span >= Real(3.14159265358979323846)) return Real(2);
  if (span <= Real(0)) return Real(0);
  return pseudo_angle(std::cos(span), std::sin(span));
}

struct Touch {
  Real pseudo = kBig;
  Real a = 0, b = 0;
  bool behind = false;  // within tolerance on the closing side already
  std::size_t slot = 0;
  bool found = false;

  // Considers the rotation from a link point w onto the point v (|w| == |v|),
  // given a = w.v and b = w x v scaled by any positive factor k; b / k_perp is
  // the point's distance from the link on the closing side (k_perp = 1 when
  // w, v are unit-free as for the proximal link, |v| for the carried distal).
  // Keeps the first touch.
  void consider(Real a_, Real b_, Real k_perp, Real tol, Real plimit, std::size_t slot_) noexcept {
    if (b_ < Real(0)) {
      // Behind the closing side: touching now if within tol of the link, else unreachable.
      if (a_ > Real(0) && -b_ <= tol * k_perp) {
        if (!found || !behind || pseudo > Real(0)) {
          pseudo = Real(0);
          a = a_;
          b = Real(0);
          behind = true;
          slot = slot_;
          found = true;
        }
      }
      return;
    }
    const Real p = pseudo_angle(a_, b_);
    if (p > plimit) return;
    if (!found || p < pseudo) {
      pseudo = p;
      a = a_;
      b = b_;
      behind = false;
      slot = slot_;
      found = true;
    }
  }
  Real angle() const noexcept { return behind ? Real(0) : std::atan2(b, a); }
};

constexpr Real kPi = Real(3.14159265358979323846);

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

struct FingerState {
  Real theta1, theta2;
  JointStop stop1, stop2;
};

struct Ctx {
  const GripperModel& g;
  const SliceParams& prm;
  const Real* x;
  const Real* y;
  const Real* z;
  std::size_t n;
};

// Ends a joint's rotation (pivot at (px, pz), canonical) at the first of: the
// mid-plane (rotation `mid`), the first touch `best`, or the upper limit `hi`.
void settle(const Ctx& c, Real sg, Real px, Real pz, const Touch& best, Real mid, Real hi,
            Real* theta, JointStop* stop) noexcept {
  Real delta = kBig, r = Real(1);
  if (best.found) {
    delta = best.angle();
    const Real vx = sg * c.x[best.slot] - px, vz = c.z[best.slot] - pz;
    r = std::sqrt(vx * vx + vz * vz);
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
  Touch best;
  const Real Lp2 = Lp * Lp, reach2 = reach * reach, Lps2 = Lp2 * s2 * s2;
  for (std::size_t i = 0; i < c.n; ++i) {
    if (std::abs(c.y[i]) > hw) continue;
    const Real vx = sg * c.x[i] - jx, vz = c.z[i] - jz;
    const Real r2 = vx * vx + vz * vz;
    if (r2 > reach2 || r2 <= Real(0)) continue;
    if (r2 <= Lp2) {
      // The proximal link (direction d): a = d.v, b = d x v is the signed
      // distance from the link line, so no square root is needed.
      const Real b = cross_phi(s1, c1, vx, vz);
      if (b >= -tol) best.consider(s1 * vx + c1 * vz, b, Real(1), tol, plim, i);
      if (c2 >= Real(0)) continue;  // the carried distal link reaches r < Lp only past 90 deg
    }
    // The distal link, carried rigidly: s* with |J2 + s u| = r.
    const Real s = -Lp * c2 + std::sqrt(r2 - Lps2);
    if (s < Real(0) || s > Ld) continue;
    const Real wx = J2x + s * s12, wz = J2z + s * c12;
    const Real b = cross_phi(wx, wz, vx, vz);
    best.consider(wx * vx + wz * vz, b, b < Real(0) ? std::sqrt(r2) : Real(1), tol, plim, i);
  }
  // The mid-plane, met first by the distal joint or the fingertip.
  const Real tipx = J2x + Ld * s12, tipz = J2z + Ld * c12;
  const Real mid = std::min(midline_rotation(jx, Lp, st.theta1),
                            midline_rotation(jx, std::sqrt(tipx * tipx + tipz * tipz),
                                             std::atan2(tipx, tipz)));
  settle(c, sg, jx, jz, best, mid, f.proximal_limits.hi, &st.theta1, &st.stop1);
}

void close_distal(const Ctx& c, Real sg, FingerState& st) noexcept {
  const FingerModel& f = c.g.finger;
  const Real Lp = f.proximal_length, Ld = f.distal_length;
  const Real j2x = -c.g.finger_spacing * Real(0.5) + Lp * std::sin(st.theta1);
  const Real j2z = f.knuckle_height + Lp * std::cos(st.theta1);
  const Real hw = f.link_width * Real(0.5), tol = c.prm.contact_tolerance;
  const Real plim = pseudo_limit(f.distal_limits.hi - st.theta2);
  const Real phi = st.theta1 + st.theta2;
  const Real sp = std::sin(phi), cp = std::cos(phi);
  Touch best;
  for (std::size_t i = 0; i < c.n; ++i) {
    if (std::abs(c.y[i]) > hw) continue;
    const Real vx = sg * c.x[i] - j2x, vz = c.z[i] - j2z;
    const Real r2 = vx * vx + vz * vz;
    if (r2 > Ld * Ld || r2 <= Real(0)) continue;
    const Real b = cross_phi(sp, cp, vx, vz);
    if (b >= -tol) best.consider(sp * vx + cp * vz, b, Real(1), tol, plim, i);
  }
  const Real mid = midline_rotation(j2x, Ld, phi);
  settle(c, sg, j2x, j2z, best, mid, f.distal_limits.hi, &st.theta2, &st.stop2);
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

// True when segments a0-a1 and b0-b1 (2-D) intersect or touch.
bool segments_cross(const Vec2& a0, const Vec2& a1, const Vec2& b0, const Vec2& b1) noexcept {
  auto orient = [](const Vec2& p, const Vec2& q, const Vec2& r) {
    return (q.x() - p.x()) * (r.y() - p.y()) - (q.y() - p.y()) * (r.x() - p.x());
  };
  const Real d1 = orient(b0, b1, a0), d2 = orient(b0, b1, a1);
  const Real d3 = orient(a0, a1, b0), d4 = orient(a0, a1, b1);
  return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

// Corners of one link's patch: the points extreme along the four diagonals
// (+-along +-y), so a rectangular patch yields its four corners, a line across
// the link its two ends, and a single touching point itself.
struct Patch {
  std::size_t slot[4] = {0, 0, 0, 0};
  Real key[4] = {-kBig, -kBig, -kBig, -kBig};
  Real along[4] = {0, 0, 0, 0};
  bool any = false;

  void add(std::size_t s, Real al, Real y) noexcept {
    any = true;
    const Real k[4] = {al + y, al - y, -al + y, -al - y};
    for (int i = 0; i < 4; ++i) {
      if (k[i] > key[i]) {
        key[i] = k[i];
        slot[i] = s;
        along[i] = al;
      }
    }
  }
};

// The gripper front at canonical-free x (G frame) for the approach: the highest
// z of the palm face, knuckle tops and open finger segments above x, for a
// point at lateral offset y. Returns false when no part is above x.
struct Front {
  Real W2, pd2, lw2, s2, kw2, hk;
  // open finger polyline of finger 0 (canonical): J1 -> J2 -> tip
  Real px[3], pz[3];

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
                     const SliceParams& prm, SliceScratch& ws, GraspContacts* out) noexcept {
  if (out == nullptr) return Status::kInvalidArgument;
  if (!tree.built()) return Status::kEmptyInput;
  if (!ok(g.validate()) || !(prm.contact_tolerance > Real(0)) ||
      !std::isfinite(prm.contact_tolerance) || !(prm.patch_tolerance >= Real(0)) ||
      !(prm.patch_tolerance <= prm.contact_tolerance) || prm.normal_k < 3 || prm.normal_k > kMaxKnn ||
      !cand.start.R.allFinite() || !cand.start.t.allFinite() || !(cand.max_advance >= Real(0))) {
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
  const Vec3 ex = R.col(0), ey = R.col(1), ez = R.col(2);
  const Vec3 t0 = cand.start.t;

  // 1. Slice.
  const Real half_w = std::max(g.palm_depth, fm.link_width) * Real(0.5);
  const Real reach = fm.proximal_length + fm.distal_length;
  const Real X = std::max(g.palm_width * Real(0.5),
                          g.finger_spacing * Real(0.5) + std::max(fm.knuckle_width * Real(0.5), reach));
  const Real Zmax = cand.max_advance + fm.knuckle_height + reach;
  Aabb clip;
  clip.lo = Vec3::Constant(kBig);
  clip.hi = Vec3::Constant(-kBig);
  for (int k = 0; k < 8; ++k) {
    const Vec3 gp((k & 1) ? X : -X, (k & 2) ? half_w : -half_w,
                  (k & 4) ? Zmax : -(g.palm_thickness + tol));
    const Vec3 p = cand.start.to_object(gp);
    clip.lo = clip.lo.cwiseMin(p);
    clip.hi = clip.hi.cwiseMax(p);
  }
  Slab slab;
  slab.normal = ey;
  slab.offset = ey.dot(t0);
  slab.half_thickness = half_w;
  std::size_t n = 0;
  const Status qs = tree.slab_points(slab, &clip, Span<PointIndex>(ws.idx_, ws.cap_), &n);
  if (!ok(qs)) return qs;
  res.slice_points = static_cast<std::uint32_t>(n);
  if (n == 0) {  // nothing to touch: the fingers close until they meet or reach their limits
    const Ctx none{g, prm, ws.x_, ws.y_, ws.z_, 0};
    for (int f = 0; f < 2; ++f) {
      FingerState st{cand.theta1_open, cand.theta2_open, JointStop::kReachedLimit,
                     JointStop::kReachedLimit};
      close_proximal(none, f == 0 ? Real(1) : Real(-1), st);
      close_distal(none, f == 0 ? Real(1) : Real(-1), st);
      res.theta[f][0] = st.theta1;
      res.theta[f][1] = st.theta2;
      res.stop[f][0] = st.stop1;
      res.stop[f][1] = st.stop2;
    }
    res.outcome = Outcome::kEmptySlice;
    return Status::kOk;
  }
  const PointSet& pts = tree.points();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 d = pts.point(ws.idx_[i]) - t0;
    ws.x_[i] = d.dot(ex);
    ws.y_[i] = d.dot(ey);
    ws.z_[i] = d.dot(ez);
  }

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
  Real gap_min = kBig;
  for (std::size_t i = 0; i < n; ++i) {
    Real zf;
    bool palm;
    if (!front.at(ws.x_[i], ws.y_[i], &zf, &palm)) continue;
    if (ws.z_[i] < -tol && zf <= Real(0) && ws.z_[i] >= -g.palm_thickness) {
      gap_min = ws.z_[i];  // inside the palm's body: the palm starts inside the object
      break;
    }
    if (ws.z_[i] < Real(0) && zf <= Real(0)) continue;  // behind the palm
    gap_min = std::min(gap_min, ws.z_[i] - zf);
  }
  if (gap_min < -tol) {
    res.outcome = Outcome::kStartCollision;
    return Status::kOk;
  }
  Real advance = 0;
  if (!cand.fixed_standoff) {
    advance = gap_min > cand.max_advance ? cand.max_advance : std::max(Real(0), gap_min);
  }
  res.advance = advance;
  res.pose.t = t0 + ez * advance;
  for (std::size_t i = 0; i < n; ++i) ws.z_[i] -= advance;

  // 3. Fingers: proximal, then distal.
  const Ctx ctx{g, prm, ws.x_, ws.y_, ws.z_, n};
  FingerState st[2];
  for (int f = 0; f < 2; ++f) {
    st[f] = FingerState{cand.theta1_open, cand.theta2_open, JointStop::kReachedLimit,
                        JointStop::kReachedLimit};
    const Real sg = f == 0 ? Real(1) : Real(-1);
    close_proximal(ctx, sg, st[f]);
    close_distal(ctx, sg, st[f]);
    res.theta[f][0] = st[f].theta1;
    res.theta[f][1] = st[f].theta2;
    res.stop[f][0] = st[f].stop1;
    res.stop[f][1] = st[f].stop2;
  }

  // 4. Contacts in the final pose.
  Patch patch[kNumLinks];
  FingerPoints fp[2];
  for (int f = 0; f < 2; ++f) fp[f] = finger_points(g, 0, st[f].theta1, st[f].theta2);
  // Bounding boxes (x, z; G frame, finger 1 mirrored back) of the four links
  // grown by the tolerance: most points fail this cheap test.
  struct Box2 {
    Real x0, x1, z0, z1;
    bool has(Real x, Real z) const noexcept { return x >= x0 && x <= x1 && z >= z0 && z <= z1; }
  } lbox[4];
  for (int f = 0; f < 2; ++f) {
    const Real sg = f == 0 ? Real(1) : Real(-1);
    const Vec2 pts2[3] = {fp[f].proximal_joint, fp[f].distal_joint, fp[f].tip};
    for (int k = 0; k < 2; ++k) {
      const Real xa = sg * pts2[k].x(), xb = sg * pts2[k + 1].x();
      lbox[2 * f + k] = Box2{std::min(xa, xb) - tol, std::max(xa, xb) + tol,
                             std::min(pts2[k].y(), pts2[k + 1].y()) - tol,
                             std::max(pts2[k].y(), pts2[k + 1].y()) + tol};
    }
  }
  const Real palm_top = std::max(Real(0), fm.knuckle_height) + tol;
  // Calls visit(link, slot, distance, along, y) for every point within `tol` of a link.
  auto each_touch = [&](auto&& visit) {
    for (std::size_t i = 0; i < n; ++i) {
      const Real xi = ws.x_[i], yi = ws.y_[i], zi = ws.z_[i];
      Real zf;
      bool palm;
      if (zi <= palm_top && front.at(xi, yi, &zf, &palm) && palm && std::abs(zi - zf) <= tol) {
        visit(0, i, std::abs(zi - zf), xi, yi);
      }
      if (std::abs(yi) > front.lw2) continue;
      for (int f = 0; f < 2; ++f) {
        const Real xc = f == 0 ? xi : -xi;
        const FingerPoints& q = fp[f];
        Real al;
        if (lbox[2 * f].has(xi, zi)) {
          const Real d = seg_dist(q.proximal_joint.x(), q.proximal_joint.y(), q.distal_joint.x(),
                                  q.distal_joint.y(), xc, zi, &al);
          if (d <= tol) visit(1 + 2 * f, i, d, al, yi);
        }
        if (lbox[2 * f + 1].has(xi, zi)) {
          const Real d = seg_dist(q.distal_joint.x(), q.distal_joint.y(), q.tip.x(), q.tip.y(),
                                  xc, zi, &al);
          if (d <= tol) visit(2 + 2 * f, i, d, al, yi);
        }
      }
    }
  };
  // A link touches when a point lies within `tol`; its patch is the points
  // within patch_tolerance of the closest one, so a curved surface gives its
  // touching point and a flat face its whole extent.
  Real dmin[kNumLinks];
  for (Real& d : dmin) d = kBig;
  each_touch([&](int l, std::size_t, Real d, Real, Real) { dmin[l] = std::min(dmin[l], d); });
  const Real ptol = prm.patch_tolerance;
  each_touch([&](int l, std::size_t i, Real d, Real al, Real y) {
    if (d <= dmin[l] + ptol) patch[l].add(i, al, y);
  });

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
    if (l != 0) {
      const int f = static_cast<int>((l - 1) / 2);
      const Real phi = (l % 2 == 1) ? st[f].theta1 : st[f].theta1 + st[f].theta2;
      const Real sg = f == 0 ? Real(1) : Real(-1);
      motion_g = Vec3(sg * std::cos(phi), 0, -std::sin(phi));
    }
    const Vec3 motion = R * motion_g;
    std::size_t kept = 0;
    for (std::size_t e = 0; e < 4 && kept < kMaxContactsPerLink; ++e) {
      const std::size_t s = patch[l].slot[e];
      bool dup = false;
      for (std::size_t prev = 0; prev < e; ++prev) dup = dup || patch[l].slot[prev] == s;
      if (dup) continue;
      Contact& ct = res.contacts[nc];
      ct.point = ws.idx_[s];
      ct.position = pts.point(ct.point);
      ct.link = link;
      ct.along = patch[l].along[e];
      if (pts.has_normals()) {
        ct.normal = pts.normal(ct.point);
      } else {
        Vec3 nrm;
        if (!ok(estimate_normal_at(tree, ct.position, prm.normal_k, &nrm))) nrm = -motion;
        ct.normal = nrm.dot(motion) > Real(0) ? Vec3(-nrm) : nrm;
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
  max_slice_points = std::max<std::size_t>(max_slice_points, r.slice_points);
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
                              SliceScratch& scratch, Span<GraspContacts> results,
                              PoolSummary* summary) noexcept {
  PoolSummary sum;
  if (results.size < pool.size) return Status::kCapacityExceeded;
  for (std::size_t i = 0; i < pool.size; ++i) {
    const Status s = find_contacts(tree, gripper, pool[i], params, scratch, &results[i]);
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
