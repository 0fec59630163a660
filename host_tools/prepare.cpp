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

#include "io/plural.hpp"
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
// (b - a) x (c - a) of triangle t's corners a, b, c: its normal by its
// winding, of length twice its area.
V3 triangle_normal2(const std::vector<double>& tri, std::size_t t) {
  const V3 a = corner(tri, t, 0);
  return cross(sub(corner(tri, t, 1), a), sub(corner(tri, t, 2), a));
}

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

// How a mesh's faces are turned to point outward. Two faces that share an
// edge no other face has are neighbours; they agree when they traverse that
// edge in opposite directions. A walk over the neighbours gives each face the
// sign (+1 as wound, -1 turned) that makes it agree with the first face of
// its surface (a connected set of neighbours); a pair that cannot agree with
// the signs already given is a conflict (a non-orientable surface, such as a
// Moebius strip). A surface is then turned whole when the volume it encloses,
// signed by its faces' orientation about the points' centroid, is negative:
// exact for a closed surface, where that volume does not depend on the
// centre. An edge of one face makes its surface open: an open surface has two
// sides and nothing tells which is the object's outside. Edges of more than
// two faces join none of them (a non-manifold edge, a duplicated triangle).
constexpr std::size_t kNoFace = static_cast<std::size_t>(-1);
struct Orientation {
  std::vector<std::size_t> corners;  ///< 3 per triangle: indices of the points, or kNoFace (not a face)
  V3 centroid{0, 0, 0};           ///< of the points (the centre of the signed volumes)
  std::vector<signed char> sign;  ///< per triangle: +1, -1, or 0 (not a face)
  std::size_t faces = 0;          ///< triangles of nonzero area whose corners are distinct points
  std::size_t surfaces = 0;       ///< connected sets of neighbouring faces
  std::size_t open_edges = 0;     ///< edges of one face only
  std::size_t conflicts = 0;      ///< neighbours that cannot agree
  std::size_t turned = 0;         ///< faces whose winding was turned
  std::size_t inward = 0;         ///< surfaces most of whose faces were turned
  std::size_t bare_points = 0;    ///< points on no face
  std::size_t shared_edges = 0;   ///< edges of more than two faces
  std::size_t copies = 0;         ///< faces on the same three points as an earlier face, left out
  std::size_t unmatched = 0;      ///< triangles of nonzero area whose corners are not all points
  std::size_t unclosed_edges = 0; ///< edges the oriented faces do not traverse equally both ways
  std::vector<std::size_t> surface;  ///< per triangle: its surface (0, 1, ...), or kNoFace (not a face)
  std::vector<double> volume;        ///< per surface: 6 x the volume it encloses (>= 0 once turned)
  std::vector<char> closed;          ///< per surface: its edges balanced and its faces wound alike
  bool usable() const {
    return faces > 0 && conflicts == 0 && unclosed_edges == 0 && bare_points == 0 && unmatched == 0;
  }
};

std::array<double, 3> centroid(const LoadedPoints& obj) {
  std::array<double, 3> c{0, 0, 0};
  for (std::size_t i = 0; i < obj.count; ++i) {
    for (std::size_t k = 0; k < 3; ++k) c[k] += obj.xyz[3 * i + k] / static_cast<double>(obj.count);
  }
  return c;
}

// Fills o.corners: a mesh's triangles as indices of obj's points, 3 per
// triangle, or kNoFace for each corner of a triangle whose area is zero or
// not finite, or whose corners are not three distinct points (counted in
// o.unmatched). The key of a point is its coordinates with -0 read as +0
// (deduplicate() keeps one of the two).
void match_corners(const LoadedPoints& obj, Orientation& o) {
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
  o.corners.assign(3 * nt, kNoFace);
  for (std::size_t t = 0; t < nt; ++t) {
    const double area2 = norm(triangle_normal2(obj.triangles, t));
    if (!(area2 > 0) || !std::isfinite(area2)) continue;
    std::size_t c[3];
    bool found = true;
    for (int k = 0; k < 3 && found; ++k) {
      const auto it = index.find(key(corner(obj.triangles, t, k)));
      found = it != index.end();
      if (found) c[k] = it->second;
    }
    if (!found || c[0] == c[1] || c[1] == c[2] || c[2] == c[0]) {
      ++o.unmatched;
      continue;
    }
    std::copy(c, c + 3, o.corners.begin() + static_cast<std::ptrdiff_t>(3 * t));
  }
}

