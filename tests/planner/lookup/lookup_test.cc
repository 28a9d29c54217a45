// Tests of the look-up key, its metric (phi3 periodic), nearest-entry search and the grasp-time choice
// of both online modes, and PlanOnline's paths. Two tests solve for real from one real entry (the
// quick stabilisation round; an entry's mating point); tests/services/ runs PlanOnline end to end
// through the daemon.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <limits>
#include <string>
#include <random>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "planner/lookup/lookup_key.h"
#include "planner/lookup/online_planner.h"
#include "planner/model/scenario.h"
#include "planner/search/global_search.h"
#include "planner/validation/independent_check.h"
#include "planner/target/target_orientation.h"
#include "tests/support/known_feasible_start.h"

namespace spingrasp {
namespace {

constexpr double kPi = 3.14159265358979323846;

const Scenario& Reference() {
  static const Scenario s = [] {
    const char* root = std::getenv("SPINGRASP_SOURCE_DIR");
    return LoadScenario(std::string(root ? root : ".") + "/scenarios/reference/scenario.yaml");
  }();
  return s;
}

TableEntry EntryAt(double phi1, double phi2, double phi3, double spin) {
  TableEntry e;
  e.key = LookupKey{phi1, phi2, phi3, spin};
  return e;
}

// Start 10 of (30, 0, 45, +4), the global-search test's feasible start, computed once per process.
const StartOutcome& RealStart() {
  static const StartOutcome start = RunStart(Reference(), GraspTask::FromDegrees(30, 0, 45, 4),
                                             testing::kKnownFeasibleStart, SearchOptions());
  return start;
}

double Uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
}

TEST(WrapDegrees, LandsInHalfOpenIntervalAndKeepsTheAngle) {
  std::mt19937_64 rng(7);
  for (int i = 0; i < 1000; ++i) {
    const double a = Uniform(rng, -2000.0, 2000.0);
    const double w = WrapDegrees(a);
    EXPECT_GT(w, -180.0);
    EXPECT_LE(w, 180.0);
    const double turns = (a - w) / 360.0;
    EXPECT_NEAR(turns, std::round(turns), 1e-9) << a;
  }
  EXPECT_EQ(WrapDegrees(180.0), 180.0);
  EXPECT_EQ(WrapDegrees(-180.0), 180.0);
  EXPECT_EQ(WrapDegrees(360.0), 0.0);
}

// The paper's point: 355 deg is next to 0 deg, not to 315 deg.
TEST(LookupMetric, PeriodicPhi3PicksTheNeighbourAcrossZero) {
  const std::vector<TableEntry> entries = {EntryAt(30, 0, 315, 4), EntryAt(30, 0, 0, 4), EntryAt(30, 0, 45, 4)};
  EXPECT_EQ(NearestEntry(entries, LookupKey{30, 0, 355, 4}).index, 1);
  EXPECT_NEAR(NearestEntry(entries, LookupKey{30, 0, 355, 4}).distance, 5.0, 1e-12);
  EXPECT_EQ(NearestEntry(entries, LookupKey{30, 0, -10, 4}).index, 1);
  EXPECT_EQ(NearestEntry(entries, LookupKey{30, 0, -30, 4}).index, 0);  // 330 deg: 15 from 315, 30 from 0
  // The same entry written as 360 deg is the same key.
  EXPECT_NEAR(KeyDistance(LookupKey{30, 0, 360, 4}, LookupKey{30, 0, 0, 4}), 0.0, 1e-12);
  // A table stored in (-180, 180] and a query in [0, 360) meet too.
  const std::vector<TableEntry> signed_entries = {EntryAt(30, 0, -45, 4), EntryAt(30, 0, 90, 4)};
  EXPECT_EQ(NearestEntry(signed_entries, LookupKey{30, 0, 300, 4}).index, 0);
}

// Independent path: the phi3 term is the angle of the relative rotation about x.
TEST(LookupMetric, Phi3TermIsTheRelativeRotationAngle) {
  std::mt19937_64 rng(11);
  for (int i = 0; i < 200; ++i) {
    const double a = Uniform(rng, -720, 720), b = Uniform(rng, -720, 720);
    const Eigen::AngleAxisd rel(CardanRotation(Vector3d(0, 0, a * kPi / 180)).transpose() *
                                CardanRotation(Vector3d(0, 0, b * kPi / 180)));
    EXPECT_NEAR(KeyDistance(LookupKey{0, 0, a, 0}, LookupKey{0, 0, b, 0}), rel.angle() * 180 / kPi, 1e-7);
  }
}

TEST(LookupMetric, IsAMetricWithTheDocumentedSpinWeight) {
  LookupMetric m;
  EXPECT_NEAR(KeyDistance(LookupKey{0, 0, 0, 1}, LookupKey{0, 0, 0, -1}, m), 2.0 * m.spin_weight, 1e-12);
  EXPECT_NEAR(KeyDistance(LookupKey{3, 4, 0, 0}, LookupKey{0, 0, 0, 0}, m), 5.0, 1e-12);
  std::mt19937_64 rng(13);
  auto random_key = [&] {
    return LookupKey{Uniform(rng, -90, 90), Uniform(rng, -90, 90), Uniform(rng, -400, 400), Uniform(rng, -5, 5)};
  };
  for (int i = 0; i < 500; ++i) {
    const LookupKey a = random_key(), b = random_key(), c = random_key();
    EXPECT_NEAR(KeyDistance(a, b, m), KeyDistance(b, a, m), 1e-9);
    EXPECT_LE(KeyDistance(a, c, m), KeyDistance(a, b, m) + KeyDistance(b, c, m) + 1e-9);
    EXPECT_NEAR(KeyDistance(a, a, m), 0.0, 1e-12);
  }
  std::string why;
  EXPECT_FALSE((LookupMetric{-1.0, 1.0}.IsValid(&why)));
  EXPECT_NE(why.find("angle_weight"), std::string::npos);
  EXPECT_FALSE((LookupMetric{0.0, 0.0}.IsValid(&why)));
}

// Brute force: every entry's distance, sorted by (distance, index) (the documented order: ties to the
// lower index), the first k.
std::vector<int> BruteForceNearest(const std::vector<TableEntry>& entries, const LookupKey& q, int k) {
  std::vector<std::pair<double, int>> all;
  for (int e = 0; e < static_cast<int>(entries.size()); ++e) all.emplace_back(KeyDistance(entries[e].key, q), e);
  std::sort(all.begin(), all.end());
  std::vector<int> out;
  for (int i = 0; i < k && i < static_cast<int>(all.size()); ++i) out.push_back(all[i].second);
  return out;
}

std::vector<int> Indices(const std::vector<Neighbour>& n) {
  std::vector<int> out;
  for (const Neighbour& x : n) out.push_back(x.index);
  return out;
}

TEST(NearestEntries, SortedByDistanceTiesToLowerIndexAndAgreesWithBruteForce) {
  std::mt19937_64 rng(17);
  std::vector<TableEntry> entries;
  for (double p1 : {30.0, 60.0})
    for (double p2 : {0.0, 45.0})
      for (int k = 0; k < 8; ++k)
        for (double s : {-4.0, 4.0}) entries.push_back(EntryAt(p1, p2, 45.0 * k, s));
  for (int i = 0; i < 100; ++i) {
    const LookupKey q{Uniform(rng, 30, 60), Uniform(rng, 0, 45), Uniform(rng, 0, 45), Uniform(rng, -4, 4)};
    for (int k : {1, 5, 17}) {
      const std::vector<Neighbour> n = NearestEntries(entries, q, k);
      ASSERT_EQ(n.size(), static_cast<size_t>(k));
      // The same k entries in the same order as the brute force, with their distances.
      EXPECT_EQ(Indices(n), BruteForceNearest(entries, q, k)) << "query " << i << ", k " << k;
      for (const Neighbour& x : n) EXPECT_EQ(x.distance, KeyDistance(entries[x.index].key, q));
    }
  }
  // Ties: the same keys at several indices (bit-identical distances), queried at keys and between them.
  std::vector<TableEntry> dup;
  const LookupKey keys[] = {{30, 0, 45, 4}, {30, 0, 90, 4}, {60, 45, 0, -4}};
  for (int rep = 0; rep < 3; ++rep)
    for (const LookupKey& key : keys) dup.push_back(EntryAt(key.phi1_deg, key.phi2_deg, key.phi3_deg, key.spin_deg_s));
  for (const LookupKey& q : {keys[0], keys[1], keys[2], LookupKey{30, 0, 67.5, 4}, LookupKey{45, 20, 30, 0}})
    for (int k = 1; k <= static_cast<int>(dup.size()) + 2; ++k)
      EXPECT_EQ(Indices(NearestEntries(dup, q, k)), BruteForceNearest(dup, q, k)) << "k " << k;
  // At keys[1]: its three copies (indices 1, 4, 7) first, in index order.
  const std::vector<int> at1 = Indices(NearestEntries(dup, keys[1], 3));
  EXPECT_EQ(at1, (std::vector<int>{1, 4, 7}));
  const std::vector<TableEntry> twins = {EntryAt(0, 0, 10, 0), EntryAt(0, 0, 10, 0)};
  EXPECT_EQ(NearestEntry(twins, LookupKey{0, 0, 0, 0}).index, 0);
  EXPECT_EQ(NearestEntries(twins, LookupKey{0, 0, 0, 0}, 10).size(), 2u);
  EXPECT_EQ(NearestEntry({}, LookupKey{}).index, -1);
  EXPECT_THROW(NearestEntries(twins, LookupKey{0, 0, 0, 0}, 0), std::invalid_argument);
  EXPECT_THROW(NearestEntries(twins, LookupKey{0, std::nan(""), 0, 0}, 1), std::invalid_argument);
}

TEST(OnlineRequest, KeyAtPaperGraspTimeRoundTrips) {
  const Scenario& s = Reference();
  std::mt19937_64 rng(19);
  for (int i = 0; i < 50; ++i) {
    const LookupKey key{Uniform(rng, 30, 60), Uniform(rng, 0, 45), Uniform(rng, 0, 45), Uniform(rng, -4, 4)};
    const OnlineRequest r = OnlineRequest::FromKeyAtPaperGraspTime(s, key);
    const LookupKey back = LookupKey::FromTask(TaskAt(s.target, r.Motion(s.target), s.phases.GraspTime()));
    EXPECT_NEAR(KeyDistance(back, key), 0.0, 1e-7) << key.ToString() << " -> " << back.ToString();
  }
}

TEST(OnlineRequest, QuaternionStateAndCardanAtEpochAgree) {
  const Scenario& s = Reference();
  const OnlineRequest cardan = OnlineRequest::FromCardanAtEpoch(s.target, 40, 20, 10, -3);
  const TargetMotion m = cardan.Motion(s.target);
  const OnlineRequest state = OnlineRequest::FromState(s.target, m.Quaternion(0.0), m.AngularVelocity_O());
  EXPECT_NEAR(state.spin_rate, cardan.spin_rate, 1e-12);
  EXPECT_LT((state.R_OT_epoch - cardan.R_OT_epoch).norm(), 1e-9);
  // A tumbling state is not a flat spin.
  EXPECT_THROW(OnlineRequest::FromState(s.target, m.Quaternion(0.0), m.AngularVelocity_O() + Vector3d(0.01, 0.02, 0)),
               std::invalid_argument);
}

TEST(ChooseCandidates, PaperModeUsesTheFixedGraspTimeAndTheNearestEntries) {
  const Scenario& s = Reference();
  std::vector<TableEntry> entries = {EntryAt(30, 0, 0, 4), EntryAt(30, 0, 45, 4), EntryAt(60, 0, 0, 4)};
  const OnlineRequest r = OnlineRequest::FromKeyAtPaperGraspTime(s, LookupKey{35, 2, 40, 3});
  OnlineOptions o = OnlineOptions::Paper();
  o.neighbours = 2;
  const std::vector<GraspCandidate> c = ChooseCandidates(s, entries, r, o);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0].entry, 1);
  for (const GraspCandidate& x : c) {
    EXPECT_DOUBLE_EQ(x.grasp_time_s, s.phases.GraspTime());
    EXPECT_NEAR(x.distance, KeyDistance(x.key, entries[x.entry].key), 1e-12);
  }
  o.max_key_distance = 1.0;
  EXPECT_TRUE(ChooseCandidates(s, entries, r, o).empty());
  OnlineRequest short_window = r;
  short_window.prediction_window_s = s.phases.GraspTime() - 1.0;
  EXPECT_THROW(ChooseCandidates(s, entries, short_window, o), std::invalid_argument);
}

