// test_octree.cpp — every octree query against brute force on seeded clouds.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "slicegrasp/octree.hpp"
#include "support/precision.hpp"
#include "support/seed.hpp"
#include "support/shapes.hpp"

using namespace slicegrasp;
using sgtest::Cloud;
using sgtest::Rng;

namespace {

using Tree = Octree<40000, 20000>;

std::vector<Cloud> clouds(Rng& rng) {
  std::vector<Cloud> v;
  for (std::size_t n : {1u, 7u, 100u, 3000u, 30000u}) v.push_back(sgtest::uniform_cube(rng, n, Real(0.1)));
  v.push_back(sgtest::fibonacci_sphere(20000, Real(0.05)));
  v.push_back(sgtest::box_surface(rng, 10000, Vec3(0.08, 0.02, 0.01)));
  Cloud same;  // all identical
  for (int i = 0; i < 500; ++i) same.add(Vec3(0.01, -0.02, 0.03));
  v.push_back(same);
  Cloud plane;  // all on z = 0.005
  for (int i = 0; i < 5000; ++i) plane.add(rng.in_box(Vec3(-0.1, -0.1, 0.005), Vec3(0.1, 0.1, 0.005)));
  v.push_back(plane);
  Cloud line;  // all on a line, with duplicates
  for (int i = 0; i < 2000; ++i) line.add(Vec3(Real(i % 700) * 1e-4, 0, 0));
  v.push_back(line);
  return v;
}

std::vector<PointIndex> sorted(std::vector<PointIndex> v) {
  std::sort(v.begin(), v.end());
  return v;
}

Slab random_slab(Rng& rng, const Cloud& c) {
  Slab s;
  s.normal = rng.unit();
  const Vec3 p = c.point(static_cast<std::size_t>(rng.uniform(0, Real(c.size()) - Real(1e-9))));
  s.offset = s.normal.dot(p) + rng.uniform(-0.01, 0.01);
  s.half_thickness = rng.uniform(0, 0.02);
  return s;
}

Aabb random_box(Rng& rng) {
  Aabb b;
  const Vec3 c = rng.in_box(Vec3::Constant(-0.1), Vec3::Constant(0.1));
  const Vec3 h = rng.in_box(Vec3::Zero(), Vec3::Constant(0.08));
  b.lo = c - h;
  b.hi = c + h;
  return b;
}

// The points of slab `s` (clipped to `clip` when given) and of `box`, from the
// tree, equal a scan of every point of `c`; returns the slab's points, sorted.
// `out` must hold c.size() indices.
std::vector<PointIndex> check_slab_and_box(const Tree& tree, const Cloud& c, const Slab& s, const Aabb* clip,
                                           const Aabb& box, std::vector<PointIndex>& out) {
  std::vector<PointIndex> want, want_box;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Vec3 p = c.point(i);
    if (std::abs(s.normal.dot(p) - s.offset) <= s.half_thickness && (clip == nullptr || clip->contains(p)))
      want.push_back(static_cast<PointIndex>(i));
    if (box.contains(p)) want_box.push_back(static_cast<PointIndex>(i));
  }
  std::size_t n = 0;
  REQUIRE(tree.slab_points(s, clip, Span<PointIndex>(out.data(), out.size()), &n) == Status::kOk);
  CHECK(sorted({out.begin(), out.begin() + static_cast<long>(n)}) == want);
  REQUIRE(tree.box_points(box, Span<PointIndex>(out.data(), out.size()), &n) == Status::kOk);
  CHECK(sorted({out.begin(), out.begin() + static_cast<long>(n)}) == want_box);
  return want;
}

// The k nearest neighbours of `x` from the tree equal a sorted scan of every
// point of `c`, indices and squared distances, ties broken by index.
void check_knn(const OctreeBase& tree, const Cloud& c, const Vec3& x, std::size_t k) {
  REQUIRE(k <= kMaxKnn);
  std::vector<std::pair<Real, PointIndex>> all;
  for (std::size_t i = 0; i < c.size(); ++i) all.emplace_back((c.point(i) - x).squaredNorm(), static_cast<PointIndex>(i));
  std::sort(all.begin(), all.end());
  PointIndex idx[kMaxKnn];
  Real d2[kMaxKnn];
  std::size_t n = 0;
  REQUIRE(tree.knn(x, Span<PointIndex>(idx, k), Span<Real>(d2, k), &n) == Status::kOk);
  REQUIRE(n == std::min(k, c.size()));
  for (std::size_t j = 0; j < n; ++j) {
    CHECK(idx[j] == all[j].second);
    CHECK(d2[j] == all[j].first);
  }
}

}  // namespace

