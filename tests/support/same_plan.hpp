// same_plan.hpp — doctest checks that two plans give the same answer: the
// counts and the best K (pool index, Q, epsilon, contacts), every ranked grasp
// exact. Used to compare one pass, two passes and exact quality.
#pragma once

#include <doctest/doctest.h>

#include "slicegrasp/plan.hpp"

namespace sgtest {

inline void check_same_plan(const slicegrasp::PlanResult& got, const slicegrasp::PlanResult& want) {
  CHECK(got.evaluated == want.evaluated);
  CHECK(got.force_closure == want.force_closure);
  CHECK(got.found == want.found);
  REQUIRE(got.num_best == want.num_best);
  for (std::size_t k = 0; k < want.num_best; ++k) {
    CAPTURE(k);
    CHECK(got.best[k].candidate.index == want.best[k].candidate.index);
    CHECK(got.best[k].quality.q == want.best[k].quality.q);
    CHECK(got.best[k].quality.epsilon == want.best[k].quality.epsilon);
    CHECK(got.best[k].contacts.num_contacts == want.best[k].contacts.num_contacts);
    CHECK(got.best[k].quality.epsilon_exact);
  }
}

}  // namespace sgtest
