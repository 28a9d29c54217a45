// The NLPs' options say themselves what is wrong with them (IsValid, Ceres-style), and the problems'
// constructors refuse what IsValid refuses, with its reason: the defaults are valid; each value out of
// its range, and each clash of two options, is refused by a message that names the option.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "planner/problem/approach_problem.h"
#include "planner/problem/stabilisation_problem.h"
#include "planner/problem/tracking.h"
#include "tests/support/reference_scenario.h"

namespace spingrasp {
namespace {

template <typename Options>
void ExpectRefused(const Options& options, const std::string& names) {
  std::string why;
  EXPECT_FALSE(options.IsValid(&why)) << names;
  EXPECT_NE(why.find(names), std::string::npos) << "'" << why << "' does not name " << names;
  EXPECT_FALSE(options.IsValid(nullptr));
}

TEST(OptionsIsValid, DefaultsAreValid) {
  std::string why = "unchanged";
  EXPECT_TRUE(ApproachOptions().IsValid(&why));
  EXPECT_EQ(why, "");
  EXPECT_TRUE(StabilisationOptions().IsValid(&why));
  EXPECT_TRUE(TrackingOptions().IsValid(&why));
  EXPECT_TRUE(TrackingOptions().IsValid(nullptr));
}

TEST(OptionsIsValid, TrackingOptionsOutOfRange) {
  const std::vector<std::pair<std::string, std::function<void(TrackingOptions*)>>> cases = {
      {"position_gain", [](TrackingOptions* o) { o->position_gain = -1.0; }},
      {"null_space_gain", [](TrackingOptions* o) { o->null_space_gain = NAN; }},
      {"damping", [](TrackingOptions* o) { o->damping = INFINITY; }},
      {"error_saturation", [](TrackingOptions* o) { o->error_saturation = 0.0; }},
      {"integrator", [](TrackingOptions* o) { o->integrator.abs_tolerance = 0.0; }},
  };
  for (const auto& [name, spoil] : cases) {
    TrackingOptions o;
    spoil(&o);
    ExpectRefused(o, name);
  }
}

TEST(OptionsIsValid, ApproachOptionsOutOfRangeOrClashing) {
  const std::vector<std::pair<std::string, std::function<void(ApproachOptions*)>>> cases = {
      {"quadrature_points", [](ApproachOptions* o) { o->quadrature_points = 6; }},
      {"integrator", [](ApproachOptions* o) { o->integrator.rel_tolerance = -1.0; }},
      {"tracking: damping", [](ApproachOptions* o) { o->tracking.damping = -0.1; }},
      {"limit_aggregation", [](ApproachOptions* o) { o->limit_aggregation = 1.0; }},
      {"distance_aggregation", [](ApproachOptions* o) { o->distance_aggregation = -0.01; }},
      {"tracking_steps", [](ApproachOptions* o) { o->tracking_steps = 0; }},
      {"initial_tracking_rate_fraction",
       [](ApproachOptions* o) {
         o->constrain_tracking = false;
         o->initial_tracking_rate_fraction = 1.5;
       }},
      {"cost_scale", [](ApproachOptions* o) { o->cost_scale = 0.0; }},
      {"free_grasp_shift with free_mating_point",
       [](ApproachOptions* o) {
         o->free_grasp_shift = true;
         o->free_mating_point = true;
       }},
      {"grasp shift bounds",
       [](ApproachOptions* o) {
         o->free_grasp_shift = true;
         o->grasp_shift_lower = 1.0;
         o->grasp_shift_upper = -1.0;
       }},
  };
  for (const auto& [name, spoil] : cases) {
    ApproachOptions o;
    spoil(&o);
    ExpectRefused(o, name);
  }
  // Only with the tracking block do its steps matter; only without it the initial-rate fraction.
  ApproachOptions stage1;
  stage1.constrain_tracking = false;
  stage1.tracking_steps = 0;
  EXPECT_TRUE(stage1.IsValid(nullptr));
  ApproachOptions stage2;
  stage2.initial_tracking_rate_fraction = 1.5;
  EXPECT_TRUE(stage2.IsValid(nullptr));
}

TEST(OptionsIsValid, StabilisationOptionsOutOfRange) {
  const std::vector<std::pair<std::string, std::function<void(StabilisationOptions*)>>> cases = {
      {"quadrature_points", [](StabilisationOptions* o) { o->quadrature_points = 0; }},
      {"integrator tolerances", [](StabilisationOptions* o) { o->integrator.abs_tolerance = NAN; }},
      {"cost_scale", [](StabilisationOptions* o) { o->cost_scale = -1.0; }},
      {"acceleration_weight", [](StabilisationOptions* o) { o->acceleration_weight = -0.5; }},
      {"distance_aggregation", [](StabilisationOptions* o) { o->distance_aggregation = 2.0; }},
  };
  for (const auto& [name, spoil] : cases) {
    StabilisationOptions o;
    spoil(&o);
    ExpectRefused(o, name);
  }
}

TEST(OptionsIsValid, ApproachProblemRefusesWhatIsValidRefuses) {
  ApproachOptions o;
  o.limit_aggregation = 1.5;
  std::string why;
  ASSERT_FALSE(o.IsValid(&why));
  try {
    ApproachProblem problem(testing::ReferenceScenario(), GraspTask::FromDegrees(30, 0, 0, 4), o);
    FAIL() << "ApproachProblem accepted invalid options";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "ApproachProblem: " + why);
  }
}

}  // namespace
}  // namespace spingrasp
