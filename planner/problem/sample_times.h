// The sample times of a dense simulation: [a, b] split into equal steps no longer than 1 / rate, both
// ends included (the stabilisation's record and the whole manoeuvre's re-simulation share them).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

namespace spingrasp {

inline std::vector<double> SampleTimes(double a, double b, double rate) {
  const int n = std::max(1, static_cast<int>(std::ceil((b - a) * rate - 1e-9)));
  std::vector<double> t;
  for (int i = 0; i <= n; ++i) t.push_back(a + (b - a) * i / n);
  return t;
}

}  // namespace spingrasp
