// Mesh refinement and the mesh-collision closing baseline: see
// slicegrasp/refine.hpp. libccd is used only through ccdMPRIntersect and
// ccdMPRPenetration, which keep their state on the stack.
#include "slicegrasp/refine.hpp"

#include <ccd/ccd.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "slicegrasp/normals.hpp"

namespace slicegrasp {

const char* to_string(StartPose s) noexcept {
  switch (s) {
    case StartPose::kClear: return "clear";
    case StartPose::kBackedOff: return "backed_off";
    case StartPose::kRejected: return "rejected";
  }
  return "?";
}

const char* to_string(Solid s) noexcept {
  switch (s) {
    case Solid::kNone: return "none";
    case Solid::kPalm: return "palm";
    case Solid::kKnuckle0: return "knuckle0";
    case Solid::kKnuckle1: return "knuckle1";
    case Solid::kProximal0: return "proximal0";
    case Solid::kDistal0: return "distal0";
    case Solid::kProximal1: return "proximal1";
    case Solid::kDistal1: return "distal1";
  }
  return "?";
}

Status CollisionObjectBase::build_mesh(const TriangleMesh& mesh, const OctreeParams& params) noexcept {
  tree_ = nullptr;
  mesh_ = TriangleMesh{};
  radius_ = Real(0);
  if (!ok(mesh.vertices.validate()) || (mesh.num_triangles > 0 && mesh.indices == nullptr)) {
    return Status::kInvalidArgument;
  }
  if (mesh.num_triangles == 0 || mesh.vertices.count == 0) return Status::kEmptyInput;
  if (mesh.num_triangles > max_triangles_) return Status::kCapacityExceeded;
  Real r2 = Real(0);
  for (std::size_t t = 0; t < mesh.num_triangles; ++t) {
    Vec3 v[3];
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t i = mesh.indices[3 * t + static_cast<std::size_t>(k)];
      if (i >= mesh.vertices.count) return Status::kInvalidArgument;
      v[k] = mesh.vertices.point(i);
      if (!v[k].allFinite()) return Status::kInvalidArgument;
    }
    const Vec3 c = (v[0] + v[1] + v[2]) / Real(3);
    for (int k = 0; k < 3; ++k) r2 = std::max(r2, (v[k] - c).squaredNorm());
    for (int k = 0; k < 3; ++k) centroids_[3 * t + static_cast<std::size_t>(k)] = c[k];
  }
  PointSet cs;
  cs.xyz = centroids_;
  cs.count = mesh.num_triangles;
  const Status s = centroid_tree_.build(cs, params);
  if (!ok(s)) return s;
  mesh_ = mesh;
  radius_ = std::sqrt(r2);
  tree_ = &centroid_tree_;
  return Status::kOk;
}

Status CollisionObjectBase::build_points(const OctreeBase& points, Real radius) noexcept {
  tree_ = nullptr;
  mesh_ = TriangleMesh{};
  radius_ = Real(0);
  if (!(radius > Real(0)) || !std::isfinite(radius)) return Status::kInvalidArgument;
  if (!points.built()) return Status::kEmptyInput;
  radius_ = radius;
  tree_ = &points;
  return Status::kOk;
}

namespace {

constexpr Real kBig = Real(1e30);

// An oriented box in the reference gripper frame G0.
struct Box {
  Vec3 c;
  Vec3 ax[3];  // unit axes
  Vec3 h;      // half extents along ax
  Solid id;

  Vec3 extent() const noexcept {  // half size of its axis-aligned box
    Vec3 e = Vec3::Zero();
    for (int i = 0; i < 3; ++i) e += ax[i].cwiseAbs() * h[i];
    return e;
  }
  // Half its length along the unit direction u (how far it reaches from c).
  Real radius_along(const Vec3& u) const noexcept {
    Real r = 0;
    for (int k = 0; k < 3; ++k) r += h[k] * std::abs(u.dot(ax[k]));
    return r;
  }
};

// One ccd shape: a box, or an element (triangle, or sphere of `radius`).
struct Shape {
  const Box* box = nullptr;
  Real grow = Real(0);  // box grown (> 0) or shrunk (< 0) by this on every side
  const CulledElement* el = nullptr;
  Real radius = Real(0);  // > 0: el is a sphere around v[0]
};

void to_ccd(const Vec3& v, ccd_vec3_t* out) noexcept {
  ccdVec3Set(out, static_cast<ccd_real_t>(v.x()), static_cast<ccd_real_t>(v.y()),
             static_cast<ccd_real_t>(v.z()));
}
Vec3 from_ccd(const ccd_vec3_t* v) noexcept {
  return Vec3(static_cast<Real>(ccdVec3X(v)), static_cast<Real>(ccdVec3Y(v)),
              static_cast<Real>(ccdVec3Z(v)));
}

void support(const void* obj, const ccd_vec3_t* dir, ccd_vec3_t* out) noexcept {
  const Shape& s = *static_cast<const Shape*>(obj);
  const Vec3 d = from_ccd(dir);
  if (s.box != nullptr) {
    Vec3 p = s.box->c;
    for (int i = 0; i < 3; ++i) {
      const Real k = s.box->ax[i].dot(d) >= Real(0) ? Real(1) : Real(-1);
      p += k * (s.box->h[i] + s.grow) * s.box->ax[i];
    }
    to_ccd(p, out);
    return;
  }
  if (s.radius > Real(0)) {
    const Real n = d.norm();
    to_ccd(n > Real(0) ? Vec3(s.el->v[0] + d * (s.radius / n)) : s.el->v[0], out);
    return;
  }
  int best = 0;
  Real bd = s.el->v[0].dot(d);
  for (int k = 1; k < 3; ++k) {
    const Real v = s.el->v[k].dot(d);
    if (v > bd) {
      bd = v;
      best = k;
    }
  }
  to_ccd(s.el->v[best], out);
}

void center(const void* obj, ccd_vec3_t* out) noexcept {
  const Shape& s = *static_cast<const Shape*>(obj);
  if (s.box != nullptr) {
    to_ccd(s.box->c, out);
  } else if (s.radius > Real(0)) {
    to_ccd(s.el->v[0], out);
  } else {
    to_ccd((s.el->v[0] + s.el->v[1] + s.el->v[2]) / Real(3), out);
  }
}

// Closest point of triangle abc to p (Ericson, Real-Time Collision Detection 5.1.5).
Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) noexcept {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const Real d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const Real d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const Real vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Vec3 cp = p - c;
  const Real d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const Real vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const Real va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  }
  const Real den = va + vb + vc;
  if (!(den > Real(0))) return a;  // degenerate triangle
  return a + ab * (vb / den) + ac * (vc / den);
}

