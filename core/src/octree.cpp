// octree.cpp — build (Morton codes + radix sort + top-down split) and queries.
#include "slicegrasp/octree.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

#include "scatter.hpp"

namespace slicegrasp {
namespace {

constexpr int kBitsPerAxis = kOctreeMaxDepth;  // 10
constexpr std::uint32_t kCells = 1u << kBitsPerAxis;
constexpr std::size_t kStackSize = 8 * kOctreeMaxDepth + 1;
// Leaf boxes: how many points ahead the build prefetches (a hint; no effect on results).
constexpr PointIndex kPrefetchAhead = 8;
// Child ranges of a node with at most this many points are found by a linear
// scan of its sorted codes rather than by bisection (measured faster below ~200).
constexpr PointIndex kScanRange = 192;
// compute_frames(): an inner node with at most this many points takes its
// extents from the points (a second read of them per level) instead of from
// its children's boxes. Across a curved patch the union of the children's
// tilted boxes is several times thicker than the points, and the slicing
// search's bounds pay for that; above a few hundred points (the top levels)
// the tighter extents measured no gain (10k sphere: the same node visits at
// 256, 512 and 2048).
constexpr PointIndex kExactExtents = 256;

// Spreads the low 10 bits of v so that bit i lands at bit 3i.
constexpr std::uint32_t spread3_bits(std::uint32_t v) noexcept {
  v &= 0x3FFu;
  v = (v | (v << 16)) & 0x030000FFu;
  v = (v | (v << 8)) & 0x0300F00Fu;
  v = (v | (v << 4)) & 0x030C30C3u;
  v = (v | (v << 2)) & 0x09249249u;
  return v;
}

// The same as a 4 KiB table in flash/rodata: one load instead of 12 operations.
struct SpreadTable {
  std::uint32_t v[kCells];
  constexpr SpreadTable() noexcept : v() {
    for (std::uint32_t i = 0; i < kCells; ++i) v[i] = spread3_bits(i);
  }
};
constexpr SpreadTable kSpread{};

inline std::uint32_t spread3(std::uint32_t v) noexcept { return kSpread.v[v]; }

// Cell of a coordinate. build() calls it only with a finite extent and a
// finite inv_edge, and every v - lo of a point lies in [0, edge], so the
// product lies in [0, kCells + 1) and the cast is defined: at most kCells
// when inv_edge is a normal number, an ulp or two above it when inv_edge is
// subnormal (an extent above half the largest Real). kCells comes only at (or
// a rounding away from) the far end of the longest axis and takes the top
// cell: c >> kBitsPerAxis is 1 there, 0 elsewhere. Integer arithmetic instead
// of a clamp in Real: GCC turns std::min(std::max(0, q), kCells - 1) into two
// branches per coordinate, on q <= 0 and on q > kCells - 1, which a box's
// faces mispredict (a face at lo gives 0, the longest axis's far face kCells,
// at random from point to point): the 100k box built in 2.09 ms against the
// sphere's 1.34, and in 1.13 ms with this (one process, best of 30 alternated
// builds).
inline std::uint32_t quantize(Real v, Real lo, Real inv_edge) noexcept {
  const std::uint32_t c = static_cast<std::uint32_t>((v - lo) * inv_edge * Real(kCells));
  return c - (c >> kBitsPerAxis);
}

// A (Morton code, point index) pair as one 64-bit key, code in the high
// half. One of the sort's buffers is the octree's permutation-and-codes array
// (32-bit elements), so its packed view may alias them.
typedef std::uint64_t __attribute__((__may_alias__)) PackedKey;

// The radix sort. Below kWideSortPoints it sorts the 30-bit codes fully, in
// three 10-bit passes with a 4 KiB histogram (what a Cortex-M's stack
// affords). From kWideSortPoints on it sorts code bits [kWideLowBits, 30) only,
// in two 11-bit passes with an 8 KiB histogram: the third pass over the low
// bits cost about 200 us of a 2.3 ms build at 100k points, and only nodes at
// depth kWideLowDepth or deeper split on them (none in the benchmark's
// 100k-point sphere and box with bucket 16, whose leaves end by depth 7; a
// thin box's leaves reach depth 8). Such a node partitions its own slots by its
// digit (Builder::partition) instead.
constexpr std::size_t kWideSortPoints = 65536;
constexpr int kWideLowBits = 8;
// A node at depth d splits on code bits [27 - 3d, 30 - 3d).
constexpr int kWideLowDepth = (27 - kWideLowBits) / 3 + 1;  // 7

// The sort's last pass when it reads the scratch: each key's digit at code bit
// kShift takes its slot from the running offsets h[], and the key lands
// unpacked in perm and codes. Apart from radix_sort() so that a 32-bit core
// keeps the two output pointers in registers (inside it they were reloaded
// from the stack for every key).
template <int kBits, int kShift>
__attribute__((noinline)) void scatter_unpacked(const PackedKey* a, std::size_t n,
                                                std::uint32_t* h, PointIndex* perm,
                                                std::uint32_t* codes) noexcept {
  constexpr std::uint32_t kMask = (1u << kBits) - 1u;
  for (std::size_t i = 0; i < n; ++i) {
    const PackedKey k = a[i];
    const std::uint32_t c = static_cast<std::uint32_t>(k >> 32);
    const std::uint32_t o = h[(c >> kShift) & kMask]++;
    perm[o] = static_cast<PointIndex>(k);
    codes[o] = c;
  }
}

// Stable LSD radix sort of packed keys by code bits [kFrom, kFrom + kPasses *
// kBits) between the buffers `a` (the input) and `b`, one of which is
// `scratch` and the other the packed view of perm[] and codes[]; the result
// ends unpacked in perm and codes. One key per element moves as a unit: one
// write stream per bucket instead of two (keys and values apart took 1.2-1.5x
// as long at 100k points). The last pass is the exception: when it reads the
// scratch, it scatters straight into perm and codes, which saves a pass over
// the keys (callgrind: 19.4 -> 18.6 M instructions per 100k build, 2.15 ->
// 2.04 M at 10k; builds alternated in one process, best of 100: 10k 8-11 %
// faster, 100k sphere 5-6 %, 100k box the same, 1M 5-9 %; the Cortex-M7 plan,
// with the digit from the code word alone, 31,685,920 -> 31,622,080). Each
// pass counts its own digit into one histogram on the stack (counting all
// digits at once took 12 KiB of a Cortex-M's stack). A digit that is the same
// for every key is skipped (in practice only when all points are identical:
// every digit holds bits of all three axes, and the longest axis spans cells 0
// to 1023); the keys are then unpacked from wherever they are. Not inlined,
// so that only the variant that runs takes its stack.
template <int kBits, int kPasses, int kFrom>
__attribute__((noinline)) void radix_sort(PackedKey* a, PackedKey* b, const PackedKey* scratch,
                                          std::size_t n, PointIndex* perm,
                                          std::uint32_t* codes) noexcept {
  constexpr std::uint32_t kRadix = 1u << kBits;
  // The digit at code bit `shift`: one 64-bit shift on a 64-bit core; a
  // 32-bit core shifts the key's high (code) word alone instead of a pair
  // (the same value).
  auto digit = [](PackedKey k, int shift) {
    if (sizeof(void*) >= 8) return static_cast<std::uint32_t>(k >> (32 + shift)) & (kRadix - 1u);
    return (static_cast<std::uint32_t>(k >> 32) >> shift) & (kRadix - 1u);
  };
  std::uint32_t h[kRadix];
  for (int pass = 0; pass < kPasses; ++pass) {
    const int shift = kFrom + pass * kBits;
    std::fill(h, h + kRadix, 0u);
    for (std::size_t i = 0; i < n; ++i) ++h[digit(a[i], shift)];
    if (h[digit(a[0], shift)] == n) continue;  // stable no-op pass
    std::uint32_t sum = 0;
    for (std::uint32_t d = 0; d < kRadix; ++d) {
      const std::uint32_t c = h[d];
      h[d] = sum;
      sum += c;
    }
    if (pass == kPasses - 1 && a == scratch) {
      scatter_unpacked<kBits, kFrom + (kPasses - 1) * kBits>(a, n, h, perm, codes);
      return;
    }
    for (std::size_t i = 0; i < n; ++i) {
      const PackedKey k = a[i];
      b[h[digit(k, shift)]++] = k;
    }
    std::swap(a, b);
  }
  // Passes were skipped. Keys that end in the packed view of perm and codes
  // go to the scratch first: the unpack would overwrite them as it reads.
  if (a != scratch) {
    std::copy(a, a + n, b);
    a = b;
  }
  for (std::size_t i = 0; i < n; ++i) {
    perm[i] = static_cast<PointIndex>(a[i]);
    codes[i] = static_cast<std::uint32_t>(a[i] >> 32);
  }
}

Real box_dist2(const Aabb& b, const Vec3& q) noexcept {
  const Vec3 d = (b.lo - q).cwiseMax(q - b.hi).cwiseMax(Vec3::Zero());
  return d.squaredNorm();
}

// -1: box outside slab; 0: crosses; 1: fully inside.
int classify(const Slab& s, const Aabb& b) noexcept {
  const Vec3 c = (b.lo + b.hi) * Real(0.5);
  const Vec3 e = (b.hi - b.lo) * Real(0.5);
  const Real d = std::abs(s.normal.dot(c) - s.offset);
  const Real r = s.normal.cwiseAbs().dot(e);
  if (d > s.half_thickness + r) return -1;
  return d + r <= s.half_thickness ? 1 : 0;
}

bool box_inside(const Aabb& inner, const Aabb& outer) noexcept {
  return (inner.lo.array() >= outer.lo.array()).all() && (inner.hi.array() <= outer.hi.array()).all();
}

struct Builder {
  OctreeNode* nodes;
  std::size_t max_nodes;
  std::size_t used;
  std::uint32_t* codes;
  PointIndex* perm;
  PackedKey* tmp;  // the sort's scratch, free once the keys are unpacked: partition()'s buffer
  const PointSet* pts;
  std::uint32_t bucket;
  PointIndex num_points;
  int depth_limit;
  int low_depth;  // from this depth a split partitions its slots (the sort left its bits)
  OctreeStats* stats;