// An entry whose key the predicted motion passes through at t* is found at t*, at distance ~0; and
// the extended distance is never worse than the paper-mode one (the scan includes that time).
TEST(ChooseCandidates, ExtendedModeFindsTheGraspTimeWhereTheKeyMeetsAnEntry) {
  const Scenario& s = Reference();
  const OnlineRequest r = OnlineRequest::FromKeyAtPaperGraspTime(s, LookupKey{40, 10, 20, 4});
  const TargetMotion m = r.Motion(s.target);
  const double t_star = 47.3;
  TableEntry hit;
  hit.key = LookupKey::FromTask(TaskAt(s.target, m, t_star));
  std::vector<TableEntry> entries = {EntryAt(30, 0, 0, 4), hit, EntryAt(60, 45, 90, -4)};
  OnlineOptions o = OnlineOptions::Extended();
  o.neighbours = 3;
  const std::vector<GraspCandidate> c = ChooseCandidates(s, entries, r, o);
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c[0].entry, 1);
  EXPECT_LT(c[0].distance, 1e-3);
  EXPECT_NEAR(c[0].grasp_time_s, t_star, 1e-2);
  for (const GraspCandidate& x : c) {
    EXPECT_GE(x.grasp_time_s, s.phases.GraspTime());
    EXPECT_LE(x.grasp_time_s, r.prediction_window_s);
    EXPECT_LE(x.distance, KeyDistance(LookupKey::FromTask(TaskAt(s.target, m, s.phases.GraspTime())),
                                      entries[x.entry].key) + 1e-9);
    // The candidate's task reproduces the predicted orientation at its grasp time.
    const Matrix3d R = TargetOrientationFromCardan(s.target, x.task.phi);
    EXPECT_LT((R - m.Orientation(x.grasp_time_s)).norm(), 1e-9);
  }
}

