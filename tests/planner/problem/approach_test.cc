// Approach NLP: exact derivatives against central finite differences of the same discrete map (step
// sequence frozen), at several random points, for the cost and every constraint (via-point
// distances, pre-grasp, tracking block); constraint bookkeeping; bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <string>

#include <Eigen/Geometry>

#include "planner/model/scenario.h"
#include "planner/problem/approach_problem.h"
#include "planner/search/initial_guess.h"
#include "planner/target/target_orientation.h"
#include "tests/support/aggregated_rows.h"

namespace spingrasp {
namespace {

const Scenario& Reference() {
  static const Scenario s = LoadScenario(std::string(std::getenv("SPINGRASP_SOURCE_DIR")) + "/scenarios/reference/scenario.yaml");
  return s;
}

// A point near the pre-grasp manifold (so the tracking law is in its useful regime) and a random one.
Eigen::VectorXd TestPoint(ApproachProblem& problem, unsigned seed, bool project) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Scenario& s = Reference();
  Eigen::VectorXd theta = s.theta_in + 0.6 * Eigen::VectorXd::NullaryExpr(7, [&] { return u(rng); });
  if (project) theta = ProjectOntoPreGrasp(s, problem.target_motion(), theta).theta;
  Eigen::VectorXd x = problem.StraightLineTo(theta);
  for (int i = 0; i < x.size(); ++i) x(i) += 0.05 * u(rng);  // off the straight line, interior points too
  Eigen::VectorXd lo, hi;
  problem.VariableBounds(&lo, &hi);
  return x.cwiseMax(lo).cwiseMin(hi);
}

// (seed, projected onto the pre-grasp pose, stage 1 with the tracking law's initial rates bounded
// instead of the tracking block)
class ApproachGradientTest : public ::testing::TestWithParam<std::tuple<unsigned, bool, bool>> {};

// Central differences of every row and the cost in every variable at x (step sequence frozen), with
// two steps: 1e-6, and 1e-4 for rows whose round-off is amplified (the tracking accelerations divide a
// rate difference by 10 ms, so at 1e-6 their central differences carry noise near 1e-5; a wrong
// derivative disagrees at both steps). An entry passes when it agrees at either step.
void ExpectDerivativesMatchCentralDifferences(ApproachProblem& problem, const Eigen::VectorXd& x) {
  problem.FreezeStepSequence(x);
  NlpEvaluation exact;
  ASSERT_TRUE(problem.Evaluate(x, true, &exact));
  const double h = 1e-6, h_coarse = 1e-4;
  int compared = 0, skipped = 0;
  for (int k = 0; k < problem.num_variables(); ++k) {
    auto central = [&](double step, NlpEvaluation* ep, NlpEvaluation* em) {
      Eigen::VectorXd xp = x, xm = x;
      xp(k) += step;
      xm(k) -= step;
      ASSERT_TRUE(problem.Evaluate(xp, false, ep));
      ASSERT_TRUE(problem.Evaluate(xm, false, em));
    };
    NlpEvaluation ep, em, cp, cm;
    central(h, &ep, &em);
    central(h_coarse, &cp, &cm);
    const double fd_f = (ep.f - em.f) / (2 * h);
    EXPECT_NEAR(exact.grad_f(k), fd_f, 1e-6 * (1.0 + std::abs(fd_f))) << "d f / d x" << k;
    for (int i = 0; i < problem.num_constraints(); ++i) {
      const double fd = (ep.g(i) - em.g(i)) / (2 * h);
      // Signed distances have kinks where the witness points jump (docs/numerics.md): there the
      // one-sided slopes differ, so compare only where both sides agree with each other.
      const double one_sided_gap = std::abs((ep.g(i) - exact.g(i)) - (exact.g(i) - em.g(i))) / h;
      if (one_sided_gap > 1e-3 * (1.0 + std::abs(fd))) {
        ++skipped;
        continue;
      }
      ++compared;
      const double fd_coarse = (cp.g(i) - cm.g(i)) / (2 * h_coarse);
      const double error = std::min(std::abs(exact.jac_g(i, k) - fd), std::abs(exact.jac_g(i, k) - fd_coarse));
      EXPECT_LE(error, 1e-5 * (1.0 + std::abs(fd))) << problem.ConstraintName(i) << " / x" << k << ": exact "
                                                    << exact.jac_g(i, k) << ", central " << fd << " (h = 1e-6), "
                                                    << fd_coarse << " (h = 1e-4)";
    }
  }
  EXPECT_GT(compared, 20 * skipped) << "too many kinks skipped: the check would lose its teeth";
}

TEST_P(ApproachGradientTest, ExactDerivativesMatchCentralDifferences) {
  const auto [seed, project, stage1_rates] = GetParam();
  ApproachOptions options;
  options.distance_aggregation = 0.0;  // one row per pair and point; the aggregated rows: below
  if (stage1_rates) {
    options.constrain_tracking = false;
    options.initial_tracking_rate_fraction = 0.5;
  }
  ApproachProblem problem(Reference(), GraspTask::FromDegrees(30, 0, 45, 4), options);
  ExpectDerivativesMatchCentralDifferences(problem, TestPoint(problem, seed, project));
}

// With the mating point free: its two variables (base start, the Servicer manoeuvre's speed,
// distance and cost terms) and every other row's dependence on them.
TEST(ApproachMatingPointTest, ExactDerivativesMatchCentralDifferences) {
  ApproachOptions options;
  options.free_mating_point = true;
  ApproachProblem problem(Reference(), GraspTask::FromDegrees(30, 0, 45, 4), options);
  ASSERT_EQ(problem.num_variables(), problem.num_spline_parameters() + 2);
  Eigen::VectorXd x = TestPoint(problem, 2, true);
  x.tail<2>() = Eigen::Vector2d(0.25, -0.2);
  EXPECT_EQ(problem.MatingPointOf(x), Eigen::Vector2d(0.25, -0.2));
  ExpectDerivativesMatchCentralDifferences(problem, x);
  int servicer_rows = 0, moving_rows = 0;
  NlpEvaluation e;
  ASSERT_TRUE(problem.Evaluate(x, true, &e));
  for (int i = 0; i < problem.num_constraints(); ++i)
    if (problem.ConstraintName(i).rfind("servicer_maneuver", 0) == 0) {
      ++servicer_rows;
      moving_rows += e.jac_g.row(i).tail<2>().norm() > 1e-3 ? 1 : 0;
      EXPECT_EQ(e.jac_g.row(i).head(problem.num_spline_parameters()).norm(), 0.0) << problem.ConstraintName(i);
    }
  // A combination whose least distance falls at the Observation Point (before the Servicer moves)
  // has a zero gradient; most move with the mating point.
  EXPECT_GT(moving_rows, servicer_rows / 2);
  // The speed row and one per (robot body, Target body).
  int robot_bodies = 0, target_bodies = 0;
  for (const CollisionBody& b : Reference().collision_bodies) (b.on_target ? target_bodies : robot_bodies) += 1;
  EXPECT_EQ(servicer_rows, 1 + robot_bodies * target_bodies);
}

// The base-rotation rows (Tolerances::max_base_rotation_deg) and cost (CostWeights::base_rotation):
// derivatives, and the last via row
// against the turn of the final base rotation matrix (another route than the quaternion).
TEST(ApproachBaseRotationTest, RowsMatchCentralDifferencesAndTheFinalTurn) {
  Scenario s = Reference();
  s.tolerances.max_base_rotation_deg = 10.0;
  s.costs.base_rotation = 1000.0;  // and the cost term on the turn
  ApproachProblem problem(s, GraspTask::FromDegrees(30, 0, 45, 4));
  ApproachProblem plain(Reference(), GraspTask::FromDegrees(30, 0, 45, 4));
  ASSERT_EQ(problem.num_constraints(), plain.num_constraints() + s.tolerances.via_points + 1);
  const Eigen::VectorXd x = TestPoint(problem, 1, true);
  ExpectDerivativesMatchCentralDifferences(problem, x);
  problem.Unfreeze();
  NlpEvaluation e;
  ASSERT_TRUE(problem.Evaluate(x, false, &e));
  int last_via = -1, grasp = -1;
  for (int i = 0; i < problem.num_constraints(); ++i) {
    if (problem.ConstraintName(i) == "base_rotation[via " + std::to_string(s.tolerances.via_points) + "]") last_via = i;
    if (problem.ConstraintName(i) == "grasp_base_rotation") grasp = i;
  }
  ASSERT_GE(last_via, 0);
  // The last row before the blend's acceleration rows (4 step ends x 7 joints in the reference) and
  // the aggregated tracking distances (one per pair but the grasp contact).
  const int tracking_aggregates = static_cast<int>(s.pairs.size()) - 1;
  ASSERT_EQ(grasp, problem.num_constraints() - 1 - 4 * s.robot.num_joints() - tracking_aggregates);
  const double turn = Eigen::AngleAxisd(problem.last_diagnostics().X_OB_final.R).angle();
  EXPECT_NEAR(e.g(last_via), std::cos(0.5 * turn) * std::cos(0.5 * turn), 1e-9);
  Eigen::VectorXd gl, gu;
  problem.ConstraintBounds(&gl, &gu);
  const double bound = 0.5 * (10.0 - ApproachOptions().base_rotation_safety_deg) * M_PI / 180.0;
  EXPECT_NEAR(gl(last_via), std::cos(bound) * std::cos(bound), 1e-15);
  EXPECT_NEAR(gl(grasp), gl(last_via), 1e-15);
}

TEST(ApproachMatingPointTest, TheBaseStartsAtTheMatingPointAndTheSplineAloneIsUnchanged) {
  ApproachOptions options;
  ApproachProblem fixed(Reference(), GraspTask::FromDegrees(30, 0, 45, 4), options);
  options.free_mating_point = true;
  ApproachProblem free(Reference(), GraspTask::FromDegrees(30, 0, 45, 4), options);
  const Eigen::VectorXd p = TestPoint(fixed, 3, true);
  Eigen::VectorXd x(free.num_variables());
  x << p, 0.3, -0.1;
  NlpEvaluation a, b;
  ASSERT_TRUE(fixed.Evaluate(p, false, &a));
  ASSERT_TRUE(free.Evaluate(x, false, &b));
  // Zero momentum: moving the start moves the whole motion rigidly, so the base ends shifted by it.
  const Eigen::Vector3d shift = free.last_diagnostics().X_OB_final.p - fixed.last_diagnostics().X_OB_final.p;
  EXPECT_NEAR((shift - Eigen::Vector3d(0.3, 0.0, -0.1)).norm(), 0.0, 1e-7);
  EXPECT_NEAR(free.last_diagnostics().gamma_energy, fixed.last_diagnostics().gamma_energy, 1e-9 * (1 + a.f));
}

// With the grasp-time shift free (the online NLP's variable): its column of every row (the Target's
// pose at the via points, the pre-grasp and grasp rows, the tracking law through the grasp frame's
// motion), at both spin signs, with per-point and aggregated distance rows.
TEST(ApproachGraspShiftTest, ExactDerivativesMatchCentralDifferences) {
  for (const double spin : {4.0, -3.0}) {
    for (const double aggregation : {0.0, ApproachOptions().distance_aggregation}) {
      ApproachOptions options;
      options.distance_aggregation = aggregation;
      options.free_grasp_shift = true;
      options.grasp_shift_lower = -2.0;
      options.grasp_shift_upper = 5.0;
      ApproachProblem problem(Reference(), GraspTask::FromDegrees(40, 15, 30, spin), options);
      ASSERT_EQ(problem.num_variables(), problem.num_spline_parameters() + 1);
      Eigen::VectorXd x = TestPoint(problem, 5, true);
      x(x.size() - 1) = 1.3;
      SCOPED_TRACE("spin " + std::to_string(spin) + ", aggregation " + std::to_string(aggregation));
      ExpectDerivativesMatchCentralDifferences(problem, x);
      NlpEvaluation e;
      ASSERT_TRUE(problem.Evaluate(x, true, &e));
      // The shift moves the Target, so the rows that read it must see it (a zero column would pass
      // the difference check for a shift that is never read).
      int moving = 0;
      for (int i = 0; i < problem.num_constraints(); ++i)
        if (std::abs(e.jac_g(i, x.size() - 1)) > 1e-6) ++moving;
      EXPECT_GT(moving, 10);
      EXPECT_EQ(e.grad_f(x.size() - 1), 0.0) << "Gamma_energy does not depend on when the manoeuvre starts";
    }
  }
}

// An independent route to the shifted rows: the problem with the shift s at x equals, row by row, the
// problem without a shift variable whose task is the Target's orientation s later (the flat spin is
// time-invariant), and TargetMotionAt is that motion.
TEST(ApproachGraspShiftTest, AShiftIsTheTaskOfTheTargetThatMuchLater) {
  const GraspTask task = GraspTask::FromDegrees(45, 20, 10, -3);
  ApproachOptions shifted_options;
  shifted_options.free_grasp_shift = true;
  shifted_options.grasp_shift_lower = 0.0;
  shifted_options.grasp_shift_upper = 10.0;
  ApproachProblem shifted(Reference(), task, shifted_options);
  const double s = 4.2;
  const TargetMotion motion = MakeTargetMotion(Reference(), task);
  GraspTask later;
  later.phi = CardanAnglesOf(Reference().target, motion.Orientation(Reference().phases.GraspTime() + s));
  later.spin_rate = task.spin_rate;
  ApproachProblem fixed(Reference(), later);
  const Eigen::VectorXd p = TestPoint(fixed, 6, true);
  Eigen::VectorXd x(shifted.num_variables());
  x << p, s;
  EXPECT_DOUBLE_EQ(shifted.GraspShiftOf(x), s);
  NlpEvaluation a, b;
  ASSERT_TRUE(fixed.Evaluate(p, false, &a));
  ASSERT_TRUE(shifted.Evaluate(x, false, &b));
  ASSERT_EQ(a.g.size(), b.g.size());
  for (int i = 0; i < a.g.size(); ++i)
    EXPECT_NEAR(a.g(i), b.g(i), 1e-7 * (1.0 + std::abs(a.g(i)))) << fixed.ConstraintName(i);
  EXPECT_NEAR(a.f, b.f, 1e-9 * (1.0 + std::abs(a.f)));
  const TargetMotion at = shifted.TargetMotionAt(x);
  for (const double t : {0.0, 6.0, 12.5})
    EXPECT_LT((at.GraspFramePose(t).p - fixed.target_motion().GraspFramePose(t).p).norm(), 1e-9) << t;
  // Out of bounds and combined with a free mating point: refused by name.
  ApproachOptions bad = shifted_options;
  bad.grasp_shift_lower = 3.0;
  bad.grasp_shift_upper = 1.0;
  EXPECT_THROW(ApproachProblem(Reference(), task, bad), std::invalid_argument);
  bad = shifted_options;
  bad.free_mating_point = true;
  EXPECT_THROW(ApproachProblem(Reference(), task, bad), std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(Points, ApproachGradientTest,
                         ::testing::Values(std::make_tuple(1u, true, false), std::make_tuple(2u, true, false),
                                           std::make_tuple(3u, false, false), std::make_tuple(4u, true, true)));

TEST(ApproachProblemTest, ConstraintNamesCoverEveryRowAndBoundsAreConsistent) {
  ApproachProblem problem(Reference(), GraspTask::FromDegrees(60, 45, 90, -4));
  Eigen::VectorXd gl, gu, xl, xu;
  problem.ConstraintBounds(&gl, &gu);
  problem.VariableBounds(&xl, &xu);
  ASSERT_EQ(gl.size(), problem.num_constraints());
  for (int i = 0; i < problem.num_constraints(); ++i) {
    EXPECT_LE(gl(i), gu(i)) << problem.ConstraintName(i);
    EXPECT_EQ(problem.ConstraintName(i).find("invalid"), std::string::npos);
  }
  EXPECT_TRUE((xl.array() < xu.array()).all());
  // 6 pre-grasp rows, then speed, distances (one aggregated row per pair: the default) and the
  // tracking block, ending with the grasp rows, the extension's joints, the accelerations at the step
  // ends inside the 1 s blend (4 x 7 rows) and one aggregated distance row per tracking pair.
  const int accelerations = 4 * 7, aggregates = static_cast<int>(Reference().pairs.size()) - 1;
  const int end = problem.num_constraints() - aggregates;
  EXPECT_EQ(problem.ConstraintName(0), "pregrasp_position_x");
  EXPECT_EQ(problem.ConstraintName(end - 8 - accelerations), "grasp_closing_dot_z_G");
  EXPECT_EQ(problem.ConstraintName(end - 1 - accelerations), "extension_joint_position[joint 7]");
  EXPECT_EQ(problem.ConstraintName(end - accelerations), "tracking_joint_acceleration[tracking step 1][joint 1]");
  EXPECT_EQ(problem.ConstraintName(end - 1), "tracking_joint_acceleration[tracking step 4][joint 7]");
  const double a_max = Reference().tolerances.joint_acceleration_limit - ApproachOptions().tracking_acceleration_safety;
  EXPECT_DOUBLE_EQ(gu(end - 1), a_max);
  EXPECT_DOUBLE_EQ(gl(end - 1), -a_max);
  for (int i = end; i < problem.num_constraints(); ++i) {
    EXPECT_EQ(problem.ConstraintName(i).rfind("tracking_signed_distance_aggregate(", 0), 0u) << i;
    EXPECT_EQ(gu(i), 1.0);
  }
}

// The acceleration rows evaluate the law 10 ms ahead; the rows before them must not see that state.
// With one tracking step its end is inside the blend's rows, so the grasp rows are compared with a
// problem whose acceleration rows are dropped (tracking_acceleration_safety < 0).
TEST(ApproachProblemTest, AccelerationRowsLeaveTheOtherTrackingRowsUnchanged) {
  const GraspTask task = GraspTask::FromDegrees(30, 0, 45, 4);
  ApproachOptions with, without;
  with.tracking_steps = without.tracking_steps = 1;
  with.distance_aggregation = without.distance_aggregation = 0.0;  // rows compared by index
  without.tracking_acceleration_safety = -1.0;
  ApproachProblem a(Reference(), task, with), b(Reference(), task, without);
  ASSERT_EQ(a.num_constraints(), b.num_constraints() + Reference().robot.num_joints());
  const Eigen::VectorXd x = TestPoint(a, 5, true);
  NlpEvaluation ea, eb;
  ASSERT_TRUE(a.Evaluate(x, false, &ea));
  ASSERT_TRUE(b.Evaluate(x, false, &eb));
  for (int i = 0; i < b.num_constraints(); ++i) {
    ASSERT_EQ(a.ConstraintName(i), b.ConstraintName(i));
    EXPECT_EQ(ea.g(i), eb.g(i)) << a.ConstraintName(i);
  }
}

// Two problems of one task (per-row a, aggregated b) evaluated at the same x, with a's bounds.
struct BothAt {
  BothAt(ApproachProblem& a, ApproachProblem& b, const Eigen::VectorXd& x) {
    EXPECT_TRUE(a.Evaluate(x, false, &ea));
    EXPECT_TRUE(b.Evaluate(x, false, &eb));
    a.ConstraintBounds(&al, &au);
  }
  NlpEvaluation ea, eb;
  Eigen::VectorXd al, au;  ///< the per-row problem's bounds
};

// Aggregated distance rows (ApproachOptions::distance_aggregation): derivatives against central
// differences (a 1 m buffer, so that most pairs have terms), and every aggregated row against the sum
// formed here from the per-point rows of the same problem without aggregation; all other rows equal.
// The derivative check at a projected point of (30, 0, 45, +4) with these options.
void ExpectDerivativesMatchCentralDifferencesWith(const ApproachOptions& options) {
  ApproachProblem problem(Reference(), GraspTask::FromDegrees(30, 0, 45, 4), options);
  ExpectDerivativesMatchCentralDifferences(problem, TestPoint(problem, 3, true));
}

TEST(ApproachDistanceAggregationTest, ExactDerivativesMatchCentralDifferences) {
  ApproachOptions options;
  options.distance_aggregation = 1.0;
  ExpectDerivativesMatchCentralDifferencesWith(options);
}

TEST(ApproachDistanceAggregationTest, RowsAreTheSumsOfThePerPointRows) {
  const GraspTask task = GraspTask::FromDegrees(30, 0, 45, 4);
  ApproachOptions per_point, aggregated;
  per_point.distance_aggregation = 0.0;
  aggregated.distance_aggregation = 0.3;
  ApproachProblem a(Reference(), task, per_point), b(Reference(), task, aggregated);
  const int pairs = static_cast<int>(Reference().pairs.size());
  const int via = static_cast<int>(a.via_times().size()), steps = per_point.tracking_steps;
  const int tracking_pairs = pairs - 1;  // all but the grasp contact
  ASSERT_EQ(a.num_constraints() - b.num_constraints(), (via - 1) * pairs + (steps - 1) * tracking_pairs);
  const BothAt both(a, b, TestPoint(a, 4, true));
  const NlpEvaluation& ea = both.ea;
  const Eigen::VectorXd& al = both.al;
  // Sum the per-point rows by name: "signed_distance[via k](A, B)" -> "signed_distance_aggregate(A, B)".
  std::map<std::string, double> expected;
  std::map<std::string, int> terms_seen;
  for (int i = 0; i < a.num_constraints(); ++i) {
    const std::string name = a.ConstraintName(i);
    std::string key;
    if (name.rfind("signed_distance[via ", 0) == 0) key = "signed_distance_aggregate" + name.substr(name.find(']') + 1);
    if (name.rfind("tracking_signed_distance[tracking step ", 0) == 0)
      key = "tracking_signed_distance_aggregate" + name.substr(name.find(']') + 1);
    if (key.empty()) continue;
    const double lb = al(i), excess = std::max(0.0, (lb + 0.3 - ea.g(i)) / 0.3);
    expected[key] += excess * excess;
    terms_seen[key] += 1;
  }
  std::map<std::string, double> others_a;
  for (int i = 0; i < a.num_constraints(); ++i)
    if (!terms_seen.count(a.ConstraintName(i)) && a.ConstraintName(i).find("signed_distance[") == std::string::npos)
      others_a[a.ConstraintName(i)] = ea.g(i);
  const testing::AggregatedRows rows = testing::CompareAggregatedRows(b, both.eb, expected);
  EXPECT_EQ(rows.compared, pairs + tracking_pairs);
  EXPECT_GT(rows.active, 0) << "no pair within the buffer: the comparison would be vacuous";
  EXPECT_EQ(others_a, rows.others) << "every other row is unchanged";
}

// Aggregated tracking limits (ApproachOptions::limit_aggregation): derivatives against central
// differences (a buffer of 90% of the half range, so that most values have terms), and every
// aggregated row against the sum formed here from the per-step rows of the same problem without
// aggregation; every other row unchanged.
TEST(ApproachLimitAggregationTest, ExactDerivativesMatchCentralDifferences) {
  ApproachOptions options;
  options.limit_aggregation = 0.9;
  ExpectDerivativesMatchCentralDifferencesWith(options);
}

TEST(ApproachLimitAggregationTest, RowsAreTheSumsOfThePerStepRows) {
  const GraspTask task = GraspTask::FromDegrees(30, 0, 45, 4);
  ApproachOptions per_step, aggregated;
  const double fraction = 0.5;
  aggregated.limit_aggregation = fraction;
  ApproachProblem a(Reference(), task, per_step), b(Reference(), task, aggregated);
  const int n = Reference().robot.num_joints(), steps = per_step.tracking_steps, blend_steps = 4;
  ASSERT_EQ(a.num_constraints() - b.num_constraints(), 2 * steps * n + blend_steps * n - 3 * n);
  const BothAt both(a, b, TestPoint(a, 4, true));
  const NlpEvaluation& ea = both.ea;
  const Eigen::VectorXd &al = both.al, &au = both.au;
  // "tracking_joint_speed[tracking step k][joint j]" -> "tracking_joint_speed_aggregate[joint j]".
  std::map<std::string, double> expected;
  std::map<std::string, int> terms;
  std::map<std::string, double> others_a;
  int in_buffer = 0;
  for (int i = 0; i < a.num_constraints(); ++i) {
    const std::string name = a.ConstraintName(i);
    std::string key;
    for (const char* kind : {"position", "speed", "acceleration"}) {
      const std::string prefix = std::string("tracking_joint_") + kind + "[tracking step ";
      if (name.rfind(prefix, 0) == 0)
        key = std::string("tracking_joint_") + kind + "_aggregate" + name.substr(name.find(']') + 1);
    }
    if (key.empty()) {
      others_a[name] = ea.g(i);
      continue;
    }
    const double lo = al(i), hi = au(i), b_i = fraction * 0.5 * (hi - lo), v = ea.g(i);
    const double excess = std::max({0.0, (v - (hi - b_i)) / b_i, ((lo + b_i) - v) / b_i});
    in_buffer += excess > 0 ? 1 : 0;
    expected[key] += excess * excess;
    terms[key] += 1;
  }
  const testing::AggregatedRows rows = testing::CompareAggregatedRows(b, both.eb, expected);
  EXPECT_EQ(rows.compared, 3 * n);
  EXPECT_EQ(terms["tracking_joint_position_aggregate[joint 1]"], steps);
  EXPECT_EQ(terms["tracking_joint_acceleration_aggregate[joint 7]"], blend_steps);
  EXPECT_GT(in_buffer, 0) << "no value within the buffer: the comparison would be vacuous";
  EXPECT_EQ(others_a, rows.others) << "every other row is unchanged";
}

TEST(ApproachProblemTest, InitialTrackingRateRowsOnlyWithoutTheTrackingBlock) {
  ApproachOptions stage1;
  stage1.constrain_tracking = false;
  const ApproachProblem plain(Reference(), GraspTask::FromDegrees(30, 0, 45, 4), stage1);
  stage1.initial_tracking_rate_fraction = 0.5;
  const ApproachProblem bounded(Reference(), GraspTask::FromDegrees(30, 0, 45, 4), stage1);
  ASSERT_EQ(bounded.num_constraints(), plain.num_constraints() + 7);
  EXPECT_EQ(bounded.ConstraintName(bounded.num_constraints() - 1), "initial_tracking_joint_speed[joint 7]");
  Eigen::VectorXd gl, gu;
  bounded.ConstraintBounds(&gl, &gu);
  const Eigen::VectorXd vmax = Reference().robot.VelocityLimits().cwiseMin(Reference().tolerances.joint_speed_limit);
  EXPECT_NEAR(gu(gu.size() - 1), 0.5 * (vmax(6) - stage1.tracking_speed_safety), 1e-12);
  EXPECT_NEAR(gl(gl.size() - 1), -gu(gu.size() - 1), 1e-12);
  ApproachOptions with_block;
  with_block.initial_tracking_rate_fraction = 0.5;  // ignored: the tracking block bounds the rates itself
  EXPECT_EQ(ApproachProblem(Reference(), GraspTask::FromDegrees(30, 0, 45, 4), with_block).num_constraints(),
            ApproachProblem(Reference(), GraspTask::FromDegrees(30, 0, 45, 4)).num_constraints());
  stage1.initial_tracking_rate_fraction = 1.5;
  EXPECT_THROW(ApproachProblem(Reference(), GraspTask::FromDegrees(30, 0, 45, 4), stage1), std::invalid_argument);
}

TEST(ApproachProblemTest, BadInputIsRejected) {
  ApproachProblem problem(Reference(), GraspTask::FromDegrees(30, 0, 0, 4));
  NlpEvaluation e;
  EXPECT_THROW(problem.Evaluate(Eigen::VectorXd::Zero(3), false, &e), std::invalid_argument);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(problem.num_variables());
  x(0) = NAN;
  EXPECT_FALSE(problem.Evaluate(x, false, &e));  // a failed evaluation, not a crash or a value
  EXPECT_THROW(GraspTask::FromDegrees(30, 0, NAN, 4), std::invalid_argument);
  EXPECT_THROW(GraspTask::FromDegrees(30, 0, 0, 400), std::invalid_argument);
  for (double buffer : {-0.1, 1.5, static_cast<double>(NAN)}) {
    ApproachOptions options;
    options.distance_aggregation = buffer;
    EXPECT_THROW(ApproachProblem(Reference(), GraspTask::FromDegrees(30, 0, 0, 4), options), std::invalid_argument)
        << buffer;
  }
  for (double fraction : {-0.1, 1.0, static_cast<double>(NAN)}) {
    ApproachOptions options;
    options.limit_aggregation = fraction;
    try {
      ApproachProblem(Reference(), GraspTask::FromDegrees(30, 0, 0, 4), options);
      ADD_FAILURE() << "limit_aggregation " << fraction << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("limit_aggregation"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace spingrasp
