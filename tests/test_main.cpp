// test_main.cpp — doctest runner; SLICEGRASP_SEED (env) reseeds the randomized cases.
#define DOCTEST_CONFIG_IMPLEMENT
#include <doctest/doctest.h>

#include <cstdio>
#include <cstdlib>

#include "support/seed.hpp"

namespace sgtest {
std::uint64_t g_seed = 20261213;
}

int main(int argc, char** argv) {
  if (const char* s = std::getenv("SLICEGRASP_SEED")) sgtest::g_seed = std::strtoull(s, nullptr, 10);
  std::printf("slicegrasp tests: seed %llu (set SLICEGRASP_SEED to change)\n",
              static_cast<unsigned long long>(sgtest::g_seed));
  doctest::Context ctx(argc, argv);
  return ctx.run();
}