TEST(ChooseCandidates, WithoutSpinTheEarliestGraspTimeIsChosen) {
  const Scenario& s = Reference();
  const OnlineRequest r = OnlineRequest::FromCardanAtEpoch(s.target, 40, 10, 20, 0.0);
  const std::vector<TableEntry> entries = {EntryAt(30, 0, 0, 4)};
  const std::vector<GraspCandidate> c = ChooseCandidates(s, entries, r, OnlineOptions::Extended());
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].grasp_time_s, s.phases.GraspTime(), 1e-12);
}

TEST(PlanOnline, EmptyTableIsNoEntryAndOptionsAreChecked) {
  const Scenario& s = Reference();
  const OnlineRequest r = OnlineRequest::FromCardanAtEpoch(s.target, 40, 10, 20, 2.0);
  const OnlinePlanResult res = PlanOnline(s, {}, r, OnlineOptions::Paper());
  EXPECT_EQ(res.status, OnlineStatus::kNoEntry);
  EXPECT_FALSE(res.message.empty());
  EXPECT_TRUE(res.attempts.empty());
  OnlineOptions bad = OnlineOptions::Paper();
  bad.neighbours = 0;
  EXPECT_THROW(PlanOnline(s, {EntryAt(30, 0, 0, 4)}, r, bad), std::invalid_argument);
}

// An entry whose p1 does not fit the problem is skipped, never solved; nothing validated = no success.
TEST(PlanOnline, MismatchedEntryIsSkippedAndNotASuccess) {
  const Scenario& s = Reference();
  TableEntry e = EntryAt(30, 0, 0, 4);
  e.p1 = Eigen::VectorXd::Zero(3);
  const OnlinePlanResult res =
      PlanOnline(s, {e}, OnlineRequest::FromKeyAtPaperGraspTime(s, LookupKey{30, 0, 0, 4}), OnlineOptions::Paper());
  EXPECT_EQ(res.status, OnlineStatus::kInfeasible);
  ASSERT_EQ(res.attempts.size(), 1u);
  EXPECT_FALSE(res.attempts[0].validated);
  EXPECT_NE(res.attempts[0].report.find("parameters"), std::string::npos);
}

TEST(PlanOnline, CancelStopsBeforeTheFirstSolve) {
  const Scenario& s = Reference();
  const OnlinePlanResult res = PlanOnline(s, {EntryAt(30, 0, 0, 4)},
                                          OnlineRequest::FromKeyAtPaperGraspTime(s, LookupKey{30, 0, 0, 4}),
                                          OnlineOptions::Paper(), [] { return true; });
  EXPECT_EQ(res.status, OnlineStatus::kCancelled);
  EXPECT_TRUE(res.attempts.empty());
}