// The contact normal of box b and triangle e: the triangle's normal when its
// plane has the whole box on one side, else, of the separating-axis
// theorem's 13 axes (the triangle's normal, the box's 3 face normals and the
// 9 cross products of their edges), the one along which the two overlap
// least; pointing from the triangle toward the box: the object's outward
// normal where they touch (G frame), a unit vector. Touching within the
// tolerance, that is the triangle's normal on a face, the box's face normal
// where an edge or a corner of the object presses on a face of the solid,
// and the common normal of two crossing edges. Zero for a degenerate
// triangle (collinear vertices): it has no surface, so no side.
Vec3 contact_axis(const Box& b, const CulledElement& e) noexcept {
  const Vec3 edge[3] = {e.v[1] - e.v[0], e.v[2] - e.v[1], e.v[0] - e.v[2]};
  Vec3 best = Vec3::Zero();
  Real least = std::numeric_limits<Real>::infinity();
  const auto consider = [&](Vec3 a) {
    const Real len = a.norm();
    if (!(len > Real(1e-12))) return;  // parallel edges: no axis
    a /= len;
    const Real r = b.radius_along(a);
    const Real c = a.dot(b.c);
    Real tmin = a.dot(e.v[0]), tmax = tmin;
    for (int v = 1; v < 3; ++v) {
      const Real t = a.dot(e.v[v]);
      tmin = std::min(tmin, t);
      tmax = std::max(tmax, t);
    }
    const Real up = tmax - (c - r);    // overlap with the box on the + side
    const Real down = (c + r) - tmin;  // ... on the - side
    const Real o = std::min(up, down);
    if (o < least) {
      least = o;
      best = up <= down ? a : Vec3(-a);
    }
  };
  consider(edge[0].cross(edge[1]));
  // A degenerate triangle; or the triangle's plane has the whole box on one
  // side (a face contact, the common case: no other axis can give the side).
  if (best == Vec3::Zero() || !(least > Real(0))) return best;
  for (int k = 0; k < 3; ++k) consider(b.ax[k]);
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j) consider(b.ax[k].cross(edge[j]));
  return best;
}

// The object's outward normal where a point x inside solid b (or on its
// surface) touches it, G frame: the reverse of the outward normal of b's face
// nearest x.
Vec3 nearest_face(const Box& b, const Vec3& x) noexcept {
  int best = 0;
  Real best_gap = std::numeric_limits<Real>::infinity(), side = 1;
  for (int k = 0; k < 3; ++k) {
    const Real u = (x - b.c).dot(b.ax[k]);
    const Real gap = std::abs(b.h[k] - std::abs(u));
    if (gap < best_gap) {
      best_gap = gap;
      best = k;
      side = u < Real(0) ? Real(-1) : Real(1);
    }
  }
  return -side * b.ax[best];
}

// Everything one refinement or one baseline closing needs.
struct Ctx {
  const CollisionObjectBase& obj;
  const GripperModel& g;
  const RefineParams& prm;
  Span<CulledElement> el;
  std::size_t n = 0;  // culled elements
  Pose ref;           // G0 in the object frame
  ccd_t ccd;
  RefineReport* rep;

  Ctx(const CollisionObjectBase& o, const GripperModel& gr, const RefineParams& p, CullScratch& s,
      const Pose& pose, RefineReport* r) noexcept
      : obj(o), g(gr), prm(p), el(s.elements), ref(pose), rep(r) {
    CCD_INIT(&ccd);
    ccd.support1 = support;
    ccd.support2 = support;
    ccd.center1 = center;
    ccd.center2 = center;
    ccd.max_iterations = p.max_ccd_iterations;
    // MPR's boundary tolerance is absolute: far below the contact tolerance.
    ccd.mpr_tolerance = static_cast<ccd_real_t>(p.contact_tolerance) * 1e-3;
  }

