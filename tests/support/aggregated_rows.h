// The check the aggregated-row tests share (approach distances and tracking limits, stabilisation
// distances): each row of the aggregated problem whose name is a key of `expected` (the sum the test
// formed from the per-row problem) must equal it and carry the aggregate's bounds (-inf, 1]; every
// other row is collected by name, for the test to compare with the per-row problem's.
#pragma once

#include <cmath>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "planner/solver/nlp.h"

namespace spingrasp::testing {

struct AggregatedRows {
  int compared = 0;  ///< aggregated rows found and compared
  int active = 0;    ///< of them, rows with a nonzero value
  std::map<std::string, double> others;  ///< every other row: name -> value
};

inline AggregatedRows CompareAggregatedRows(const NlpProblem& aggregated, const NlpEvaluation& at_x,
                                            const std::map<std::string, double>& expected) {
  Eigen::VectorXd lower, upper;
  aggregated.ConstraintBounds(&lower, &upper);
  AggregatedRows out;
  for (int i = 0; i < aggregated.num_constraints(); ++i) {
    const std::string name = aggregated.ConstraintName(i);
    const auto sum = expected.find(name);
    if (sum == expected.end()) {
      out.others[name] = at_x.g(i);
      continue;
    }
    ++out.compared;
    out.active += at_x.g(i) > 0 ? 1 : 0;
    EXPECT_NEAR(at_x.g(i), sum->second, 1e-12 * (1 + sum->second)) << name;
    EXPECT_EQ(lower(i), -INFINITY) << name;
    EXPECT_EQ(upper(i), 1.0) << name;
  }
  return out;
}

}  // namespace spingrasp::testing
