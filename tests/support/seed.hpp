#pragma once
#include <cstdint>
namespace sgtest {
/// Base seed of randomized property tests (SLICEGRASP_SEED overrides it).
extern std::uint64_t g_seed;
}  // namespace sgtest