// A candidate whose solve ends at the solver's own small cap is a failed candidate, not the end of
// the budget: the next one is tried, and with time left the outcome is infeasible, not deadline. The
// entries are synthetic (straight-line p1), so no plan validates here.
TEST(PlanOnline, CandidatesAreTriedInTurnUntilOneValidates) {
  const Scenario& s = Reference();
  ApproachProblem problem(s, GraspTask::FromDegrees(30, 0, 0, 4));
  std::vector<TableEntry> entries = {EntryAt(30, 0, 0, 4), EntryAt(30, 0, 45, 4)};
  for (TableEntry& e : entries) e.p1 = problem.StraightLineTo(s.theta_in);
  OnlineOptions o = OnlineOptions::Paper();
  o.neighbours = 2;
  o.time_budget_s = 60.0;
  o.solver.max_cpu_time_s = 0.2;
  o.solver.max_iterations = 3;
  const OnlinePlanResult res = PlanOnline(s, entries, OnlineRequest::FromKeyAtPaperGraspTime(s, LookupKey{30, 0, 10, 4}), o);
  ASSERT_EQ(res.attempts.size(), 2u) << res.BriefReport();
  EXPECT_EQ(res.attempts[0].candidate.entry, 0);
  EXPECT_EQ(res.attempts[1].candidate.entry, 1);
  for (const OnlineAttempt& a : res.attempts) EXPECT_FALSE(a.feasible) << a.report;
  EXPECT_EQ(res.status, OnlineStatus::kInfeasible) << res.BriefReport();
  EXPECT_EQ(res.p1.size(), 0);
  EXPECT_TRUE(res.trajectory.samples.empty());
}

// The plan re-checked from outside: the validator and the independent route (not the code that
// accepted it).
void ExpectIndependentlyFeasible(const Scenario& s, const OnlinePlanResult& res) {
  ManeuverParameters params;
  params.task = res.task;
  params.p1 = res.p1;
  params.p3 = res.p3;
  if (res.mating_point != s.servicer_maneuver.observation_point) params.mating_point = res.mating_point;
  else params.wait_s = WaitBeforeApproach(s, res.grasp_time_s);
  const ValidationReport check = ValidateTrajectory(s, SimulateManeuver(s, params));
  EXPECT_TRUE(check.feasible && check.stabilisation_checked && check.stabilisation_ok) << check.BriefReport();
  const IndependentReport independent = IndependentCheck(s, params);
  EXPECT_TRUE(independent.feasible && independent.stabilisation_checked) << independent.BriefReport();
}

// From a real entry (the known feasible start of (30, 0, 45, +4), tests/support) to a query
// near it: with a quick stabilisation round of q iterations the first round runs at most q, a second
// round runs only when the first round's plan failed validation (forced with a p3 1 rad off), and
// every success passes an independent re-simulation; with q = 0 there is one round.
TEST(PlanOnline, QuickStabilisationRoundIsResumedOnlyIfItsPlanFailsValidation) {
  const Scenario& s = Reference();
  const StartOutcome& start = RealStart();
  ASSERT_TRUE(start.feasible) << start.solver_report << " / " << start.validation;
  TableEntry e = EntryAt(30, 0, 45, 4);
  e.p1 = start.p1;
  e.p3 = start.p3;
  const OnlineRequest query = OnlineRequest::FromKeyAtPaperGraspTime(s, LookupKey{30, 0, 47, 3.5});
  TableEntry without_p3 = e;
  without_p3.p3.resize(0);  // the stabilisation then starts from its own guess
  TableEntry far_p3 = e;
  far_p3.p3.array() += 1.0;  // every interior control point 1 rad off: one iteration cannot repair it
  const struct {
    const TableEntry& entry;
    int quick;
    int rounds;  // expected; 0: 1 or 2
  } cases[] = {{e, 1, 0}, {e, 5, 0}, {e, 0, 1}, {without_p3, 1, 0}, {far_p3, 1, 2}};
  for (const auto& [entry, quick, rounds] : cases) {
    OnlineOptions o = OnlineOptions::Paper();
    o.time_budget_s = 300.0;  // not a timing test: the budget must not decide
    o.quick_stabilisation_iterations = quick;
    const OnlinePlanResult res = PlanOnline(s, {entry}, query, o);
    ASSERT_EQ(res.status, OnlineStatus::kSuccess) << "quick " << quick << ": " << res.BriefReport();
    ASSERT_EQ(res.attempts.size(), 1u);
    const OnlineAttempt& a = res.attempts[0];
    ASSERT_FALSE(a.stabilisation_iterations.empty());
    if (rounds > 0) {
      EXPECT_EQ(a.stabilisation_iterations.size(), static_cast<size_t>(rounds)) << a.report;
    }
    if (quick > 0) {
      EXPECT_LE(a.stabilisation_iterations[0], quick) << a.report;
      EXPECT_LE(a.stabilisation_iterations.size(), 2u) << a.report;
      EXPECT_EQ(a.stabilisation_iterations.size() == 2, a.report.find("stabilisation resumed") != std::string::npos)
          << a.report;
    }
    std::printf("quick %d, %s: stabilisation rounds of %s iterations; %s\n", quick,
                &entry == &far_p3 ? "p3 1 rad off" : entry.p3.size() > 0 ? "entry p3" : "no entry p3",
                [&] {
                  std::string r;
                  for (int it : a.stabilisation_iterations) r += (r.empty() ? "" : " + ") + std::to_string(it);
                  return r;
                }()
                    .c_str(),
                res.BriefReport().c_str());
    // And by the independent route (not the code that accepted the plan).
    ExpectIndependentlyFeasible(s, res);
  }
}