TEST_CASE("octree: structure invariants on every distribution") {
  Rng rng(sgtest::g_seed);
  auto tree = std::make_unique<Tree>();
  for (const Cloud& c : clouds(rng)) {
    CAPTURE(c.size());
    REQUIRE(tree->build(c.view()) == Status::kOk);
    std::vector<int> seen(c.size(), 0);
    std::size_t leaves = 0;
    for (NodeIndex i = 0; i < tree->num_nodes(); ++i) {
      const OctreeNode& nd = tree->node(i);
      for (PointIndex s = nd.begin; s < nd.begin + nd.count; ++s) {
        REQUIRE(nd.box.contains(c.point(tree->slot(s))));
      }
      if (nd.num_children == 0) {
        ++leaves;
        for (PointIndex s = nd.begin; s < nd.begin + nd.count; ++s) ++seen[tree->slot(s)];
      } else {
        PointIndex sum = 0, at = nd.begin;
        for (int k = 0; k < nd.num_children; ++k) {
          const OctreeNode& ch = tree->node(nd.first_child + static_cast<NodeIndex>(k));
          CHECK(ch.begin == at);
          CHECK(ch.depth == nd.depth + 1);
          at += ch.count;
          sum += ch.count;
        }
        CHECK(sum == nd.count);
      }
    }
    CHECK(leaves == tree->stats().leaves);
    CHECK(std::all_of(seen.begin(), seen.end(), [](int k) { return k == 1; }));
    CHECK(tree->stats().max_depth <= kOctreeMaxDepth);
  }
}

namespace {

// Clouds whose trees go deep: tight clusters (down to the finest cells) with
// repeated points, beside a sparse background that sets a large cube. The
// first has more than 65,536 points, where the build sorts only the codes'
// upper bits and deep nodes partition their own slots; the second fewer.
std::vector<Cloud> deep_clouds(Rng& rng) {
  std::vector<Cloud> v;
  for (std::size_t size : {70000u, 6000u}) {
    Cloud c;
    for (std::size_t i = 0; i < size / 20; ++i) c.add(rng.in_box(Vec3::Constant(-0.1), Vec3::Constant(0.1)));
    while (c.size() < size) {
      // A cluster of 1-4 copies of points within 20 um of its centre.
      const Vec3 centre = rng.in_box(Vec3::Constant(-0.1), Vec3::Constant(0.1));
      for (int i = 0; i < 200; ++i) {
        const Vec3 p = centre + rng.in_box(Vec3::Constant(-2e-5), Vec3::Constant(2e-5));
        const int copies = 1 + static_cast<int>(rng.uniform(0, Real(3.999)));
        for (int r = 0; r < copies; ++r) c.add(p);
      }
    }
    v.push_back(c);
  }
  return v;
}

}  // namespace

TEST_CASE("octree: all-identical clouds filling the tree, on both sides of 65,536 points") {
  // Every digit of every key is the same, so the sort skips all its passes
  // and unpacks the keys from where they started. From 65,536 points they
  // start in the permutation-and-codes array itself; at full capacity an
  // unpack in place would overwrite keys before reading them. One leaf, and
  // every point in it exactly once.
  auto tree = std::make_unique<Octree<70000, 4>>();
  for (std::size_t n : {std::size_t{65535}, std::size_t{70000}}) {
    CAPTURE(n);
    Cloud c;
    for (std::size_t i = 0; i < n; ++i) c.add(Vec3(-0.2, 0.1, 0.3));
    REQUIRE(tree->build(c.view()) == Status::kOk);
    REQUIRE(tree->num_nodes() == 1);
    CHECK(tree->node(0).count == n);
    std::vector<int> seen(n, 0);
    for (PointIndex s = 0; s < n; ++s) ++seen[tree->slot(s)];
    CHECK(std::all_of(seen.begin(), seen.end(), [](int k) { return k == 1; }));
  }
}