Orientation orient(const LoadedPoints& obj) {
  Orientation o;
  match_corners(obj, o);
  o.centroid = centroid(obj);
  const std::vector<std::size_t>& tc = o.corners;
  const std::size_t nt = tc.size() / 3;
  o.sign.assign(nt, 0);
  // A face on the same three points as an earlier one (either winding) is a
  // copy: left out, or a sheet stored twice would pass for a closed surface.
  std::vector<bool> skip(nt, true);
  {
    std::vector<std::pair<std::array<std::size_t, 3>, std::size_t>> tri;
    tri.reserve(nt);
    for (std::size_t t = 0; t < nt; ++t) {
      if (tc[3 * t] == kNoFace) continue;
      std::array<std::size_t, 3> k{tc[3 * t], tc[3 * t + 1], tc[3 * t + 2]};
      std::sort(k.begin(), k.end());
      tri.push_back({k, t});
    }
    std::sort(tri.begin(), tri.end());
    for (std::size_t i = 0; i < tri.size(); ++i) {
      if (i > 0 && tri[i].first == tri[i - 1].first) {
        ++o.copies;
      } else {
        skip[tri[i].second] = false;
      }
    }
  }
  // Each edge once per face: (smaller point, larger point, direction bit) and
  // the face, sorted, so that a run of equal edges is one edge and its faces.
  struct EdgeUse {
    std::uint64_t key;
    std::size_t face;
    bool operator<(const EdgeUse& b) const { return key != b.key ? key < b.key : face < b.face; }
  };
  std::vector<EdgeUse> uses;
  uses.reserve(tc.size());
  std::vector<bool> on_face(obj.count, false);
  for (std::size_t t = 0; t < nt; ++t) {
    if (skip[t]) continue;
    const std::size_t* v = &tc[3 * t];
    ++o.faces;
    for (int e = 0; e < 3; ++e) {
      const std::uint64_t from = v[e], to = v[(e + 1) % 3];
      on_face[v[e]] = true;
      uses.push_back({(std::min(from, to) * obj.count + std::max(from, to)) << 1 | (from < to ? 0u : 1u), t});
    }
  }
  for (const bool b : on_face) {
    if (!b) ++o.bare_points;
  }
  std::sort(uses.begin(), uses.end());
  // neighbours: up to 3 per face, (face << 1 | wound alike)
  constexpr std::uint64_t kNone = ~std::uint64_t{0};
  std::vector<std::uint64_t> nb(3 * nt, kNone);
  std::vector<unsigned char> degree(nt, 0);
  for (std::size_t b = 0; b < uses.size();) {
    std::size_t e = b;
    while (e < uses.size() && uses[e].key >> 1 == uses[b].key >> 1) ++e;
    if (e - b == 1) {
      ++o.open_edges;
    } else if (e - b > 2) {
      ++o.shared_edges;
    } else {
      const std::size_t f = uses[b].face, g = uses[b + 1].face;
      const std::uint64_t alike = (uses[b].key & 1u) != (uses[b + 1].key & 1u) ? 1u : 0u;  // opposite directions
      nb[3 * f + degree[f]++] = static_cast<std::uint64_t>(g) << 1 | alike;
      nb[3 * g + degree[g]++] = static_cast<std::uint64_t>(f) << 1 | alike;
    }
    b = e;
  }
  const V3& c0 = o.centroid;
  std::vector<std::size_t> stack, members;
  o.surface.assign(nt, kNoFace);
  for (std::size_t root = 0; root < nt; ++root) {
    if (skip[root] || o.sign[root] != 0) continue;
    ++o.surfaces;
    members.clear();
    o.sign[root] = 1;
    stack.assign(1, root);
    bool conflicted = false;
    double volume6 = 0;
    while (!stack.empty()) {
      const std::size_t f = stack.back();
      stack.pop_back();
      members.push_back(f);
      const V3 a = sub(corner(obj.triangles, f, 0), c0), b = sub(corner(obj.triangles, f, 1), c0),
               c = sub(corner(obj.triangles, f, 2), c0);
      volume6 += o.sign[f] * dot(a, cross(b, c));
      for (std::size_t k = 0; k < degree[f]; ++k) {
        const auto g = static_cast<std::size_t>(nb[3 * f + k] >> 1);
        const bool alike = (nb[3 * f + k] & 1u) != 0;
        const signed char want = static_cast<signed char>(alike ? o.sign[f] : -o.sign[f]);
        if (o.sign[g] == 0) {
          o.sign[g] = want;
          stack.push_back(g);
        } else if (o.sign[g] != want && f < g) {
          ++o.conflicts;  // counted once per pair
          conflicted = true;
        }
      }
    }
    const signed char turn = volume6 < 0 ? -1 : 1;
    std::size_t turned = 0;
    for (const std::size_t f : members) {
      o.sign[f] = static_cast<signed char>(o.sign[f] * turn);
      if (o.sign[f] < 0) ++turned;
    }
    o.turned += turned;
    if (2 * turned > members.size()) ++o.inward;  // most of it was wound inward
    for (const std::size_t f : members) o.surface[f] = o.volume.size();
    o.volume.push_back(std::abs(volume6));
    o.closed.push_back(conflicted ? 0 : 1);
  }
  // Closed: with the signs given, every edge is traversed as often one way as
  // the other (an edge of one face never is; one of three faces cannot be).
  // Only then is each surface's enclosed volume exact, and its sign the outside.
  for (std::size_t b = 0; b < uses.size();) {
    std::size_t e = b;
    long balance = 0;
    for (; e < uses.size() && uses[e].key >> 1 == uses[b].key >> 1; ++e) {
      balance += ((uses[e].key & 1u) == 0 ? 1 : -1) * o.sign[uses[e].face];
    }
    if (balance != 0) {
      ++o.unclosed_edges;
      for (std::size_t u = b; u < e; ++u) o.closed[o.surface[uses[u].face]] = 0;
    }
    b = e;
  }
  return o;
}

