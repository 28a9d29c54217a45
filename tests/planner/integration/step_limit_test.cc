// The step limit of the adaptive base-motion integration: joint motion that the
// error control can follow only with ever more steps (here a 16 kHz oscillation over 10 s, millions
// of steps; a link of 1e308 kg did the same) stops with an error that says so, in both sampling
// modes, instead of running for ever with memory growing. Smooth motion is untouched (base_motion_test).
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "planner/dynamics/numerical_failure.h"
#include "planner/integration/base_motion.h"
#include "tests/support/random_chain.h"

namespace spingrasp {
namespace {

JointTrajectoryFn<double> FastOscillation(int n, double w) {
  return [n, w](double t, JointSample<double>& s) {
    s.q.resize(n);
    s.qd.resize(n);
    s.qdd.resize(n);
    for (int i = 0; i < n; ++i) {
      s.q(i) = 0.3 * std::sin(w * t + i);
      s.qd(i) = 0.3 * w * std::cos(w * t + i);
      s.qdd(i) = -0.3 * w * w * std::sin(w * t + i);
    }
  };
}

void ExpectStepLimit(SampleMode mode) {
  const MultibodyModel model = testing::RandomChain(5);
  BaseStated x0;
  x0 << 0, 0, 0, 1, 0, 0, 0;
  std::vector<double> samples;
  for (int k = 0; k <= 10; ++k) samples.push_back(k);
  try {
    IntegrateBaseMotion(model, FastOscillation(model.num_joints(), 1e5), x0, Vector6d::Zero(), 0.0, 10.0, samples, mode,
                        BaseMotionOptions());
    FAIL() << "integrated a 16 kHz oscillation over 10 s without reaching the step limit";
  } catch (const NumericalFailure& e) {  // what the NLPs treat as a failed evaluation
    const std::string what = e.what();
    EXPECT_NE(what.find("step limit reached"), std::string::npos) << what;
    EXPECT_NE(what.find("[0, 10] s"), std::string::npos) << what;
    EXPECT_NE(what.find("masses and inertias"), std::string::npos) << what;
  }
}

TEST(StepLimit, StepToSamplesStopsWithAClearError) { ExpectStepLimit(SampleMode::kStepToSamples); }

TEST(StepLimit, DenseOutputStopsWithAClearError) { ExpectStepLimit(SampleMode::kDenseOutput); }

// The same oscillation over a span it can follow within the limit integrates as before.
TEST(StepLimit, AShortSpanOfTheSameMotionIntegrates) {
  const MultibodyModel model = testing::RandomChain(5);
  BaseStated x0;
  x0 << 0, 0, 0, 1, 0, 0, 0;
  const auto r = IntegrateBaseMotion(model, FastOscillation(model.num_joints(), 1e5), x0, Vector6d::Zero(), 0.0, 1e-3,
                                     {1e-3}, SampleMode::kDenseOutput, BaseMotionOptions());
  ASSERT_EQ(r.samples.size(), 1u);
  EXPECT_TRUE(r.samples[0].allFinite());
  EXPECT_GT(r.step_times.size(), 10u);
}

}  // namespace
}  // namespace spingrasp
