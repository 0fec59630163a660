// hull6.cpp — quickhull in six dimensions over fixed pools.
#include "slicegrasp/hull6.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace slicegrasp {
namespace {

constexpr int kD = 6;

// Component of e orthogonal to the first nb (orthonormal) basis vectors, twice
// (modified Gram-Schmidt with re-orthogonalisation).
void orthogonalise(Wrench& e, const Wrench* basis, int nb) noexcept {
  for (int pass = 0; pass < 2; ++pass) {
    for (int j = 0; j < nb; ++j) e -= e.dot(basis[j]) * basis[j];
  }
}

}  // namespace

Real HullBase::dist(std::uint32_t f, std::uint32_t point) const noexcept {
  const HullFacet& h = facets_[f];
  const Wrench& p = pts_[point];
  Real s = -h.b;
  for (int i = 0; i < kD; ++i) s += h.n[i] * p(i);
  return s;
}

bool HullBase::alloc_facet(std::uint32_t* id) noexcept {
  if (free_ >= 0) {
    *id = static_cast<std::uint32_t>(free_);
    free_ = facets_[*id].outside;
    return true;
  }
  if (used_ >= max_facets_) return false;
  *id = static_cast<std::uint32_t>(used_++);
  // A fresh slot is on no stack. A reused one keeps its `queued`: a facet that
  // died while queued leaves its id on compute_once's pending stack, which
  // then stands for the facet now in the slot (pushing the id again let the
  // stack, sized for max_facets_ ids, grow past its end).
  facets_[*id].queued = false;
  return true;
}

bool HullBase::plane(std::uint32_t f) noexcept {
  HullFacet& h = facets_[f];
  const Wrench& v0 = pts_[h.vertex[0]];
  Wrench basis[kD - 1];
  for (int k = 1; k < kD; ++k) {
    Wrench e = pts_[h.vertex[k]] - v0;
    orthogonalise(e, basis, k - 1);
    const Real len = e.norm();
    if (!(len > Real(0))) return false;
    basis[k - 1] = e / len;
  }
  // The normal spans the complement of the basis. Project the coordinate axis
  // that the basis covers least (largest residual 1 - sum_j basis_j(i)^2).
  int axis = 0;
  Real covered = std::numeric_limits<Real>::max();
  for (int i = 0; i < kD; ++i) {
    Real c = 0;
    for (int j = 0; j < kD - 1; ++j) c += basis[j](i) * basis[j](i);
    if (c < covered) {
      covered = c;
      axis = i;
    }
  }
  Wrench best = Wrench::Unit(axis);
  orthogonalise(best, basis, kD - 1);
  const Real best_len = best.norm();
  if (!(best_len > Real(0))) return false;
  Wrench n = best / best_len;
  Real b = n.dot(v0);
  if (n.dot(interior_) > b) {
    n = -n;
    b = -b;
  }
  for (int i = 0; i < kD; ++i) h.n[i] = n(i);
  h.b = b;
  return true;
}

bool HullBase::pencil_plane(std::uint32_t f, std::uint32_t vis, std::uint32_t hor,
                            std::uint32_t eye) noexcept {
  // Every hyperplane through the ridge shared by `vis` and `hor` has its normal
  // in span(n_vis, n_hor); the one through the eye is c n_vis - a n_hor with
  // a, c the eye's distances to the two planes (a > tol >= c). O(d) instead of
  // Gram-Schmidt; falls back (returns false) when the two planes are so close
  // to parallel that the combination cancels.
  const HullFacet& v = facets_[vis];
  const HullFacet& g = facets_[hor];
  const Real a = dist(vis, eye), c = dist(hor, eye);
  Real n[kD];
  Real len2 = 0;
  for (int i = 0; i < kD; ++i) {
    n[i] = a * g.n[i] - c * v.n[i];
    len2 += n[i] * n[i];
  }
  if (!(len2 > Real(1e-8) * a * a)) return false;
  const Real inv = Real(1) / std::sqrt(len2);
  HullFacet& h = facets_[f];
  const Wrench& e = pts_[eye];
  Real b = 0, bi = 0;
  for (int i = 0; i < kD; ++i) {
    h.n[i] = n[i] * inv;
    b += h.n[i] * e(i);
    bi += h.n[i] * interior_(i);
  }
  h.b = b;
  if (bi > b) {  // cannot happen for a convex hull; be safe
    for (int i = 0; i < kD; ++i) h.n[i] = -h.n[i];
    h.b = -b;
  }
  // Accept it only if every vertex lies on it to a small fraction of the
  // tolerance; otherwise Gram-Schmidt redoes the facet.
  for (int k = 0; k < kD; ++k) {
    if (std::abs(dist(f, h.vertex[k])) > HullNumerics::kPencilAccept * tol_) return false;
  }
  return true;
}