TEST_CASE("octree: nodes are the Morton cells of the bounding cube") {
  // An independent statement of the tree: the cube has the bounding box's low
  // corner and its longest edge; a point's cell at depth d is its
  // 10-bit-per-axis coordinate q = floor((p - lo) / edge * 1024), clamped to
  // 1023, shifted right by 10 - d. Every node's points share one cell at its
  // depth; an inner node's children are the non-empty cells one level down,
  // in Morton order (x the lowest bit, then y, then z), each with exactly its
  // points; a node is a leaf exactly when it holds at most bucket_size points,
  // is at the depth limit, or all its points share a finest cell.
  Rng rng(sgtest::g_seed + 11);
  auto tree = std::make_unique<Octree<80000, 200000>>();  // bucket 1 needs ~2 nodes per point
  std::vector<Cloud> all = clouds(rng);
  const std::size_t first_deep = all.size();
  for (Cloud& c : deep_clouds(rng)) all.push_back(std::move(c));
  // One deep cloud on each side of the build's 65,536-point switch.
  REQUIRE(all.size() == first_deep + 2);
  CHECK(all[first_deep].size() > 65536);
  CHECK(all[first_deep + 1].size() < 65536);
  for (std::uint32_t bucket : {1u, 4u, 16u}) {
    for (std::size_t ci = 0; ci < all.size(); ++ci) {
      const Cloud& c = all[ci];
      CAPTURE(bucket);
      CAPTURE(c.size());
      REQUIRE(tree->build(c.view(), OctreeParams{bucket, 0}) == Status::kOk);
      // The deep clouds do reach below depth 7, even with bucket 16: there
      // the large one's nodes partition their own slots.
      if (ci >= first_deep) CHECK(tree->stats().max_depth >= 9);
      Vec3 lo = c.point(0), hi = lo;
      for (std::size_t i = 0; i < c.size(); ++i) {
        lo = lo.cwiseMin(c.point(i));
        hi = hi.cwiseMax(c.point(i));
      }
      const Real edge = (hi - lo).maxCoeff();
      const Real inv = edge > Real(0) ? Real(1) / edge : Real(0);
      auto q = [&](PointIndex i, int axis) {
        const Real v = (c.point(i)(axis) - lo(axis)) * inv * Real(1024);
        return static_cast<std::uint32_t>(std::min(std::max(v, Real(0)), Real(1023)));
      };
      // The cell of point i at depth d, as a Morton digit sequence.
      auto cell = [&](PointIndex i, int d) {
        std::uint64_t m = 0;
        for (int l = 0; l < d; ++l) {
          const int sh = kOctreeMaxDepth - 1 - l;
          const std::uint64_t dig = ((q(i, 0) >> sh) & 1u) | (((q(i, 1) >> sh) & 1u) << 1) |
                                    (((q(i, 2) >> sh) & 1u) << 2);
          m = (m << 3) | dig;
        }
        return m;
      };
      int deepest = 0;
      std::size_t bad = 0;
      for (NodeIndex ni = 0; ni < tree->num_nodes(); ++ni) {
        const OctreeNode& nd = tree->node(ni);
        deepest = std::max(deepest, static_cast<int>(nd.depth));
        const PointIndex first = tree->slot(nd.begin);
        bool same_finest = true;
        for (PointIndex s = nd.begin; s < nd.begin + nd.count; ++s) {
          if (cell(tree->slot(s), nd.depth) != cell(first, nd.depth)) ++bad;
          same_finest = same_finest && cell(tree->slot(s), kOctreeMaxDepth) == cell(first, kOctreeMaxDepth);
        }
        const bool leaf = nd.count <= bucket || nd.depth >= kOctreeMaxDepth || same_finest;
        CHECK((nd.num_children == 0) == leaf);
        if (nd.num_children == 0) continue;
        // The children: the distinct cells one level down, in increasing order.
        std::vector<std::uint64_t> want;
        for (PointIndex s = nd.begin; s < nd.begin + nd.count; ++s) want.push_back(cell(tree->slot(s), nd.depth + 1));
        std::sort(want.begin(), want.end());
        want.erase(std::unique(want.begin(), want.end()), want.end());
        REQUIRE(static_cast<std::size_t>(nd.num_children) == want.size());
        for (int k = 0; k < nd.num_children; ++k) {
          const OctreeNode& ch = tree->node(nd.first_child + static_cast<NodeIndex>(k));
          for (PointIndex s = ch.begin; s < ch.begin + ch.count; ++s) {
            if (cell(tree->slot(s), nd.depth + 1) != want[static_cast<std::size_t>(k)]) ++bad;
          }
        }
      }
      CHECK(bad == 0);
      CHECK(deepest == tree->stats().max_depth);
    }
  }
}