  // Collects the elements whose box meets the G0 box [lo, hi] into el.
  Status cull(const Vec3& lo, const Vec3& hi, Span<PointIndex> query) noexcept {
    Aabb box;
    box.lo = Vec3::Constant(kBig);
    box.hi = Vec3::Constant(-kBig);
    for (int k = 0; k < 8; ++k) {
      const Vec3 cg((k & 1) ? hi.x() : lo.x(), (k & 2) ? hi.y() : lo.y(), (k & 4) ? hi.z() : lo.z());
      const Vec3 co = ref.to_object(cg);
      box.lo = box.lo.cwiseMin(co);
      box.hi = box.hi.cwiseMax(co);
    }
    const Real r = obj.element_radius();
    box.lo.array() -= r;
    box.hi.array() += r;
    std::size_t count = 0;
    const Status s = obj.tree()->box_points(box, query, &count);
    if (!ok(s)) return s;
    if (count > el.size) return Status::kCapacityExceeded;
    const bool mesh = obj.is_mesh();
    n = 0;
    for (std::size_t q = 0; q < count; ++q) {
      CulledElement& e = el[n];
      e.id = query[q];
      if (mesh) {
        const TriangleMesh& m = obj.mesh();
        for (int k = 0; k < 3; ++k) {
          e.v[k] = ref.to_gripper(m.vertices.point(m.indices[3 * std::size_t(e.id) + std::size_t(k)]));
        }
        e.lo = e.v[0].cwiseMin(e.v[1]).cwiseMin(e.v[2]);
        e.hi = e.v[0].cwiseMax(e.v[1]).cwiseMax(e.v[2]);
      } else {
        e.v[0] = ref.to_gripper(obj.tree()->points().point(e.id));
        e.v[1] = e.v[2] = e.v[0];
        e.lo = e.v[0].array() - r;
        e.hi = e.v[0].array() + r;
      }
      // keep only elements that meet the G0 box (the object-frame box is larger)
      if ((e.hi.array() < lo.array()).any() || (e.lo.array() > hi.array()).any()) continue;
      ++n;
    }
    rep->elements_culled = static_cast<std::uint32_t>(n);
    return Status::kOk;
  }

  Shape element_shape(std::size_t i) const noexcept {
    Shape s;
    s.el = &el[i];
    s.radius = obj.is_mesh() ? Real(0) : obj.element_radius();
    return s;
  }

  // True when box b (grown by `grow`) meets element i.
  bool meets(const Box& b, Real grow, std::size_t i, const Vec3& blo, const Vec3& bhi) noexcept {
    const CulledElement& e = el[i];
    if ((e.hi.array() < blo.array()).any() || (e.lo.array() > bhi.array()).any()) return false;
    Shape a;
    a.box = &b;
    a.grow = grow;
    const Shape o = element_shape(i);
    ++rep->ccd_calls;
    return ccdMPRIntersect(&a, &o, &ccd) != 0;
  }

  // True when box b (grown by `grow`, negative shrinks, never below a flat box)
  // meets any element.
  bool hits(const Box& box, Real grow) noexcept {
    Box b = box;
    if (grow < Real(0)) {
      b.h = (b.h.array() + grow).cwiseMax(Real(0));
      grow = Real(0);
    }
    const Vec3 ext = b.extent() + Vec3::Constant(grow);
    const Vec3 blo = b.c - ext, bhi = b.c + ext;
    for (std::size_t i = 0; i < n; ++i) {
      if (meets(b, grow, i, blo, bhi)) return true;
    }
    return false;
  }
};

// Sign of finger f's closing direction along x.
Real side(int f) noexcept { return f == 0 ? Real(1) : Real(-1); }

// A link solid: its inner face is the segment from joint j along the link's
// direction at absolute angle phi; the solid extends away from the other finger.
Box link_box(const Vec2& j, Real phi, Real length, Real thickness, Real width, int f, Real dz,
             Solid id) noexcept {
  const Real sg = side(f);
  const Vec3 u(sg * std::sin(phi), 0, std::cos(phi));
  const Vec3 nrm(sg * std::cos(phi), 0, -std::sin(phi));
  Box b;
  b.ax[0] = u;
  b.ax[1] = Vec3::UnitY();
  b.ax[2] = nrm;
  b.h = Vec3(length, width, thickness) * Real(0.5);
  b.c = Vec3(j.x(), 0, j.y() + dz) + u * (length * Real(0.5)) - nrm * (thickness * Real(0.5));
  b.id = id;
  return b;
}

Box axis_box(const Vec3& lo, const Vec3& hi, Solid id) noexcept {
  Box b;
  b.ax[0] = Vec3::UnitX();
  b.ax[1] = Vec3::UnitY();
  b.ax[2] = Vec3::UnitZ();
  b.c = (lo + hi) * Real(0.5);
  b.h = (hi - lo) * Real(0.5);
  b.id = id;
  return b;
}