void HullBase::assign(std::uint32_t point, const std::uint32_t* cand, std::size_t ncand) noexcept {
  Real best = tol_;
  std::int64_t where = -1;
  for (std::size_t i = 0; i < ncand; ++i) {
    const Real d = dist(cand[i], point);
    if (d > best) {
      best = d;
      where = cand[i];
    }
  }
  if (where < 0) return;  // inside (or within tolerance of) the hull
  HullFacet& h = facets_[static_cast<std::size_t>(where)];
  next_[point] = h.outside;
  h.outside = static_cast<std::int32_t>(point);
}

Status HullBase::start(Span<const Wrench> points, const HullParams& params,
                       HullResult* out) noexcept {
  if (out == nullptr || !(params.distance_tolerance > Real(0)) ||
      !(params.closure_tolerance > Real(0)) || !std::isfinite(params.distance_tolerance) ||
      !std::isfinite(params.closure_tolerance) || std::isnan(params.stop_below) ||
      !std::isfinite(params.decide_at)) {
    return Status::kInvalidArgument;
  }
  *out = HullResult{};
  used_ = 0;
  free_ = -1;
  stamp_ = 0;
  pts_ = points.data;
  n_ = points.size;
  if (n_ > max_points_) return Status::kCapacityExceeded;
  Real S = 0;
  for (std::size_t i = 0; i < n_; ++i) {
    if (!points[i].allFinite()) return Status::kInvalidArgument;
    S = std::max(S, points[i].cwiseAbs().maxCoeff());
  }
  if (n_ == 0 || !(S > Real(0))) return Status::kOk;  // empty or all at the origin: rank 0
  tol_ = params.distance_tolerance * S;

  // Initial simplex: greedy farthest points from the growing affine span.
  Wrench mean = Wrench::Zero();
  for (std::size_t i = 0; i < n_; ++i) mean += points[i];
  mean /= static_cast<Real>(n_);
  {
    Real best = -1;
    for (std::size_t i = 0; i < n_; ++i) {
      const Real d = (points[i] - mean).squaredNorm();
      if (d > best) {
        best = d;
        simplex_[0] = static_cast<std::uint32_t>(i);
      }
    }
  }
  // Residuals e_i = p_i - p_s0, kept orthogonal to the basis as it grows
  // (each added basis vector projected out twice: re-orthogonalised
  // Gram-Schmidt, one vector at a time), in work_.
  Real* E = work_;
  const Wrench& p0 = points[simplex_[0]];
  for (std::size_t i = 0; i < n_; ++i) {
    for (int j = 0; j < kD; ++j) E[kD * i + static_cast<std::size_t>(j)] = points[i](j) - p0(j);
  }
  int rank = 0;
  for (int k = 1; k <= kD; ++k) {
    Real best = -1;
    std::uint32_t bi = 0;
    for (std::size_t i = 0; i < n_; ++i) {
      const Real* e = E + kD * i;
      Real d2 = 0;
      for (int j = 0; j < kD; ++j) d2 += e[j] * e[j];
      if (d2 > best) {
        best = d2;
        bi = static_cast<std::uint32_t>(i);
      }
    }
    best = std::sqrt(std::max(best, Real(0)));
    if (!(best > tol_)) break;
    Real b[kD];
    for (int j = 0; j < kD; ++j) b[j] = E[kD * bi + static_cast<std::size_t>(j)] / best;
    ++rank;
    simplex_[k] = bi;
    if (k == kD) break;
    for (std::size_t i = 0; i < n_; ++i) {
      Real* e = E + kD * i;
      for (int pass = 0; pass < 2; ++pass) {
        Real dot = 0;
        for (int j = 0; j < kD; ++j) dot += e[j] * b[j];
        for (int j = 0; j < kD; ++j) e[j] -= dot * b[j];
      }
    }
  }
  out->rank = rank;
  if (rank < kD) return Status::kOk;  // lower-dimensional: no interior, no volume

  interior_ = Wrench::Zero();
  for (int k = 0; k <= kD; ++k) interior_ += points[simplex_[k]];
  interior_ /= Real(kD + 1);

  for (int i = 0; i <= kD; ++i) {
    std::uint32_t id;
    if (!alloc_facet(&id)) return Status::kCapacityExceeded;
    HullFacet& h = facets_[id];
    int slot = 0;
    for (int j = 0; j <= kD; ++j) {
      if (j == i) continue;
      h.vertex[slot] = static_cast<std::uint16_t>(simplex_[j]);
      h.neighbor[slot] = static_cast<std::uint32_t>(j);  // facet j omits simplex_[j]
      ++slot;
    }
    h.outside = -1;
    h.mark = 0;
    h.alive = true;
    h.queued = false;
    if (!plane(id)) return Status::kDegenerate;
  }
  return Status::kOk;
}