// Unit normal of every point: the area-weighted mean of the normals of the
// faces around it, each turned by its sign; a point whose faces cancel
// points away from the centroid.
std::vector<double> vertex_normals(const LoadedPoints& obj, const Orientation& o) {
  const std::vector<std::size_t>& tc = o.corners;
  std::vector<double> vn(3 * obj.count, 0.0);
  for (std::size_t t = 0; 3 * t < tc.size(); ++t) {
    if (tc[3 * t] == kNoFace) continue;
    const V3 nrm = triangle_normal2(obj.triangles, t);  // |n| = 2 * area
    for (std::size_t c = 0; c < 3; ++c) {
      for (std::size_t k = 0; k < 3; ++k) vn[3 * tc[3 * t + c] + k] += o.sign[t] * nrm[k];
    }
  }
  const V3& cen = o.centroid;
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

// The points whose file normal (obj.normals) points into the closed
// surface their faces make, and how many points the closed surfaces have
// (`judged`). A normal is behind a point's faces when its dot product with
// each oriented unit face normal around it is below -1e-9, ahead of them
// when above 1e-9 with each; anywhere in the cone of its faces' normals, as
// at a knife edge, it is neither. Only closed surfaces (o.closed) tell their
// outside; a point on an open one, on two surfaces, or with a zero or
// non-finite normal is not judged. orient() winds every surface as a solid,
// also a cavity's wall, whose outside faces the hollow: so a surface most of
// whose points are behind is taken as the file winds it (an inverted part,
// or a cavity), and its points ahead are the inward ones; otherwise its
// points behind are. The closed surface enclosing the most volume, when
// every surface is closed, has nothing around it: its points behind are
// inward whatever the majority.
std::size_t count_inward(const LoadedPoints& obj, const Orientation& o, std::size_t& judged) {
  constexpr std::size_t kShared = kNoFace - 1;
  std::vector<double> hi(obj.count, -HUGE_VAL), lo(obj.count, HUGE_VAL);  // over the faces around the point
  std::vector<std::size_t> surface_of(obj.count, kNoFace);
  for (std::size_t t = 0; 3 * t < o.corners.size(); ++t) {
    if (o.surface[t] == kNoFace) continue;  // not a face, or a copy
    const V3 n2 = triangle_normal2(obj.triangles, t);
    const double l = norm(n2);
    for (std::size_t c = 0; c < 3; ++c) {
      const std::size_t i = o.corners[3 * t + c];
      const V3 n{obj.normals[3 * i], obj.normals[3 * i + 1], obj.normals[3 * i + 2]};
      const double d = o.sign[t] * dot(n2, n) / (l * norm(n));
      hi[i] = std::max(hi[i], d);
      lo[i] = std::min(lo[i], d);
      if (!std::isfinite(d)) surface_of[i] = kShared;  // (not judged either)
      if (surface_of[i] == kNoFace) surface_of[i] = o.surface[t];
      if (surface_of[i] != o.surface[t]) surface_of[i] = kShared;
    }
  }
  const std::size_t ns = o.volume.size();
  std::vector<std::size_t> behind(ns, 0), ahead(ns, 0), points(ns, 0);
  for (std::size_t i = 0; i < obj.count; ++i) {
    const std::size_t k = surface_of[i];
    if (k >= kShared || !o.closed[k]) continue;
    ++points[k];
    if (hi[i] < -1e-9) ++behind[k];
    if (lo[i] > 1e-9) ++ahead[k];
  }
  const bool all_closed = std::all_of(o.closed.begin(), o.closed.end(), [](char c) { return c != 0; });
  std::size_t largest = kNoFace;
  for (std::size_t k = 0; all_closed && k < ns; ++k) {
    if (largest == kNoFace || o.volume[k] > o.volume[largest]) largest = k;
  }
  std::size_t inward = 0;
  judged = 0;
  for (std::size_t k = 0; k < ns; ++k) {
    judged += points[k];
    inward += k != largest && 2 * behind[k] > points[k] ? ahead[k] : behind[k];
  }
  return inward;
}

// Per triangle, the sign that turns its winding's normal to the side its
// corners' file normals (obj.normals) point to, by their sum; 0 for a
// triangle whose corners are not all points, or whose normals' sum is
// perpendicular to it (counted in `unsigned_triangles`, with those of zero
// area left out).
std::vector<signed char> file_signs(const LoadedPoints& obj, const Orientation& o, std::size_t& unsigned_triangles) {
  const std::size_t nt = obj.triangles.size() / 9;
  std::vector<signed char> sign(nt, 0);
  unsigned_triangles = o.unmatched;
  for (std::size_t t = 0; t < nt; ++t) {
    if (o.corners[3 * t] == kNoFace) continue;
    V3 sum{0, 0, 0};
    for (std::size_t c = 0; c < 3; ++c) {
      for (std::size_t k = 0; k < 3; ++k) sum[k] += obj.normals[3 * o.corners[3 * t + c] + k];
    }
    const double d = dot(triangle_normal2(obj.triangles, t), sum);
    sign[t] = static_cast<signed char>(d > 0 ? 1 : d < 0 ? -1 : 0);
    if (sign[t] == 0) ++unsigned_triangles;
  }
  return sign;
}

// Samples the triangles uniformly by area at `spacing`. With `sign` (per
// triangle: +1 as wound, -1 turned, 0 not sampled), every point gets a
// normal: its triangle's, turned by its sign, for a sample, and
// `vertex_nrm` (3 per point) for a vertex; without, obj.normals is left
// empty (the core estimates them). Returns the samples added.
std::size_t upsample(LoadedPoints& obj, double spacing, std::uint64_t seed, const std::vector<signed char>* sign,
                     std::vector<double> vertex_nrm) {
  const std::vector<double>& tri = obj.triangles;
  const std::size_t nt = tri.size() / 9;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::vector<double> sx, sn;
  const double per_area = 1.0 / (spacing * spacing);
  for (std::size_t t = 0; t < nt; ++t) {
    const V3 a = corner(tri, t, 0), b = corner(tri, t, 1), c = corner(tri, t, 2);
    const V3 nrm = triangle_normal2(tri, t);  // |n| = 2 * area
    const double len = norm(nrm);
    if (!(len > 0) || !std::isfinite(len)) continue;
    // a copy of an earlier face is not sampled again (a usable orientation has
    // no other faces of sign 0), nor a face that file normals do not orient
    if (sign != nullptr && (*sign)[t] == 0) continue;
    const double sg = sign != nullptr ? (*sign)[t] : 1.0;
    const V3 u{sg * nrm[0] / len, sg * nrm[1] / len, sg * nrm[2] / len};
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
  if (sign != nullptr) {
    obj.normals = std::move(vertex_nrm);
    obj.normals.insert(obj.normals.end(), sn.begin(), sn.end());
  } else {
    obj.normals.clear();
  }
  obj.xyz.insert(obj.xyz.end(), sx.begin(), sx.end());
  obj.count = deduplicate(obj.xyz, sign != nullptr ? &obj.normals : nullptr);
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
    const bool have_file = !obj.normals.empty();  // the mesh file's own (load_points())
    MeshNormals mode = o.mesh_normals != MeshNormals::kAuto ? o.mesh_normals
                       : have_file                          ? MeshNormals::kFile
                                                            : MeshNormals::kFaces;
    Orientation ori;
    bool oriented = false;
    if (mode == MeshNormals::kFile && have_file) {
      // A closed surface's faces tell its outside: the file's normals are
      // checked against them (an open one's cannot: there they are taken as given).
      ori = orient(obj);
      oriented = true;
      std::size_t judged = 0;
      rep.file_normals_inward = count_inward(obj, ori, judged);
      if (rep.file_normals_inward > 0) {
        // auto takes the faces' instead only where they give normals: else
        // the points would carry none (worse than a few inward).
        const bool replace = o.mesh_normals == MeshNormals::kAuto && ori.usable();
        std::ostringstream s;
        if (!replace) s << "warning: ";
        s << "the file's vertex normals point inward at " << rep.file_normals_inward << " of the " << judged
          << " vertices of its closed surfaces (behind every face around them)";
        if (replace) {
          s << ": normals from the faces instead (--mesh-normals file to keep the file's)";
          mode = MeshNormals::kFaces;
        } else if (o.mesh_normals == MeshNormals::kAuto) {
          s << "; kept, as the faces do not close the whole mesh and give none";
        } else {
          s << "; kept, as --mesh-normals file asks (--mesh-normals faces to take them from the faces)";
        }
        obj.notes.push_back(s.str());
      }
    }
    const bool use_file = mode == MeshNormals::kFile && have_file;
    const bool faces_mode = mode == MeshNormals::kFaces;
    if (have_file && !use_file) {
      obj.normals.clear();
      if (rep.file_normals_inward == 0) {  // (else the note above says why)
        obj.notes.push_back(std::string("the file's vertex normals are not used (--mesh-normals ") +
                            (faces_mode ? "faces" : "estimate") + ")");
      }
    }
    bool up = false;
    if (o.upsample != Upsample::kOff) {
      rep.vertex_spacing_m = edge_spacing(obj.triangles);
      up = o.upsample == Upsample::kOn || rep.vertex_spacing_m > o.finger_width;
    }
    if (use_file && !up) {
      rep.file_normals = true;
      obj.notes.push_back("normals from the file (at each of its " + std::to_string(obj.count) +
                          " vertices; --mesh-normals faces to take them from the faces)");
    } else if (up || faces_mode || mode == MeshNormals::kFile) {
      std::ostringstream why;  // why a mesh's points carry no normals
      if (faces_mode) {
        if (!oriented) ori = orient(obj);
        rep.faces = ori.faces;
        rep.surfaces = ori.surfaces;
        rep.open_edges = ori.open_edges;
        rep.conflicts = ori.conflicts;
        rep.faces_turned = ori.turned;
        rep.inward_surfaces = ori.inward;
        rep.bare_points = ori.bare_points;
        rep.shared_edges = ori.shared_edges;
        rep.copies = ori.copies;
        rep.unclosed_edges = ori.unclosed_edges;
        if (ori.faces == 0) {
          why << "no face has three distinct corners";
        } else if (ori.unmatched > 0) {
          why << count_text(ori.unmatched, "triangle has", "triangles have") << " corners that are not among its points";
        } else if (ori.bare_points > 0) {
          why << count_text(ori.bare_points, "of its points is", "of its points are") << " on no face";
        } else if (ori.open_edges > 0) {
          why << "the mesh is open (" << count_text(ori.open_edges, "edge", "edges") << " of one face only): an open "
              << "surface has two sides, and its faces do not tell which is outside";
        } else if (ori.conflicts > 0) {
          why << "its faces cannot all be wound alike (a non-orientable surface: wound from one face, "
              << count_text(ori.conflicts, "pair", "pairs") << " of neighbours disagree)";
        } else {
          why << "its faces do not close it (" << count_text(ori.unclosed_edges, "edge", "edges")
              << " of three or more faces not traversed equally both ways), so which side is outside is unknown";
        }
      } else if (!use_file) {  // (with the file's, the samples follow them)
        why << (mode == MeshNormals::kFile ? "--mesh-normals file, and no usable vertex normals were read from the file"
                                           : "--mesh-normals estimate");
      }
      const bool use_faces = faces_mode && ori.usable();
      std::ostringstream how;  // how the faces were turned
      if (use_faces) {
        how << count_text(ori.surfaces, "closed surface", "closed surfaces");
        if (ori.shared_edges > 0) how << " (" << count_text(ori.shared_edges, "edge", "edges") << " of more than two faces)";
        how << ", " << ori.turned << " of " << ori.faces << " faces turned";
        if (ori.inward > 0) how << " (" << count_text(ori.inward, "surface", "surfaces") << " wound inward)";
        if (ori.copies > 0) how << ", " << count_text(ori.copies, "copy of a face", "copies of faces") << " left out";
      }
      if (up) {
        double spacing = o.spacing > 0 ? o.spacing : o.finger_width / 4;
        double area = 0;
        for (std::size_t t = 0; t < obj.triangles.size() / 9; ++t) {
          area += 0.5 * norm(triangle_normal2(obj.triangles, t));
        }
        // Keep within half the capacity (so the vertices fit beside), or within
        // kMaxUpsampled when there is no capacity.
        const double budget = o.capacity > 0 ? 0.5 * static_cast<double>(o.capacity)
                                             : static_cast<double>(kMaxUpsampled);
        if (area / (spacing * spacing) > budget) spacing = std::sqrt(area / budget);
        rep.upsample_spacing_m = spacing;
        std::vector<signed char> file_sign;
        if (use_file) file_sign = file_signs(obj, ori, rep.unsampled_triangles);
        const std::vector<signed char>* sign = use_faces ? &ori.sign : use_file ? &file_sign : nullptr;
        std::vector<double> vertex_nrm;
        if (use_faces) vertex_nrm = vertex_normals(obj, ori);
        if (use_file) vertex_nrm = obj.normals;
        rep.upsampled_added = upsample(obj, spacing, o.seed, sign, std::move(vertex_nrm));
        rep.face_normals = use_faces;
        rep.file_normals = use_file;
        std::ostringstream s;
        s << "sparse mesh (vertex spacing " << mm(rep.vertex_spacing_m) << ", 95th percentile of "
          << "the edges; finger width " << mm(o.finger_width) << "): up-sampled with "
          << rep.upsampled_added << " points on the triangles at " << mm(spacing) << " spacing, ";
        if (use_file) {
          s << "with the file's normals (a vertex its own, a sample its triangle's, turned to the side its "
               "corners' normals point to";
          if (rep.unsampled_triangles > 0) {
            s << "; " << count_text(rep.unsampled_triangles, "triangle", "triangles")
              << " not sampled: corners not among the points, or normals that do not tell a side";
          }
          s << ")";
        } else if (use_faces) {
          s << "with face normals (" + how.str() + ")";
        } else {
          s << "without normals (" + why.str() + "; the planner estimates them from the points)";
        }
        s << " (--upsample off to keep the vertices only)";
        obj.notes.push_back(s.str());
      } else if (use_faces) {
        obj.normals = vertex_normals(obj, ori);
        rep.face_normals = true;
        obj.notes.push_back("normals from the mesh's faces (area-weighted at each of its " + std::to_string(obj.count) +
                            " vertices; " + how.str() + "; --mesh-normals estimate to estimate them from the points)");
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