// From the real entry to a query near it, with the approach solve's iteration budget cut below what
// it takes to converge, largest first: a solve stopped at its limit after it evaluated a feasible
// point has that point validated (OnlineOptions::use_best_feasible), and with the option off the same
// candidate fails. The case must occur.
// The real entry (RealStart) at its grid point.
TableEntry RealEntry() {
  TableEntry e = EntryAt(30, 0, 45, 4);
  e.p1 = RealStart().p1;
  e.p3 = RealStart().p3;
  return e;
}

// Paper mode with a budget that never decides (these are not timing tests).
OnlineOptions UntimedPaper() {
  OnlineOptions o = OnlineOptions::Paper();
  o.time_budget_s = 300.0;
  return o;
}

TEST(PlanOnline, AnApproachStoppedAtItsLimitIsValidatedAtItsBestFeasiblePoint) {
  const Scenario& s = Reference();
  ASSERT_TRUE(RealStart().feasible) << RealStart().solver_report;
  const TableEntry e = RealEntry();
  const OnlineRequest query = OnlineRequest::FromKeyAtPaperGraspTime(s, LookupKey{30, 0, 47, 3.5});
  OnlineOptions o = UntimedPaper();
  const OnlinePlanResult full = PlanOnline(s, {e}, query, o);
  ASSERT_EQ(full.status, OnlineStatus::kSuccess) << full.BriefReport();
  ASSERT_TRUE(Converged(full.attempts[0].solve_status)) << full.attempts[0].report;
  bool found = false;
  for (int limit = full.attempts[0].iterations - 1; limit >= 1 && !found; --limit) {
    o.solver.max_iterations = limit;
    o.use_best_feasible = true;
    const OnlinePlanResult res = PlanOnline(s, {e}, query, o);
    if (res.status != OnlineStatus::kSuccess || res.attempts[0].solve_status != SolveStatus::kIterationLimit) continue;
    found = true;
    EXPECT_NE(res.attempts[0].report.find("best feasible point"), std::string::npos) << res.attempts[0].report;
    ExpectIndependentlyFeasible(s, res);
    o.use_best_feasible = false;
    const OnlinePlanResult without = PlanOnline(s, {e}, query, o);
    EXPECT_EQ(without.status, OnlineStatus::kInfeasible) << without.BriefReport();
    ASSERT_EQ(without.attempts.size(), 1u);
    EXPECT_FALSE(without.attempts[0].validated) << without.attempts[0].report;
  }
  EXPECT_TRUE(found) << "no limit below " << full.attempts[0].iterations
                     << " left a validated feasible point: the case this test is about did not occur";
}

// SolverOptions::stop_at_feasible: the approach solve stops at its first feasible point, no later than
// the solve that converges, with status acceptable; the plan passes the checks from outside.
TEST(PlanOnline, StopAtFeasibleEndsTheApproachSolveNoLaterAndThePlanValidates) {
  const Scenario& s = Reference();
  ASSERT_TRUE(RealStart().feasible) << RealStart().solver_report;
  const TableEntry e = RealEntry();
  const OnlineRequest query = OnlineRequest::FromKeyAtPaperGraspTime(s, LookupKey{30, 0, 52, 3.5});
  OnlineOptions o = UntimedPaper();
  const OnlinePlanResult full = PlanOnline(s, {e}, query, o);
  o.solver.stop_at_feasible = true;
  const OnlinePlanResult early = PlanOnline(s, {e}, query, o);
  ASSERT_EQ(early.status, OnlineStatus::kSuccess) << early.BriefReport();
  ASSERT_EQ(full.status, OnlineStatus::kSuccess) << full.BriefReport();
  EXPECT_EQ(early.attempts[0].solve_status, SolveStatus::kAcceptable);
  EXPECT_NE(early.attempts[0].report.find("stopped at a feasible point"), std::string::npos) << early.attempts[0].report;
  EXPECT_LE(early.attempts[0].iterations, full.attempts[0].iterations);
  ExpectIndependentlyFeasible(s, early);
}

// Each candidate's approach problem starts at its entry's mating point (an entry without one at the
// Observation Point): read back from the problem PlanOnline built. Synthetic entries and a 1-iteration
// budget, so nothing validates; only where the problems start is asserted.
TEST(PlanOnline, EachCandidateStartsAtItsEntrysMatingPoint) {
  const Scenario& s = Reference();
  ApproachProblem problem(s, GraspTask::FromDegrees(30, 0, 0, 4));
  std::vector<TableEntry> entries = {EntryAt(30, 0, 0, 4), EntryAt(30, 0, 45, 4), EntryAt(30, 0, 90, 4)};
  for (TableEntry& e : entries) e.p1 = problem.StraightLineTo(s.theta_in);
  const Vector2d mating_point(0.125, -0.25);
  entries[0].mating_point = mating_point;
  entries[2].mating_point = Vector2d(-0.0625, 0.5);
  entries[2].p1 = Eigen::VectorXd::Zero(3);  // skipped, but its attempt still says where it would start
  OnlineOptions o = OnlineOptions::Paper();
  o.neighbours = 3;
  o.time_budget_s = 60.0;
  o.solver.max_iterations = 1;
  o.plan_stabilisation = false;
  const OnlinePlanResult res = PlanOnline(s, entries, OnlineRequest::FromKeyAtPaperGraspTime(s, LookupKey{30, 0, 10, 4}), o);
  ASSERT_EQ(res.attempts.size(), 3u) << res.BriefReport();
  for (const OnlineAttempt& a : res.attempts) {
    const TableEntry& e = entries[a.candidate.entry];
    const Vector2d expected = e.mating_point.value_or(s.servicer_maneuver.observation_point);
    EXPECT_EQ(a.mating_point, expected) << "entry " << a.candidate.entry << ": " << a.mating_point.transpose();
  }
  EXPECT_NE(mating_point, s.servicer_maneuver.observation_point);  // else the test could not tell them apart

  // Freeing it online is not implemented: a caller asking for it is told so.
  OnlineOptions free = o;
  free.approach.free_mating_point = true;
  try {
    PlanOnline(s, entries, OnlineRequest::FromKeyAtPaperGraspTime(s, LookupKey{30, 0, 10, 4}), free);
    FAIL() << "approach.free_mating_point was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("free_mating_point"), std::string::npos) << e.what();
  }
}