Status HullBase::insert(std::uint32_t eye, std::uint32_t f, bool redistribute,
                        std::size_t* created) noexcept {
  // Visible facets: connected, grown from f (which the eye is above).
  ++stamp_;
  std::size_t nv = 0;
  visible_[nv++] = f;
  facets_[f].mark = stamp_;
  for (std::size_t i = 0; i < nv; ++i) {
    const HullFacet& vf = facets_[visible_[i]];
    for (int k = 0; k < kD; ++k) {
      const std::uint32_t g = vf.neighbor[k];
      if (facets_[g].mark == stamp_) continue;
      if (dist(g, eye) > tol_) {
        facets_[g].mark = stamp_;
        visible_[nv++] = g;
      }
    }
  }
  // Cone the horizon to the eye. The coned facet on the ridge of visible facet
  // vi opposite its slot k copies vi's vertices with the eye in slot k. vi's
  // neighbor[k] (the horizon facet) is then overwritten with the coned facet's
  // id, flagged, and the coned facet's `mark` holds vi, for the linking below
  // (vi is retired afterwards).
  constexpr std::uint32_t kConed = 0x80000000u;  // facet ids are < 2^31
  constexpr std::uint32_t kUnset = 0xFFFFFFFFu;
  std::size_t nc = 0;
  for (std::size_t i = 0; i < nv; ++i) {
    const std::uint32_t vi = visible_[i];
    for (int k = 0; k < kD; ++k) {
      const std::uint32_t g = facets_[vi].neighbor[k];
      if ((g & kConed) != 0 || facets_[g].mark == stamp_) continue;
      std::uint32_t id;
      if (!alloc_facet(&id)) return Status::kCapacityExceeded;
      HullFacet& h = facets_[id];
      HullFacet& vf = facets_[vi];
      for (int j = 0; j < kD; ++j) {
        h.vertex[j] = vf.vertex[j];
        h.neighbor[j] = kUnset;
      }
      h.vertex[k] = static_cast<std::uint16_t>(eye);
      h.neighbor[k] = g;
      h.outside = -1;
      h.mark = vi;
      h.alive = true;
      HullFacet& hg = facets_[g];
      for (int s = 0; s < kD; ++s) {
        if (hg.neighbor[s] == vi) hg.neighbor[s] = id;
      }
      if (!(fast_planes_ && pencil_plane(id, vi, g, eye)) && !plane(id)) return Status::kDegenerate;
      vf.neighbor[k] = id | kConed;
      created_[nc++] = id;
    }
  }
  // Link the coned facets across the ridges through the eye. Coned facet F, made
  // on the horizon ridge r = V - {a} of visible facet V, meets across ridge
  // eye + s, s = r - {u}, the coned facet of the next horizon ridge around the
  // 4-face s. The facets around s form a cycle, so walk from V around s
  // through visible facets until a horizon ridge (a flagged neighbor) is
  // crossed. At each visible facet `cur` the two vertices not in s are p
  // (omitted by the ridge the walk came in through) and q; the walk leaves
  // through the ridge omitting q. Exact (no hashing); a walk that leaves the
  // visible set or does not end means rounding broke the hull.
  for (std::size_t i = 0; i < nc; ++i) {
    const std::uint32_t fid = created_[i];
    const std::uint32_t parent = facets_[fid].mark;
    int ke = 0;
    while (ke < kD && facets_[fid].vertex[ke] != eye) ++ke;
    for (int us = 0; us < kD; ++us) {
      if (us == ke || facets_[fid].neighbor[us] != kUnset) continue;
      std::uint32_t cur = parent;
      int slot_p = ke, slot_q = us;
      std::size_t steps = 0;
      for (;;) {
        const std::uint32_t nb = facets_[cur].neighbor[slot_q];
        if ((nb & kConed) != 0) {
          const std::uint32_t gid = nb & ~kConed;
          std::uint32_t& back = facets_[gid].neighbor[slot_p];
          if (back != kUnset && back != fid) return Status::kDegenerate;
          back = fid;
          facets_[fid].neighbor[us] = gid;
          break;
        }
        if (facets_[nb].mark != stamp_ || ++steps > nv) return Status::kDegenerate;
        const HullFacet& g = facets_[nb];
        int t = 0;  // g's slot opposite the ridge it shares with cur
        while (t < kD && g.neighbor[t] != cur) ++t;
        if (t == kD) return Status::kDegenerate;
        const std::uint16_t p = facets_[cur].vertex[slot_p];
        int sq = 0;
        while (sq < kD && g.vertex[sq] != p) ++sq;
        if (sq == kD) return Status::kDegenerate;
        cur = nb;
        slot_q = sq;
        slot_p = t;
      }
    }
  }
  for (std::size_t i = 0; i < nc; ++i) {
    HullFacet& h = facets_[created_[i]];
    for (int k = 0; k < kD; ++k) {
      if (h.neighbor[k] == kUnset) return Status::kDegenerate;
    }
    h.mark = 0;
  }
  // Hand the visible facets' outside points to the new facets; retire them.
  for (std::size_t i = 0; i < nv; ++i) {
    HullFacet& vf = facets_[visible_[i]];
    std::int32_t q = redistribute ? vf.outside : -1;
    while (q >= 0) {
      const std::int32_t nq = next_[q];
      if (static_cast<std::uint32_t>(q) != eye) assign(static_cast<std::uint32_t>(q), created_, nc);
      q = nq;
    }
    vf.alive = false;
    vf.outside = free_;
    free_ = static_cast<std::int32_t>(visible_[i]);
  }
  *created = nc;
  return Status::kOk;
}

