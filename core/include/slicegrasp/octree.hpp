// slicegrasp/octree.hpp — a static octree over caller-owned points.
//
// Why it exists: the slicing contact search asks, thousands of times per plan,
// "which points lie in this slab near the finger?". The octree answers with the
// leaves the slab crosses and then tests only their points.
//
// Storage: a fixed pool of nodes and one permutation of point indices, both
// inside the Octree<kMaxPoints, kMaxNodes> object (put it in static storage or on
// a big enough stack). The points themselves are never copied: nodes hold index
// ranges [begin, begin+count) into the permutation, which is in Morton order, so
// a node's points are contiguous (unibn/nanoflann style, without their heap).
// The nodes and their slot ranges follow the full 30-bit codes; the order of
// the points inside a leaf is deterministic but not otherwise specified.
//
// Build: Morton codes (10 bits per axis over the cloud's bounding cube), an LSD
// radix sort, then a top-down split of the sorted codes. Below 65,536 points
// the sort orders the whole 30-bit codes (three passes); from 65,536 on only
// their upper 22 bits (two passes), and a node at depth 7 or deeper that
// splits partitions its own slots by its digit first. O(n) time plus
// O(nodes) for the tight node boxes. A node becomes a leaf when it holds at
// most `bucket_size` points, when its cell edge would fall below
// `min_extent`, or at depth kOctreeMaxDepth; so all-identical points make one
// leaf, never a loop. build() uses about 4.5 KiB of stack below 65,536 points
// (a 4 KiB radix histogram) and 8.5 KiB from 65,536 on (8 KiB), and recurses
// at most kOctreeMaxDepth levels.
//
// Queries read the points through the PointSet given to build() and write into
// caller buffers, in slot order (so in no specified order within a leaf). When
// a buffer is too small they write what fits (which points, then, is not
// specified either), set *count to the number written and return
// kCapacityExceeded. Every query is re-entrant (const, no hidden state); the
// traversal stack is bounded by 8 * kOctreeMaxDepth entries on the call stack.
#pragma once

#include <array>

#include "slicegrasp/config.hpp"
#include "slicegrasp/types.hpp"

namespace slicegrasp {

/// One node: 64 bytes with double, 40 with float. Uninitialised until build()
/// writes it, so a static octree costs nothing at start-up.
struct OctreeNode {
  Aabb box;                   ///< tight bounds of the node's points, object frame
  PointIndex begin;           ///< first slot in the permutation
  PointIndex count;           ///< number of points below this node
  NodeIndex first_child;      ///< children are contiguous: [first_child, first_child+num_children)
  std::uint8_t num_children;  ///< 0 for a leaf
  std::uint8_t depth;
};

/// An oriented box around a node's points (object frame, m): the points lie
/// in centre + sum_k t_k axis[k] with |t_k| <= 1 (axis[k] = half-extent times
/// a unit axis of the points' principal frame). For a patch of a curved
/// surface it is far thinner than the node's axis-aligned box, which is what
/// the slicing search's bounds need. `oriented` is false when the oriented box
/// is not clearly smaller (volume above a quarter of the axis-aligned box's): the
/// search then uses the axis-aligned box. 104 bytes with double.
struct NodeFrame {
  Vec3 centre;
  Vec3 axis[3];
  bool oriented;
};

/// Build parameters.
struct OctreeParams {
  std::uint32_t bucket_size = 16;  ///< a node with <= this many points is a leaf; >= 1
  Real min_extent = Real(0);       ///< m; no cell edge below this (0: only the depth limit)
};

/// Counters a caller can print; never reset by queries.
struct OctreeStats {
  std::size_t nodes = 0;
  std::size_t leaves = 0;
  int max_depth = 0;
};

/// The algorithms, over storage the derived class owns (ETL's ivector pattern):
/// functions that take an octree take `const OctreeBase&` and are not templated
/// on the capacities.
class OctreeBase {
 public:
  OctreeBase(const OctreeBase&) = delete;
  OctreeBase& operator=(const OctreeBase&) = delete;

  /// Builds over `points` (which must outlive the octree and stay unchanged).
  /// Errors: kInvalidArgument (bad view or params, non-finite coordinate),
  /// kEmptyInput (no points), kCapacityExceeded (more points than kMaxPoints or
  /// more nodes than kMaxNodes; the octree is then empty). O(n).
  Status build(const PointSet& points, const OctreeParams& params = {}) noexcept;

  /// True after a successful build().
  bool built() const noexcept { return num_nodes_ > 0; }

  /// Computes every node's NodeFrame (principal axes of its points, closed
  /// form for 3x3, and the extents along them). Optional: the slicing search
  /// uses the frames when they exist and gives the same answers without them;
  /// plan() calls it. O(n * depth); no heap. Valid until the next build().
  /// Errors: kEmptyInput when not built.
  Status compute_frames() noexcept;
  bool has_frames() const noexcept { return frames_valid_; }
  /// The frame of node i; only after compute_frames().
  const NodeFrame& frame(NodeIndex i) const noexcept { return frames_[i]; }
  const PointSet& points() const noexcept { return points_; }
  const OctreeStats& stats() const noexcept { return stats_; }
  std::size_t num_nodes() const noexcept { return num_nodes_; }
  const OctreeNode& node(NodeIndex i) const noexcept { return nodes_[i]; }
  /// The permutation: slot s holds a point index; a node owns slots
  /// [begin, begin + count). Within a leaf the order is not specified.
  PointIndex slot(PointIndex s) const noexcept { return perm_[s]; }
  std::size_t capacity_points() const noexcept { return max_points_; }
  std::size_t capacity_nodes() const noexcept { return max_nodes_; }