// From the real entry with a mating point 2 cm off the Observation Point: the validated plan starts
// there (its first base position, the Servicer's manoeuvre to it checked by the validator), the
// result says so, and an independent re-simulation with that mating point passes. Approach and
// tracking only (no stabilisation): cheap, and enough to see where the base starts. Phase 0 is cut to
// 10 s: over the reference scenario's 200 s the spinning Target's panels sweep through the arm at
// theta_in wherever the Servicer waits (the validator's Servicer-manoeuvre check fails at every
// mating point), which is not what this test is about.
TEST(PlanOnline, AnEntrysMatingPointIsWhereTheValidatedPlanStarts) {
  Scenario s = Reference();
  s.servicer_maneuver.duration = 10.0;
  const StartOutcome& start = RealStart();
  ASSERT_TRUE(start.feasible) << start.solver_report << " / " << start.validation;
  TableEntry e = EntryAt(30, 0, 45, 4);
  e.p1 = start.p1;
  const Vector2d mating_point = s.servicer_maneuver.observation_point + Vector2d(0.02, -0.01);
  e.mating_point = mating_point;
  OnlineOptions o = OnlineOptions::Paper();
  o.time_budget_s = 300.0;  // not a timing test: the budget must not decide
  o.plan_stabilisation = false;
  const OnlinePlanResult res = PlanOnline(s, {e}, OnlineRequest::FromKeyAtPaperGraspTime(s, e.key), o);
  ASSERT_EQ(res.status, OnlineStatus::kSuccess) << res.BriefReport();
  EXPECT_EQ(res.mating_point, mating_point);
  ASSERT_FALSE(res.trajectory.samples.empty());
  const Vector3d p_OB0 = res.trajectory.samples.front().base.head<3>();
  EXPECT_NEAR(p_OB0.x(), mating_point.x(), 1e-12);
  EXPECT_NEAR(p_OB0.y(), 0.0, 1e-12);
  EXPECT_NEAR(p_OB0.z(), mating_point.y(), 1e-12);
  EXPECT_TRUE(res.validation.servicer_maneuver_planned) << res.validation.BriefReport();
  EXPECT_TRUE(res.validation.servicer_maneuver_ok) << res.validation.BriefReport();

  ManeuverParameters params;
  params.task = res.task;
  params.p1 = res.p1;
  params.mating_point = mating_point;
  const ManeuverTrajectory again = SimulateManeuver(s, params);
  EXPECT_TRUE(ValidateTrajectory(s, again).feasible);
  // The independent route starts its approach at the mating point too (phase 0 itself: the validator's).
  const IndependentReport independent = IndependentCheck(s, params);
  EXPECT_TRUE(independent.feasible) << independent.BriefReport();
  ASSERT_EQ(again.samples.size(), res.trajectory.samples.size());
  EXPECT_LT((again.samples.back().base - res.trajectory.samples.back().base).norm(), 1e-9);
}


// Threads of this process, from /proc (the parallel candidates must all have ended on return).
int ThreadCount() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("Threads:", 0) == 0) return std::stoi(line.substr(8));
  }
  return -1;
}

// Two candidates on two threads: one from a synthetic entry (a straight line, which cannot validate
// within its few iterations), one from the real entry. The real one wins with exactly the plan it
// gives when solved alone on one thread (a solve does not depend on what runs beside it), and no
// thread outlives the call.
TEST(PlanOnline, ParallelCandidatesGiveTheWinnersOwnPlanAndLeaveNoThread) {
  const Scenario& s = Reference();
  ASSERT_TRUE(RealStart().feasible) << RealStart().solver_report;
  const TableEntry real = RealEntry();
  TableEntry synthetic = EntryAt(30, 0, 44, 3.5);  // nearer the query than the real entry: tried first
  ApproachProblem problem(s, GraspTask::FromDegrees(30, 0, 44, 3.5));
  synthetic.p1 = problem.StraightLineTo(s.theta_in);
  const OnlineRequest query = OnlineRequest::FromKeyAtPaperGraspTime(s, LookupKey{30, 0, 44, 3.5});
  OnlineOptions alone = UntimedPaper();
  const OnlinePlanResult reference = PlanOnline(s, {real}, query, alone);
  ASSERT_EQ(reference.status, OnlineStatus::kSuccess) << reference.BriefReport();

  OnlineOptions o = UntimedPaper();
  o.neighbours = 2;
  o.parallel_candidates = 2;
  const int threads_before = ThreadCount();
  const OnlinePlanResult res = PlanOnline(s, {synthetic, real}, query, o);
  EXPECT_EQ(ThreadCount(), threads_before);
  ASSERT_EQ(res.status, OnlineStatus::kSuccess) << res.BriefReport();
  EXPECT_EQ(res.entry, 1);
  ASSERT_EQ(res.attempts.size(), 2u) << res.BriefReport();
  EXPECT_EQ(res.attempts[0].candidate.entry, 0) << "attempts are listed in candidate order";
  EXPECT_FALSE(res.attempts[0].feasible) << res.attempts[0].report;
  EXPECT_TRUE(res.attempts[1].feasible) << res.attempts[1].report;
  EXPECT_EQ(res.p1, reference.p1);
  EXPECT_EQ(res.p3, reference.p3);
  EXPECT_EQ(res.validation.gamma_margin, reference.validation.gamma_margin);
  ExpectIndependentlyFeasible(s, res);
}