namespace {

// The orientation facet b = a.neighbor[ka] must carry when facet a carries
// `sa` (+1 / -1): -sa times the parity of the permutation that takes a's ridge
// opposite its vertex ka to b's ridge opposite its vertex off the ridge (kb;
// the same five points), times (-1)^(ka + kb). Then the two signed vertex
// orders induce opposite orientations on the shared ridge, as neighbours in
// one oriented closed surface do. One pass over the ridge's vertices.
int sign_across(const HullFacet& a, int ka, const HullFacet& b, int sa) noexcept {
  int at[kD - 1];  // b's slot of each of a's ridge vertices, in a's order
  bool on_ridge[kD] = {false, false, false, false, false, false};
  int m = 0;
  for (int i = 0; i < kD; ++i) {
    if (i == ka) continue;
    at[m] = 0;
    for (int j = 0; j < kD; ++j) {
      if (b.vertex[j] == a.vertex[i]) {
        at[m] = j;
        on_ridge[j] = true;
      }
    }
    ++m;
  }
  int kb = 0;
  for (int j = 0; j < kD; ++j) kb = on_ridge[j] ? kb : j;
  int inversions = 0;
  for (int i = 0; i < kD - 1; ++i)
    for (int j = i + 1; j < kD - 1; ++j) inversions += at[i] > at[j] ? 1 : 0;
  // Slots are compared with kb still among them: kb lies on no ridge vertex,
  // so the order of the others, and the parity, are the same without it.
  return ((inversions + ka + kb) % 2 == 0) ? -sa : sa;
}

}  // namespace

