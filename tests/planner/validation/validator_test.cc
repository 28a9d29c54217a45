// The dense validator on failing trajectories: from one feasible manoeuvre (the known feasible start,
// re-simulated), each check is broken once just past its tolerance and once just inside it, by
// editing one sample of the record or by moving the limit to just beside the value the test measures
// itself from the samples. The past case must fail that phase with that check's message and leave
// the other phases passing; the inside case must pass. Gamma_margin against a hand sum.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "planner/model/scenario.h"
#include "planner/search/global_search.h"
#include "planner/validation/maneuver.h"
#include "tests/support/effort_limits.h"
#include "tests/support/known_feasible_start.h"
#include "tests/support/reference_scenario.h"

namespace spingrasp {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

const Scenario& Reference() { return testing::ReferenceScenario(); }

struct Known {
  ManeuverParameters params;
  ManeuverTrajectory trajectory;
};

// Every pair's distance kept: the tests below read them, and re-validate the record against other
// margins than those it was simulated for.
SimulationOptions EveryPair() {
  SimulationOptions o;
  o.every_pair_distance = true;
  return o;
}

// The known feasible start, solved once per process, re-simulated with its stabilisation.
const Known& KnownFeasible() {
  static const Known k = [] {
    const GraspTask task = GraspTask::FromDegrees(testing::kKnownFeasiblePhiDeg[0], testing::kKnownFeasiblePhiDeg[1],
                                                  testing::kKnownFeasiblePhiDeg[2], testing::kKnownFeasibleSpinDegS);
    const StartOutcome s = RunStart(Reference(), task, testing::kKnownFeasibleStart, SearchOptions());
    Known out;
    out.params.task = task;
    out.params.p1 = s.p1;
    out.params.p3 = s.p3;
    out.trajectory = SimulateManeuver(Reference(), out.params, EveryPair());
    return out;
  }();
  return k;
}

bool AnyContains(const std::vector<std::string>& lines, const std::string& what) {
  for (const std::string& l : lines)
    if (l.find(what) != std::string::npos) return true;
  return false;
}

bool PhaseOk(const ValidationReport& r, Phase p) {
  switch (p) {
    case Phase::kApproach: return r.approach_ok;
    case Phase::kTracking: return r.tracking_ok;
    case Phase::kStabilisation: return r.stabilisation_ok;
  }
  return false;
}

const char* Name(Phase p) {
  return p == Phase::kApproach ? "approach" : p == Phase::kTracking ? "tracking" : "stabilisation";
}

// Past: infeasible, `phase` failed with a violation containing `what`, every other phase passed.
void ExpectOnlyPhaseFails(const ValidationReport& r, Phase phase, const std::string& what, bool has_amount = true) {
  EXPECT_FALSE(r.feasible) << r.BriefReport();
  EXPECT_TRUE(AnyContains(r.violations, what)) << "no violation naming '" << what << "': " << r.BriefReport();
  for (Phase p : {Phase::kApproach, Phase::kTracking, Phase::kStabilisation})
    EXPECT_EQ(PhaseOk(r, p), p != phase) << Name(p) << ": " << r.BriefReport();
  if (has_amount) {
    EXPECT_GT(r.worst_violation, 0.0);
  }
}

void ExpectFeasible(const ValidationReport& r) {
  EXPECT_TRUE(r.feasible) << r.BriefReport();
  EXPECT_TRUE(r.stabilisation_checked && r.stabilisation_ok) << r.BriefReport();
  EXPECT_TRUE(r.violations.empty()) << r.BriefReport();
}

// Index of a sample in the middle of `phase`.
size_t MidSample(const ManeuverTrajectory& m, Phase phase) {
  std::vector<size_t> idx;
  for (size_t i = 0; i < m.samples.size(); ++i)
    if (m.samples[i].phase == phase) idx.push_back(i);
  EXPECT_GT(idx.size(), 10u) << Name(phase);
  return idx.empty() ? 0 : idx[idx.size() / 2];
}

// The first sample of `phase` (a boundary's right-hand sample).
size_t FirstSample(const ManeuverTrajectory& m, Phase phase) {
  for (size_t i = 1; i < m.samples.size(); ++i)
    if (m.samples[i].phase == phase) return i;
  ADD_FAILURE() << "no " << Name(phase) << " sample";
  return 0;
}

size_t SampleAt(const ManeuverTrajectory& m, Phase phase, double t) {
  for (size_t i = 0; i < m.samples.size(); ++i)
    if (m.samples[i].phase == phase && std::abs(m.samples[i].t - t) < 1e-9) return i;
  ADD_FAILURE() << "no " << Name(phase) << " sample at t=" << t;
  return 0;
}

// AppendStabilisation on the approach and tracking gives what SimulateManeuver gives with p3, sample
// for sample (the planners validate the approach first and then append the stabilisation only), and
// the report is the same; a trajectory without its tracking phase is refused.
TEST(ValidatorTest, AppendedStabilisationEqualsTheWholeSimulation) {
  const Known& k = KnownFeasible();
  ManeuverParameters without_p3 = k.params;
  without_p3.p3.resize(0);
  ManeuverTrajectory appended = SimulateManeuver(Reference(), without_p3, EveryPair());
  ASSERT_LT(appended.samples.size(), k.trajectory.samples.size());
  AppendStabilisation(Reference(), k.params, EveryPair(), &appended);
  ASSERT_EQ(appended.samples.size(), k.trajectory.samples.size());
  for (size_t i = 0; i < appended.samples.size(); ++i) {
    const ManeuverSample &a = appended.samples[i], &b = k.trajectory.samples[i];
    ASSERT_EQ(a.t, b.t) << i;
    ASSERT_EQ(a.phase, b.phase) << i;
    EXPECT_TRUE(a.q == b.q && a.qd == b.qd && a.tau == b.tau && a.base == b.base) << "sample " << i;
    EXPECT_EQ(a.least_distance, b.least_distance) << i;
    EXPECT_EQ(a.pair_distances, b.pair_distances) << i;
  }
  EXPECT_EQ(appended.stabilisation.samples.size(), k.trajectory.stabilisation.samples.size());
  EXPECT_EQ(appended.stabilisation.momentum_drift, k.trajectory.stabilisation.momentum_drift);
  EXPECT_EQ(ValidateTrajectory(Reference(), appended).BriefReport(),
            ValidateTrajectory(Reference(), k.trajectory).BriefReport());
  SimulationOptions approach_only;
  approach_only.include_tracking = false;
  ManeuverTrajectory short_one = SimulateManeuver(Reference(), without_p3, approach_only);
  EXPECT_THROW(AppendStabilisation(Reference(), k.params, approach_only, &short_one), std::invalid_argument);
}

TEST(ValidatorTest, TheKnownStartIsFeasibleWithNoViolation) {
  const ManeuverTrajectory& m = KnownFeasible().trajectory;
  ASSERT_FALSE(m.stabilisation.samples.empty());
  ExpectFeasible(ValidateTrajectory(Reference(), m));
}

TEST(ValidatorTest, JointPositionPastItsReducedRangeInEachPhase) {
  const Scenario& s = Reference();
  const ValidationTolerances tol;
  const Eigen::VectorXd lo = s.robot.LowerLimits(), hi = s.robot.UpperLimits();
  for (Phase phase : {Phase::kApproach, Phase::kTracking, Phase::kStabilisation}) {
    const double fraction =
        phase == Phase::kApproach ? s.tolerances.approach_range_fraction : s.tolerances.stabilisation_range_fraction;
    for (int side : {+1, -1}) {
      const int j = side > 0 ? 1 : 5;
      // The edge of the usable range, from the limits: the range shrunk by (1 - fraction) / 2 each side.
      const double edge = side > 0 ? hi(j) - 0.5 * (1 - fraction) * (hi(j) - lo(j)) : lo(j) + 0.5 * (1 - fraction) * (hi(j) - lo(j));
      for (double eps : {+0.5 * tol.position_limit, -0.5 * tol.position_limit}) {
        ManeuverTrajectory m = KnownFeasible().trajectory;
        m.samples[MidSample(m, phase)].q(j) = edge + side * (tol.position_limit + eps);
        const ValidationReport r = ValidateTrajectory(s, m);
        SCOPED_TRACE(std::string(Name(phase)) + " joint " + std::to_string(j + 1) + " eps " + std::to_string(eps));
        if (eps > 0)
          ExpectOnlyPhaseFails(r, phase, "joint " + std::to_string(j + 1) + " at");
        else
          ExpectFeasible(r);
      }
    }
  }
}

// Largest |qd| per phase and over all, from the samples.
struct SpeedMax {
  double all = 0.0;
  double phase[4] = {0, 0, 0, 0};
};

SpeedMax MeasureSpeeds(const ManeuverTrajectory& m) {
  SpeedMax out;
  for (const ManeuverSample& s : m.samples) {
    const double v = s.qd.cwiseAbs().maxCoeff();
    out.all = std::max(out.all, v);
    out.phase[static_cast<int>(s.phase)] = std::max(out.phase[static_cast<int>(s.phase)], v);
  }
  return out;
}

TEST(ValidatorTest, JointSpeedLimitJustBelowAndJustAboveTheLargestSpeed) {
  const ManeuverTrajectory& m = KnownFeasible().trajectory;
  const ValidationTolerances tol;
  const SpeedMax v = MeasureSpeeds(m);
  ASSERT_GT(v.all, 0.1);
  ASSERT_GE(Reference().robot.VelocityLimits().minCoeff(), v.all) << "the URDF limit would hide the scenario's";
  for (double eps : {+0.1 * tol.speed, -0.1 * tol.speed}) {
    Scenario s = Reference();
    s.tolerances.joint_speed_limit = v.all - tol.speed - eps;
    const ValidationReport r = ValidateTrajectory(s, m);
    SCOPED_TRACE("eps " + std::to_string(eps));
    EXPECT_NEAR(r.max_joint_speed, v.all, 1e-15);
    if (eps < 0) {
      ExpectFeasible(r);
      continue;
    }
    EXPECT_FALSE(r.feasible);
    EXPECT_TRUE(AnyContains(r.violations, "speed")) << r.BriefReport();
    // Exactly the phases whose own largest speed is past the limit's tolerance fail.
    for (Phase p : {Phase::kApproach, Phase::kTracking, Phase::kStabilisation})
      EXPECT_EQ(PhaseOk(r, p), v.phase[static_cast<int>(p)] - s.tolerances.joint_speed_limit <= tol.speed)
          << Name(p) << ": " << r.BriefReport();
  }
}

// A rate step in joint j between samples i-1 and i of (limit + eps) dt, every later sample shifted by
// the same amount so that it is the record's only step (the pattern of continuity_test.cc).
ManeuverTrajectory WithStep(const ManeuverTrajectory& base, size_t i, int j, double acceleration) {
  ManeuverTrajectory m = base;
  const double dt = m.samples[i].t - m.samples[i - 1].t;
  const double shift = m.samples[i - 1].qd(j) + acceleration * dt - m.samples[i].qd(j);
  for (size_t k = i; k < m.samples.size(); ++k) m.samples[k].qd(j) += shift;
  return m;
}

TEST(ValidatorTest, JointAccelerationStepInsideEachPhase) {
  const Scenario& s = Reference();
  const ValidationTolerances tol;
  const double limit = s.tolerances.joint_acceleration_limit;
  for (Phase phase : {Phase::kApproach, Phase::kTracking, Phase::kStabilisation})
    for (double eps : {+0.5 * tol.acceleration, -0.5 * tol.acceleration}) {
      const ManeuverTrajectory& base = KnownFeasible().trajectory;
      const size_t i = MidSample(base, phase);
      const ManeuverTrajectory m = WithStep(base, i, 3, limit + tol.acceleration + eps);
      const ValidationReport r = ValidateTrajectory(s, m);
      SCOPED_TRACE(std::string(Name(phase)) + " eps " + std::to_string(eps));
      EXPECT_NEAR(r.max_joint_acceleration, limit + tol.acceleration + eps, 1e-6);
      if (eps > 0)
        ExpectOnlyPhaseFails(r, phase, "joint 4 rate changes");
      else
        ExpectFeasible(r);
    }
}

TEST(ValidatorTest, JointAccelerationLimitJustBelowAndJustAboveTheLargestMeasured) {
  const ManeuverTrajectory& m = KnownFeasible().trajectory;
  const ValidationTolerances tol;
  // The largest rate change over its sample spacing, and per phase (a pair belongs to its later sample).
  double all = 0.0, phase_max[4] = {0, 0, 0, 0};
  for (size_t i = 1; i < m.samples.size(); ++i) {
    const double a = (m.samples[i].qd - m.samples[i - 1].qd).cwiseAbs().maxCoeff() / (m.samples[i].t - m.samples[i - 1].t);
    all = std::max(all, a);
    double& pm = phase_max[static_cast<int>(m.samples[i].phase)];
    pm = std::max(pm, a);
  }
  ASSERT_GT(all, 0.05);
  for (double eps : {+0.1 * tol.acceleration, -0.1 * tol.acceleration}) {
    Scenario s = Reference();
    s.tolerances.joint_acceleration_limit = all - tol.acceleration - eps;
    const ValidationReport r = ValidateTrajectory(s, m);
    SCOPED_TRACE("eps " + std::to_string(eps));
    EXPECT_NEAR(r.max_joint_acceleration, all, 1e-9);
    if (eps < 0) {
      ExpectFeasible(r);
      continue;
    }
    EXPECT_TRUE(AnyContains(r.violations, "rate changes")) << r.BriefReport();
    for (Phase p : {Phase::kApproach, Phase::kTracking, Phase::kStabilisation})
      EXPECT_EQ(PhaseOk(r, p), phase_max[static_cast<int>(p)] - s.tolerances.joint_acceleration_limit <= tol.acceleration)
          << Name(p) << ": " << r.BriefReport();
  }
}

TEST(ValidatorTest, RateStepAtEachPhaseBoundaryIsNamed) {
  const Scenario& s = Reference();
  const ValidationTolerances tol;
  const double limit = s.tolerances.joint_acceleration_limit;
  struct Boundary {
    Phase right;
    const char* name;
  };
  for (const Boundary& b : {Boundary{Phase::kTracking, "approach/tracking boundary"},
                            Boundary{Phase::kStabilisation, "tracking/stabilisation boundary"}})
    for (double eps : {+0.5 * tol.acceleration, -0.5 * tol.acceleration}) {
      const ManeuverTrajectory& base = KnownFeasible().trajectory;
      const size_t i = FirstSample(base, b.right);
      const double dt = base.samples[i].t - base.samples[i - 1].t;
      const ManeuverTrajectory m = WithStep(base, i, 0, limit + tol.acceleration + eps);
      const ValidationReport r = ValidateTrajectory(s, m);
      SCOPED_TRACE(std::string(b.name) + " eps " + std::to_string(eps));
      EXPECT_NEAR(r.max_boundary_rate_jump, (limit + tol.acceleration + eps) * dt, 1e-9);
      if (eps > 0)
        ExpectOnlyPhaseFails(r, b.right, b.name);
      else
        ExpectFeasible(r);
    }
}

// The default record leaves pairs that can be neither a sample's least nor below their margin at
// +infinity: its report is the every-pair record's, figure for figure, for the reference margins and
// for a scenario whose margin on the nearest pair (seen from the every-pair record) makes it fail.
TEST(ValidatorTest, TheCulledRecordValidatesAsTheEveryPairRecord) {
  const Known& k = KnownFeasible();
  int nearest = -1;
  double nearest_distance = INFINITY;
  for (const ManeuverSample& s : k.trajectory.samples)
    if (s.phase != Phase::kStabilisation && s.least_pair >= 0 && s.least_distance < nearest_distance) {
      nearest_distance = s.least_distance;
      nearest = s.least_pair;
    }
  ASSERT_GE(nearest, 0);
  Scenario tight = Reference();
  tight.pairs[nearest].margin = nearest_distance + 0.01;
  for (const Scenario* s : {&Reference(), static_cast<const Scenario*>(&tight)}) {
    const ManeuverTrajectory every = SimulateManeuver(*s, k.params, EveryPair());
    const ManeuverTrajectory culled = SimulateManeuver(*s, k.params);
    ASSERT_EQ(culled.samples.size(), every.samples.size());
    size_t unevaluated = 0;
    for (size_t i = 0; i < culled.samples.size(); ++i) {
      const ManeuverSample &c = culled.samples[i], &e = every.samples[i];
      EXPECT_EQ(c.least_distance, e.least_distance) << i;
      EXPECT_EQ(c.least_pair, e.least_pair) << i;
      for (size_t q = 0; q < c.pair_distances.size(); ++q) {
        if (c.pair_distances[q] == e.pair_distances[q]) continue;
        ++unevaluated;
        EXPECT_EQ(c.pair_distances[q], INFINITY) << "sample " << i << " pair " << q;
      }
    }
    EXPECT_GT(unevaluated, culled.samples.size()) << "the cull left nothing out: this test shows nothing";
    const ValidationReport rc = ValidateTrajectory(*s, culled), re = ValidateTrajectory(*s, every);
    EXPECT_EQ(rc.BriefReport(), re.BriefReport());
    EXPECT_EQ(rc.violations, re.violations);
    EXPECT_EQ(rc.fired, re.fired);
    EXPECT_EQ(rc.worst_violation, re.worst_violation);
    EXPECT_EQ(rc.feasible, s == &Reference()) << rc.BriefReport();
  }
}

// Each listed pair in turn: its margin set just above / below the least distance the test reads from
// the samples (the other pairs keep margin 0). Pairs with different margins: the least distance of
// a sample is not always its tightest pair (the validator used to check only the least one).
TEST(ValidatorTest, EachPairsMarginJustPastAndJustInsideItsLeastDistance) {
  const ManeuverTrajectory& m = KnownFeasible().trajectory;
  const ValidationTolerances tol;
  const size_t num_pairs = Reference().pairs.size();
  ASSERT_GE(num_pairs, 10u);
  int checked = 0;
  for (size_t k = 0; k < num_pairs; ++k) {
    // The least distance over the record and over each phase: a pair whose bodies hardly move
    // relative to each other across a boundary (the arm against its own bus or wings, at rest at the
    // end of the approach) has its least distance in two phases at once.
    double least = INFINITY;
    std::map<Phase, double> least_in;
    for (const ManeuverSample& s : m.samples) {
      if (s.pair_distances.empty()) continue;  // stabilisation: its own held-Target pairs
      ASSERT_EQ(s.pair_distances.size(), num_pairs);
      least = std::min(least, s.pair_distances[k]);
      auto it = least_in.emplace(s.phase, INFINITY).first;
      it->second = std::min(it->second, s.pair_distances[k]);
    }
    ASSERT_TRUE(std::isfinite(least)) << "pair " << k << " never evaluated";
    ASSERT_GT(least, 0.0);
    const Scenario& ref = Reference();
    const std::string a = ref.collision_bodies[ref.pairs[k].a].name, b = ref.collision_bodies[ref.pairs[k].b].name;
    for (double eps : {+0.5 * tol.distance, -0.5 * tol.distance}) {
      Scenario s = Reference();
      for (CollisionPair& p : s.pairs) p.margin = 0.0;
      s.pairs[k].margin = least + tol.distance + eps;
      const ValidationReport r = ValidateTrajectory(s, m);
      SCOPED_TRACE(a + "-" + b + " eps " + std::to_string(eps));
      if (eps > 0) {
        // Exactly the phases whose own least distance is below the margin less the tolerance fail.
        EXPECT_FALSE(r.feasible) << r.BriefReport();
        EXPECT_TRUE(AnyContains(r.violations, "between " + a + " and " + b + " is below the margin")) << r.BriefReport();
        for (Phase p : {Phase::kApproach, Phase::kTracking}) {
          const bool below = least_in.count(p) && least_in[p] < s.pairs[k].margin - tol.distance;
          EXPECT_EQ(PhaseOk(r, p), !below) << Name(p) << ": " << r.BriefReport();
        }
        EXPECT_TRUE(r.stabilisation_ok) << r.BriefReport();
      } else {
        ExpectFeasible(r);
      }
    }
    ++checked;
  }
  EXPECT_EQ(checked, static_cast<int>(num_pairs));
}

// The held-Target pair `pair`, whose closest approach in the record is `closest`, gets a margin just
// past it (the stabilisation alone must fail, naming the pair) and just inside it (feasible).
void ExpectHeldPairMarginChecked(int pair, double closest) {
  const StabilisationTolerances tol;
  for (double eps : {+0.5 * tol.distance, -0.5 * tol.distance}) {
    ManeuverTrajectory m = KnownFeasible().trajectory;
    m.stabilisation.pairs[pair].margin = closest + tol.distance + eps;
    const ValidationReport r = ValidateTrajectory(Reference(), m);
    SCOPED_TRACE("eps " + std::to_string(eps));
    if (eps > 0)
      ExpectOnlyPhaseFails(r, Phase::kStabilisation, "held Target pair " + m.stabilisation.pair_names[pair]);
    else
      ExpectFeasible(r);
  }
}

// Every held-Target pair is checked against its own margin, not only the nearest pair of a sample:
// a margin just past the closest approach of a pair that is never the nearest one fails that pair.
TEST(ValidatorTest, HeldTargetPairThatIsNeverTheNearestIsCheckedToo) {
  const StabilisationTrajectory& st = KnownFeasible().trajectory.stabilisation;
  const size_t num_pairs = st.pairs.size();
  std::vector<double> closest(num_pairs, INFINITY);
  std::vector<char> ever_nearest(num_pairs, 0);
  for (const StabilisationSample& s : st.samples) {
    ASSERT_EQ(s.pair_distances.size(), num_pairs);
    for (size_t c = 0; c < num_pairs; ++c) closest[c] = std::min(closest[c], s.pair_distances[c]);
    if (s.least_pair >= 0) ever_nearest[s.least_pair] = 1;
  }
  int pair = -1;
  for (size_t c = 0; c < num_pairs; ++c)
    if (!ever_nearest[c] && std::isfinite(closest[c]) && (pair < 0 || closest[c] < closest[pair])) pair = static_cast<int>(c);
  ASSERT_GE(pair, 0) << "every held-Target pair is the nearest at some sample: nothing to test";
  ExpectHeldPairMarginChecked(pair, closest[pair]);
}

// The held Target's pairs in the stabilisation record: the margin of the pair nearest at the
// record's closest sample, just past and just inside that distance.
TEST(ValidatorTest, HeldTargetPairMarginJustPastAndJustInside) {
  const StabilisationTrajectory& st = KnownFeasible().trajectory.stabilisation;
  double least = INFINITY;
  int pair = -1;
  for (const StabilisationSample& s : st.samples)
    if (s.least_pair >= 0 && s.least_distance < least) {
      least = s.least_distance;
      pair = s.least_pair;
    }
  ASSERT_GE(pair, 0);
  ExpectHeldPairMarginChecked(pair, least);
}

// A grasp frame placed relative to the tool frame at sample i: position error `position` along a
// unit direction, the closing axis turned by `closing_deg` about the approach axis, the approach
// axis tilted by `cone_deg` about the closing axis. `offset`: d_pre for the pre-grasp, 0 for the grasp.
void PlaceGraspFrame(ManeuverSample& s, double offset, double position, double closing_deg, double cone_deg) {
  const Matrix3d R_E = s.X_OE.R;
  const Matrix3d Rz = Eigen::AngleAxisd(closing_deg / kRadToDeg, Vector3d::UnitZ()).toRotationMatrix();
  const Matrix3d Rx = Eigen::AngleAxisd(cone_deg / kRadToDeg, Vector3d::UnitX()).toRotationMatrix();
  s.X_OG.R = R_E * Rz * Rx;
  s.X_OG.p = s.X_OE.p + offset * R_E.col(2) + position * Vector3d(1, 2, -2).normalized();
}

TEST(ValidatorTest, PreGraspAndGraspPoseJustPastAndJustInside) {
  const Scenario& s = Reference();
  const double t1 = s.phases.t0 + s.phases.approach, t2 = t1 + s.phases.tracking;
  const double pos = s.tolerances.pose_position, ang = s.tolerances.pose_orientation_deg;
  const double cone = s.gripper.approach_cone_deg + ang;
  struct Case {
    const char* what;
    Phase phase;
    double position, closing, cone;
  };
  // Each case breaks one quantity; the others stay at a third of their bound.
  const Case cases[] = {
      {"pre-grasp position error", Phase::kApproach, pos, ang / 3, cone / 3},
      {"pre-grasp closing-axis error", Phase::kApproach, pos / 3, ang, cone / 3},
      {"approach axis", Phase::kApproach, pos / 3, ang / 3, cone},
      {"grasp position error", Phase::kTracking, pos, ang / 3, 0.0},
      {"grasp closing-axis error", Phase::kTracking, pos / 3, ang, 0.0},
  };
  for (const Case& c : cases)
    for (double rel : {1.0 + 1e-6, 1.0 - 1e-6}) {
      ManeuverTrajectory m = KnownFeasible().trajectory;
      const bool pre = c.phase == Phase::kApproach;
      ManeuverSample& sample = m.samples[SampleAt(m, c.phase, pre ? t1 : t2)];
      const bool broken_pos = c.position == pos, broken_closing = c.closing == ang;
      PlaceGraspFrame(sample, pre ? s.gripper.d_pre : 0.0, broken_pos ? c.position * rel : c.position,
                      broken_closing ? c.closing * rel : c.closing, (!broken_pos && !broken_closing) ? c.cone * rel : c.cone);
      const ValidationReport r = ValidateTrajectory(s, m);
      SCOPED_TRACE(std::string(c.what) + " x " + std::to_string(rel));
      if (pre) {
        EXPECT_NEAR(r.pregrasp_position_error, broken_pos ? pos * rel : pos / 3, 1e-12);
        EXPECT_NEAR(r.pregrasp_orientation_error_deg, broken_closing ? ang * rel : ang / 3, 1e-7);
      } else {
        EXPECT_NEAR(r.grasp_position_error, broken_pos ? pos * rel : pos / 3, 1e-12);
        EXPECT_NEAR(r.grasp_orientation_error_deg, broken_closing ? ang * rel : ang / 3, 1e-7);
      }
      if (rel > 1)
        ExpectOnlyPhaseFails(r, c.phase, c.what);
      else
        ExpectFeasible(r);
    }
}

TEST(ValidatorTest, AMissingPoseSampleFailsItsPhase) {
  const Scenario& s = Reference();
  const double t1 = s.phases.t0 + s.phases.approach, t2 = t1 + s.phases.tracking;
  ManeuverTrajectory m = KnownFeasible().trajectory;
  m.samples.erase(m.samples.begin() + SampleAt(m, Phase::kTracking, t2));
  // Without the grasp instant the rate change spans two spacings, still inside the bound.
  ExpectOnlyPhaseFails(ValidateTrajectory(s, m), Phase::kTracking, "no tracking sample at the grasp time", false);
  m = KnownFeasible().trajectory;
  m.samples.erase(m.samples.begin() + SampleAt(m, Phase::kApproach, t1));
  ExpectOnlyPhaseFails(ValidateTrajectory(s, m), Phase::kApproach, "no approach sample at the pre-grasp time", false);
}

TEST(ValidatorTest, GripperForceAndTorqueJustPastAndJustInside) {
  const Scenario& s = Reference();
  const StabilisationTolerances tol;
  for (bool force : {true, false})
    for (double rel : {1.0 + 2 * tol.wrench, 1.0 + 0.5 * tol.wrench}) {
      ManeuverTrajectory m = KnownFeasible().trajectory;
      StabilisationSample& ss = m.stabilisation.samples[m.stabilisation.samples.size() / 2];
      const double limit = force ? s.gripper.max_force : s.gripper.max_torque;
      ASSERT_LT((force ? ss.force_E : ss.torque_E).norm(), limit);
      (force ? ss.force_E : ss.torque_E) = limit * rel * Vector3d(2, -1, 2).normalized();
      const ValidationReport r = ValidateTrajectory(s, m);
      SCOPED_TRACE(std::string(force ? "force" : "torque") + " x " + std::to_string(rel));
      if (rel > 1 + tol.wrench)
        ExpectOnlyPhaseFails(r, Phase::kStabilisation, force ? "gripper force" : "gripper torque");
      else
        ExpectFeasible(r);
    }
}

TEST(ValidatorTest, RestAtTheEndJustPastAndJustInside) {
  const StabilisationTolerances tol;
  for (bool speed : {true, false})
    for (double rel : {2.0, 0.5}) {
      ManeuverTrajectory m = KnownFeasible().trajectory;
      StabilisationSample& last = m.stabilisation.samples.back();
      const double bound = speed ? tol.end_speed : tol.end_position;
      ASSERT_LT(speed ? last.qd.cwiseAbs().maxCoeff() : (last.q - m.stabilisation.theta_end).cwiseAbs().maxCoeff(),
                0.1 * bound);
      if (speed)
        last.qd(2) = -rel * bound;
      else
        last.q(2) = m.stabilisation.theta_end(2) + rel * bound;
      const ValidationReport r = ValidateTrajectory(Reference(), m);
      SCOPED_TRACE(std::string(speed ? "end speed" : "end position") + " x " + std::to_string(rel));
      if (rel > 1)
        ExpectOnlyPhaseFails(r, Phase::kStabilisation, speed ? "not at rest at the end" : "end configuration off theta_2+");
      else
        ExpectFeasible(r);
    }
}

// The base's turn from its start attitude, from the samples' quaternions by the rotation matrices.
double TurnDeg(const BaseStated& a, const BaseStated& b) {
  const Matrix3d R = PoseOfState<double>(a).R.transpose() * PoseOfState<double>(b).R;
  return std::acos(std::clamp(0.5 * (R.trace() - 1.0), -1.0, 1.0)) * kRadToDeg;
}

TEST(ValidatorTest, BaseRotationBudgetJustBelowAndJustAboveTheLargestTurn) {
  const ManeuverTrajectory& m = KnownFeasible().trajectory;
  const ValidationTolerances tol;
  double all = 0.0, approach = 0.0;
  for (const ManeuverSample& s : m.samples) {
    if (s.phase == Phase::kStabilisation) continue;
    const double turn = TurnDeg(m.samples.front().base, s.base);
    all = std::max(all, turn);
    if (s.phase == Phase::kApproach) approach = std::max(approach, turn);
  }
  ASSERT_GT(all, 1.0);
  for (double eps : {+0.1 * tol.base_rotation_deg, -0.1 * tol.base_rotation_deg}) {
    Scenario s = Reference();
    s.tolerances.max_base_rotation_deg = all - tol.base_rotation_deg - eps;
    const ValidationReport r = ValidateTrajectory(s, m);
    SCOPED_TRACE("eps " + std::to_string(eps));
    EXPECT_NEAR(r.max_base_rotation_deg, all, 1e-6);
    if (eps < 0)
      ExpectFeasible(r);
    else
      ExpectOnlyPhaseFails(r, approach >= all ? Phase::kApproach : Phase::kTracking, "base turned");
  }
}

// A turn past the budget in the middle of the approach, back inside by its end: the approach's
// violation, not the tracking's (the attribution used to look at the approach's end only).
TEST(ValidatorTest, BaseTurnPastTheBudgetMidApproachIsTheApproachs) {
  const ManeuverTrajectory& base = KnownFeasible().trajectory;
  const ValidationTolerances tol;
  double all = 0.0;
  for (const ManeuverSample& s : base.samples)
    if (s.phase != Phase::kStabilisation) all = std::max(all, TurnDeg(base.samples.front().base, s.base));
  Scenario s = Reference();
  s.tolerances.max_base_rotation_deg = all + 1.0;
  ExpectFeasible(ValidateTrajectory(s, base));
  for (double eps : {+0.1 * tol.base_rotation_deg, -0.1 * tol.base_rotation_deg}) {
    ManeuverTrajectory m = base;
    const Eigen::Vector4d q0 = m.samples.front().base.tail<4>();
    const double angle = (s.tolerances.max_base_rotation_deg + tol.base_rotation_deg + eps) / kRadToDeg;
    // q0 * (cos(a/2), sin(a/2) axis), quaternions (w, x, y, z).
    const Eigen::Quaterniond turned =
        Eigen::Quaterniond(q0(0), q0(1), q0(2), q0(3)) * Eigen::Quaterniond(Eigen::AngleAxisd(angle, Vector3d(0, 0.6, 0.8)));
    BaseStated& b = m.samples[MidSample(m, Phase::kApproach) / 2].base;
    b.tail<4>() << turned.w(), turned.x(), turned.y(), turned.z();
    const ValidationReport r = ValidateTrajectory(s, m);
    SCOPED_TRACE("eps " + std::to_string(eps));
    if (eps > 0)
      ExpectOnlyPhaseFails(r, Phase::kApproach, "base turned");
    else
      ExpectFeasible(r);
  }
}

// Gamma_margin (eq. 14) by hand: per joint the largest excess of |theta - mid| over k half, clipped
// at zero, summed over joints; on the known manoeuvre and on three samples built to a known answer.
TEST(ValidatorTest, GammaMarginIsTheHandSum) {
  const Scenario& s = Reference();
  const int n = s.robot.num_joints();
  const double k = s.tolerances.margin_k;
  const ManeuverTrajectory& m = KnownFeasible().trajectory;
  double hand = 0.0;
  for (int j = 0; j < n; ++j) {
    const Body& body = s.robot.body(j + 1);
    double worst = 0.0;
    for (const ManeuverSample& sample : m.samples)
      worst = std::max(worst, std::abs(sample.q(j) - 0.5 * (body.lower + body.upper)) - k * 0.5 * (body.upper - body.lower));
    hand += worst;
  }
  EXPECT_NEAR(GammaMargin(s, m.samples), hand, 1e-12);
  EXPECT_NEAR(ValidateTrajectory(s, m).gamma_margin, hand, 1e-12);
  EXPECT_GT(hand, 0.0);

  // Joint j sits at mid + sign (k half + a) in sample 1 and (k half + a / 2) in sample 2; sample 3 at
  // mid. Positive a adds a; negative a (inside the band) adds nothing.
  const double a[] = {0.1, -0.05, 0.02, 0.0, 0.3, -0.2, 0.07};
  ASSERT_EQ(n, 7);
  std::vector<ManeuverSample> samples(3);
  for (ManeuverSample& sample : samples) sample.q.resize(n);
  double expected = 0.0;
  for (int j = 0; j < n; ++j) {
    const Body& body = s.robot.body(j + 1);
    const double mid = 0.5 * (body.lower + body.upper), half = 0.5 * (body.upper - body.lower);
    const double sign = j % 2 == 0 ? 1.0 : -1.0;
    samples[0].q(j) = mid + sign * (k * half + a[j]);
    samples[1].q(j) = mid - sign * (k * half + a[j] / 2);
    samples[2].q(j) = mid;
    expected += std::max(0.0, a[j]);
  }
  EXPECT_NEAR(GammaMargin(s, samples), expected, 1e-12);
  EXPECT_NEAR(expected, 0.49, 1e-15);
}

// Joint torques against the URDF's effort limits. One sample's torque in each phase just past and just
// inside its joint's limit (the record edited), and the limit itself moved just beside the largest
// torque the samples carry (the stabilisation's include the held Target's load).
TEST(ValidatorTest, JointTorqueJustPastAndJustInsideItsEffortLimitInEachPhase) {
  const Scenario& s = Reference();
  const ValidationTolerances tol;
  const int j = 1;
  const double effort = s.robot.body(j + 1).effort_limit;
  ASSERT_GT(effort, 0.0);
  for (Phase phase : {Phase::kApproach, Phase::kTracking, Phase::kStabilisation})
    for (double eps : {+0.5 * tol.torque, -0.5 * tol.torque}) {
      ManeuverTrajectory m = KnownFeasible().trajectory;
      ManeuverSample& sample = m.samples[MidSample(m, phase)];
      ASSERT_EQ(sample.tau.size(), sample.q.size());
      sample.tau(j) = -(effort + tol.torque + eps);
      const ValidationReport r = ValidateTrajectory(s, m);
      SCOPED_TRACE(std::string(Name(phase)) + " eps " + std::to_string(eps));
      if (eps > 0) {
        ExpectOnlyPhaseFails(r, phase, "joint 2 torque");
        EXPECT_EQ(r.fired, (std::set<FiredCheck>{{static_cast<int>(phase), CheckKind::kJointTorque}})) << r.BriefReport();
      } else {
        ExpectFeasible(r);
      }
    }
}

TEST(ValidatorTest, EffortLimitJustBelowAndJustAboveTheLargestTorque) {
  const ManeuverTrajectory& m = KnownFeasible().trajectory;
  const ValidationTolerances tol;
  // The largest |tau| of each joint and the phase of it, from the samples.
  const int n = Reference().robot.num_joints();
  Eigen::VectorXd largest = Eigen::VectorXd::Zero(n);
  std::vector<Phase> where(n, Phase::kApproach);
  bool stabilisation_torques = false;
  for (const ManeuverSample& s : m.samples) {
    ASSERT_EQ(s.tau.size(), n);
    stabilisation_torques |= s.phase == Phase::kStabilisation && s.tau.norm() > 0.0;
    for (int j = 0; j < n; ++j)
      if (std::abs(s.tau(j)) > largest(j)) {
        largest(j) = std::abs(s.tau(j));
        where[j] = s.phase;
      }
  }
  ASSERT_TRUE(stabilisation_torques);
  for (int j : {0, 3, 6}) {
    ASSERT_GT(largest(j), 1e-3) << "joint " << j + 1;
    for (double eps : {+0.1 * tol.torque, -0.1 * tol.torque}) {
      Scenario s = Reference();
      s.robot = testing::WithEffortLimit(s.robot, j, largest(j) - tol.torque - eps);
      const ValidationReport r = ValidateTrajectory(s, m);
      SCOPED_TRACE("joint " + std::to_string(j + 1) + " eps " + std::to_string(eps));
      EXPECT_NEAR(r.max_abs_torque(j), largest(j), 1e-12);
      if (eps < 0) {
        ExpectFeasible(r);
      } else {
        EXPECT_FALSE(r.feasible) << r.BriefReport();
        EXPECT_TRUE(r.fired.count(FiredCheck{static_cast<int>(where[j]), CheckKind::kJointTorque})) << r.BriefReport();
        for (const FiredCheck& f : r.fired) EXPECT_EQ(f.kind, CheckKind::kJointTorque) << f.ToString();
      }
    }
  }
}

// ValidateStabilisation's own checks on its record: position and speed of a sample, the momentum
// drift and the gap between its two routes, each just past and just inside its tolerance.
TEST(ValidatorTest, StabilisationOwnPositionAndSpeedChecksJustPastAndJustInside) {
  const Scenario& s = Reference();
  const StabilisationTolerances tol;
  const Eigen::VectorXd lo = s.robot.LowerLimits(), hi = s.robot.UpperLimits();
  const Eigen::VectorXd vmax = s.robot.VelocityLimits().cwiseMin(s.tolerances.joint_speed_limit);
  const double fraction = s.tolerances.stabilisation_range_fraction;
  const int j = 4;
  const double edge = hi(j) - 0.5 * (1 - fraction) * (hi(j) - lo(j));
  ASSERT_TRUE(ValidateStabilisation(s, KnownFeasible().trajectory.stabilisation).ok);
  for (bool position : {true, false})
    for (double eps : {+0.5, -0.5}) {
      StabilisationTrajectory st = KnownFeasible().trajectory.stabilisation;
      StabilisationSample& sample = st.samples[st.samples.size() / 2];
      if (position)
        sample.q(j) = edge + tol.position_limit * (1 + eps);
      else
        sample.qd(j) = -(vmax(j) + tol.speed * (1 + eps));
      const StabilisationReport r = ValidateStabilisation(s, st);
      SCOPED_TRACE(std::string(position ? "position" : "speed") + " eps " + std::to_string(eps));
      if (eps > 0) {
        EXPECT_FALSE(r.ok) << r.BriefReport();
        EXPECT_TRUE(AnyContains(r.violations, position ? "joint 5 at" : "joint 5 speed")) << r.BriefReport();
        EXPECT_EQ(r.fired, (std::set<CheckKind>{position ? CheckKind::kJointPosition : CheckKind::kJointSpeed}));
      } else {
        EXPECT_TRUE(r.ok) << r.BriefReport();
        EXPECT_TRUE(r.fired.empty());
      }
    }
}

TEST(ValidatorTest, StabilisationMomentumDriftAndRouteGapJustPastAndJustInside) {
  const Scenario& s = Reference();
  const StabilisationTolerances tol;
  const StabilisationTrajectory& known = KnownFeasible().trajectory.stabilisation;
  ASSERT_TRUE(known.cross_checked);
  ASSERT_LT(known.momentum_drift, 0.1 * tol.momentum_drift);
  ASSERT_LT(std::max(known.route_gap_position, known.route_gap_angle), 0.1 * tol.route_gap);
  enum Field { kDrift, kGapPosition, kGapAngle };
  for (Field field : {kDrift, kGapPosition, kGapAngle})
    for (double rel : {1.01, 0.99}) {
      ManeuverTrajectory m = KnownFeasible().trajectory;
      StabilisationTrajectory& st = m.stabilisation;
      if (field == kDrift) st.momentum_drift = rel * tol.momentum_drift;
      if (field == kGapPosition) st.route_gap_position = rel * tol.route_gap;
      if (field == kGapAngle) st.route_gap_angle = rel * tol.route_gap;
      const ValidationReport r = ValidateTrajectory(s, m);
      SCOPED_TRACE("field " + std::to_string(field) + " x " + std::to_string(rel));
      if (rel > 1) {
        ExpectOnlyPhaseFails(r, Phase::kStabilisation, field == kDrift ? "momentum drifts" : "first- and second-order routes");
        EXPECT_EQ(r.fired, (std::set<FiredCheck>{{3, CheckKind::kMomentum}})) << r.BriefReport();
      } else {
        ExpectFeasible(r);
      }
    }
  // A record whose cross-check did not run fails too: the check cannot pass unseen.
  ManeuverTrajectory m = KnownFeasible().trajectory;
  m.stabilisation.cross_checked = false;
  ExpectOnlyPhaseFails(ValidateTrajectory(s, m), Phase::kStabilisation, "momentum cross-check not run", false);
}

// The momentum check on a real run, not an edited record: the stabilisation re-simulated at a loose
// integrator tolerance drifts past the check's tolerance and fails it; at the default it passes.
TEST(ValidatorTest, StabilisationAtALooseIntegratorToleranceFailsTheMomentumCheck) {
  const Scenario& s = Reference();
  const Known& k = KnownFeasible();
  SimulationOptions loose;
  loose.integrator.abs_tolerance = 1e-3;
  loose.integrator.rel_tolerance = 1e-3;
  ManeuverParameters without_p3 = k.params;
  without_p3.p3.resize(0);
  ManeuverTrajectory m = SimulateManeuver(s, without_p3);
  AppendStabilisation(s, k.params, loose, &m);
  const StabilisationReport r = ValidateStabilisation(s, m.stabilisation);
  EXPECT_GT(std::max({r.momentum_drift, r.route_gap_position, r.route_gap_angle}), StabilisationTolerances().momentum_drift)
      << r.BriefReport();
  EXPECT_TRUE(r.fired.count(CheckKind::kMomentum)) << r.BriefReport();
  EXPECT_TRUE(ValidateStabilisation(s, k.trajectory.stabilisation).ok);
}

}  // namespace
}  // namespace spingrasp
