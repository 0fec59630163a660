// slicegrasp/config.hpp — compile-time capacities and their memory budgets.
//
// Why it exists: the core has no heap, so every buffer has a size fixed at
// compile time. The defaults suit a host or a Cortex-M7 with a few hundred KiB
// of RAM for ~2,000-point objects; override any of them with -D on the
// compiler line (all translation units must agree) or instantiate the
// templates (Octree<P, N>, PlannerStorage<...>) with your own numbers.
//
// Exceeding any capacity returns Status::kCapacityExceeded; nothing is written
// out of bounds.
#pragma once

#include <cstddef>
#include <cstdint>

namespace slicegrasp {

/// Index of a point in the caller's PointSet. 32 bits: up to 4,294,967,295 points.
using PointIndex = std::uint32_t;
/// Index of an octree node in its pool.
using NodeIndex = std::uint32_t;

#ifndef SLICEGRASP_MAX_CONTACTS_PER_LINK
#define SLICEGRASP_MAX_CONTACTS_PER_LINK 4
#endif

/// Representative contacts kept per link: the corners of its contact patch
/// (see slicing.hpp). Five links (palm, 2 proximal, 2 distal) share a grasp.
constexpr std::size_t kMaxContactsPerLink = SLICEGRASP_MAX_CONTACTS_PER_LINK;
constexpr std::size_t kNumLinks = 5;
/// Contacts one grasp can hold: every link at its cap.
constexpr std::size_t kMaxContactsPerGrasp = kNumLinks * kMaxContactsPerLink;

#ifndef SLICEGRASP_MAX_CONE_EDGES
#define SLICEGRASP_MAX_CONE_EDGES 32
#endif

/// Most friction-cone edges per contact (FrictionParams::cone_edges). It sizes
/// the planner's wrench buffers (kMaxWrenchesPerGrasp): 32 costs 65 KiB with
/// double, 8 (the default cone) 19 KiB, which an on-board build wants.
constexpr std::size_t kMaxConeEdges = SLICEGRASP_MAX_CONE_EDGES;

/// Largest k of a k-nearest-neighbour query (normal estimation uses k <= this).
constexpr std::size_t kMaxKnn = 64;

/// Deepest octree level (root = 0). Morton codes use 10 bits per axis.
constexpr int kOctreeMaxDepth = 10;

static_assert(kMaxContactsPerLink >= 1 && kMaxContactsPerLink <= 16,
              "contacts per link: 1..16");
static_assert(kMaxConeEdges >= 3 && kMaxConeEdges <= 32, "cone edges: 3..32");

}  // namespace slicegrasp
