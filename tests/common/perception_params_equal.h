// Equality of perception parameters for tests, field by field through the
// one description (perception/parameters.h): a failure names the fields.
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "wren/perception/parameters.h"

namespace wren::test {

inline void expect_perception_params_equal(const perception::PerceptionParams& a,
                                           const perception::PerceptionParams& b,
                                           bool compare_quantum = true) {
  EXPECT_EQ(perception::parameters::differing_fields(a, b, compare_quantum),
            std::vector<std::string>{});
}

}  // namespace wren::test