// A winner stops the others: whichever candidate validates first is the plan returned, the other is
// either stopped (its report says by whom, and it counts as no plan) or ended on its own, and the call
// returns with no thread left. Which one wins depends on the machine; the stop itself is checked
// deterministically by the next test.
TEST(PlanOnline, TheFirstValidatedCandidateIsThePlanAndTheOthersStop) {
  const Scenario& s = Reference();
  ASSERT_TRUE(RealStart().feasible) << RealStart().solver_report;
  const TableEntry real = RealEntry();
  TableEntry synthetic = EntryAt(30, 0, 46, 3.5);
  ApproachProblem problem(s, GraspTask::FromDegrees(30, 0, 46, 3.5));
  synthetic.p1 = problem.StraightLineTo(s.theta_in);
  const OnlineRequest query = OnlineRequest::FromKeyAtPaperGraspTime(s, LookupKey{30, 0, 45.5, 3.7});
  OnlineOptions o = UntimedPaper();
  o.neighbours = 2;
  o.parallel_candidates = 2;
  const int threads_before = ThreadCount();
  const OnlinePlanResult res = PlanOnline(s, {real, synthetic}, query, o);
  EXPECT_EQ(ThreadCount(), threads_before);
  ASSERT_EQ(res.status, OnlineStatus::kSuccess) << res.BriefReport();
  ASSERT_EQ(res.attempts.size(), 2u) << res.BriefReport();
  int winners = 0;
  for (size_t i = 0; i < res.attempts.size(); ++i) {
    const OnlineAttempt& a = res.attempts[i];
    std::cerr << "candidate " << i + 1 << " (entry " << a.candidate.entry << "): " << a.report << "\n";
    if (a.candidate.entry == res.entry && a.feasible) ++winners;
    if (a.solve_status == SolveStatus::kTimeLimit) {
      EXPECT_FALSE(a.feasible) << a.report;
      EXPECT_NE(a.report.find("stopped by its caller"), std::string::npos) << a.report;
      EXPECT_NE(a.report.find("validated first"), std::string::npos) << a.report;
    }
  }
  EXPECT_EQ(winners, 1);
  ExpectIndependentlyFeasible(s, res);
}

// A candidate that throws (here: an entry whose p1 is not finite, which SolveNlp refuses) on a
// solver thread: the exception reaches the caller once every thread has ended, as it does with one
// thread, instead of ending the process.
TEST(PlanOnline, AnExceptionOnACandidateThreadReachesTheCaller) {
  const Scenario& s = Reference();
  ApproachProblem problem(s, GraspTask::FromDegrees(30, 0, 0, 4));
  std::vector<TableEntry> entries = {EntryAt(30, 0, 0, 4), EntryAt(30, 0, 15, 4)};
  for (TableEntry& e : entries) {
    e.p1 = problem.StraightLineTo(s.theta_in);
    e.p1(0) = std::numeric_limits<double>::quiet_NaN();
  }
  const OnlineRequest query = OnlineRequest::FromKeyAtPaperGraspTime(s, LookupKey{30, 0, 5, 4});
  OnlineOptions o = UntimedPaper();
  o.neighbours = 2;
  for (const int threads : {1, 2}) {
    o.parallel_candidates = threads;
    const int threads_before = ThreadCount();
    EXPECT_THROW(PlanOnline(s, entries, query, o), std::invalid_argument) << threads << " thread(s)";
    EXPECT_EQ(ThreadCount(), threads_before);
  }
}

// SolverOptions::stop: a solve whose stop flag is already set ends at its first iteration, as the
// deadline does, and says it was stopped by its caller; without the flag the same solve runs on.
TEST(SolveNlp, TheStopFlagEndsTheSolveAtItsNextIteration) {
  const Scenario& s = Reference();
  ApproachProblem problem(s, GraspTask::FromDegrees(30, 0, 45, 4));
  PrimalDual start;
  start.x = problem.StraightLineTo(s.theta_in);
  SolverOptions options = SolverOptions::Online();
  options.max_iterations = 5;
  std::atomic<bool> stop{true};
  options.stop = &stop;
  const SolveResult stopped = SolveNlp(problem, start, options);
  EXPECT_EQ(stopped.status, SolveStatus::kTimeLimit) << stopped.BriefReport();
  EXPECT_NE(stopped.message.find("stopped by its caller"), std::string::npos) << stopped.message;
  EXPECT_LE(stopped.iterations, 1);
  stop = false;
  const SolveResult running = SolveNlp(problem, start, options);
  EXPECT_NE(running.status, SolveStatus::kTimeLimit) << running.BriefReport();
  EXPECT_GT(running.iterations, 1);
}

