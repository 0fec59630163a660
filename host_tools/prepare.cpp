// host_tools/prepare.cpp — see prepare.hpp.
#include "prepare.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <iomanip>
#include <random>
#include <sstream>
#include <stdexcept>
#include <unordered_map>
#include <utility>
#include <vector>

#include "slicegrasp/normals.hpp"

namespace slicegrasp {
namespace hostio {
namespace {

std::string mm(double m) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(m < 0.01 ? 2 : 1) << m * 1e3 << " mm";
  return s.str();
}

void bounds(const std::vector<double>& xyz, double lo[3], double hi[3]) {
  for (int k = 0; k < 3; ++k) {
    lo[k] = HUGE_VAL;
    hi[k] = -HUGE_VAL;
  }
  for (std::size_t i = 0; i + 2 < xyz.size(); i += 3) {
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], xyz[i + static_cast<std::size_t>(k)]);
      hi[k] = std::max(hi[k], xyz[i + static_cast<std::size_t>(k)]);
    }
  }
}

using V3 = std::array<double, 3>;
V3 corner(const std::vector<double>& t, std::size_t tri, int c) {
  const std::size_t b = 9 * tri + 3 * static_cast<std::size_t>(c);
  return {t[b], t[b + 1], t[b + 2]};
}
V3 sub(const V3& a, const V3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
V3 cross(const V3& a, const V3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double norm(const V3& a) { return std::sqrt(dot(a, a)); }

// 95th percentile of the triangles' edge lengths.
double edge_spacing(const std::vector<double>& tri) {
  const std::size_t n = tri.size() / 9;
  std::vector<double> e;
  e.reserve(3 * n);
  for (std::size_t t = 0; t < n; ++t) {
    const V3 a = corner(tri, t, 0), b = corner(tri, t, 1), c = corner(tri, t, 2);
    e.push_back(norm(sub(b, a)));
    e.push_back(norm(sub(c, b)));
    e.push_back(norm(sub(a, c)));
  }
  if (e.empty()) return 0;
  const std::size_t k = std::min(e.size() - 1, e.size() * 95 / 100);
  std::nth_element(e.begin(), e.begin() + static_cast<std::ptrdiff_t>(k), e.end());
  return e[k];
}

struct BitsHash {
  std::size_t operator()(const V3& v) const noexcept {
    std::uint64_t h = 1469598103934665603ull;
    for (double d : v) {
      std::uint64_t b;
      const double z = d == 0.0 ? 0.0 : d;
      std::memcpy(&b, &z, 8);
      h = (h ^ b) * 1099511628211ull;
    }
    return static_cast<std::size_t>(h);
  }
};

// A mesh's triangles as indices of obj's points: 3 per triangle, or kNoFace
// for each corner of a triangle whose corners are not three distinct points
// (a corner not found, two coinciding) or whose area is zero or not finite.
// The key of a point is its coordinates with -0 read as +0 (deduplicate()
// keeps one of the two).
constexpr std::size_t kNoFace = static_cast<std::size_t>(-1);
std::vector<std::size_t> triangle_corners(const LoadedPoints& obj) {
  const auto key = [](V3 p) {
    for (double& d : p) d = d == 0.0 ? 0.0 : d;
    return p;
  };
  std::unordered_map<V3, std::size_t, BitsHash> index;
  index.reserve(obj.count * 2);
  for (std::size_t i = 0; i < obj.count; ++i) {
    index.emplace(key({obj.xyz[3 * i], obj.xyz[3 * i + 1], obj.xyz[3 * i + 2]}), i);
  }
  const std::size_t nt = obj.triangles.size() / 9;
  std::vector<std::size_t> v(3 * nt, kNoFace);
  for (std::size_t t = 0; t < nt; ++t) {
    std::size_t c[3];
    bool found = true;
    for (int k = 0; k < 3 && found; ++k) {
      const auto it = index.find(key(corner(obj.triangles, t, k)));
      found = it != index.end();
      if (found) c[k] = it->second;
    }
    if (!found || c[0] == c[1] || c[1] == c[2] || c[2] == c[0]) continue;
    const V3 a = corner(obj.triangles, t, 0);
    const double area2 = norm(cross(sub(corner(obj.triangles, t, 1), a), sub(corner(obj.triangles, t, 2), a)));
    if (!(area2 > 0) || !std::isfinite(area2)) continue;
    std::copy(c, c + 3, v.begin() + static_cast<std::ptrdiff_t>(3 * t));
  }
  return v;
}

// How a mesh's faces are wound. Two faces sharing an edge agree when they
// traverse it in opposite directions; an edge traversed twice the same way
// means one of them is flipped (or three faces share it). The faces point
// outward when the signed volume they enclose about the points' centroid is
// positive (exact for a closed mesh; for an open one the sign of the larger
// part); `flip` is -1 when it is negative.
struct Winding {
  std::size_t faces = 0;           ///< triangles of nonzero area whose corners are points
  std::size_t same_way_edges = 0;  ///< edges two faces traverse the same way
  std::size_t open_edges = 0;      ///< edges of one face only
  double flip = 1;
  bool consistent() const { return faces > 0 && same_way_edges == 0; }
};

std::array<double, 3> centroid(const LoadedPoints& obj) {
  std::array<double, 3> c{0, 0, 0};
  for (std::size_t i = 0; i < obj.count; ++i) {
    for (std::size_t k = 0; k < 3; ++k) c[k] += obj.xyz[3 * i + k] / static_cast<double>(obj.count);
  }
  return c;
}

Winding winding(const LoadedPoints& obj, const std::vector<std::size_t>& tc) {
  Winding w;
  const V3 c0 = centroid(obj);
  // Each edge once per face as (smaller index, larger index, direction bit),
  // sorted: a run of equal edges is one edge and the faces on it.
  std::vector<std::uint64_t> edges;
  edges.reserve(tc.size());
  double volume6 = 0;
  for (std::size_t t = 0; 3 * t < tc.size(); ++t) {
    const std::size_t* v = &tc[3 * t];
    if (v[0] == kNoFace) continue;
    ++w.faces;
    const V3 a = sub(corner(obj.triangles, t, 0), c0), b = sub(corner(obj.triangles, t, 1), c0),
             c = sub(corner(obj.triangles, t, 2), c0);
    volume6 += dot(a, cross(b, c));
    for (int e = 0; e < 3; ++e) {
      const std::uint64_t from = v[e], to = v[(e + 1) % 3];
      edges.push_back((std::min(from, to) * obj.count + std::max(from, to)) << 1 | (from < to ? 0u : 1u));
    }
  }
  std::sort(edges.begin(), edges.end());
  for (std::size_t b = 0; b < edges.size();) {
    std::size_t e = b, forward = 0;
    while (e < edges.size() && edges[e] >> 1 == edges[b] >> 1) forward += (edges[e++] & 1u) == 0;
    const std::size_t backward = e - b - forward;
    if (forward > 1 || backward > 1) ++w.same_way_edges;
    if (e - b == 1) ++w.open_edges;
    b = e;
  }
  w.flip = volume6 < 0 ? -1.0 : 1.0;
  return w;
}

// Unit normal of every point: the area-weighted mean of the normals of the
// faces around it, times flip; a point on no face (or whose faces cancel)
// points away from the centroid.
std::vector<double> vertex_normals(const LoadedPoints& obj, const std::vector<std::size_t>& tc, double flip) {
  std::vector<double> vn(3 * obj.count, 0.0);
  for (std::size_t t = 0; 3 * t < tc.size(); ++t) {
    if (tc[3 * t] == kNoFace) continue;
    const V3 a = corner(obj.triangles, t, 0);
    const V3 nrm = cross(sub(corner(obj.triangles, t, 1), a), sub(corner(obj.triangles, t, 2), a));  // |n| = 2 * area
    for (std::size_t c = 0; c < 3; ++c) {
      for (std::size_t k = 0; k < 3; ++k) vn[3 * tc[3 * t + c] + k] += flip * nrm[k];
    }
  }
  const V3 cen = centroid(obj);
  for (std::size_t i = 0; i < obj.count; ++i) {
    double* n = &vn[3 * i];
    double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(l > 0)) {
      for (std::size_t k = 0; k < 3; ++k) n[k] = obj.xyz[3 * i + k] - cen[k];
      l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      if (!(l > 0)) {
        n[0] = n[1] = 0;
        n[2] = l = 1;
      }
    }
    for (int k = 0; k < 3; ++k) n[k] /= l;
  }
  return vn;
}

// Samples the triangles uniformly by area at `spacing`. With `normals`, every
// point gets one: its face's for a sample, vertex_normals() for a vertex
// (times w.flip); without, obj.normals is left empty (the core estimates them).
// Returns the samples added.
std::size_t upsample(LoadedPoints& obj, double spacing, std::uint64_t seed, const std::vector<std::size_t>& tc,
                     const Winding& w, bool normals) {
  const std::vector<double>& tri = obj.triangles;
  const std::size_t nt = tri.size() / 9;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::vector<double> sx, sn;
  const double per_area = 1.0 / (spacing * spacing);
  for (std::size_t t = 0; t < nt; ++t) {
    const V3 a = corner(tri, t, 0), b = corner(tri, t, 1), c = corner(tri, t, 2);
    const V3 nrm = cross(sub(b, a), sub(c, a));  // |n| = 2 * area
    const double len = norm(nrm);
    if (!(len > 0) || !std::isfinite(len)) continue;
    const V3 u{w.flip * nrm[0] / len, w.flip * nrm[1] / len, w.flip * nrm[2] / len};
    const double expected = 0.5 * len * per_area;
    const auto n = static_cast<std::size_t>(std::floor(expected + U(rng)));
    for (std::size_t s = 0; s < n; ++s) {
      const double r1 = std::sqrt(U(rng)), r2 = U(rng);
      for (int k = 0; k < 3; ++k) {
        const auto uk = static_cast<std::size_t>(k);
        sx.push_back((1 - r1) * a[uk] + r1 * (1 - r2) * b[uk] + r1 * r2 * c[uk]);
        sn.push_back(u[uk]);
      }
    }
  }
  if (normals) {
    obj.normals = vertex_normals(obj, tc, w.flip);
    obj.normals.insert(obj.normals.end(), sn.begin(), sn.end());
  } else {
    obj.normals.clear();
  }
  obj.xyz.insert(obj.xyz.end(), sx.begin(), sx.end());
  obj.count = deduplicate(obj.xyz, normals ? &obj.normals : nullptr);
  return sx.size() / 3;
}

// Cell key of a point: 21 bits per axis from `lo`.
std::uint64_t cell_key(const double* p, const double lo[3], double voxel) {
  std::uint64_t key = 0;
  for (int k = 0; k < 3; ++k) {
    const double c = std::floor((p[k] - lo[k]) / voxel);
    const auto i = static_cast<std::uint64_t>(std::min(std::max(c, 0.0), 2097151.0));
    key = (key << 21) | i;
  }
  return key;
}

std::size_t occupied(const std::vector<double>& xyz, const double lo[3], double voxel) {
  std::vector<std::uint64_t> keys(xyz.size() / 3);
  for (std::size_t i = 0; i < keys.size(); ++i) keys[i] = cell_key(&xyz[3 * i], lo, voxel);
  std::sort(keys.begin(), keys.end());
  return static_cast<std::size_t>(std::unique(keys.begin(), keys.end()) - keys.begin());
}

}  // namespace