TEST_CASE("octree: every node's oriented frame holds all of its points") {
  // compute_frames(): each point of a node, written in the frame's axes, lies
  // within the half-extents (up to rounding); the axes are orthogonal; and a
  // thin curved patch gets an oriented box thinner than its axis-aligned one.
  Rng rng(sgtest::g_seed + 3);
  auto tree = std::make_unique<Tree>();
  std::size_t nodes = 0, oriented = 0;
  int which = 0;
  for (const Cloud& c : clouds(rng)) {
    CAPTURE(which++);
    REQUIRE(tree->build(c.view()) == Status::kOk);
    CHECK_FALSE(tree->has_frames());
    REQUIRE(tree->compute_frames() == Status::kOk);
    REQUIRE(tree->has_frames());
    for (NodeIndex i = 0; i < tree->num_nodes(); ++i) {
      const OctreeNode& nd = tree->node(i);
      const NodeFrame& f = tree->frame(i);
      ++nodes;
      oriented += f.oriented ? 1u : 0u;
      Real h[3];
      Vec3 u[3];
      for (int k = 0; k < 3; ++k) {
        h[k] = f.axis[k].norm();
        u[k] = h[k] > 0 ? Vec3(f.axis[k] / h[k]) : Vec3::Zero();
      }
      for (int k = 0; k < 3; ++k) {
        for (int j = k + 1; j < 3; ++j) {
          if (h[k] > 0 && h[j] > 0) CHECK(std::abs(u[k].dot(u[j])) < sgtest::tol(1e-9));
        }
      }
      const Real size = (nd.box.hi - nd.box.lo).norm() + nd.box.hi.cwiseAbs().maxCoeff();
      for (PointIndex s = nd.begin; s < nd.begin + nd.count; ++s) {
        const Vec3 d = Vec3(tree->points().point(tree->slot(s))) - f.centre;
        for (int k = 0; k < 3; ++k) {
          if (!(std::abs(u[k].dot(d)) <= h[k] + 1e-12 * size)) {
            FAIL_CHECK("point outside node " << i << " frame axis " << k);
          }
        }
      }
    }
  }
  CHECK(oriented > 0);
  CHECK(oriented < nodes);
  // A 5 x 5 mm patch of a 40 mm sphere, tilted 45 degrees: its oriented box
  // is as thin as the patch's sag (0.07 mm), its axis-aligned box over 1 mm
  // in every direction.
  Cloud patch;
  for (int i = 0; i < 16; ++i) {
    const Real a = Real(0.785) + Real(0.12) * (rng.uniform(0, 1) - Real(0.5));
    const Real b = Real(0.12) * (rng.uniform(0, 1) - Real(0.5));
    const Vec3 p(std::cos(a) * std::cos(b), std::sin(b), std::sin(a) * std::cos(b));
    patch.add(Real(0.04) * p, p);
  }
  REQUIRE(tree->build(patch.view()) == Status::kOk);
  REQUIRE(tree->compute_frames() == Status::kOk);
  const NodeFrame& f = tree->frame(0);
  CHECK(f.oriented);
  CHECK(f.axis[2].norm() < Real(0.0001));
  CHECK((tree->node(0).box.hi - tree->node(0).box.lo).minCoeff() > Real(0.001));
}