// The solids of the gripper with its palm at z = dz of G0 and the given angles:
// [0] palm, [1..2] knuckles, [3 + 2f] proximal f, [4 + 2f] distal f.
struct Solids {
  Box s[7];
};

Box palm_box(const GripperModel& g, Real dz) noexcept {
  return axis_box(Vec3(-g.palm_width / 2, -g.palm_depth / 2, dz - g.palm_thickness),
                  Vec3(g.palm_width / 2, g.palm_depth / 2, dz), Solid::kPalm);
}

Box knuckle_box(const GripperModel& g, int f, Real dz) noexcept {
  const FingerModel& fm = g.finger;
  const Real xk = -side(f) * g.finger_spacing / 2;
  return axis_box(Vec3(xk - fm.knuckle_width / 2, -fm.link_width / 2, dz),
                  Vec3(xk + fm.knuckle_width / 2, fm.link_width / 2, dz + fm.knuckle_height),
                  f == 0 ? Solid::kKnuckle0 : Solid::kKnuckle1);
}

void finger_boxes(const GripperModel& g, int f, Real t1, Real t2, Real dz, Box* prox, Box* dist) noexcept {
  const FingerModel& fm = g.finger;
  const FingerPoints p = finger_points(g, f, t1, t2);
  *prox = link_box(p.proximal_joint, t1, fm.proximal_length, fm.proximal_thickness, fm.link_width, f, dz,
                   f == 0 ? Solid::kProximal0 : Solid::kProximal1);
  *dist = link_box(p.distal_joint, t1 + t2, fm.distal_length, fm.distal_thickness, fm.link_width, f, dz,
                   f == 0 ? Solid::kDistal0 : Solid::kDistal1);
}

Solids all_solids(const GripperModel& g, const Real th[2][2], Real dz) noexcept {
  Solids out;
  out.s[0] = palm_box(g, dz);
  for (int f = 0; f < 2; ++f) {
    out.s[1 + f] = knuckle_box(g, f, dz);
    finger_boxes(g, f, th[f][0], th[f][1], dz, &out.s[3 + 2 * f], &out.s[4 + 2 * f]);
  }
  return out;
}

// True when the solid of finger f passes the mid-plane x = 0.
bool past_midplane(const Box& b, int f) noexcept {
  return side(f) * b.c.x() + b.radius_along(Vec3::UnitX()) > Real(0);
}

// The first solid that meets the object (grown by `grow`), or kNone.
Solid first_hit(Ctx& c, const Solids& s, Real grow) noexcept {
  for (const Box& b : s.s) {
    if (c.hits(b, grow)) return b.id;
  }
  return Solid::kNone;
}

// Sweeps x from `from` toward `to` in steps of `step`, evaluating test(x) (0:
// go on). At the first x with a non-zero result it bisects between the last
// zero and that x until they are at most `fine` apart, or no Real lies between
// them (a `fine` below the rounding step of x). Returns the last zero (lo),
// the first non-zero (hi) and hi's result; {to, to, 0} when none. A step that
// rounds away (lo + step == lo) goes to `to` at once and bisects from there:
// the loop always ends (check_refine() bounds the number of coarse steps).
struct Sweep {
  Real lo, hi;
  int result;
};

template <typename Test>
Sweep sweep(Real from, Real to, Real step, Real fine, Test&& test) noexcept {
  Real lo = from;
  while (lo < to) {
    Real up = std::min(lo + step, to);
    if (!(up > lo)) up = to;
    int r = test(up);
    if (r == 0) {
      lo = up;
      continue;
    }
    Real top = up;
    while (top - lo > fine) {
      const Real mid = (lo + top) * Real(0.5);
      if (!(mid > lo && mid < top)) break;
      const int rm = test(mid);
      if (rm == 0) {
        lo = mid;
      } else {
        top = mid;
        r = rm;
      }
    }
    return {lo, top, r};
  }
  return {to, to, 0};
}

// One joint's closing: from angle a0 toward hi. phase 0 moves the proximal
// joint (proximal and distal solids), phase 1 the distal joint.
struct JointResult {
  Real angle;
  JointStop stop;
};

JointResult close_joint(Ctx& c, int f, int phase, Real th[2][2], Real dz) noexcept {
  const FingerModel& fm = c.g.finger;
  const Real a0 = th[f][phase];
  const Real hi = phase == 0 ? fm.proximal_limits.hi : fm.distal_limits.hi;
  // farthest point of the moving solids from the joint
  const Real reach = phase == 0 ? fm.proximal_length + fm.distal_length + fm.distal_thickness +
                                      fm.proximal_thickness
                                : fm.distal_length + fm.distal_thickness;
  const Real thin = std::min(fm.proximal_thickness, fm.distal_thickness);
  const Real step = std::min(c.prm.coarse_step, thin) / reach;
  const Real fine = c.prm.contact_tolerance / reach;
  // 0 free, 1 touches the object, 2 passes the mid-plane
  auto test = [&](Real a) -> int {
    ++c.rep->steps;
    Real t[2] = {th[f][0], th[f][1]};
    t[phase] = a;
    Box prox, dist;
    finger_boxes(c.g, f, t[0], t[1], dz, &prox, &dist);
    if (phase == 0 && c.hits(prox, 0)) return 1;
    if (c.hits(dist, 0)) return 1;
    if ((phase == 0 && past_midplane(prox, f)) || past_midplane(dist, f)) return 2;
    return 0;
  };
  const Sweep sw = sweep(a0, hi, step, fine, test);
  th[f][phase] = sw.lo;
  if (sw.result == 0) return {sw.lo, JointStop::kReachedLimit};
  if (sw.lo == a0) return {sw.lo, JointStop::kBlocked};
  return {sw.lo, sw.result == 1 ? JointStop::kTouched : JointStop::kMetOtherFinger};
}