namespace detail {

bool signed_volume(const HullFacet* facets, std::size_t used, std::uint32_t live, const Wrench* pts,
                   const Wrench& interior, std::uint32_t* sign, std::uint32_t* queue,
                   Real* volume) noexcept {
  const auto det = [&](const HullFacet& h) {
    Eigen::Matrix<Real, 6, 6> M;
    for (int k = 0; k < kD; ++k) M.col(k) = pts[h.vertex[k]] - interior;
    return M.determinant();
  };
  for (std::size_t f = 0; f < used; ++f) sign[f] = 0;
  std::size_t first = 0;
  while (first < used && !facets[first].alive) ++first;
  bool consistent = first < used;
  Real vol = 0;
  std::size_t tail = 0;
  if (consistent) {
    sign[first] = 1;
    queue[0] = static_cast<std::uint32_t>(first);
    tail = 1;
  }
  for (std::size_t head = 0; head < tail; ++head) {
    const HullFacet& h = facets[queue[head]];
    const int sf = sign[queue[head]] == 1 ? 1 : -1;
    vol += static_cast<Real>(sf) * det(h);
    for (int k = 0; k < kD; ++k) {
      const std::uint32_t g = h.neighbor[k];
      if (g >= used || !facets[g].alive) {
        consistent = false;
        continue;
      }
      const std::uint32_t want = sign_across(h, k, facets[g], sf) > 0 ? 1u : 2u;
      if (sign[g] == 0) {
        sign[g] = want;
        queue[tail++] = g;
      } else if (sign[g] != want) {
        consistent = false;  // a ridge the walk did not cross disagrees: not orientable
      }
    }
  }
  if (!consistent || tail != live) {
    vol = 0;
    for (std::size_t f = 0; f < used; ++f) {
      if (facets[f].alive) vol += std::abs(det(facets[f]));
    }
    *volume = vol / Real(720);
    return false;
  }
  *volume = std::abs(vol) / Real(720);  // 6!: a 6-simplex's volume from its determinant
  return true;
}

}  // namespace detail

void HullBase::finish(const HullParams& params, bool with_volume, HullResult* out) noexcept {
  Real min_b = std::numeric_limits<Real>::max();
  std::uint32_t weakest = 0;
  Real vol = 0;
  for (std::size_t p = 0; p < n_; ++p) next_[p] = 0;  // reuse as a vertex flag
  std::uint32_t nf = 0;
  for (std::uint32_t f = 0; f < used_; ++f) {
    const HullFacet& h = facets_[f];
    if (!h.alive) continue;
    ++nf;
    if (h.b < min_b) {
      min_b = h.b;
      weakest = f;
    }
    for (int k = 0; k < kD; ++k) next_[h.vertex[k]] = 1;
  }
  if (with_volume) detail::signed_volume(facets_, used_, nf, pts_, interior_, created_, pending_, &vol);
  std::uint32_t nvert = 0;
  for (std::size_t p = 0; p < n_; ++p) nvert += next_[p] != 0 ? 1u : 0u;
  out->facets = nf;
  out->vertices = nvert;
  out->volume = vol;
  out->volume_valid = with_volume;
  if (min_b > params.closure_tolerance) {
    out->force_closure = true;
    out->epsilon = min_b;
    for (int i = 0; i < kD; ++i) out->weakest(i) = facets_[weakest].n[i];
    out->upper_direction = out->weakest;
  }
}

namespace {
// Deterministic value in [-1, 1] for (point, coordinate, attempt): splitmix64.
Real jitter(std::uint64_t i, std::uint64_t k, std::uint64_t attempt) noexcept {
  std::uint64_t z = (i * 6 + k) * 0x9E3779B97F4A7C15ull + attempt * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return Real(2) * static_cast<Real>(z >> 11) * Real(1.0 / 9007199254740992.0) - Real(1);
}
}  // namespace