TEST_CASE("octree: slab, box and leaf queries equal brute force") {
  Rng rng(sgtest::g_seed + 1);
  auto tree = std::make_unique<Tree>();
  std::vector<PointIndex> out(40000);
  std::vector<NodeIndex> leaves(40000);
  for (const Cloud& c : clouds(rng)) {
    CAPTURE(c.size());
    REQUIRE(tree->build(c.view(), OctreeParams{8, 0}) == Status::kOk);
    for (int q = 0; q < 40; ++q) {
      const Slab s = random_slab(rng, c);
      const Aabb box = random_box(rng);
      const bool clipped = q % 2 == 1;
      const std::vector<PointIndex> want = check_slab_and_box(*tree, c, s, clipped ? &box : nullptr, box, out);

      // (a) leaves: each returned leaf's box meets the slab; every slab point is in one.
      std::size_t nl = 0;
      REQUIRE(tree->slab_leaves(s, clipped ? &box : nullptr, Span<NodeIndex>(leaves.data(), leaves.size()), &nl) == Status::kOk);
      std::vector<int> covered(c.size(), 0);
      for (std::size_t k = 0; k < nl; ++k) {
        const OctreeNode& nd = tree->node(leaves[k]);
        REQUIRE(nd.num_children == 0);
        const Vec3 ctr = (nd.box.lo + nd.box.hi) / 2, ext = (nd.box.hi - nd.box.lo) / 2;
        CHECK(std::abs(s.normal.dot(ctr) - s.offset) <= s.half_thickness + s.normal.cwiseAbs().dot(ext) + 1e-12);
        for (PointIndex sl = nd.begin; sl < nd.begin + nd.count; ++sl) covered[tree->slot(sl)] = 1;
      }
      for (PointIndex i : want) CHECK(covered[i] == 1);
    }
  }
}

TEST_CASE("octree: k nearest neighbours equal brute force (ties by index)") {
  Rng rng(sgtest::g_seed + 2);
  auto tree = std::make_unique<Tree>();
  for (const Cloud& c : clouds(rng)) {
    CAPTURE(c.size());
    REQUIRE(tree->build(c.view()) == Status::kOk);
    for (int q = 0; q < 30; ++q) {
      const Vec3 x = q % 3 == 0 ? c.point(static_cast<std::size_t>(q) % c.size())
                                : rng.in_box(Vec3::Constant(-0.12), Vec3::Constant(0.12));
      check_knn(*tree, c, x, 1 + static_cast<std::size_t>(q) % kMaxKnn);
    }
  }
}

namespace {
// Half of an extent whose inverse is subnormal and whose product at the far
// end, (hi - lo) * (1 / edge) * 1024, is 1024.0000000000005 in double and
// 1024.00024 in float.
template <typename R>
struct FarEnd;
template <>
struct FarEnd<double> {
  static constexpr double half = 0x1.c4d9b6f8cd01dp+1022;
};
template <>
struct FarEnd<float> {
  static constexpr float half = 0x1.800ddcp+126f;
};
}  // namespace