  // True when every code in [b, e) is the same (all points in one finest
  // cell: a leaf whatever its count). The slots are ordered by the code bits
  // above the node's digit, so the first and the last differ unless those
  // bits agree throughout; the bits below need a look at every slot.
  bool same_cell(PointIndex b, PointIndex e) const noexcept {
    const std::uint32_t c = codes[b];
    if (codes[e - 1] != c) return false;
    for (PointIndex s = b + 1; s + 1 < e; ++s) {
      if (codes[s] != c) return false;
    }
    return true;
  }

  // A node at depth >= low_depth: a stable counting sort of slots [b, e) by
  // the 3-bit digit at `shift` (through tmp). The non-empty buckets are the
  // children, in digit order as the scan below finds them; their slots come
  // out ordered by the digits down to this one, then as they came in.
  int partition(PointIndex b, PointIndex e, int shift, PointIndex* child_begin) noexcept {
    PointIndex cnt[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    for (PointIndex s = b; s < e; ++s) {
      tmp[s - b] = (static_cast<std::uint64_t>(codes[s]) << 32) | perm[s];
      ++cnt[(codes[s] >> shift) & 7u];
    }
    PointIndex at[8];
    PointIndex sum = b;
    int nc = 0;
    for (int d = 0; d < 8; ++d) {
      at[d] = sum;
      if (cnt[d] > 0) child_begin[nc++] = sum;
      sum += cnt[d];
    }
    for (PointIndex k = 0; k < e - b; ++k) {
      const std::uint32_t c = static_cast<std::uint32_t>(tmp[k] >> 32);
      const PointIndex o = at[(c >> shift) & 7u]++;
      codes[o] = c;
      perm[o] = static_cast<PointIndex>(tmp[k]);
      // The children's leaves read these points next, and the leaf-box loop's
      // own prefetch, ahead of the slots, reaches into ranges that are not
      // partitioned yet (the wrong points): fetch them now (1M-point sphere:
      // 47.0 -> 43.2 ms, best of 10).
      __builtin_prefetch(pts->xyz + static_cast<std::size_t>(perm[o]) * pts->stride);
    }
    return nc;
  }

  // Fills nodes[ni] (range already set) and its subtree. false on pool exhaustion.
  bool split(NodeIndex ni, int depth) noexcept {
    OctreeNode& nd = nodes[ni];
    nd.depth = static_cast<std::uint8_t>(depth);
    if (depth > stats->max_depth) stats->max_depth = depth;
    const PointIndex b = nd.begin;
    const PointIndex e = nd.begin + nd.count;
    if (nd.count <= bucket || depth >= depth_limit || same_cell(b, e)) {
      Aabb box;
      box.lo = box.hi = pts->point(perm[b]);
      for (PointIndex s = b + 1; s < e; ++s) {
        // Points are read in Morton order, at random in memory: fetch ahead,
        // into the next leaves too (leaves are split in slot order).
        if (s + kPrefetchAhead < num_points) {
          __builtin_prefetch(pts->xyz + static_cast<std::size_t>(perm[s + kPrefetchAhead]) * pts->stride);
        }
        const auto p = pts->point(perm[s]);
        box.lo = box.lo.cwiseMin(p);
        box.hi = box.hi.cwiseMax(p);
      }
      nd.box = box;
      nd.num_children = 0;
      ++stats->leaves;
      return true;
    }
    const int shift = 3 * (kOctreeMaxDepth - 1 - depth);
    PointIndex child_begin[9];
    int nc = 0;
    if (depth >= low_depth) {
      nc = partition(b, e, shift, child_begin);
    } else {
      PointIndex s = b;
      while (s < e) {
        // Codes are sorted down to this node's digit at least and share the
        // parent's prefix, so the child of slot s ends at the first code whose
        // (prefix, digit) exceeds that of codes[s].
        // A short range is scanned (sequential reads), a long one bisected.
        const std::uint32_t bound = (codes[s] >> shift) + 1u;
        child_begin[nc++] = s;
        if (e - s <= kScanRange) {
          PointIndex t = s + 1;
          while (t < e && (codes[t] >> shift) < bound) ++t;
          s = t;
        } else {
          const std::uint32_t* it = std::lower_bound(
              codes + s, codes + e, bound,
              [shift](std::uint32_t c, std::uint32_t v) { return (c >> shift) < v; });
          s = static_cast<PointIndex>(it - codes);
        }
      }
    }
    child_begin[nc] = e;
    if (used + static_cast<std::size_t>(nc) > max_nodes) return false;
    const NodeIndex first = static_cast<NodeIndex>(used);
    used += static_cast<std::size_t>(nc);
    nodes[ni].first_child = first;
    nodes[ni].num_children = static_cast<std::uint8_t>(nc);
    for (int c = 0; c < nc; ++c) {
      OctreeNode& ch = nodes[first + static_cast<NodeIndex>(c)];
      ch.first_child = 0;
      ch.num_children = 0;
      ch.begin = child_begin[c];
      ch.count = child_begin[c + 1] - child_begin[c];
    }
    Aabb box;
    box.lo = Vec3::Constant(std::numeric_limits<Real>::max());
    box.hi = Vec3::Constant(std::numeric_limits<Real>::lowest());
    for (int c = 0; c < nc; ++c) {
      const NodeIndex ci = first + static_cast<NodeIndex>(c);
      if (!split(ci, depth + 1)) return false;
      box.lo = box.lo.cwiseMin(nodes[ci].box.lo);
      box.hi = box.hi.cwiseMax(nodes[ci].box.hi);
    }
    nodes[ni].box = box;
    return true;
  }
};

}  // namespace

Status OctreeBase::build(const PointSet& points, const OctreeParams& params) noexcept {
  num_nodes_ = 0;
  frames_valid_ = false;
  stats_ = OctreeStats{};
  points_ = PointSet{};
  const Status v = points.validate();
  if (!ok(v)) return v;
  if (params.bucket_size < 1 || !(params.min_extent >= Real(0)) ||
      !std::isfinite(params.min_extent)) {
    return Status::kInvalidArgument;
  }
  const std::size_t n = points.count;
  if (n == 0) return Status::kEmptyInput;
  if (n > max_points_) return Status::kCapacityExceeded;
  if (max_nodes_ < 1) return Status::kCapacityExceeded;

  Vec3 lo = points.point(0);
  Vec3 hi = lo;
  for (std::size_t i = 0; i < n; ++i) {
    const auto p = points.point(i);
    if (!p.allFinite()) return Status::kInvalidArgument;
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Real edge = (hi - lo).maxCoeff();
  const Real inv_edge = edge > Real(0) ? Real(1) / edge : Real(0);

  // The sort's last pass reads the scratch and writes the permutation and the
  // sorted codes (the permutation-and-codes array, 8-byte aligned, 2 entries
  // per point of capacity, whose packed view is the sort's other buffer), so
  // the keys start where that pass, the third or the second, finds them in
  // the scratch: three passes start in the scratch, two in the array.
  PackedKey* const work = static_cast<PackedKey*>(static_cast<void*>(perm_));
  PackedKey* const tmp = static_cast<PackedKey*>(static_cast<void*>(scratch_));
  const bool wide = n >= kWideSortPoints;
  PackedKey* const keys = wide ? work : tmp;
  auto key = [](std::uint32_t code, std::size_t i) {
    return (static_cast<std::uint64_t>(code) << 32) | static_cast<std::uint64_t>(i);
  };
  if (std::isfinite(edge) && std::isfinite(inv_edge)) {
    for (std::size_t i = 0; i < n; ++i) {
      const auto p = points.point(i);
      keys[i] = key(spread3(quantize(p.x(), lo.x(), inv_edge)) |
                        (spread3(quantize(p.y(), lo.y(), inv_edge)) << 1) |
                        (spread3(quantize(p.z(), lo.z(), inv_edge)) << 2),
                    i);
    }
  } else {
    // No usable cell size: an extent beyond the largest finite Real (points
    // at -1e308 and +1e308 in double), or one whose inverse overflows (under
    // about 5.6e-309 in double, 2.9e-39 in float). Every point takes cell 0: the tree is
    // one leaf, whatever its count, and the queries stay exact.
    for (std::size_t i = 0; i < n; ++i) keys[i] = key(0u, i);
  }
  if (wide) {
    radix_sort<11, 2, kWideLowBits>(work, tmp, tmp, n, perm_, codes_);
  } else {
    radix_sort<10, 3, 0>(tmp, work, tmp, n, perm_, codes_);
  }

  // Depth limit from min_extent: the cell edge at depth d is edge / 2^d.
  int depth_limit = kOctreeMaxDepth;
  if (params.min_extent > Real(0) && edge > Real(0)) {
    depth_limit = 0;
    Real cell = edge;
    while (depth_limit < kOctreeMaxDepth && cell * Real(0.5) >= params.min_extent) {
      cell *= Real(0.5);
      ++depth_limit;
    }
  }

  points_ = points;
  nodes_[0].first_child = 0;
  nodes_[0].num_children = 0;
  nodes_[0].begin = 0;
  nodes_[0].count = static_cast<PointIndex>(n);
  Builder bld{nodes_, max_nodes_, 1, codes_, perm_, tmp, &points_, params.bucket_size,
              static_cast<PointIndex>(n), depth_limit, wide ? kWideLowDepth : kOctreeMaxDepth,
              &stats_};
  if (!bld.split(0, 0)) {
    points_ = PointSet{};
    stats_ = OctreeStats{};
    return Status::kCapacityExceeded;
  }
  num_nodes_ = bld.used;
  stats_.nodes = num_nodes_;
  return Status::kOk;
}

template <typename Visit>
Status OctreeBase::collect(const Slab* slab, const Aabb* clip, Visit&& visit) const noexcept {
  if (!built()) return Status::kEmptyInput;
  // A slab of NaN or negative thickness held nothing and a zero normal held
  // everything, both reported as kOk: bad queries are errors.
  if (slab != nullptr &&
      (!slab->normal.allFinite() || !(std::abs(slab->normal.squaredNorm() - Real(1)) <= Real(1e-4)) ||
       !std::isfinite(slab->offset) || !(slab->half_thickness >= Real(0)) || !std::isfinite(slab->half_thickness))) {
    return Status::kInvalidArgument;
  }
  // A box with a NaN bound held nothing, reported as kOk (infinite bounds are
  // an unbounded box, and lo > hi an empty one: both are answers).
  if (clip != nullptr && (clip->lo.hasNaN() || clip->hi.hasNaN())) return Status::kInvalidArgument;
  NodeIndex stack[kStackSize];
  std::size_t top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const OctreeNode& nd = nodes_[stack[--top]];
    bool inside = true;
    if (clip != nullptr) {
      if (!nd.box.intersects(*clip)) continue;
      inside = box_inside(nd.box, *clip);
    }
    if (slab != nullptr) {
      const int c = classify(*slab, nd.box);
      if (c < 0) continue;
      inside = inside && c > 0;
    }
    if (nd.num_children == 0) {
      if (!visit(nd, inside)) return Status::kCapacityExceeded;
      continue;
    }
    for (int c = nd.num_children - 1; c >= 0; --c) {
      stack[top++] = nd.first_child + static_cast<NodeIndex>(c);
    }
  }
  return Status::kOk;
}

Status OctreeBase::slab_leaves(const Slab& slab, const Aabb* clip, Span<NodeIndex> out,
                               std::size_t* count) const noexcept {
  std::size_t k = 0;
  if (count != nullptr) *count = 0;
  const Status s = collect(&slab, clip, [&](const OctreeNode& nd, bool) {
    if (k >= out.size) return false;
    out[k++] = static_cast<NodeIndex>(&nd - nodes_);
    return true;
  });
  if (count != nullptr) *count = k;
  return s;
}

Status OctreeBase::slab_points(const Slab& slab, const Aabb* clip, Span<PointIndex> out,
                               std::size_t* count) const noexcept {
  std::size_t k = 0;
  if (count != nullptr) *count = 0;
  const Status s = collect(&slab, clip, [&](const OctreeNode& nd, bool inside) {
    const PointIndex e = nd.begin + nd.count;
    for (PointIndex sl = nd.begin; sl < e; ++sl) {
      const PointIndex i = perm_[sl];
      if (!inside) {
        const Vec3 p = points_.point(i);
        if (!slab.contains(p) || (clip != nullptr && !clip->contains(p))) continue;
      }
      if (k >= out.size) return false;
      out[k++] = i;
    }
    return true;
  });
  if (count != nullptr) *count = k;
  return s;
}

Status OctreeBase::box_points(const Aabb& box, Span<PointIndex> out,
                              std::size_t* count) const noexcept {
  std::size_t k = 0;
  if (count != nullptr) *count = 0;
  const Status s = collect(nullptr, &box, [&](const OctreeNode& nd, bool inside) {
    const PointIndex e = nd.begin + nd.count;
    for (PointIndex sl = nd.begin; sl < e; ++sl) {
      const PointIndex i = perm_[sl];
      if (!inside && !box.contains(points_.point(i))) continue;
      if (k >= out.size) return false;
      out[k++] = i;
    }
    return true;
  });
  if (count != nullptr) *count = k;
  return s;
}

Status OctreeBase::knn(const Vec3& q, Span<PointIndex> out, Span<Real> dist2,
                       std::size_t* count) const noexcept {
  if (count != nullptr) *count = 0;
  if (!built()) return Status::kEmptyInput;
  if (out.size > kMaxKnn || (!dist2.empty() && dist2.size < out.size)) {
    return Status::kInvalidArgument;
  }
  if (!q.allFinite()) return Status::kInvalidArgument;
  const std::size_t k = std::min(out.size, points_.count);
  if (k == 0) return Status::kOk;

  // Sorted ascending by (d2, index); `best_d2[k-1]` is the pruning radius.
  Real best_d2[kMaxKnn];
  PointIndex best_i[kMaxKnn];
  std::size_t m = 0;
  auto worse = [](Real da, PointIndex ia, Real db, PointIndex ib) {
    return da > db || (da == db && ia > ib);
  };

  struct Entry {
    NodeIndex node;
    Real d2;
  };
  Entry stack[kStackSize];
  std::size_t top = 0;
  stack[top++] = Entry{0, box_dist2(nodes_[0].box, q)};
  while (top > 0) {
    const Entry en = stack[--top];
    if (m == k && en.d2 > best_d2[k - 1]) continue;
    const OctreeNode& nd = nodes_[en.node];
    if (nd.num_children == 0) {
      const PointIndex e = nd.begin + nd.count;
      for (PointIndex sl = nd.begin; sl < e; ++sl) {
        const PointIndex i = perm_[sl];
        const Real d2 = (points_.point(i) - q).squaredNorm();
        if (m == k && !worse(best_d2[k - 1], best_i[k - 1], d2, i)) continue;
        std::size_t pos = (m < k) ? m++ : k - 1;
        while (pos > 0 && worse(best_d2[pos - 1], best_i[pos - 1], d2, i)) {
          best_d2[pos] = best_d2[pos - 1];
          best_i[pos] = best_i[pos - 1];
          --pos;
        }
        best_d2[pos] = d2;
        best_i[pos] = i;
      }
      continue;
    }
    // Push children farthest first so the nearest is explored first.
    Entry ch[8];
    int nc = 0;
    for (int c = 0; c < nd.num_children; ++c) {
      const NodeIndex ci = nd.first_child + static_cast<NodeIndex>(c);
      const Entry e{ci, box_dist2(nodes_[ci].box, q)};
      int pos = nc++;
      while (pos > 0 && ch[pos - 1].d2 < e.d2) {
        ch[pos] = ch[pos - 1];
        --pos;
      }
      ch[pos] = e;
    }
    for (int c = 0; c < nc; ++c) {
      if (m == k && ch[c].d2 > best_d2[k - 1]) continue;
      stack[top++] = ch[c];
    }
  }
  // A squared distance that overflowed ties with every other at inf, and ties
  // go by index: the "nearest" would be arbitrary (a query at 1e200 m). With
  // the k-th finite, every answer is exact (a box's distance is at most its points').
  if (m > 0 && !std::isfinite(best_d2[m - 1])) return Status::kInvalidArgument;
  for (std::size_t j = 0; j < m; ++j) {
    out[j] = best_i[j];
    if (!dist2.empty()) dist2[j] = best_d2[j];
  }
  if (count != nullptr) *count = m;
  return Status::kOk;
}

namespace {

// Principal axes of a symmetric 3x3 matrix (largest variance first), made
// exactly orthonormal; the coordinate axes when the closed form degenerates.
void principal_axes(const Mat3& cov, Vec3 axes[3]) noexcept {
  Eigen::SelfAdjointEigenSolver<Mat3> es;
  es.computeDirect(cov);
  Vec3 u = es.eigenvectors().col(2), v = es.eigenvectors().col(1);
  bool good = u.allFinite() && v.allFinite() && u.norm() > Real(0.5);
  if (good) {
    u.normalize();
    v -= v.dot(u) * u;
    good = v.norm() > Real(0.5);
    if (good) v.normalize();
  }
  if (!good) {
    u = Vec3::UnitX();
    v = Vec3::UnitY();
  }
  axes[0] = u;
  axes[1] = v;
  axes[2] = u.cross(v);
}

}  // namespace

Status OctreeBase::compute_frames() noexcept {
  frames_valid_ = false;
  if (!built()) return Status::kEmptyInput;
  constexpr Real kEps = std::numeric_limits<Real>::epsilon();
  // Children have larger indices than their parent, so a backward sweep
  // finishes every child before its parent. A leaf's frame comes from its
  // points; an inner node's axes from its children's centres and shapes. Its
  // extents come from its points when it has at most kExactExtents of them,
  // else from its children's frame corners, which hold all its points.
  for (std::size_t ii = num_nodes_; ii-- > 0;) {
    const OctreeNode& nd = nodes_[ii];
    NodeFrame& fr = frames_[ii];
    const Vec3 origin = (nd.box.lo + nd.box.hi) * Real(0.5);  // keeps the sums small
    Mat3 cov = Mat3::Zero();
    Vec3 axes[3];
    Real lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    // The ranges of the node's points along the axes.
    auto extents_from_points = [&]() {
      const PointIndex end = nd.begin + nd.count;
      for (PointIndex s = nd.begin; s < end; ++s) {
        const Vec3 d = points_.point(perm_[s]) - origin;
        for (int k = 0; k < 3; ++k) {
          const Real t = axes[k].dot(d);
          if (s == nd.begin || t < lo[k]) lo[k] = t;
          if (s == nd.begin || t > hi[k]) hi[k] = t;
        }
      }
    };
    if (nd.num_children == 0) {
      Vec3 mean;
      detail::mean_and_scatter(
          nd.count, [&](std::size_t k) { return points_.point(perm_[nd.begin + k]); }, origin,
          &mean, &cov);
      principal_axes(cov, axes);
      extents_from_points();
    } else {
      Vec3 mean = Vec3::Zero();
      for (int c = 0; c < nd.num_children; ++c) {
        const NodeIndex ci = nd.first_child + static_cast<NodeIndex>(c);
        mean += static_cast<Real>(nodes_[ci].count) * (frames_[ci].centre - origin);
      }
      mean /= static_cast<Real>(nd.count);
      for (int c = 0; c < nd.num_children; ++c) {
        const NodeIndex ci = nd.first_child + static_cast<NodeIndex>(c);
        const NodeFrame& cf = frames_[ci];
        const Real w = static_cast<Real>(nodes_[ci].count);
        const Vec3 d = cf.centre - origin - mean;
        cov.noalias() += w * d * d.transpose();
        for (int k = 0; k < 3; ++k) cov.noalias() += (w / Real(3)) * cf.axis[k] * cf.axis[k].transpose();
      }
      principal_axes(cov, axes);
      if (nd.count <= kExactExtents) {
        extents_from_points();
      } else {
        bool first = true;
        for (int c = 0; c < nd.num_children; ++c) {
          const NodeFrame& cf = frames_[nd.first_child + static_cast<NodeIndex>(c)];
          for (int k = 0; k < 3; ++k) {
            // Range of axes[k] over the child's box: centre +- the support.
            const Real m = axes[k].dot(cf.centre - origin);
            const Real e = std::abs(axes[k].dot(cf.axis[0])) + std::abs(axes[k].dot(cf.axis[1])) +
                           std::abs(axes[k].dot(cf.axis[2]));
            if (first || m - e < lo[k]) lo[k] = m - e;
            if (first || m + e > hi[k]) hi[k] = m + e;
          }
          first = false;
        }
      }
    }
    // Rounding slack: a few ulps of the node's size and position.
    const Real slack = Real(64) * kEps *
                       (origin.cwiseAbs().maxCoeff() + (nd.box.hi - nd.box.lo).cwiseAbs().maxCoeff());
    Vec3 centre = origin;
    Real obb_volume = 1, aabb_volume = 1;
    for (int k = 0; k < 3; ++k) {
      centre += axes[k] * ((lo[k] + hi[k]) * Real(0.5));
      const Real h = (hi[k] - lo[k]) * Real(0.5) + slack;
      fr.axis[k] = axes[k] * h;
      obb_volume *= Real(2) * h;
      aabb_volume *= nd.box.hi(k) - nd.box.lo(k) + Real(2) * slack;
    }
    fr.centre = centre;
    fr.oriented = obb_volume < Real(0.25) * aabb_volume;
  }
  frames_valid_ = true;
  return Status::kOk;
}

}  // namespace slicegrasp