Status HullBase::with_joggle(Span<const Wrench> points, const HullParams& params,
                             HullResult* out, bool full) noexcept {
  Status s = full ? compute_once(points, params, out) : epsilon_once(points, params, out);
  if (s != Status::kDegenerate || points.size > max_points_) return s;
  // Rounding broke the hull: retry on a copy moved by at most 1e-9, 1e-7,
  // 1e-5 of the largest coordinate (qhull's 'QJ' idea), which changes the
  // answers by no more than about that.
  Real S = 0;
  for (std::size_t i = 0; i < points.size; ++i) S = std::max(S, points[i].cwiseAbs().maxCoeff());
  Real scale = HullNumerics::kJoggleFirst * S;
  for (std::uint32_t attempt = 1; attempt <= 3; ++attempt, scale *= HullNumerics::kJoggleStep) {
    for (std::size_t i = 0; i < points.size; ++i) {
      for (int k = 0; k < kD; ++k) {
        jog_[i](k) = points[i](k) + scale * jitter(i, static_cast<std::uint64_t>(k), attempt);
      }
    }
    const Span<const Wrench> moved(jog_, points.size);
    s = full ? compute_once(moved, params, out) : epsilon_once(moved, params, out);
    if (s != Status::kDegenerate) {
      if (ok(s)) out->joggle = scale;
      return s;
    }
  }
  return s;
}

Status HullBase::compute(Span<const Wrench> points, const HullParams& params,
                         HullResult* out) noexcept {
  return with_joggle(points, params, out, true);
}

bool HullBase::verify(bool vertices_only) noexcept {
  // Every point (or every hull vertex) must lie inside every live facet, else
  // rounding made a facet wrong: the caller retries on a joggled copy.
  const Real slack = Real(1000) * tol_;  // 1e-9 S by default: the accuracy promised
  // The points to check, listed in next_ (finish() left a vertex flag there;
  // the list overwrites it in place, as the k-th entry is written only after
  // the flag of point k or a later one was read).
  std::size_t m = 0;
  for (std::size_t p = 0; p < n_; ++p) {
    if (!vertices_only || next_[p] != 0) next_[m++] = static_cast<std::int32_t>(p);
  }
  // Their coordinates as six columns in work_, so the inner loop streams.
  Real* X = work_;
  for (std::size_t k = 0; k < m; ++k) {
    const Wrench& w = pts_[next_[k]];
    for (int j = 0; j < kD; ++j) X[static_cast<std::size_t>(j) * m + k] = w(j);
  }
  const Real *X0 = X, *X1 = X + m, *X2 = X + 2 * m, *X3 = X + 3 * m, *X4 = X + 4 * m,
             *X5 = X + 5 * m;
  for (std::uint32_t f = 0; f < used_; ++f) {
    const HullFacet& h = facets_[f];
    if (!h.alive) continue;
    const Real n0 = h.n[0], n1 = h.n[1], n2 = h.n[2], n3 = h.n[3], n4 = h.n[4], n5 = h.n[5];
    const Real limit = h.b + slack;
    int out = 0;
    for (std::size_t k = 0; k < m; ++k) {
      const Real d = n0 * X0[k] + n1 * X1[k] + n2 * X2[k] + n3 * X3[k] + n4 * X4[k] + n5 * X5[k];
      out |= d > limit ? 1 : 0;
    }
    if (out != 0) return false;
  }
  return true;
}

Status HullBase::epsilon(Span<const Wrench> points, const HullParams& params,
                         HullResult* out) noexcept {
  return with_joggle(points, params, out, false);
}

