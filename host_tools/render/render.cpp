// host_tools/render/render.cpp — see render.hpp.
#include "render/render.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "xml_text.hpp"

namespace slicegrasp {
namespace render {
namespace {

std::string f1(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}

const char* link_name(Link l) { return to_string(l); }

struct Box2 {
  double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
  void add(double x, double y) {
    lo[0] = std::min(lo[0], x);
    lo[1] = std::min(lo[1], y);
    hi[0] = std::max(hi[0], x);
    hi[1] = std::max(hi[1], y);
  }
};

}  // namespace

std::string slice_svg(const RenderInput& in, std::size_t grasp) {
  if (in.result == nullptr || grasp >= in.result->num_best) {
    throw std::invalid_argument("render: no grasp to draw (the plan ranked none with both fingers)");
  }
  const RankedGrasp& g = in.result->best[grasp];
  const GraspContacts& c = g.contacts;
  const GripperModel& G = in.gripper;
  const double half_w = static_cast<double>(G.finger.link_width) / 2;
  // SVG y grows downward: draw (x, -z), millimetres.
  std::vector<std::array<double, 2>> pts;
  for (std::size_t i = 0; i < in.points.count; ++i) {
    const Vec3 q = c.pose.to_gripper(in.points.point(i));
    if (std::abs(static_cast<double>(q.y())) <= half_w) {
      pts.push_back({static_cast<double>(q.x()) * 1e3, -static_cast<double>(q.z()) * 1e3});
    }
  }
  Box2 box;
  for (const auto& p : pts) box.add(p[0], p[1]);
  const double pw = static_cast<double>(G.palm_width) * 1e3, pt = static_cast<double>(G.palm_thickness) * 1e3;
  box.add(-pw / 2, pt);
  box.add(pw / 2, 0);
  FingerPoints fp[2];
  for (int f = 0; f < 2; ++f) {
    fp[f] = finger_points(G, f, c.theta[f][0], c.theta[f][1]);
    for (const Vec2* v : {&fp[f].proximal_joint, &fp[f].distal_joint, &fp[f].tip}) {
      box.add(static_cast<double>(v->x()) * 1e3, -static_cast<double>(v->y()) * 1e3);
    }
  }
  const double margin = 20;
  const double x0 = box.lo[0] - margin, y0 = box.lo[1] - margin - 10;
  const double w = box.hi[0] - box.lo[0] + 2 * margin, h = box.hi[1] - box.lo[1] + 2 * margin + 10;
  std::ostringstream s;
  s << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" id=\"slice\" viewBox=\"" << f1(x0) << " " << f1(y0)
    << " " << f1(w) << " " << f1(h) << "\" width=\"" << f1(w * 4) << "\" height=\"" << f1(h * 4) << "\">\n";
  s << "<!-- slicegrasp: grasp rank " << grasp + 1 << " in the finger plane (gripper frame x right,"
       " approach z up; 1 unit = 1 mm) -->\n";
  s << "<rect id=\"background\" x=\"" << f1(x0) << "\" y=\"" << f1(y0) << "\" width=\"" << f1(w)
    << "\" height=\"" << f1(h) << "\" fill=\"#ffffff\"/>\n";
  s << "<text id=\"title\" x=\"" << f1(x0 + 3) << "\" y=\"" << f1(y0 + 7) << "\" font-size=\"3.5\" "
       "font-family=\"sans-serif\">"
    << xml_escape(in.title) << " - grasp " << grasp + 1 << ", Q " << f1(static_cast<double>(g.quality.q))
    << ", " << to_string(c.type) << ", " << pts.size() << " slice points</text>\n";
  s << "<g id=\"points\" fill=\"#3a6ea5\">\n";
  for (const auto& p : pts) {
    s << "<circle class=\"point\" cx=\"" << f1(p[0]) << "\" cy=\"" << f1(p[1]) << "\" r=\"0.6\"/>\n";
  }
  s << "</g>\n";
  s << "<rect id=\"palm\" x=\"" << f1(-pw / 2) << "\" y=\"0\" width=\"" << f1(pw) << "\" height=\""
    << f1(std::max(pt, 1.0)) << "\" fill=\"#888888\"/>\n";
  const double kw = static_cast<double>(G.finger.knuckle_width) * 1e3;
  const double kh = static_cast<double>(G.finger.knuckle_height) * 1e3;
  for (int f = 0; f < 2; ++f) {
    const double jx = static_cast<double>(fp[f].proximal_joint.x()) * 1e3;
    s << "<rect class=\"knuckle\" data-finger=\"" << f << "\" x=\"" << f1(jx - kw / 2) << "\" y=\""
      << f1(-kh) << "\" width=\"" << f1(kw) << "\" height=\"" << f1(kh) << "\" fill=\"#aaaaaa\"/>\n";
  }
  const double thick[2] = {static_cast<double>(G.finger.proximal_thickness) * 1e3,
                           static_cast<double>(G.finger.distal_thickness) * 1e3};
  for (int f = 0; f < 2; ++f) {
    const Vec2* a[2] = {&fp[f].proximal_joint, &fp[f].distal_joint};
    const Vec2* b[2] = {&fp[f].distal_joint, &fp[f].tip};
    for (int l = 0; l < 2; ++l) {
      s << "<line class=\"link " << (l == 0 ? "proximal" : "distal") << "\" data-finger=\"" << f
        << "\" x1=\"" << f1(static_cast<double>(a[l]->x()) * 1e3) << "\" y1=\""
        << f1(-static_cast<double>(a[l]->y()) * 1e3) << "\" x2=\"" << f1(static_cast<double>(b[l]->x()) * 1e3)
        << "\" y2=\"" << f1(-static_cast<double>(b[l]->y()) * 1e3) << "\" stroke=\"#444444\" stroke-opacity=\"0.7\" "
           "stroke-width=\"" << f1(std::max(thick[l], 1.0)) << "\" stroke-linecap=\"round\"/>\n";
    }
  }
  const double alpha = std::atan(static_cast<double>(in.mu));
  s << "<g id=\"contacts\">\n";
  for (std::size_t k = 0; k < c.num_contacts; ++k) {
    const Contact& ct = c.contacts[k];
    const Vec3 q = c.pose.to_gripper(ct.position);
    const Vec3 n = c.pose.R.transpose() * ct.normal;
    const double px = static_cast<double>(q.x()) * 1e3, py = -static_cast<double>(q.z()) * 1e3;
    // Inward normal in the plane (drawn coordinates: x, -z).
    double ix = -static_cast<double>(n.x()), iy = static_cast<double>(n.z());
    const double l = std::hypot(ix, iy);
    if (l > 1e-9) {
      ix /= l;
      iy /= l;
    } else {
      ix = 0;
      iy = -1;
    }
    const double len = 15;
    const auto edge = [&](double sgn, double* ex, double* ey) {
      const double ca = std::cos(sgn * alpha), sa = std::sin(sgn * alpha);
      *ex = px + len * (ca * ix - sa * iy);
      *ey = py + len * (sa * ix + ca * iy);
    };
    double ax, ay, bx, by;
    edge(1, &ax, &ay);
    edge(-1, &bx, &by);
    s << "<path class=\"cone\" d=\"M " << f1(ax) << " " << f1(ay) << " L " << f1(px) << " " << f1(py)
      << " L " << f1(bx) << " " << f1(by) << "\" fill=\"#e07b39\" fill-opacity=\"0.25\" stroke=\"#e07b39\" "
         "stroke-width=\"0.5\"/>\n";
    s << "<circle class=\"contact\" data-link=\"" << link_name(ct.link) << "\" cx=\"" << f1(px)
      << "\" cy=\"" << f1(py) << "\" r=\"1.5\" fill=\"#d62728\"/>\n";
  }
  s << "</g>\n</svg>\n";
  return s.str();
}

std::string view_html(const RenderInput& in, std::size_t grasps, std::size_t max_points) {
  const PlanResult* r = in.result;
  Vec3 centroid = Vec3::Zero();
  for (std::size_t i = 0; i < in.points.count; ++i) centroid += in.points.point(i);
  if (in.points.count > 0) centroid /= static_cast<Real>(in.points.count);
  const auto mm = [&](const Vec3& p, std::ostringstream& o) {
    const Vec3 q = (p - centroid) * Real(1000);
    o << "[" << f1(static_cast<double>(q.x())) << "," << f1(static_cast<double>(q.y())) << ","
      << f1(static_cast<double>(q.z())) << "]";
  };
  std::ostringstream pts, gr, ap;
  const std::size_t step = std::max<std::size_t>(1, (in.points.count + max_points - 1) / std::max<std::size_t>(max_points, 1));
  bool first = true;
  for (std::size_t i = 0; i < in.points.count; i += step) {
    if (!first) pts << ",";
    first = false;
    mm(in.points.point(i), pts);
  }
  // Each grasp: line segments (palm outline, links of both fingers) in the object frame.
  const std::size_t ng = r == nullptr ? 0 : std::min<std::size_t>(grasps, r->num_best);
  const GripperModel& G = in.gripper;
  for (std::size_t k = 0; k < ng; ++k) {
    const GraspContacts& c = r->best[k].contacts;
    const auto P = [&](double x, double y, double z) {
      return c.pose.to_object(Vec3(static_cast<Real>(x), static_cast<Real>(y), static_cast<Real>(z)));
    };
    std::vector<std::pair<Vec3, Vec3>> seg;
    const double hw = static_cast<double>(G.palm_width) / 2, hd = static_cast<double>(G.palm_depth) / 2;
    const Vec3 corners[4] = {P(-hw, -hd, 0), P(hw, -hd, 0), P(hw, hd, 0), P(-hw, hd, 0)};
    for (int e = 0; e < 4; ++e) seg.emplace_back(corners[e], corners[(e + 1) % 4]);
    for (int f = 0; f < 2; ++f) {
      const FingerPoints fp = finger_points(G, f, c.theta[f][0], c.theta[f][1]);
      const Vec3 base = P(static_cast<double>(fp.proximal_joint.x()), 0, 0);
      const Vec3 j1 = P(static_cast<double>(fp.proximal_joint.x()), 0, static_cast<double>(fp.proximal_joint.y()));
      const Vec3 j2 = P(static_cast<double>(fp.distal_joint.x()), 0, static_cast<double>(fp.distal_joint.y()));
      const Vec3 tip = P(static_cast<double>(fp.tip.x()), 0, static_cast<double>(fp.tip.y()));
      seg.emplace_back(base, j1);
      seg.emplace_back(j1, j2);
      seg.emplace_back(j2, tip);
    }
    gr << (k > 0 ? "," : "") << "{\"rank\":" << k + 1 << ",\"q\":" << f1(static_cast<double>(r->best[k].quality.q))
       << ",\"found\":" << (r->best[k].quality.found ? "true" : "false") << ",\"segments\":[";
    for (std::size_t e = 0; e < seg.size(); ++e) {
      gr << (e > 0 ? "," : "") << "[";
      mm(seg[e].first, gr);
      gr << ",";
      mm(seg[e].second, gr);
      gr << "]";
    }
    gr << "]}";
  }
  for (std::size_t i = 0; i < in.pool.size; ++i) {
    const Pose& p = in.pool[i].start;
    const Vec3 z = p.R.col(2);
    ap << (i > 0 ? "," : "") << "[";
    mm(p.t - z * Real(0.03), ap);
    ap << ",";
    mm(p.t, ap);
    ap << "]";
  }
  std::ostringstream h;
  h << R"(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>)" << xml_escape(in.title) << R"( - slicegrasp</title>
<style>body{margin:0;background:#f4f4f4;font:13px sans-serif}#info{position:absolute;left:8px;top:6px;color:#222}
canvas{display:block}</style></head><body>
<div id="info"></div><canvas id="view"></canvas>
<script id="data" type="application/json">{"title":")" << xml_escape(in.title) << R"(","points":[)" << pts.str()
    << R"(],"grasps":[)" << gr.str() << R"(],"approaches":[)" << ap.str() << R"(]}</script>
<script>
// slicegrasp 3-D view: object points (blue), gripper at the best grasps (red: rank 1,
// orange: others), sampled approach directions (grey). Drag to rotate, wheel to zoom.
const D = JSON.parse(document.getElementById('data').textContent);
const cv = document.getElementById('view'), cx = cv.getContext('2d');
let yaw = 0.6, pitch = -0.4, zoom = 1;
let radius = 1;
for (const p of D.points) radius = Math.max(radius, Math.hypot(p[0], p[1], p[2]));
document.getElementById('info').textContent = D.title + ': ' + D.points.length + ' points, ' +
  D.grasps.length + ' grasps, ' + D.approaches.length + ' approach directions (drag to rotate)';
function project(p, w, h) {
  const cy = Math.cos(yaw), sy = Math.sin(yaw), cp = Math.cos(pitch), sp = Math.sin(pitch);
  const x = cy * p[0] - sy * p[1], y0 = sy * p[0] + cy * p[1];
  const y = cp * p[2] - sp * y0, z = sp * p[2] + cp * y0;
  const s = zoom * 0.42 * Math.min(w, h) / (radius * 1.6);
  return [w / 2 + s * x, h / 2 - s * y, z];
}
function draw() {
  const w = cv.width = window.innerWidth, h = cv.height = window.innerHeight;
  cx.fillStyle = '#f4f4f4'; cx.fillRect(0, 0, w, h);
  cx.strokeStyle = '#9aa4ad'; cx.lineWidth = 1;
  for (const a of D.approaches) {
    const p = project(a[0], w, h), q = project(a[1], w, h);
    cx.beginPath(); cx.moveTo(p[0], p[1]); cx.lineTo(q[0], q[1]); cx.stroke();
  }
  const pr = D.points.map(p => project(p, w, h)).sort((a, b) => a[2] - b[2]);
  for (const p of pr) {
    const t = Math.max(0, Math.min(1, 0.5 + p[2] / (2 * radius)));
    cx.fillStyle = 'rgb(' + Math.round(40 + 60 * t) + ',' + Math.round(80 + 70 * t) + ',' + Math.round(140 + 90 * t) + ')';
    cx.fillRect(p[0] - 1.5, p[1] - 1.5, 3, 3);
  }
  for (let k = D.grasps.length - 1; k >= 0; --k) {
    cx.strokeStyle = k === 0 ? '#d62728' : '#ff9f1c'; cx.lineWidth = k === 0 ? 4 : 2;
    for (const s of D.grasps[k].segments) {
      const p = project(s[0], w, h), q = project(s[1], w, h);
      cx.beginPath(); cx.moveTo(p[0], p[1]); cx.lineTo(q[0], q[1]); cx.stroke();
    }
  }
}
let drag = null;
cv.addEventListener('mousedown', e => { drag = [e.clientX, e.clientY]; });
window.addEventListener('mouseup', () => { drag = null; });
window.addEventListener('mousemove', e => {
  if (!drag) return;
  yaw += (e.clientX - drag[0]) * 0.01; pitch += (e.clientY - drag[1]) * 0.01;
  drag = [e.clientX, e.clientY]; draw();
});
cv.addEventListener('wheel', e => { e.preventDefault(); zoom *= e.deltaY < 0 ? 1.1 : 1 / 1.1; draw(); });
window.addEventListener('resize', draw);
draw();
</script></body></html>
)";
  return h.str();
}

}  // namespace render
}  // namespace slicegrasp
