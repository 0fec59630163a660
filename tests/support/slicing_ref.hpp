// slicing_ref.hpp — a brute-force reference of the slicing contact search, for tests.
//
// It follows the contract in slicegrasp/slicing.hpp literally and shares no
// code with core/src/slicing.cpp: every point of the cloud is mapped to the
// gripper frame and tested; rotations are true angles from atan2 (the core
// compares pseudo-angles); the carried distal link's touch is found by
// intersecting the link's segment with the point's circle about the joint;
// no pruning of any kind. Ties go to the smaller point index, as in the core.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "slicegrasp/slicing.hpp"

namespace sgtest {

using slicegrasp::GraspCandidate;
using slicegrasp::GripperModel;
using slicegrasp::JointStop;
using slicegrasp::Link;
using slicegrasp::Outcome;
using slicegrasp::PointSet;
using slicegrasp::Real;
using slicegrasp::SliceParams;
using slicegrasp::Vec2;
using slicegrasp::Vec3;

struct RefResult {
  Outcome outcome = Outcome::kEmptySlice;
  Real advance = 0;
  Real theta[2][2] = {{0, 0}, {0, 0}};
  JointStop stop[2][2] = {};
  // Contact point indices per link (palm, prox0, dist0, prox1, dist1), sorted.
  std::vector<std::uint32_t> contacts[5];
};

namespace ref_detail {

constexpr Real kInf = std::numeric_limits<Real>::infinity();
constexpr Real kPiR = Real(3.14159265358979323846);

// Angle in (-pi, pi].
inline Real wrap(Real a) {
  while (a > kPiR) a -= 2 * kPiR;
  while (a <= -kPiR) a += 2 * kPiR;
  return a;
}

// Polar angle of v from +z toward +x (the gripper's joint-angle convention).
inline Real polar(Real x, Real z) { return std::atan2(x, z); }

// Heights of the gripper's front parts above (x, y); returns the highest and
// whether it is the palm face or a knuckle top. False when nothing is above.
inline bool front_height(const GripperModel& g, const Vec2 open[3], Real x, Real y, Real* zf,
                         bool* palm) {
  bool any = false;
  Real best = -kInf;
  *palm = false;
  if (std::abs(y) <= g.palm_depth / 2 && std::abs(x) <= g.palm_width / 2) {
    best = 0;
    any = true;
    *palm = true;
  }
  if (std::abs(y) <= g.finger.link_width / 2) {
    for (int f = 0; f < 2; ++f) {
      const Real xc = f == 0 ? x : -x;  // finger 1 is the mirror image
      if (std::abs(xc + g.finger_spacing / 2) <= g.finger.knuckle_width / 2 &&
          g.finger.knuckle_height > best) {
        best = g.finger.knuckle_height;
        any = true;
        *palm = true;
      }
      for (int k = 0; k < 2; ++k) {
        const Vec2 a = open[k], b = open[k + 1];
        if (a.x() == b.x()) continue;  // a vertical segment covers no x-interval
        const Real t = (xc - a.x()) / (b.x() - a.x());
        if (t < 0 || t > 1) continue;
        const Real z = a.y() + t * (b.y() - a.y());
        if (z > best) {
          best = z;
          any = true;
          *palm = false;
        }
      }
    }
  }
  *zf = best;
  return any;
}

struct Pt {
  Real x, y, z;
  std::uint32_t i;
};

// First touch of one rotating joint: true rotation (rad) to the first point.
struct First {
  Real delta = kInf;
  Real r = 1;
  bool behind = false;
  std::uint32_t i = 0;
  bool found = false;
  void offer(Real d, bool bh, Real r_, std::uint32_t idx) {
    if (found) {
      if (d > delta) return;
      if (d == delta && ((behind && !bh) || (behind == bh && idx >= i))) return;
    }
    delta = d;
    behind = bh;
    r = r_;
    i = idx;
    found = true;
  }
};

// Rotation of a point at angle psi_v from a link point at angle psi_w, both
// at distance r from the joint: accepted when 0 <= rotation <= span, or when
// the point lies just behind (within tol of the ray through w, in front of
// the joint): then 0, "behind".
inline void offer_rotation(First& fst, Real psi_w, Real psi_v, Real r, Real span, Real tol,
                           std::uint32_t idx) {
  const Real d = wrap(psi_v - psi_w);
  if (d >= 0) {
    if (d <= span + Real(1e-12)) fst.offer(d, false, r, idx);
  } else if (std::cos(d) > 0 && r * std::sin(-d) <= tol) {
    fst.offer(0, true, r, idx);
  }
}

// Rotation bringing a point at distance r from the joint (at x = px < 0, now
// at polar angle psi) onto the mid-plane x = 0.
inline Real to_midplane(Real px, Real r, Real psi) {
  if (px >= 0) return 0;
  if (r <= -px) return kInf;
  const Real star = std::asin(-px / r);
  if (psi <= star) return star - psi;
  if (psi < kPiR - star) return 0;
  return kInf;
}

inline void finish(const First& fst, Real mid, Real hi, Real* theta, JointStop* stop) {
  if (mid < fst.delta && mid <= hi - *theta) {
    *theta += mid;
    *stop = JointStop::kMetOtherFinger;
  } else if (fst.found) {
    *stop = (fst.behind || fst.delta * fst.r < Real(1e-6)) ? JointStop::kBlocked : JointStop::kTouched;
    *theta += fst.delta;
  } else {
    *theta = hi;
    *stop = JointStop::kReachedLimit;
  }
}

}  // namespace ref_detail

/// The reference search over every point of `pts`.
inline RefResult slicing_reference(const PointSet& pts, const GripperModel& g,
                                   const GraspCandidate& cand, const SliceParams& prm) {
  using namespace ref_detail;
  const auto& fm = g.finger;
  const Real tol = prm.contact_tolerance;
  const Real reach = fm.proximal_length + fm.distal_length;
  const Real X = std::max(g.palm_width / 2, g.finger_spacing / 2 + std::max(fm.knuckle_width / 2, reach));
  const Real Y = std::max(g.palm_depth, fm.link_width) / 2;
  const Real zlo = -(g.palm_thickness + tol), zhi = cand.max_advance + fm.knuckle_height + reach;
  RefResult out;
  for (int f = 0; f < 2; ++f) {
    out.theta[f][0] = cand.theta1_open;
    out.theta[f][1] = cand.theta2_open;
  }
  std::vector<Pt> sl;
  for (std::size_t i = 0; i < pts.count; ++i) {
    const Vec3 p = cand.start.to_gripper(Vec3(pts.point(i)));
    if (std::abs(p.x()) <= X && std::abs(p.y()) <= Y && p.z() >= zlo && p.z() <= zhi) {
      sl.push_back(Pt{p.x(), p.y(), p.z(), static_cast<std::uint32_t>(i)});
    }
  }
  const slicegrasp::FingerPoints op = slicegrasp::finger_points(g, 0, cand.theta1_open, cand.theta2_open);
  const Vec2 open[3] = {op.proximal_joint, op.distal_joint, op.tip};
  Real gap = kInf;
  for (const Pt& p : sl) {
    Real zf;
    bool palm;
    if (!front_height(g, open, p.x, p.y, &zf, &palm)) continue;
    if (zf <= 0 && p.z < -g.palm_thickness) continue;
    gap = std::min(gap, p.z - zf);
  }
  if (!sl.empty() && gap < -tol) {
    out.outcome = Outcome::kStartCollision;
    return out;
  }
  Real adv = 0;
  if (!sl.empty() && !cand.fixed_standoff) adv = gap > cand.max_advance ? cand.max_advance : std::max(Real(0), gap);
  out.advance = adv;
  for (Pt& p : sl) p.z -= adv;

  const Real jx = -g.finger_spacing / 2, jz = fm.knuckle_height;
  const Real Lp = fm.proximal_length, Ld = fm.distal_length;
  for (int f = 0; f < 2; ++f) {
    const Real sg = f == 0 ? Real(1) : Real(-1);
    Real& t1 = out.theta[f][0];
    Real& t2 = out.theta[f][1];
    // Proximal joint, the distal link carried rigidly.
    {
      First fst;
      const Real span = fm.proximal_limits.hi - t1;
      const Vec2 J2(Lp * std::sin(t1), Lp * std::cos(t1));  // relative to J1
      const Vec2 u(std::sin(t1 + t2), std::cos(t1 + t2));
      for (const Pt& p : sl) {
        if (std::abs(p.y) > fm.link_width / 2) continue;
        const Vec2 v(sg * p.x - jx, p.z - jz);
        const Real r = v.norm();
        if (r > reach || r <= 0) continue;
        const Real pv = polar(v.x(), v.y());
        if (r <= Lp) offer_rotation(fst, t1, pv, r, span, tol, p.i);
        // The distal link point at distance r: the far root of |J2 + s u| = r.
        const Real bq = J2.dot(u), cq = J2.squaredNorm() - r * r, disc = bq * bq - cq;
        if (disc < 0) continue;
        const Real s = -bq + std::sqrt(disc);
        if (s < 0 || s > Ld) continue;
        if (r <= Lp && std::cos(t2) >= 0) continue;
        const Vec2 w = J2 + s * u;
        offer_rotation(fst, polar(w.x(), w.y()), pv, r, span, tol, p.i);
      }
      const Vec2 tip = J2 + Ld * u;
      const Real mid = std::min(to_midplane(jx, Lp, t1), to_midplane(jx, tip.norm(), polar(tip.x(), tip.y())));
      finish(fst, mid, fm.proximal_limits.hi, &t1, &out.stop[f][0]);
    }
    // Distal joint.
    {
      First fst;
      const Real span = fm.distal_limits.hi - t2;
      const Vec2 J2(jx + Lp * std::sin(t1), jz + Lp * std::cos(t1));
      for (const Pt& p : sl) {
        if (std::abs(p.y) > fm.link_width / 2) continue;
        const Vec2 v(sg * p.x - J2.x(), p.z - J2.y());
        const Real r = v.norm();
        if (r > Ld || r <= 0) continue;
        offer_rotation(fst, t1 + t2, polar(v.x(), v.y()), r, span, tol, p.i);
      }
      finish(fst, to_midplane(J2.x(), Ld, t1 + t2), fm.distal_limits.hi, &t2, &out.stop[f][1]);
    }
  }
  if (sl.empty()) {
    out.outcome = Outcome::kEmptySlice;
    return out;
  }

  // Contacts: per link the points within tol; the patch is those within
  // patch_tolerance of the closest; its corners the extremes along the four
  // diagonals of (along, y).
  struct Near {
    std::uint32_t i;
    Real d, along, y;
  };
  std::vector<Near> near[5];
  slicegrasp::FingerPoints fp[2];
  for (int f = 0; f < 2; ++f) fp[f] = slicegrasp::finger_points(g, 0, out.theta[f][0], out.theta[f][1]);
  auto seg = [](const Vec2& a, const Vec2& b, const Vec2& p, Real* along) {
    const Vec2 d = b - a;
    const Real t = std::clamp((p - a).dot(d) / d.squaredNorm(), Real(0), Real(1));
    *along = t * d.norm();
    return (a + t * d - p).norm();
  };
  for (const Pt& p : sl) {
    Real zf;
    bool palm;
    if (p.z <= std::max(Real(0), fm.knuckle_height) + tol && front_height(g, open, p.x, p.y, &zf, &palm) && palm &&
        std::abs(p.z - zf) <= tol) {
      near[0].push_back(Near{p.i, std::abs(p.z - zf), p.x, p.y});
    }
    if (std::abs(p.y) > fm.link_width / 2) continue;
    for (int f = 0; f < 2; ++f) {
      const Vec2 q(f == 0 ? p.x : -p.x, p.z);
      Real al;
      Real d = seg(fp[f].proximal_joint, fp[f].distal_joint, q, &al);
      if (d <= tol) near[1 + 2 * f].push_back(Near{p.i, d, al, p.y});
      d = seg(fp[f].distal_joint, fp[f].tip, q, &al);
      if (d <= tol) near[2 + 2 * f].push_back(Near{p.i, d, al, p.y});
    }
  }
  int fingers = 0;
  for (int l = 0; l < 5; ++l) {
    if (near[l].empty()) continue;
    Real dmin = kInf;
    for (const Near& n : near[l]) dmin = std::min(dmin, n.d);
    for (int e = 0; e < 4; ++e) {
      const Real sa = (e < 2) ? 1 : -1, sy = (e % 2 == 0) ? 1 : -1;
      const Near* best = nullptr;
      for (const Near& n : near[l]) {
        if (n.d > dmin + prm.patch_tolerance) continue;
        const Real k = sa * n.along + sy * n.y;
        if (best == nullptr || k > sa * best->along + sy * best->y ||
            (k == sa * best->along + sy * best->y && n.i < best->i)) {
          best = &n;
        }
      }
      out.contacts[l].push_back(best->i);
    }
    std::sort(out.contacts[l].begin(), out.contacts[l].end());
    out.contacts[l].erase(std::unique(out.contacts[l].begin(), out.contacts[l].end()), out.contacts[l].end());
  }
  fingers = (!near[1].empty() || !near[2].empty() ? 1 : 0) + (!near[3].empty() || !near[4].empty() ? 1 : 0);
  // Crossing fingers: by more than 1 um (touching links, such as two fingers
  // that both stopped on the mid-plane, do not collide).
  auto orient = [](const Vec2& p, const Vec2& q, const Vec2& r) {
    return (q.x() - p.x()) * (r.y() - p.y()) - (q.y() - p.y()) * (r.x() - p.x());
  };
  auto cross = [&](const Vec2& a0, const Vec2& a1, const Vec2& b0, const Vec2& b1) {
    const Real la = (a1 - a0).norm(), lb = (b1 - b0).norm();
    const Real da[2] = {orient(b0, b1, a0) / lb, orient(b0, b1, a1) / lb};
    const Real db[2] = {orient(a0, a1, b0) / la, orient(a0, a1, b1) / la};
    const Real s = Real(1e-6);  // m
    auto apart = [s](const Real* d) { return (d[0] > s && d[1] < -s) || (d[0] < -s && d[1] > s); };
    return apart(da) && apart(db);
  };
  const Vec2 a[3] = {fp[0].proximal_joint, fp[0].distal_joint, fp[0].tip};
  const Vec2 b[3] = {Vec2(-fp[1].proximal_joint.x(), fp[1].proximal_joint.y()),
                     Vec2(-fp[1].distal_joint.x(), fp[1].distal_joint.y()), Vec2(-fp[1].tip.x(), fp[1].tip.y())};
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) {
      if (cross(a[i], a[i + 1], b[j], b[j + 1])) {
        out.outcome = Outcome::kFingersCollide;
        return out;
      }
    }
  }
  out.outcome = fingers == 2 ? Outcome::kBothFingers : (fingers == 1 ? Outcome::kOneFinger : Outcome::kNoFingerContact);
  return out;
}

}  // namespace sgtest