Status HullBase::compute_once(Span<const Wrench> points, const HullParams& params,
                              HullResult* out) noexcept {
  fast_planes_ = false;
  const Status s0 = start(points, params, out);
  if (!ok(s0) || out->rank < kD) return s0;
  {
    std::uint32_t all[kD + 1];
    for (int i = 0; i <= kD; ++i) all[i] = static_cast<std::uint32_t>(i);
    for (std::size_t p = 0; p < n_; ++p) {
      bool in_simplex = false;
      for (int k = 0; k <= kD; ++k) in_simplex = in_simplex || simplex_[k] == p;
      if (!in_simplex) assign(static_cast<std::uint32_t>(p), all, kD + 1);
    }
  }
  std::size_t npending = 0;
  for (std::uint32_t i = 0; i <= kD; ++i) {
    if (facets_[i].outside >= 0) {
      facets_[i].queued = true;
      pending_[npending++] = i;
    }
  }
  while (npending > 0) {
    const std::uint32_t f = pending_[--npending];
    facets_[f].queued = false;
    if (!facets_[f].alive || facets_[f].outside < 0) continue;
    // Eye point: the farthest outside point of f.
    std::uint32_t eye = static_cast<std::uint32_t>(facets_[f].outside);
    Real far = -1;
    for (std::int32_t q = facets_[f].outside; q >= 0; q = next_[q]) {
      const Real d = dist(f, static_cast<std::uint32_t>(q));
      if (d > far) {
        far = d;
        eye = static_cast<std::uint32_t>(q);
      }
    }
    std::size_t nc = 0;
    const Status s = insert(eye, f, true, &nc);
    if (!ok(s)) return s;
    for (std::size_t i = 0; i < nc; ++i) {
      HullFacet& h = facets_[created_[i]];
      if (h.outside >= 0 && !h.queued) {
        h.queued = true;
        pending_[npending++] = created_[i];
      }
    }
  }
  finish(params, true, out);
  return verify(false) ? Status::kOk : Status::kDegenerate;
}

Status HullBase::epsilon_once(Span<const Wrench> points, const HullParams& params,
                              HullResult* out) noexcept {
  fast_planes_ = true;
  const Status s0 = start(points, params, out);
  if (!ok(s0) || out->rank < kD) return s0;
  // Grow an inner hull by support points (Zheng 2013): take the facet nearest
  // the origin (most negative offset first: the origin is outside it); if some
  // point lies beyond it, that point's support extends the hull; otherwise the
  // facet's hyperplane supports the whole set and its offset is the answer.
  // Bounds on the way: the inner hull's nearest facet offset is a lower bound
  // of epsilon (the inner hull lies inside the hull), the support value along
  // any facet normal an upper bound.
  Real upper = std::numeric_limits<Real>::infinity();
  Wrench upper_dir = Wrench::Zero();
  auto support = [&](const Wrench& u) {
    Real h = -std::numeric_limits<Real>::max();
    for (std::size_t p = 0; p < n_; ++p) h = std::max(h, u.dot(pts_[p]));
    return h;
  };
  for (std::size_t k = 0; k < params.num_upper_hints && params.upper_hints != nullptr; ++k) {
    const Wrench& u = params.upper_hints[k];
    const Real len = u.norm();
    if (!(len > Real(0)) || !std::isfinite(len)) continue;
    const Wrench unit = u / len;
    const Real h = support(unit);
    if (h < upper) {
      upper = h;
      upper_dir = unit;
    }
  }
  bool early = false;
  for (std::size_t iter = 0; iter <= n_; ++iter) {
    std::uint32_t fmin = 0;
    Real bmin = std::numeric_limits<Real>::max();
    for (std::uint32_t f = 0; f < used_; ++f) {
      if (facets_[f].alive && facets_[f].b < bmin) {
        bmin = facets_[f].b;
        fmin = f;
      }
    }
    std::uint32_t best = 0;
    Real gap = -std::numeric_limits<Real>::max();
    for (std::size_t p = 0; p < n_; ++p) {
      const Real d = dist(fmin, static_cast<std::uint32_t>(p));
      if (d > gap) {
        gap = d;
        best = static_cast<std::uint32_t>(p);
      }
    }
    if (!(gap > tol_)) break;
    if (bmin + gap < upper) {
      upper = bmin + gap;
      for (int i = 0; i < kD; ++i) upper_dir(i) = facets_[fmin].n[i];
    }
    if (upper < params.stop_below) {
      const Real ct = params.closure_tolerance;
      const bool closure_known = bmin > ct || upper <= ct;
      const bool side_known = bmin >= params.decide_at || upper < params.decide_at;
      if (closure_known && side_known) {
        early = true;
        break;
      }
    }
    std::size_t nc = 0;
    const Status s = insert(best, fmin, false, &nc);
    if (!ok(s)) return s;
  }
  finish(params, false, out);
  out->epsilon_exact = !early;
  out->epsilon_upper = early ? std::max(Real(0), upper) : out->epsilon;
  if (out->force_closure && early) out->upper_direction = upper_dir;
  return verify(true) ? Status::kOk : Status::kDegenerate;
}

}  // namespace slicegrasp