  /// (a) Leaves whose box intersects `slab` (and `clip`, when not null).
  /// (a), (b): kInvalidArgument for a slab whose normal is not unit length
  /// (|n|^2 within 1e-4 of 1) or not finite, or whose offset or half_thickness
  /// is not finite, or half_thickness < 0, and for a `clip` with a NaN bound
  /// (infinite bounds are allowed; lo > hi on an axis is an empty box);
  /// kEmptyInput when not built; kCapacityExceeded when `out` is full (exactly
  /// out.size written).
  Status slab_leaves(const Slab& slab, const Aabb* clip, Span<NodeIndex> out,
                     std::size_t* count) const noexcept;
  /// (b) Points exactly inside `slab` (and inside `clip`, when not null).
  Status slab_points(const Slab& slab, const Aabb* clip, Span<PointIndex> out,
                     std::size_t* count) const noexcept;
  /// (c) Points inside the closed box. Errors as for (a) and (b): a box with a
  /// NaN bound, not built, `out` full.
  Status box_points(const Aabb& box, Span<PointIndex> out, std::size_t* count) const noexcept;
  /// (d) The k nearest points to q, nearest first, with squared distances
  /// (dist2 may be empty). k = min(out.size, number of points); k <= kMaxKnn
  /// else kInvalidArgument. Ties are broken by smaller point index. When the
  /// squared distance to one of the k overflows (points about 1e154 m away in
  /// double, 1e19 m in float) the answer would be arbitrary: kInvalidArgument,
  /// nothing written; so is a non-finite q.
  Status knn(const Vec3& q, Span<PointIndex> out, Span<Real> dist2,
             std::size_t* count) const noexcept;

 protected:
  // work and scratch: 2 * max_points entries each, 8-byte aligned. work holds
  // the permutation, and the sorted Morton codes during build; the radix sort
  // moves packed 64-bit (code, index) keys between the two before.
  OctreeBase(OctreeNode* nodes, NodeFrame* frames, std::size_t max_nodes, PointIndex* work,
             std::uint32_t* scratch, std::size_t max_points) noexcept
      : nodes_(nodes), frames_(frames), max_nodes_(max_nodes), perm_(work),
        codes_(work + max_points), scratch_(scratch), max_points_(max_points) {}
  ~OctreeBase() = default;

 private:
  template <typename Visit>
  Status collect(const Slab* slab, const Aabb* clip, Visit&& visit) const noexcept;

  OctreeNode* nodes_;
  NodeFrame* frames_;
  std::size_t max_nodes_;
  PointIndex* perm_;            // work[0, max_points)
  std::uint32_t* codes_;        // work[max_points, 2 max_points): sorted Morton codes during build
  std::uint32_t* scratch_;      // the radix sort's second buffer
  std::size_t max_points_;
  std::size_t num_nodes_ = 0;
  PointSet points_{};
  OctreeStats stats_{};
  bool frames_valid_ = false;
};

namespace detail {
/// The arrays of an Octree; a base class so they exist before OctreeBase is
/// constructed with pointers to them. Index arrays are left uninitialised
/// (build() writes them before any read), so a static octree costs no
/// start-up time beyond constructing its nodes.
template <std::size_t MaxPoints, std::size_t MaxNodes>
struct OctreeStorage {
  std::array<OctreeNode, MaxNodes> nodes;
  std::array<NodeFrame, MaxNodes> frames;
  // The permutation, and the sorted Morton codes during build; the radix
  // sort's packed (code, index) keys move between the two before.
  alignas(8) std::array<PointIndex, 2 * MaxPoints> work;
  alignas(8) std::array<std::uint32_t, 2 * MaxPoints> scratch;
};
}  // namespace detail

/// An octree with its storage. Memory: kBytesPerPoint * MaxPoints +
/// kBytesPerNode * MaxNodes (node and frame; static_asserted below). A surface
/// cloud with bucket 16 needs about MaxPoints / 6 nodes; MaxNodes >= 1.
template <std::size_t MaxPoints, std::size_t MaxNodes>
class Octree final : private detail::OctreeStorage<MaxPoints, MaxNodes>, public OctreeBase {
  static_assert(MaxPoints >= 1 && MaxPoints <= 0xFFFFFFFFu, "MaxPoints: 1..2^32-1");
  static_assert(MaxNodes >= 1 && MaxNodes <= 0xFFFFFFFFu, "MaxNodes: 1..2^32-1");
  using Storage = detail::OctreeStorage<MaxPoints, MaxNodes>;

 public:
  /// Bytes of storage per point of capacity: 16 = the permutation (4), the
  /// Morton codes (4) and a build scratch (8): the radix sort moves packed
  /// 64-bit (code, index) keys between the first two and the scratch.
  static constexpr std::size_t kBytesPerPoint = sizeof(PointIndex) * 2 + sizeof(std::uint32_t) * 2;
  static_assert(kBytesPerPoint == 16, "documented: 16 bytes per point");
  /// Bytes per node of capacity: the node (64 with double) and its frame (104).
  static constexpr std::size_t kBytesPerNode = sizeof(OctreeNode) + sizeof(NodeFrame);
  static constexpr std::size_t kBytes = kBytesPerPoint * MaxPoints + kBytesPerNode * MaxNodes;

  Octree() noexcept
      : OctreeBase(Storage::nodes.data(), Storage::frames.data(), MaxNodes, Storage::work.data(),
                   Storage::scratch.data(), MaxPoints) {}
};

static_assert(sizeof(OctreeNode) <= 64, "node budget: 64 bytes");
static_assert(sizeof(Octree<1000, 100>) <= Octree<1000, 100>::kBytes + 128,
              "Octree storage must match its documented budget");

}  // namespace slicegrasp