TEST_CASE("octree: extents at the ends of the Real range build, and the queries stay exact") {
  // Finite points whose extent overflows (hi - lo beyond the largest Real),
  // and points whose extent is so small that its inverse overflows: the build
  // has no cell size, puts every point in cell 0 (one leaf) and must not
  // quantize through an infinite or NaN product. An extent near the largest
  // Real has a finite but subnormal inverse; for this one (found by search)
  // the far end's product is 1024 plus an ulp or two, and it must still take
  // the top cell (an index past it would read outside the spread table).
  Rng rng(sgtest::g_seed + 12);
  const Real big = std::numeric_limits<Real>::max() * Real(0.75);
  const Real far = FarEnd<Real>::half;
  Cloud wide = sgtest::uniform_cube(rng, 300, Real(0.1));
  wide.add(Vec3(-big, 0, 0));
  wide.add(Vec3(big, Real(0.01), 0));
  Cloud near = sgtest::uniform_cube(rng, 300, Real(0.1));
  near.add(Vec3(-far, 0, 0));
  near.add(Vec3(far, Real(0.01), 0));
  Cloud tiny;
  for (int i = 0; i < 300; ++i) {
    const Vec3 k = rng.in_box(Vec3::Zero(), Vec3::Constant(1000));
    tiny.add(Vec3(std::floor(k.x()), std::floor(k.y()), std::floor(k.z())) *
             std::numeric_limits<Real>::denorm_min());
  }
  auto tree = std::make_unique<Tree>();
  for (const Cloud* c : {&wide, &near, &tiny}) {
    CAPTURE(c->size());
    CAPTURE(c->point(c->size() - 1).x());
    REQUIRE(tree->build(c->view(), OctreeParams{8, 0}) == Status::kOk);
    if (c != &near) {
      CHECK(tree->num_nodes() == 1);
      CHECK(tree->node(0).count == c->size());
    }
    std::vector<PointIndex> out(c->size());
    for (int q = 0; q <= 20; ++q) {
      // Queries around the cloud's own points, at its own scale; the last one
      // at the extreme point (slab and box only: distances from it overflow).
      const bool extreme = q == 20;
      const Vec3 p = c->point(extreme ? c->size() - 1 : static_cast<std::size_t>(q * 13) % c->size());
      const Vec3 h = c->point(static_cast<std::size_t>(q * 7 + 1) % c->size()).cwiseAbs();
      const Aabb box{p - h, p + h};
      Slab s;
      s.normal = rng.unit();
      s.offset = s.normal.dot(p);
      s.half_thickness = h.maxCoeff();
      const std::vector<PointIndex> want = check_slab_and_box(*tree, *c, s, nullptr, box, out);
      if (extreme) {
        // Both answers hold the extreme point, so neither comparison is of empty sets.
        CHECK(box.contains(p));
        CHECK(std::find(want.begin(), want.end(), static_cast<PointIndex>(c->size() - 1)) != want.end());
        continue;
      }
      check_knn(*tree, *c, p, 8);
    }
  }
}