std::size_t voxel_downsample(LoadedPoints& obj, double voxel) {
  if (!(voxel > 0) || !std::isfinite(voxel)) throw std::invalid_argument("voxel size must be > 0");
  double lo[3], hi[3];
  bounds(obj.xyz, lo, hi);
  const std::size_t n = obj.xyz.size() / 3;
  const bool with_normals = obj.normals.size() == obj.xyz.size();
  std::vector<std::pair<std::uint64_t, std::size_t>> cells(n);
  for (std::size_t i = 0; i < n; ++i) cells[i] = {cell_key(&obj.xyz[3 * i], lo, voxel), i};
  std::sort(cells.begin(), cells.end());
  // Groups: (first point index, range in `cells`), sorted by first point.
  std::vector<std::array<std::size_t, 3>> groups;
  for (std::size_t b = 0; b < n;) {
    std::size_t e = b;
    while (e < n && cells[e].first == cells[b].first) ++e;
    groups.push_back({cells[b].second, b, e});  // cells within a key are in index order
    b = e;
  }
  std::sort(groups.begin(), groups.end());
  std::vector<double> xyz, nrm;
  xyz.reserve(3 * groups.size());
  if (with_normals) nrm.reserve(3 * groups.size());
  for (const auto& g : groups) {
    double s[3] = {0, 0, 0}, m[3] = {0, 0, 0};
    for (std::size_t j = g[1]; j < g[2]; ++j) {
      const std::size_t i = cells[j].second;
      for (int k = 0; k < 3; ++k) {
        s[k] += obj.xyz[3 * i + static_cast<std::size_t>(k)];
        if (with_normals) m[k] += obj.normals[3 * i + static_cast<std::size_t>(k)];
      }
    }
    const double cnt = static_cast<double>(g[2] - g[1]);
    for (int k = 0; k < 3; ++k) xyz.push_back(s[k] / cnt);
    if (with_normals) {
      double l = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
      if (!(l > 1e-12)) {  // opposite normals cancelled: keep the first point's
        const std::size_t i = cells[g[1]].second;
        for (int k = 0; k < 3; ++k) m[k] = obj.normals[3 * i + static_cast<std::size_t>(k)];
        l = 1;
      }
      for (int k = 0; k < 3; ++k) nrm.push_back(m[k] / l);
    }
  }
  obj.xyz = std::move(xyz);
  obj.normals = std::move(nrm);
  obj.count = obj.xyz.size() / 3;
  return obj.count;
}