// Up to four contacts per link: the extremes along the diagonals of (a, b).
struct LinkPatch {
  bool any[4] = {false, false, false, false};
  Real score[4] = {0, 0, 0, 0};
  Contact ct[4];

  void add(const Contact& c, Real a, Real y) noexcept {
    for (int e = 0; e < 4; ++e) {
      const Real s = ((e & 1) ? -a : a) + ((e & 2) ? -y : y);
      if (!any[e] || s > score[e]) {
        any[e] = true;
        score[e] = s;
        ct[e] = c;
      }
    }
  }
};

Link link_of(Solid s) noexcept {
  switch (s) {
    case Solid::kProximal0: return Link::kProximal0;
    case Solid::kDistal0: return Link::kDistal0;
    case Solid::kProximal1: return Link::kProximal1;
    case Solid::kDistal1: return Link::kDistal1;
    default: return Link::kPalm;
  }
}

// Contacts of the final pose into out (pose, theta already set).
void collect_contacts(Ctx& c, const Solids& s, GraspContacts* out) noexcept {
  const Real tol = c.prm.contact_tolerance;
  const bool edges = c.prm.edge_angle < kMaxEdgeAngle;
  const Real cos_edge = std::cos(c.prm.edge_angle);
  LinkPatch patch[kNumLinks];
  const PointSet& pts = c.obj.is_mesh() ? c.obj.mesh().vertices : c.obj.tree()->points();
  for (const Box& b : s.s) {
    const Vec3 ext = b.extent() + Vec3::Constant(tol);
    const Vec3 blo = b.c - ext, bhi = b.c + ext;
    const Link link = link_of(b.id);
    Shape a;
    a.box = &b;
    a.grow = tol;
    for (std::size_t i = 0; i < c.n; ++i) {
      if (!c.meets(b, tol, i, blo, bhi)) continue;
      const CulledElement& e = c.el[i];
      const Shape o = c.element_shape(i);
      // A degenerate triangle has no surface, so no side: no contact (the
      // faces that share its vertices give theirs; a normal made up for it
      // pointed out of a box's normal cone on its edges).
      const Vec3 axis = o.radius == Real(0) ? contact_axis(b, e) : Vec3::Zero();
      if (o.radius == Real(0) && axis == Vec3::Zero()) continue;
      ccd_real_t depth = 0;
      ccd_vec3_t dir, pos;
      ++c.rep->ccd_calls;
      Vec3 p = e.v[0];
      if (ccdMPRPenetration(&a, &o, &c.ccd, &depth, &dir, &pos) == 0 && o.radius == Real(0)) {
        p = closest_on_triangle(from_ccd(&pos), e.v[0], e.v[1], e.v[2]);
      }
      Contact ct;
      ct.link = link;
      // the contact's point index: the sphere's point, or the triangle's nearest vertex
      if (o.radius > Real(0)) {
        ct.point = e.id;
      } else {
        int kv = 0;
        for (int k = 1; k < 3; ++k) {
          if ((e.v[k] - p).squaredNorm() < (e.v[kv] - p).squaredNorm()) kv = k;
        }
        ct.point = c.obj.mesh().indices[3 * std::size_t(e.id) + std::size_t(kv)];
      }
      // A triangle contact's normal is the triangle's face normal, turned to
      // the side where the contact axis of the solid and the triangle points
      // (contact_axis(): the separating direction, from the object toward
      // the solid). It was turned toward the solid's centre, which, where a
      // link lies along one face and over the object's edge, is on the inner
      // side of the next face's plane: that face's normal pointed into the
      // object. A triangle nearly perpendicular to the contact axis is an
      // edge or a corner of the object pressing on a face of the solid: its
      // normal is then the axis (the force is along it, not across it).
      // With edge_angle below pi/2, so is a triangle whose normal departs
      // from the axis by more than edge_angle and whose plane cuts the solid
      // deeper than the contact does, plus the tolerance: that plane is not
      // the object's surface across the solid, which ends there in an edge
      // or a corner. A plane the solid lies on, or rests an edge or a corner
      // on, cuts no deeper than the contact. A cloud's point keeps its
      // normal: it has no contact axis, and the solid's face it lies beyond
      // is not one a sampled edge presses on where the solid's own edge
      // crosses it (docs/design.md, "Contacts on edges").
      Vec3 nrm;
      if (o.radius == Real(0)) {
        const Vec3 face = (e.v[1] - e.v[0]).cross(e.v[2] - e.v[0]).normalized();
        const Vec3 side = face.dot(axis) < Real(0) ? Vec3(-face) : face;
        const Real d = side.dot(axis);
        // How deep the plane with normal n (G) through the triangle's vertex
        // farthest along n cuts b: for the triangle's own plane, any vertex;
        // along the axis, the contact's own depth, as contact_axis() measures
        // the overlap (whatever the order of the vertices).
        auto cut = [&](const Vec3& n) {
          const Real top = std::max(n.dot(e.v[0]), std::max(n.dot(e.v[1]), n.dot(e.v[2])));
          return b.radius_along(n) - (n.dot(b.c) - top);
        };
        const bool edge = d < Real(0.2) || (edges && d < cos_edge && cut(side) > cut(axis) + tol);
        nrm = c.ref.R * (edge ? axis : side);
      } else if (pts.has_normals()) {
        nrm = pts.normal(e.id);
      } else {
        // the PCA normal's sign: from the point toward the solid's nearest
        // point (when the point is inside the solid, toward its nearest face)
        const Vec3 po = c.ref.to_object(p);
        Vec3 toward = b.c - e.v[0];
        for (int k = 0; k < 3; ++k) {  // the box's nearest point, relative to the point
          const Real u = (e.v[0] - b.c).dot(b.ax[k]);
          toward += b.ax[k] * std::max(-b.h[k], std::min(b.h[k], u));
        }
        if (!(toward.norm() > Real(0))) toward = nearest_face(b, e.v[0]);
        const Vec3 fw = c.ref.R * toward;
        Vec3 est;
        if (!ok(estimate_normal_at(*c.obj.tree(), po, c.prm.normal_k, &est))) est = fw;
        nrm = est.dot(fw) < Real(0) ? Vec3(-est) : est;
        nrm.normalize();
      }
      ct.normal = nrm;
      ct.position = c.ref.to_object(p);
      Real along = p.x();
      if (link != Link::kPalm) along = (p - b.c).dot(b.ax[0]) + b.h[0];
      ct.along = along;
      patch[static_cast<std::size_t>(link)].add(ct, along, p.y());
    }
  }
  std::size_t nc = 0;
  bool finger_touch[2] = {false, false};
  bool envelop = false;
  for (std::size_t l = 0; l < kNumLinks; ++l) {
    std::size_t kept = 0;
    for (int e = 0; e < 4 && kept < kMaxContactsPerLink; ++e) {
      if (!patch[l].any[e]) continue;
      bool dup = false;
      for (int prev = 0; prev < e; ++prev) {
        dup = dup || (patch[l].any[prev] && patch[l].ct[prev].position == patch[l].ct[e].position);
      }
      if (dup) continue;
      out->contacts[nc++] = patch[l].ct[e];
      ++kept;
    }
    if (kept == 0) continue;
    if (l == 0) {
      out->palm_contact = true;
      envelop = true;
    } else {
      finger_touch[(l - 1) / 2] = true;
      if (l == 1 || l == 3) envelop = true;
    }
  }
  out->num_contacts = static_cast<std::uint8_t>(nc);
  // The closed fingers must not pass through each other.
  for (int i = 3; i <= 4; ++i) {
    for (int j = 5; j <= 6; ++j) {
      Shape a, b;
      a.box = &s.s[i];
      b.box = &s.s[j];
      ++c.rep->ccd_calls;
      if (ccdMPRIntersect(&a, &b, &c.ccd) != 0) {
        out->outcome = Outcome::kFingersCollide;
        return;
      }
    }
  }
  const int fingers = (finger_touch[0] ? 1 : 0) + (finger_touch[1] ? 1 : 0);
  out->outcome = fingers == 2 ? Outcome::kBothFingers
                              : (fingers == 1 ? Outcome::kOneFinger : Outcome::kNoFingerContact);
  out->type = fingers == 2 ? (envelop ? GraspType::kEnveloping : GraspType::kFingertip) : GraspType::kNone;
}