// The grasp-time shift (OnlineOptions::grasp_shift_s): a request whose Target meets the real entry's
// key 5 s after the paper-mode grasp time. With the shift free, the plan grasps later, its task is the
// Target's predicted orientation at that grasp time, its wait at the Observation Point is checked, and
// the plan passes the independent re-check; the look-up's own grasp time and the shifted one are
// reported consistently.
TEST(PlanOnline, TheGraspTimeShiftMovesTheGraspToWhereTheEntryFits) {
  const Scenario& s = Reference();
  ASSERT_TRUE(RealStart().feasible) << RealStart().solver_report;
  const TableEntry e = RealEntry();
  const double later = 5.0;
  const GraspTask entry_task = GraspTask::FromDegrees(30, 0, 45, 4);
  const TargetMotion meets_later =
      TargetMotion::FromCardan(s.target, entry_task.phi, s.phases.GraspTime() + later, entry_task.spin_rate);
  OnlineRequest request;
  request.R_OT_epoch = meets_later.Orientation(0.0);
  request.spin_rate = entry_task.spin_rate;
  OnlineOptions o = UntimedPaper();
  o.grasp_shift_s = 8.0;
  const OnlinePlanResult res = PlanOnline(s, {e}, request, o);
  ASSERT_EQ(res.status, OnlineStatus::kSuccess) << res.BriefReport();
  const OnlineAttempt& a = res.attempts.back();
  std::printf("shift %.4f s (the entry's key is met %.1f s later); without the shift the key is %.2f from the entry; %s\n",
              a.grasp_shift_s, later, KeyDistance(res.query_key, e.key), res.BriefReport().c_str());
  EXPECT_GE(a.grasp_shift_s, 0.0);  // never before the paper-mode grasp time
  EXPECT_LE(a.grasp_shift_s, o.grasp_shift_s + 1e-9);
  EXPECT_NEAR(res.grasp_time_s, s.phases.GraspTime() + a.grasp_shift_s, 1e-12);
  EXPECT_NEAR(res.time_offset_s, a.grasp_shift_s, 1e-12);
  // The task is the predicted orientation at the plan's grasp time (another route: the request's motion).
  const GraspTask at_grasp = TaskAt(s.target, request.Motion(s.target), res.grasp_time_s);
  EXPECT_LT((at_grasp.phi - res.task.phi).norm(), 1e-9);
  EXPECT_EQ(res.validation.servicer_maneuver_planned, a.grasp_shift_s > 0.0) << "the wait is phase 0";
  EXPECT_TRUE(res.validation.servicer_maneuver_ok);
  ExpectIndependentlyFeasible(s, res);
  // Bounds: a window that ends at the paper-mode grasp time leaves no room for a later grasp.
  OnlineRequest short_window = request;
  short_window.prediction_window_s = s.phases.GraspTime();
  const OnlinePlanResult pinned = PlanOnline(s, {e}, short_window, o);
  ASSERT_FALSE(pinned.attempts.empty());
  EXPECT_NEAR(pinned.attempts[0].grasp_shift_s, 0.0, 1e-9) << pinned.attempts[0].report;
  OnlineOptions bad = o;
  bad.grasp_shift_s = -1.0;
  EXPECT_THROW(PlanOnline(s, {e}, request, bad), std::invalid_argument);
}

// The cold starts (OnlineOptions::cold_starts): with a table whose only entry cannot help (its p1 the
// straight line to theta_in, far from any solution of the request's task), the plan comes from a
// seeded global-search start at the request's key, marked as such, and passes the independent
// re-check; without cold starts the same request fails.
TEST(PlanOnline, ColdStartsPlanWhereNoEntryCarriesOver) {
  const Scenario& s = Reference();
  TableEntry useless = EntryAt(30, 0, 45, 4);
  ApproachProblem problem(s, GraspTask::FromDegrees(30, 0, 45, 4));
  useless.p1 = problem.StraightLineTo(s.theta_in);
  const OnlineRequest request = OnlineRequest::FromKeyAtPaperGraspTime(s, LookupKey{30, 0, 45, 4});
  OnlineOptions o = UntimedPaper();
  const OnlinePlanResult without = PlanOnline(s, {useless}, request, o);
  ASSERT_NE(without.status, OnlineStatus::kSuccess) << without.BriefReport();
  o.cold_starts = testing::kKnownFeasibleStart + 1;  // the known feasible draw is among them
  o.parallel_candidates = 2;
  o.solver.linear_solver = SolverOptions::LinearSolver::kKktLdl;
  const OnlinePlanResult res = PlanOnline(s, {useless}, request, o);
  ASSERT_EQ(res.status, OnlineStatus::kSuccess) << res.BriefReport();
  EXPECT_EQ(res.entry, -1);
  EXPECT_GE(res.cold_start, 0);
  EXPECT_NE(res.message.find("cold start"), std::string::npos) << res.message;
  EXPECT_GT(res.attempts.size(), 1u);
  ExpectIndependentlyFeasible(s, res);
}

// The wait before a late start, by both routes: the real entry's plan started after waits of 0 to
// 90 s at the Observation Point (the Target turning up to 360 deg meanwhile) is judged alike by the
// dense validator (CheckWaitAtStart) and the independent re-check (its own support distances).
TEST(PlanOnline, BothRoutesJudgeTheWaitBeforeALateStartAlike) {
  const Scenario& s = Reference();
  ASSERT_TRUE(RealStart().feasible) << RealStart().solver_report;
  for (const double wait : {0.0, 30.0, 60.0, 90.0}) {
    ManeuverParameters params;
    params.task = GraspTask::FromDegrees(30, 0, 45, 4);
    params.p1 = RealStart().p1;
    params.wait_s = wait;
    SimulationOptions approach_only;
    const ValidationReport dense = ValidateTrajectory(s, SimulateManeuver(s, params, approach_only));
    const IndependentReport independent = IndependentCheck(s, params);
    EXPECT_EQ(dense.servicer_maneuver_planned, wait > 0) << wait;
    EXPECT_EQ(independent.servicer_maneuver_planned, wait > 0) << wait;
    EXPECT_EQ(dense.servicer_maneuver_ok, independent.servicer_maneuver_ok)
        << "wait " << wait << " s: " << dense.BriefReport() << " / " << independent.BriefReport();
    std::printf("wait %.0f s: dense %s (margin %.4f m), independent %s (margin %.4f m)\n", wait,
                dense.servicer_maneuver_ok ? "ok" : "FAIL", dense.servicer_maneuver_least_margin,
                independent.servicer_maneuver_ok ? "ok" : "FAIL", independent.servicer_least_margin);
  }
  ManeuverParameters bad;
  bad.task = GraspTask::FromDegrees(30, 0, 45, 4);
  bad.p1 = RealStart().p1;
  bad.wait_s = -1.0;
  EXPECT_THROW(SimulateManeuver(s, bad), std::invalid_argument);
}

}  // namespace
}  // namespace spingrasp