PrepareReport prepare(LoadedPoints& obj, const PrepareOptions& o) {
  if (!(o.finger_width > 0) || !std::isfinite(o.finger_width) || !(o.spacing >= 0)) {
    throw std::invalid_argument("prepare: finger width must be > 0 and spacing >= 0");
  }
  PrepareReport rep;
  obj.loaded = obj.count;
  double lo[3], hi[3];
  bounds(obj.xyz, lo, hi);
  rep.longest_extent_m = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  const double L = rep.longest_extent_m;
  if (!(L <= kMaxExtent)) {
    std::ostringstream s;
    s << "the points span " << std::setprecision(4) << L << " m, more than " << kMaxExtent
      << " m: not a graspable object in any units (a stray point far away? check the file's coordinates)";
    throw LoadError(obj.path, s.str());
  }
  if (obj.count > 1 && L > kPlausibleMax) {
    rep.unit_warning = true;
    std::ostringstream s;
    s << "warning: the object is " << std::setprecision(4) << L
      << " m across, larger than a graspable object (" << kPlausibleMax << " m): "
      << (o.units_given ? "check the --units / --scale given"
                        : "if the file is in millimetres, use --units mm (centimetres: --units cm)");
    obj.notes.push_back(s.str());
  } else if (obj.count > 1 && L > 0 && L < kPlausibleMin) {
    rep.unit_warning = true;
    obj.notes.push_back("warning: the object is only " + mm(L) + " across, smaller than " +
                        mm(kPlausibleMin) + ": " +
                        (o.units_given ? "if the file is in metres, leave out --units / --scale"
                                       : "check the file's units (--units mm|cm|m)"));
  }

  if (!obj.triangles.empty()) {
    const bool file_normals = !obj.normals.empty();
    const bool faces_mode = o.mesh_normals == MeshNormals::kFaces;
    bool up = false;
    if (o.upsample != Upsample::kOff) {
      rep.vertex_spacing_m = edge_spacing(obj.triangles);
      up = o.upsample == Upsample::kOn || rep.vertex_spacing_m > o.finger_width;
    }
    if (up || (faces_mode && !file_normals)) {
      const std::vector<std::size_t> tc = triangle_corners(obj);
      const Winding w = winding(obj, tc);
      rep.wound_faces = w.faces;
      rep.same_way_edges = w.same_way_edges;
      rep.open_edges = w.open_edges;
      rep.inward = w.flip < 0;
      const bool use_faces = faces_mode && w.consistent();
      std::ostringstream why;  // why a mesh's points carry no normals
      if (!faces_mode) {
        why << "--mesh-normals estimate";
      } else if (w.faces == 0) {
        why << "no face has three distinct corners";
      } else {
        why << "its faces are wound inconsistently: " << w.same_way_edges << " of its edges are "
            << "traversed the same way by two faces (or shared by more than two)";
      }
      if (up) {
        double spacing = o.spacing > 0 ? o.spacing : o.finger_width / 4;
        double area = 0;
        for (std::size_t t = 0; t < obj.triangles.size() / 9; ++t) {
          const V3 a = corner(obj.triangles, t, 0);
          area += 0.5 * norm(cross(sub(corner(obj.triangles, t, 1), a), sub(corner(obj.triangles, t, 2), a)));
        }
        // Keep within half the capacity (so the vertices fit beside), or within
        // kMaxUpsampled when there is no capacity.
        const double budget = o.capacity > 0 ? 0.5 * static_cast<double>(o.capacity)
                                             : static_cast<double>(kMaxUpsampled);
        if (area / (spacing * spacing) > budget) spacing = std::sqrt(area / budget);
        rep.upsample_spacing_m = spacing;
        rep.upsampled_added = upsample(obj, spacing, o.seed, tc, w, use_faces);
        rep.face_normals = use_faces;
        std::ostringstream s;
        s << "sparse mesh (vertex spacing " << mm(rep.vertex_spacing_m) << ", 95th percentile of "
          << "the edges; finger width " << mm(o.finger_width) << "): up-sampled with "
          << rep.upsampled_added << " points on the triangles at " << mm(spacing) << " spacing, "
          << (use_faces ? "with face normals"
                        : "without normals (" + why.str() + "; the planner estimates them from the points)")
          << " (--upsample off to keep the vertices only)";
        obj.notes.push_back(s.str());
      } else if (use_faces) {
        obj.normals = vertex_normals(obj, tc, w.flip);
        rep.face_normals = true;
        std::ostringstream s;
        s << "normals from the mesh's faces (area-weighted at each of its " << obj.count << " vertices, "
          << (w.flip < 0 ? "faces wound inward, turned out" : "faces wound outward");
        if (w.open_edges > 0) s << "; " << w.open_edges << " edges on a boundary (an open mesh)";
        s << "; --mesh-normals estimate to estimate them from the points)";
        obj.notes.push_back(s.str());
      } else {
        obj.notes.push_back("the mesh's points carry no normals (" + why.str() +
                            "): the planner estimates one at each contact from the nearest points");
      }
    }
  }

  if (o.capacity > 0 && obj.count > o.capacity) {
    rep.downsampled_from = obj.count;
    bounds(obj.xyz, lo, hi);
    const double a = hi[0] - lo[0], b = hi[1] - lo[1], c = hi[2] - lo[2];
    const double surface = std::max(2 * (a * b + b * c + c * a), 1e-30);
    double voxel = std::max(std::sqrt(surface / static_cast<double>(o.capacity)),
                            std::max({a, b, c}) / 2097151.0);
    for (int it = 0; it < 40; ++it) {
      const std::size_t occ = occupied(obj.xyz, lo, voxel);
      if (occ <= o.capacity) break;
      voxel *= std::max(1.02, std::sqrt(static_cast<double>(occ) / static_cast<double>(o.capacity)) * 1.01);
    }
    voxel_downsample(obj, voxel);
    rep.voxel_m = voxel;
    std::ostringstream s;
    s << rep.downsampled_from << " points exceed the planner's capacity of " << o.capacity
      << ": down-sampled with a " << mm(voxel) << " voxel grid to " << obj.count << " points";
    obj.notes.push_back(s.str());
  }
  return rep;
}