// Culls the elements the gripper can reach with its palm anywhere in
// z in [z_lo, z_hi] of G0 (plus the fingers' full swing).
Status cull_for(Ctx& c, Real z_lo, Real z_hi, CullScratch& scratch) noexcept {
  const GripperModel& g = c.g;
  const FingerModel& fm = g.finger;
  const Real tol = c.prm.contact_tolerance;
  const Real reach = fm.proximal_length + fm.distal_length +
                     std::max(fm.proximal_thickness, fm.distal_thickness);
  const Real X = std::max(g.palm_width / 2, g.finger_spacing / 2 + std::max(fm.knuckle_width / 2, reach));
  const Real Y = std::max(g.palm_depth, fm.link_width) / 2;
  const Vec3 lo(-X - tol, -Y - tol, z_lo - g.palm_thickness - tol);
  const Vec3 hi(X + tol, Y + tol, z_hi + std::max(fm.knuckle_height, Real(0)) + reach + tol);
  return c.cull(lo, hi, scratch.query);
}

// Closes both fingers from th (open angles) at palm offset dz; fills out.
void close_fingers(Ctx& c, Real th[2][2], Real dz, GraspContacts* out) noexcept {
  for (int f = 0; f < 2; ++f) {
    out->stop[f][0] = close_joint(c, f, 0, th, dz).stop;
    out->stop[f][1] = close_joint(c, f, 1, th, dz).stop;
  }
  for (int f = 0; f < 2; ++f) {
    out->theta[f][0] = th[f][0];
    out->theta[f][1] = th[f][1];
  }
  collect_contacts(c, all_solids(c.g, th, dz), out);
}