TEST_CASE("octree: capacity limits are errors, never overflows") {
  Rng rng(sgtest::g_seed + 3);
  const Cloud c = sgtest::uniform_cube(rng, 1000, Real(0.1));
  SUBCASE("a bad slab is an argument error, not an empty or a full answer") {
    auto tree = std::make_unique<Octree<1000, 1000>>();
    REQUIRE(tree->build(c.view()) == Status::kOk);
    PointIndex out[1000];
    NodeIndex leaves[1000];
    std::size_t n = 0;
    const Real nan = std::numeric_limits<Real>::quiet_NaN();
    Slab good;
    good.normal = Vec3(1, 2, 2).normalized();
    good.half_thickness = Real(0.01);
    REQUIRE(tree->slab_points(good, nullptr, Span<PointIndex>(out, 1000), &n) == Status::kOk);
    REQUIRE(n > 0);
    Slab bad[6] = {good, good, good, good, good, good};
    bad[0].half_thickness = -1;
    bad[1].half_thickness = nan;
    bad[2].normal = Vec3::Zero();  // held every point
    bad[3].normal = Vec3(1e300, 0, 0);
    bad[4].offset = std::numeric_limits<Real>::infinity();
    bad[5].half_thickness = std::numeric_limits<Real>::infinity();
    for (const Slab& s : bad) {
      CHECK(tree->slab_points(s, nullptr, Span<PointIndex>(out, 1000), &n) == Status::kInvalidArgument);
      CHECK(tree->slab_leaves(s, nullptr, Span<NodeIndex>(leaves, 1000), &n) == Status::kInvalidArgument);
    }
    // A box or clip with a NaN bound held nothing, as kOk
    const Real inf = std::numeric_limits<Real>::infinity();
    for (int k = 0; k < 6; ++k) {
      Aabb b{Vec3::Constant(-inf), Vec3::Constant(inf)};
      (k < 3 ? b.lo : b.hi)(k % 3) = nan;
      CAPTURE(k);
      CHECK(tree->box_points(b, Span<PointIndex>(out, 1000), &n) == Status::kInvalidArgument);
      CHECK(tree->slab_points(good, &b, Span<PointIndex>(out, 1000), &n) == Status::kInvalidArgument);
      CHECK(tree->slab_leaves(good, &b, Span<NodeIndex>(leaves, 1000), &n) == Status::kInvalidArgument);
    }
    // infinite bounds are an unbounded box, lo > hi an empty one: answers, not errors
    CHECK(tree->box_points(Aabb{Vec3::Constant(-inf), Vec3::Constant(inf)}, Span<PointIndex>(out, 1000), &n) ==
          Status::kOk);
    CHECK(n == c.size());
    CHECK(tree->box_points(Aabb{Vec3::Constant(1), Vec3::Constant(-1)}, Span<PointIndex>(out, 1000), &n) ==
          Status::kOk);
    CHECK(n == 0);
  }
  SUBCASE("more points than the pool") {
    auto small = std::make_unique<Octree<999, 1000>>();
    CHECK(small->build(c.view()) == Status::kCapacityExceeded);
    CHECK_FALSE(small->built());
    std::size_t n = 7;
    PointIndex out[4];
    CHECK(small->box_points(Aabb{Vec3::Constant(-1), Vec3::Constant(1)}, Span<PointIndex>(out, 4), &n) == Status::kEmptyInput);
  }
  SUBCASE("more nodes than the pool") {
    auto small = std::make_unique<Octree<1000, 5>>();
    CHECK(small->build(c.view(), OctreeParams{1, 0}) == Status::kCapacityExceeded);
    CHECK_FALSE(small->built());
  }
  SUBCASE("result buffer too small: writes what fits, reports the error") {
    auto tree = std::make_unique<Octree<1000, 1000>>();
    REQUIRE(tree->build(c.view()) == Status::kOk);
    std::vector<PointIndex> out(10, 0xFFFFFFFFu);
    std::size_t n = 0;
    const Aabb all{Vec3::Constant(-1), Vec3::Constant(1)};
    CHECK(tree->box_points(all, Span<PointIndex>(out.data(), 9), &n) == Status::kCapacityExceeded);
    CHECK(n == 9);
    CHECK(out[9] == 0xFFFFFFFFu);  // untouched past the span
    for (std::size_t i = 0; i < 9; ++i) CHECK(out[i] < 1000);
    PointIndex k[kMaxKnn + 1];
    CHECK(tree->knn(Vec3::Zero(), Span<PointIndex>(k, kMaxKnn + 1), Span<Real>(), &n) == Status::kInvalidArgument);
    // A query so far away that the squared distances overflow: every one
    // would be inf and the "nearest" the lowest indices. Refused.
    const Real far = 2 * std::sqrt(std::numeric_limits<Real>::max());  // (far - x)^2 is inf for |x| <= 1
    CHECK(tree->knn(Vec3(far, 0, 0), Span<PointIndex>(k, 4), Span<Real>(), &n) == Status::kInvalidArgument);
    CHECK(tree->knn(Vec3(0, 0, -std::numeric_limits<Real>::max()), Span<PointIndex>(k, 4), Span<Real>(), &n) ==
          Status::kInvalidArgument);
    // Far, but measurable: the brute-force nearest (far enough to test the
    // pruning, near enough that the distances still differ in the last bits).
    const Real measurable = sizeof(Real) == 8 ? Real(1e6) : Real(1e2);
    check_knn(*tree, c, Vec3(measurable, 0, 0), 4);
  }
  SUBCASE("bad input") {
    auto tree = std::make_unique<Octree<1000, 1000>>();
    CHECK(tree->build(PointSet{}) == Status::kEmptyInput);
    Cloud bad = c;
    bad.xyz[5] = std::numeric_limits<Real>::quiet_NaN();
    CHECK(tree->build(bad.view()) == Status::kInvalidArgument);
    CHECK(tree->build(c.view(), OctreeParams{0, 0}) == Status::kInvalidArgument);
    PointSet ps = c.view();
    ps.stride = 2;
    CHECK(tree->build(ps) == Status::kInvalidArgument);
  }
}

TEST_CASE("octree: min_extent bounds the depth") {
  Rng rng(sgtest::g_seed + 4);
  const Cloud c = sgtest::uniform_cube(rng, 20000, Real(0.1));  // 0.2 m cube
  auto tree = std::make_unique<Tree>();
  REQUIRE(tree->build(c.view(), OctreeParams{1, Real(0.02)}) == Status::kOk);
  // 0.2 / 2^3 = 0.025 >= 0.02 > 0.2 / 2^4: depth 3 at most.
  CHECK(tree->stats().max_depth == 3);
}