void estimate_cloud_normals(LoadedPoints& obj, OctreeBase& tree, const double* viewpoint,
                            std::uint32_t k) {
  std::vector<Real> xyz(obj.xyz.begin(), obj.xyz.end());
  const PointSet ps{xyz.data(), nullptr, obj.count, 3};
  Status s = tree.build(ps);
  if (!ok(s)) throw std::runtime_error(std::string("normal estimation: octree build: ") + to_string(s));
  NormalParams np;
  np.k = k;
  if (viewpoint != nullptr) {
    np.orientation = NormalOrientation::kTowardViewpoint;
    np.reference = Vec3(static_cast<Real>(viewpoint[0]), static_cast<Real>(viewpoint[1]),
                        static_cast<Real>(viewpoint[2]));
  } else {
    Vec3 c = Vec3::Zero();
    for (std::size_t i = 0; i < obj.count; ++i) c += ps.point(i);
    np.orientation = NormalOrientation::kAwayFromCentroid;
    np.reference = c / static_cast<Real>(obj.count);
  }
  std::vector<Real> out(3 * obj.count);
  std::size_t degenerate = 0;
  s = estimate_normals(tree, np, Span<Real>(out.data(), out.size()), &degenerate);
  if (!ok(s)) throw std::runtime_error(std::string("normal estimation: ") + to_string(s));
  obj.normals.assign(out.begin(), out.end());
  std::ostringstream n;
  n << "normals estimated from " << k << " neighbours, oriented "
    << (viewpoint != nullptr ? "toward the viewpoint" : "away from the centroid");
  if (viewpoint != nullptr) {
    n << " (" << viewpoint[0] << ", " << viewpoint[1] << ", " << viewpoint[2] << ")";
  }
  if (degenerate > 0) n << "; " << degenerate << " points had a degenerate neighbourhood";
  obj.notes.push_back(n.str());
}

}  // namespace hostio
}  // namespace slicegrasp