Status check_args(const CollisionObjectBase& object, const GripperModel& g, const RefineParams& p,
                  const Pose& pose, const GraspContacts* out, const RefineReport* rep) noexcept {
  if (out == nullptr || rep == nullptr || !object.built() || !ok(check_refine(g, p)) ||
      !is_rotation(pose.R) || !pose.t.allFinite()) {
    return Status::kInvalidArgument;
  }
  return Status::kOk;
}

void start_result(const GraspContacts& from, GraspContacts* out) noexcept {
  *out = GraspContacts{};
  out->pose = from.pose;
  out->advance = from.advance;
}

}  // namespace

Status check_refine(const GripperModel& g, const RefineParams& p, const char** why) noexcept {
  const char* bad = nullptr;
  auto pos = [](Real v) { return std::isfinite(v) && v > Real(0); };
  const FingerModel& fm = g.finger;
  const Real thin = std::min(fm.proximal_thickness, fm.distal_thickness);
  // Coarse steps of one joint's sweep: the joint's whole range (close_on_mesh()
  // starts from a candidate's open angles, anywhere in the limits) x the reach
  // of its moving solids / the largest motion per step (close_joint()).
  auto steps = [&](const JointLimits& lim, Real reach) {
    return (lim.hi - lim.lo) * reach / std::min(p.coarse_step, thin);
  };
  const Real reach1 = fm.proximal_length + fm.distal_length + fm.distal_thickness + fm.proximal_thickness;
  const Real reach2 = fm.distal_length + fm.distal_thickness;
  const Real max_steps = Real(kMaxSweepSteps);
  if (!ok(g.validate(&bad))) {
  } else if (!pos(p.contact_tolerance)) {
    bad = "refine: contact_tolerance must be > 0";
  } else if (!pos(p.coarse_step)) {
    bad = "refine: coarse_step must be > 0";
  } else if (!(std::isfinite(p.max_backoff) && p.max_backoff >= Real(0))) {
    bad = "refine: max_backoff must be >= 0";
  } else if (!(p.normal_k >= 3 && p.normal_k <= kMaxKnn)) {
    bad = "refine: normal_k must lie in 3..kMaxKnn";
  } else if (p.max_ccd_iterations == 0) {
    bad = "refine: max_ccd_iterations must be > 0";
  } else if (!(p.edge_angle >= Real(0) && p.edge_angle <= kMaxEdgeAngle)) {
    bad = "refine: edge_angle must lie in 0..pi/2";
  } else if (!(thin > Real(0))) {
    bad = "refine: the links must have a thickness > 0 (the solids closed on the mesh)";
  } else if (!(steps(fm.proximal_limits, reach1) <= max_steps && steps(fm.distal_limits, reach2) <= max_steps)) {
    bad = "refine: a joint's sweep needs more than kMaxSweepSteps coarse steps (min(coarse_step, the thinnest "
          "link) too small for the reach and the joint range)";
  } else if (!(p.max_backoff / p.coarse_step <= max_steps)) {
    bad = "refine: max_backoff / coarse_step exceeds kMaxSweepSteps";
  }
  if (why != nullptr) *why = bad;
  return bad == nullptr ? Status::kOk : Status::kInvalidArgument;
}

Status refine_grasp(const CollisionObjectBase& object, const GripperModel& gripper,
                    const GraspContacts& slice, const RefineParams& params, CullScratch& scratch,
                    GraspContacts* out, RefineReport* report) noexcept {
  const Status a = check_args(object, gripper, params, slice.pose, out, report);
  if (!ok(a)) return a;
  *report = RefineReport{};
  for (int f = 0; f < 2; ++f) {
    for (int j = 0; j < 2; ++j) report->slice_theta[f][j] = slice.theta[f][j];
  }
  Ctx c(object, gripper, params, scratch, slice.pose, report);
  const Status cs = cull_for(c, -params.max_backoff, 0, scratch);
  if (!ok(cs)) return cs;

  const FingerModel& fm = gripper.finger;
  Real th[2][2] = {{fm.open_proximal, fm.open_distal}, {fm.open_proximal, fm.open_distal}};
  const Real tol = params.contact_tolerance;
  // Start pose: inside the object means a solid shrunk by the tolerance meets
  // it (for clouds, shrunk also by the sphere radius: a point deeper than about
  // the tolerance; the spheres alone only make touching points overlap).
  const Real inside = tol + (object.is_mesh() ? Real(0) : object.element_radius());
  const Solids at_start = all_solids(gripper, th, 0);
  const Solid deep = first_hit(c, at_start, -inside);
  Real back = 0;
  const Solid first = first_hit(c, at_start, 0);
  if (first != Solid::kNone) {
    // back off along -z: coarse steps, then bisection to tol / 2, to the first free pose
    const Sweep sw = sweep(0, params.max_backoff, params.coarse_step, tol / 2, [&](Real b) {
      return first_hit(c, all_solids(gripper, th, -b), 0) == Solid::kNone ? 1 : 0;
    });
    if (sw.result == 0) {
      start_result(slice, out);
      out->outcome = Outcome::kStartCollision;
      report->start = StartPose::kRejected;
      report->start_collider = deep != Solid::kNone ? deep : first;
      return Status::kOk;
    }
    back = sw.hi;
  }
  report->backoff_m = back;
  if (deep != Solid::kNone) {
    report->start = StartPose::kBackedOff;
    report->start_collider = deep;
  }
  start_result(slice, out);
  out->pose.t = slice.pose.t - back * slice.pose.R.col(2);
  out->advance = slice.advance - back;
  // contacts are collected in G0 (the slice pose): express the result there too
  close_fingers(c, th, -back, out);
  for (int f = 0; f < 2; ++f) {
    for (int j = 0; j < 2; ++j) {
      report->delta_theta[f][j] = out->theta[f][j] - slice.theta[f][j];
      report->max_abs_delta = std::max(report->max_abs_delta, std::abs(report->delta_theta[f][j]));
    }
  }
  return Status::kOk;
}

Status close_on_mesh(const CollisionObjectBase& object, const GripperModel& gripper,
                     const GraspCandidate& candidate, const RefineParams& params, CullScratch& scratch,
                     GraspContacts* out, RefineReport* report) noexcept {
  const Status a = check_args(object, gripper, params, candidate.start, out, report);
  if (!ok(a)) return a;
  const FingerModel& lim = gripper.finger;
  if (!std::isfinite(candidate.max_advance) || candidate.max_advance < Real(0) ||
      candidate.max_advance / params.coarse_step > Real(kMaxSweepSteps) ||
      !lim.proximal_limits.contains(candidate.theta1_open) ||
      !lim.distal_limits.contains(candidate.theta2_open)) {
    return Status::kInvalidArgument;
  }
  *report = RefineReport{};
  Ctx c(object, gripper, params, scratch, candidate.start, report);
  const Real max_adv = candidate.fixed_standoff ? Real(0) : candidate.max_advance;
  const Status cs = cull_for(c, 0, max_adv, scratch);
  if (!ok(cs)) return cs;
  *out = GraspContacts{};
  out->pose = candidate.start;
  Real th[2][2] = {{candidate.theta1_open, candidate.theta2_open},
                   {candidate.theta1_open, candidate.theta2_open}};
  const Solid first = first_hit(c, all_solids(gripper, th, 0), 0);
  if (first != Solid::kNone) {
    out->outcome = Outcome::kStartCollision;
    report->start = StartPose::kRejected;
    report->start_collider = first;
    return Status::kOk;
  }
  // approach along +z: coarse steps, then bisection to the tolerance
  const Real lo = sweep(0, max_adv, params.coarse_step, params.contact_tolerance, [&](Real z) {
                    ++report->steps;
                    return first_hit(c, all_solids(gripper, th, z), 0) == Solid::kNone ? 0 : 1;
                  }).lo;
  out->advance = lo;
  out->pose.t = candidate.start.t + lo * candidate.start.R.col(2);
  close_fingers(c, th, lo, out);
  return Status::kOk;
}

Status refine_plan(const CollisionObjectBase& object, const GripperModel& gripper,
                   const PlanParams& params, const PlanResult& plan_result,
                   const RefineParams& refine, const EncoderCalibration& calibration,
                   PlannerScratch& storage, CullScratch& scratch, Span<RefinedGrasp> out,
                   std::size_t* refined) noexcept {
  if (refined == nullptr || plan_result.num_best > kMaxBest) return Status::kInvalidArgument;
  *refined = 0;
  const std::size_t n = std::min<std::size_t>(out.size, plan_result.num_best);
  QualityParams qp = params.quality;
  qp.rank_above = -std::numeric_limits<Real>::infinity();  // exact epsilon
  for (std::size_t i = 0; i < n; ++i) {
    RefinedGrasp& r = out[i];
    r = RefinedGrasp{};
    const Status s = refine_grasp(object, gripper, plan_result.best[i].contacts, refine, scratch,
                                  &r.contacts, &r.report);
    if (!ok(s)) return s;
    *refined = i + 1;
    if (r.contacts.outcome != Outcome::kBothFingers) continue;
    r.quality_status = evaluate_grasp(r.contacts, plan_result.cog, plan_result.rho, qp, storage.hull,
                                      storage.wrenches, &r.quality);
    r.quality_valid = ok(r.quality_status);
    r.tendon_valid = ok(tendon_command(gripper, r.contacts.theta, calibration, &r.tendon));
  }
  return Status::kOk;
}

}  // namespace slicegrasp
