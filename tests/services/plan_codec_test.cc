// Tests of protocol/plan_codec and services/common/plan_service (no DDS, no daemon): request checks, request <-> planner state,
// entry conversion and table loading (mating points included), and that a reply's trajectory and the
// client's re-check agree on time offsets and on where the Servicer starts.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "planner/problem/approach_problem.h"
#include "proto/validate.h"
#include "protocol/plan_codec.h"
#include "protocol/result_codec.h"
#include "services/common/plan_service.h"
#include "tests/services/test_support.h"

namespace spingrasp::services::testing {
namespace {

using namespace spingrasp::protocol;

const Scenario& Reference() {
  static const Scenario s = LoadScenario(SourceDir() + "/scenarios/reference/scenario.yaml");
  return s;
}

// A request decoded for the reference scenario's table "t" with `entries`.
PlanJob JobFor(const spingrasp_msg_PlanRequest& r, std::vector<TableEntry> entries = {}) {
  const PlanTable table{"t", std::make_shared<const Scenario>(Reference()),
                        std::make_shared<const std::vector<TableEntry>>(std::move(entries))};
  PlanJob job;
  const std::string error = DecodePlanRequest(r, &table, RequestLimits(), &job);
  EXPECT_EQ(error, "");
  return job;
}

dds::Owned<spingrasp_msg_PlanRequest> CardanRequest() {
  dds::Owned<spingrasp_msg_PlanRequest> r;
  InitPlanRequest(&r.get(), "c", "r", "t", spingrasp_msg_MODE_PAPER, 100.0, 5.0, 10.0);
  SetCardanState(&r.get(), 40, 20, 10, -3);
  return r;
}

TEST(CheckPlanRequest, AcceptsAValidRequestAndNamesTheFieldOfABadOne) {
  EXPECT_EQ(CheckPlanRequest(CardanRequest().get(), RequestLimits(), 12.5), "");
  auto r = CardanRequest();
  r->phi3_deg = 400;
  EXPECT_NE(CheckPlanRequest(r.get()).find("PlanRequest.phi3_deg"), std::string::npos);
  r = CardanRequest();
  r->prediction_window_s = 10;
  EXPECT_NE(CheckPlanRequest(r.get(), RequestLimits(), 12.5).find("prediction_window_s"), std::string::npos);
  r = CardanRequest();
  r->time_budget_s = 1e6;
  EXPECT_NE(CheckPlanRequest(r.get()).find("time_budget_s"), std::string::npos);
  r = CardanRequest();
  r->kind = spingrasp_msg_TARGET_QUATERNION;
  r->angular_velocity_rad_s[2] = 10.0;
  EXPECT_NE(CheckPlanRequest(r.get()).find("angular_velocity_rad_s"), std::string::npos);
  r = CardanRequest();
  r->spin_deg_s = std::nan("");
  EXPECT_NE(CheckPlanRequest(r.get()).find("spin_deg_s"), std::string::npos);
  // The epoch spingrasp-plan --epoch caps, the daemon caps too (and the deadline with it).
  r = CardanRequest();
  r->epoch_unix_s = 1e12;
  EXPECT_NE(CheckPlanRequest(r.get()).find("PlanRequest.epoch_unix_s"), std::string::npos);
  r = CardanRequest();
  r->deadline_unix_s = 1e12;
  EXPECT_NE(CheckPlanRequest(r.get()).find("PlanRequest.deadline_unix_s"), std::string::npos);
}

TEST(ToOnlineRequest, CardanAndQuaternionFormsGiveTheSameState) {
  const Scenario& s = Reference();
  auto cardan = CardanRequest();
  const OnlineRequest a = ToOnlineRequest(cardan.get(), s.target);
  const OnlineRequest expected = OnlineRequest::FromCardanAtEpoch(s.target, 40, 20, 10, -3);
  EXPECT_LT((a.R_OT_epoch - expected.R_OT_epoch).norm(), 1e-12);
  auto quaternion = CardanRequest();
  SetQuaternionState(&quaternion.get(), s.target, a);
  const OnlineRequest b = ToOnlineRequest(quaternion.get(), s.target);
  EXPECT_LT((a.R_OT_epoch - b.R_OT_epoch).norm(), 1e-9);
  EXPECT_NEAR(a.spin_rate, b.spin_rate, 1e-12);
  EXPECT_EQ(b.prediction_window_s, 100.0);
}

TEST(ToTableEntries, SkipsEntriesThatDoNotFitTheProblem) {
  storage::LookupEntry good;
  good.key = storage::GridPoint{3, 30, 0, 45, -4};
  good.p1.assign(14, 0.1);
  storage::LookupEntry short_p1 = good;
  short_p1.key.task_id = 4;
  short_p1.p1.resize(5);
  storage::LookupEntry nan_p1 = good;
  nan_p1.key.task_id = 5;
  nan_p1.p1[2] = std::nan("");
  std::vector<std::string> skipped;
  const std::vector<TableEntry> e = ToTableEntries({good, short_p1, nan_p1}, 14, &skipped);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].task_id, 3);
  EXPECT_EQ(e[0].key.phi3_deg, 45);
  EXPECT_EQ(e[0].p1.size(), 14);
  ASSERT_EQ(skipped.size(), 2u);
  EXPECT_NE(skipped[0].find("task 4"), std::string::npos);
  EXPECT_EQ(P1Size(Reference()), 14);
}

// p1's size as the protocol counts it (no problem built) is the problem's own, with and without a
// freed mating point (which travels apart from p1) and with another interior point count.
TEST(P1Size, IsTheApproachProblemsSplineParameterCount) {
  for (const bool free : {false, true}) {
    for (const int interior : {0, 1}) {  // 2 would exceed the AD limit (kMaxAdDirections)
      ApproachOptions options;
      options.free_mating_point = free;
      options.interior_points = interior;
      options.constrain_tracking = false;  // the count does not depend on it; construction is cheaper
      const ApproachProblem problem(Reference(), GraspTask(), options);
      EXPECT_EQ(P1Size(Reference(), options), problem.num_spline_parameters()) << free << " " << interior;
    }
  }
}

TEST(ToTableEntries, CarriesTheMatingPointAndSkipsANonFiniteOne) {
  storage::LookupEntry without;
  without.key = storage::GridPoint{3, 30, 0, 45, -4};
  without.p1.assign(14, 0.1);
  storage::LookupEntry with = without;
  with.key.task_id = 4;
  with.mating_point = storage::MatingPoint{0.25, -0.125};
  storage::LookupEntry nan_point = with;
  nan_point.key.task_id = 5;
  nan_point.mating_point->z = std::nan("");
  std::vector<std::string> skipped;
  const std::vector<TableEntry> e = ToTableEntries({without, with, nan_point}, 14, &skipped);
  ASSERT_EQ(e.size(), 2u);
  EXPECT_FALSE(e[0].mating_point);
  ASSERT_TRUE(e[1].mating_point);
  EXPECT_EQ(*e[1].mating_point, Vector2d(0.25, -0.125));
  ASSERT_EQ(skipped.size(), 1u);
  EXPECT_NE(skipped[0].find("task 5"), std::string::npos) << skipped[0];
  EXPECT_NE(skipped[0].find("mating point"), std::string::npos) << skipped[0];
}

// A start row as the coordinator stores it, with a straight p1 of 14 parameters.
storage::StartRow StoredStart(int index, bool feasible, double gamma_margin,
                              std::optional<storage::MatingPoint> mating_point = std::nullopt) {
  storage::StartRow row;
  row.start_index = index;
  row.approach_status = "solved";
  row.stabilisation_status = "solved";
  row.feasible = feasible;
  row.gamma_energy = 1.0;
  row.gamma_margin = gamma_margin;
  row.p1.assign(14, 0.01 * (index + 1));
  row.mating_point = mating_point;
  return row;
}

// A file with one table of two grid points (30, 0, 45, +4) and (30, 0, 0, +4), 2 starts per pass, whose
// tasks' results are `rows[task]`, committed as a coordinator does.
std::string TableFile(const std::string& name, int search_passes, const std::vector<std::vector<storage::StartRow>>& rows) {
  const Scenario& s = Reference();
  const std::string path = TempDir(name) + "/table.db";
  storage::Database db(path);
  db.PutScenario(s.content_hash, s.name, s.content);
  storage::TableSpec spec;
  spec.name = name;
  spec.scenario_hash = s.content_hash;
  spec.grid_name = "two";
  spec.starts_per_task = 2;
  spec.search_passes = search_passes;
  spec.seed = 1;
  spec.build_version = "test";
  const std::int64_t id = db.CreateTable(spec, {{0, 30, 0, 45, 4}, {1, 30, 0, 0, 4}});
  for (std::int64_t task = 0; task < 2; ++task) {
    const auto lease = db.LeaseNextPending(id, "w", 1e9, 1.0);
    EXPECT_TRUE(lease);
    if (!lease) break;
    EXPECT_EQ(db.CommitResult(id, lease->point.task_id, "w", lease->attempt, rows[task], {2.0, 1.0}),
              storage::CommitOutcome::kCommitted);
  }
  return path;
}

LoadedTable LoadReadOnly(const std::string& path, const std::string& name) {
  storage::DatabaseOptions read_only;
  read_only.mode = storage::OpenMode::kReadOnly;
  storage::Database db(path, read_only);
  return LoadTable(db, name, storage::LookupRule::kBestMargin);
}

// The daemon's read of a table (LoadTable on a read-only connection, best-margin look-up) returns each
// entry's mating point as the coordinator stored it (start 1 is the best-margin entry).
TEST(LoadTable, ReturnsTheMatingPointOfEachEntry) {
  const std::string path =
      TableFile("mp", 1,
                {{StoredStart(0, true, 0.5, storage::MatingPoint{0.125, -0.0625}),
                  StoredStart(1, true, 0.25, storage::MatingPoint{0.25, -0.0625})},
                 {StoredStart(0, true, 0.5), StoredStart(1, true, 0.25)}});
  const LoadedTable t = LoadReadOnly(path, "mp");
  EXPECT_TRUE(t.skipped.empty());
  ASSERT_EQ(t.entries.size(), 2u);
  EXPECT_EQ(t.entries[0].start_index, 1);
  ASSERT_TRUE(t.entries[0].mating_point);
  EXPECT_EQ(*t.entries[0].mating_point, Vector2d(0.25, -0.0625));
  EXPECT_FALSE(t.entries[1].mating_point);
}

// A fallback table (two passes): the point that fell back is served from its second pass, with that
// start's mating point; the point its first pass reached from the Observation Point, without one.
TEST(LoadTable, AFallbackTableServesEachEntryFromItsPassWithItsMatingPoint) {
  const std::string path =
      TableFile("mpf", 2,
                {{StoredStart(0, false, 0.5), StoredStart(1, false, 0.125),
                  StoredStart(2, true, 0.75, storage::MatingPoint{0.125, -0.25}),
                  StoredStart(3, true, 0.375, storage::MatingPoint{-0.5, 0.25})},
                 {StoredStart(0, true, 0.5), StoredStart(1, false, 0.25)}});
  const LoadedTable t = LoadReadOnly(path, "mpf");
  EXPECT_TRUE(t.skipped.empty());
  ASSERT_EQ(t.entries.size(), 2u);
  EXPECT_EQ(t.entries[0].start_index, 3);
  ASSERT_TRUE(t.entries[0].mating_point);
  EXPECT_EQ(*t.entries[0].mating_point, Vector2d(-0.5, 0.25));
  EXPECT_EQ(t.entries[1].start_index, 0);
  EXPECT_FALSE(t.entries[1].mating_point);
}

// The daemon shifts the scenario's manoeuvre to the chosen grasp time; the client rebuilds the task
// from its own state at the reply's grasp time. Both must describe the same motion. The "plan" here
// is a straight-line p1 (NOT a validated plan: the result is marked success only to exercise the
// codec); the independent re-check must then see the same samples and the same (failing) verdict.
TEST(FillPlanReply, ReplyTrajectoryAndClientRecheckAgreeAtAShiftedGraspTime) {
  const Scenario& s = Reference();
  const OnlineRequest state = OnlineRequest::FromCardanAtEpoch(s.target, 40, 20, 10, 3.0);
  const TargetMotion motion = state.Motion(s.target);
  const double t_grasp = 41.7;  // as extended mode could choose
  OnlinePlanResult result;
  result.status = OnlineStatus::kSuccess;
  result.grasp_time_s = t_grasp;
  result.time_offset_s = t_grasp - s.phases.GraspTime();
  result.task = TaskAt(s.target, motion, t_grasp);
  ApproachProblem problem(s, result.task);
  result.p1 = problem.StraightLineTo(s.theta_in + Eigen::VectorXd::Constant(7, 0.2));
  ManeuverParameters params;
  params.task = result.task;
  params.p1 = result.p1;
  result.trajectory = SimulateManeuver(s, params);
  result.validation = ValidateTrajectory(s, result.trajectory);
  TableEntry entry;
  entry.key = LookupKey{30, 0, 45, 4};
  entry.task_id = 9;
  result.entry = 0;

  auto request = CardanRequest();
  dds::Owned<spingrasp_msg_PlanReply> reply;
  FillPlanReply(JobFor(request.get(), {entry}), result, 5, &reply.get());
  EXPECT_EQ(ValidatePlanReplyWithoutStabilisation(reply.get()), "");
  EXPECT_NE(dds::ValidatePlanReply(reply.get()), "");  // proto wants p3 in a success; none is planned
  EXPECT_EQ(reply->entry_task_id, 9);
  ASSERT_GT(reply->trajectory._length, 10u);
  EXPECT_NEAR(reply->trajectory._buffer[0].t_s, s.phases.t0 + result.time_offset_s, 1e-9);
  EXPECT_LE(reply->trajectory._length, result.trajectory.samples.size() / 5 + 2);

  const Recheck check = RecheckReply(s, state, reply.get());
  EXPECT_EQ(check.samples_compared, static_cast<int>(reply->trajectory._length));
  EXPECT_LT(check.max_joint_error_rad, 1e-6) << check.BriefReport();  // RK4 against Dormand-Prince in tracking
  EXPECT_EQ(check.feasible, result.validation.feasible);
  EXPECT_NEAR(check.report.gamma_margin, result.validation.gamma_margin, 1e-5 * result.validation.gamma_margin + 1e-9);

  // The trajectory CSV: comment lines, a header, one row per sample.
  const std::string csv = JointTrajectoryCsv(reply.get());
  std::istringstream in(csv);
  std::string line;
  int comments = 0, rows = 0;
  while (std::getline(in, line)) (line.rfind("#", 0) == 0 ? comments : rows)++;
  EXPECT_GE(comments, 3);
  EXPECT_EQ(rows, static_cast<int>(reply->trajectory._length) + 1);

  // A re-check of a reply that is not a success is a caller error.
  reply->status = spingrasp_msg_PLAN_INFEASIBLE;
  EXPECT_THROW(RecheckReply(s, state, reply.get()), std::invalid_argument);
}

// A plan that starts off the Observation Point: the reply carries its mating point, and the client's
// re-check simulates from there (the Servicer's manoeuvre checked, the same joint samples); the same
// reply with the mating point at the Observation Point is re-checked without a Servicer manoeuvre.
// As above, a straight-line p1 marked success only to exercise the codec.
TEST(FillPlanReply, ReplyCarriesThePlansMatingPointAndTheRecheckStartsThere) {
  const Scenario& s = Reference();
  const OnlineRequest state = OnlineRequest::FromCardanAtEpoch(s.target, 40, 20, 10, 3.0);
  OnlinePlanResult result;
  result.status = OnlineStatus::kSuccess;
  result.grasp_time_s = s.phases.GraspTime();
  result.task = TaskAt(s.target, state.Motion(s.target), result.grasp_time_s);
  ApproachProblem problem(s, result.task);
  result.p1 = problem.StraightLineTo(s.theta_in + Eigen::VectorXd::Constant(7, 0.2));
  result.mating_point = s.servicer_maneuver.observation_point + Vector2d(0.05, -0.02);
  ManeuverParameters params;
  params.task = result.task;
  params.p1 = result.p1;
  params.mating_point = result.mating_point;
  result.trajectory = SimulateManeuver(s, params);
  result.validation = ValidateTrajectory(s, result.trajectory);
  result.entry = 0;
  TableEntry entry;
  entry.mating_point = result.mating_point;

  dds::Owned<spingrasp_msg_PlanReply> reply;
  FillPlanReply(JobFor(CardanRequest().get(), {entry}), result, 5, &reply.get());
  EXPECT_EQ(reply->mating_point_x, result.mating_point(0));
  EXPECT_EQ(reply->mating_point_z, result.mating_point(1));
  EXPECT_EQ(ValidatePlanReplyWithoutStabilisation(reply.get()), "");

  const Recheck check = RecheckReply(s, state, reply.get());
  EXPECT_TRUE(check.report.servicer_maneuver_planned) << check.BriefReport();
  EXPECT_EQ(check.samples_compared, static_cast<int>(reply->trajectory._length));
  EXPECT_LT(check.max_joint_error_rad, 1e-6) << check.BriefReport();  // RK4 against Dormand-Prince in tracking
  EXPECT_NEAR(check.report.gamma_margin, result.validation.gamma_margin, 1e-5 * result.validation.gamma_margin + 1e-9);

  reply->mating_point_x = s.servicer_maneuver.observation_point(0);
  reply->mating_point_z = s.servicer_maneuver.observation_point(1);
  EXPECT_FALSE(RecheckReply(s, state, reply.get()).report.servicer_maneuver_planned);
}

TEST(FillPlanReply, FailureCarriesTheMessageAndNoPlan) {
  OnlinePlanResult result;
  result.status = OnlineStatus::kNoEntry;
  result.message = "the table has no feasible entries";
  dds::Owned<spingrasp_msg_PlanReply> reply;
  FillPlanReply(JobFor(CardanRequest().get()), result, 1, &reply.get());
  EXPECT_EQ(reply->status, spingrasp_msg_PLAN_NO_ENTRY);
  EXPECT_EQ(std::string(dds::GetString(reply->message)), result.message);
  EXPECT_EQ(reply->trajectory._length, 0u);
  EXPECT_EQ(reply->mating_point_x, 0.0);
  EXPECT_EQ(reply->mating_point_z, 0.0);
  EXPECT_EQ(dds::ValidatePlanReply(reply.get()), "");
  EXPECT_EQ(reply->entry_distance, -1.0) << "no entry to be near to";
}

// A re-send is a copy of the sample, NaN fields included; any other difference is named.
TEST(DifferingField, NamesTheFirstFieldInWhichTwoRequestsDiffer) {
  const auto a = CardanRequest();
  EXPECT_EQ(DifferingField(a.get(), a.get()), "");
  auto b = CardanRequest();
  b->epoch_unix_s = a->epoch_unix_s;
  b->deadline_unix_s = a->deadline_unix_s;
  EXPECT_EQ(DifferingField(a.get(), b.get()), "");
  b->phi1_deg = std::nan("");
  auto c = CardanRequest();
  c->epoch_unix_s = a->epoch_unix_s;
  c->deadline_unix_s = a->deadline_unix_s;
  c->phi1_deg = b->phi1_deg;
  EXPECT_EQ(DifferingField(b.get(), c.get()), "");
  EXPECT_EQ(DifferingField(a.get(), b.get()), "phi1_deg");
  c = CardanRequest();
  c->epoch_unix_s = a->epoch_unix_s + 1.0;
  c->deadline_unix_s = a->deadline_unix_s;
  EXPECT_EQ(DifferingField(a.get(), c.get()), "epoch_unix_s");
  c->epoch_unix_s = a->epoch_unix_s;
  c->orientation_wxyz[2] = 0.5;
  EXPECT_EQ(DifferingField(a.get(), c.get()), "orientation_wxyz[2]");
  c->orientation_wxyz[2] = a->orientation_wxyz[2];
  dds::SetString(c->table_name, "other", "PlanRequest.table_name");
  EXPECT_EQ(DifferingField(a.get(), c.get()), "table_name");
  const std::string message = ReusedIdMessage(a.get(), c.get());
  EXPECT_NE(message.find("PlanRequest.request_id: 'r' of client 'c'"), std::string::npos) << message;
  EXPECT_NE(message.find("another table_name"), std::string::npos) << message;
}

TEST(FillPlanReply, NoEntryCarriesTheDistanceToTheNearestEntry) {
  OnlinePlanResult result;
  result.status = OnlineStatus::kNoEntry;
  result.message = "no entry within 5 of the key";
  result.key_distance = 12.5;
  std::vector<TableEntry> entries(1);
  dds::Owned<spingrasp_msg_PlanReply> reply;
  FillPlanReply(JobFor(CardanRequest().get(), entries), result, 1, &reply.get());
  EXPECT_EQ(reply->entry_distance, 12.5);
  EXPECT_EQ(reply->entry_key[0], 0.0) << "no entry was used";
}

}  // namespace
}  // namespace spingrasp::services::testing

namespace spingrasp::services::testing {
namespace {

// A zeroed PlanReply (what an unregistered instance's invalid sample holds, its keys aside) must not
// read as a plan: status 0 is PLAN_STATUS_UNKNOWN and protocol_version 0 is refused naming both.
TEST(PlanProtocol, AZeroedReplyNeverReadsAsAPlan) {
  static_assert(spingrasp_msg_PLAN_STATUS_UNKNOWN == 0 && spingrasp_msg_PLAN_SUCCESS != 0, "0 must not be success");
  dds::Owned<spingrasp_msg_PlanReply> zeroed;
  dds::SetString(zeroed->client_id, "c", "PlanReply.client_id");
  dds::SetString(zeroed->request_id, "r", "PlanReply.request_id");
  EXPECT_NE(zeroed->status, spingrasp_msg_PLAN_SUCCESS);
  EXPECT_EQ(dds::ToString(zeroed->status), "unknown");
  const std::string error = ValidatePlanReplyWithoutStabilisation(zeroed.get());
  EXPECT_NE(error.find("PlanReply.protocol_version: 0"), std::string::npos) << error;
  EXPECT_NE(error.find("plan protocol " + std::to_string(spingrasp_msg_PLAN_PROTOCOL_VERSION)), std::string::npos)
      << error;
  zeroed->protocol_version = spingrasp_msg_PLAN_PROTOCOL_VERSION;
  EXPECT_NE(dds::ValidatePlanReply(zeroed.get()).find("PlanReply.status: PLAN_STATUS_UNKNOWN"), std::string::npos)
      << dds::ValidatePlanReply(zeroed.get());
  // A success of another (later) version is refused before anything else is read.
  zeroed->status = spingrasp_msg_PLAN_SUCCESS;
  zeroed->protocol_version = spingrasp_msg_PLAN_PROTOCOL_VERSION + 1;
  const std::string later = dds::ValidatePlanReply(zeroed.get());
  EXPECT_NE(later.find("PlanReply.protocol_version: " + std::to_string(spingrasp_msg_PLAN_PROTOCOL_VERSION + 1)),
            std::string::npos)
      << later;
}

TEST(PlanProtocol, ARequestOfAnotherVersionIsRefusedNamingBothVersions) {
  for (const int version : {0, 1, spingrasp_msg_PLAN_PROTOCOL_VERSION + 1}) {
    auto r = CardanRequest();
    r->protocol_version = version;
    const std::string error = CheckPlanRequest(r.get());
    EXPECT_EQ(error.rfind("PlanRequest.protocol_version: " + std::to_string(version) + " but this build speaks plan "
                          "protocol " + std::to_string(spingrasp_msg_PLAN_PROTOCOL_VERSION), 0),
              0u)
        << error;
  }
  EXPECT_EQ(CardanRequest()->protocol_version, spingrasp_msg_PLAN_PROTOCOL_VERSION);
}

// The key kind is the table's key itself: decoded, its key at the paper-mode grasp time is what was
// sent, and its motion is the planner's own conversion of that key (FromKeyAtPaperGraspTime), which
// the quaternion form of the same Target decodes to as well.
TEST(PlanProtocol, KeyAtGraspKindDecodesToTheKeyAndTheEpochStateOfIt) {
  const Scenario& s = Reference();
  const LookupKey key{30, 0, 45, 4};
  auto by_key = CardanRequest();
  SetKeyAtGraspState(&by_key.get(), key, s.phases.GraspTime());
  const PlanJob job = JobFor(by_key.get());
  ASSERT_TRUE(job.key_known);
  EXPECT_EQ(job.key_time_s, s.phases.GraspTime());
  EXPECT_NEAR(job.key.phi1_deg, key.phi1_deg, 1e-9);
  EXPECT_NEAR(job.key.phi2_deg, key.phi2_deg, 1e-9);
  EXPECT_NEAR(job.key.phi3_deg, key.phi3_deg, 1e-9);
  EXPECT_NEAR(job.key.spin_deg_s, key.spin_deg_s, 1e-12);
  const OnlineRequest planner = OnlineRequest::FromKeyAtPaperGraspTime(s, key);
  EXPECT_LT((job.state.R_OT_epoch - planner.R_OT_epoch).norm(), 1e-12);
  EXPECT_NEAR(job.state.spin_rate, planner.spin_rate, 1e-15);
  auto by_quaternion = CardanRequest();
  SetQuaternionState(&by_quaternion.get(), s.target, planner);
  const PlanJob from_quaternion = JobFor(by_quaternion.get());
  EXPECT_LT((from_quaternion.state.R_OT_epoch - job.state.R_OT_epoch).norm(), 1e-9);
  EXPECT_NEAR(from_quaternion.key.phi3_deg, key.phi3_deg, 1e-7);
  // The key at another time: its key at the paper-mode grasp time is the spin's 20 - 12.5 s earlier
  // orientation, as the Target's own motion model gives it.
  auto later = CardanRequest();
  SetKeyAtGraspState(&later.get(), key, 20.0);
  const PlanJob shifted = JobFor(later.get());
  const GraspTask task = GraspTask::FromDegrees(key.phi1_deg, key.phi2_deg, key.phi3_deg, key.spin_deg_s);
  const TargetMotion motion = TargetMotion::FromCardan(s.target, task.phi, 20.0, task.spin_rate);
  const LookupKey expected = LookupKey::FromTask(TaskAt(s.target, motion, s.phases.GraspTime()));
  EXPECT_NEAR(shifted.key.phi3_deg, expected.phi3_deg, 1e-9);
  EXPECT_GT(KeyDistance(shifted.key, key), 10.0) << "7.5 s of spin at 4 deg/s is 30 deg";
  // Its time must lie inside the prediction window.
  later->key_grasp_time_s = later->prediction_window_s + 1.0;
  PlanJob refused;
  const PlanTable table{"t", std::make_shared<const Scenario>(s), nullptr};
  EXPECT_NE(DecodePlanRequest(later.get(), &table, RequestLimits(), &refused).find("PlanRequest.key_grasp_time_s"),
            std::string::npos);
}

// Every reply echoes the epoch, and the key whenever the state can be read: a refusal for another
// field still carries it; an unknown table (whose Target is unknown) does not.
TEST(PlanProtocol, ErrorRepliesEchoTheEpochAndTheKeyWhenItCanBeRead) {
  const Scenario& s = Reference();
  const PlanTable table{"t", std::make_shared<const Scenario>(s), nullptr};
  auto r = CardanRequest();
  r->time_budget_s = 1e6;
  PlanJob job;
  const std::string error = DecodePlanRequest(r.get(), &table, RequestLimits(), &job);
  EXPECT_NE(error.find("PlanRequest.time_budget_s"), std::string::npos) << error;
  ASSERT_TRUE(job.key_known);
  dds::Owned<spingrasp_msg_PlanReply> reply;
  FillErrorReply(job, spingrasp_msg_PLAN_BAD_REQUEST, error, &reply.get());
  EXPECT_EQ(dds::ValidatePlanReply(reply.get()), "");
  EXPECT_EQ(reply->epoch_unix_s, r->epoch_unix_s);
  EXPECT_TRUE(reply->request_key_known);
  const LookupKey expected = LookupKey::FromTask(
      TaskAt(s.target, OnlineRequest::FromCardanAtEpoch(s.target, 40, 20, 10, -3).Motion(s.target), s.phases.GraspTime()));
  EXPECT_NEAR(reply->request_key[2], expected.phi3_deg, 1e-9);
  EXPECT_EQ(reply->request_key_time_s, s.phases.GraspTime());
  EXPECT_EQ(ReplyAnswersJob(reply.get(), job), "");
  reply->request_key[1] += 1e-6;
  EXPECT_NE(ReplyAnswersJob(reply.get(), job).find("PlanReply.request_key[1]"), std::string::npos);
  reply->epoch_unix_s += 1.0;
  EXPECT_NE(ReplyAnswersJob(reply.get(), job).find("PlanReply.epoch_unix_s"), std::string::npos);

  PlanJob unknown;
  EXPECT_NE(DecodePlanRequest(r.get(), nullptr, RequestLimits(), &unknown).find("PlanRequest.time_budget_s"),
            std::string::npos);
  EXPECT_FALSE(unknown.key_known);
  dds::Owned<spingrasp_msg_PlanReply> no_key;
  FillErrorReply(unknown, spingrasp_msg_PLAN_BAD_REQUEST, "x", &no_key.get());
  EXPECT_FALSE(no_key->request_key_known);
  EXPECT_EQ(no_key->epoch_unix_s, r->epoch_unix_s);
}

// The reply's phase spans against the scenario's phase times: every sample's phase (SamplePhases,
// and the CSV's phase column) is the one its time falls in, a boundary instant the earlier phase's.
TEST(PlanProtocol, PhaseSpansFollowTheScenariosPhaseTimes) {
  const Scenario& s = Reference();
  const OnlineRequest state = OnlineRequest::FromCardanAtEpoch(s.target, 40, 20, 10, 3.0);
  OnlinePlanResult result;
  result.status = OnlineStatus::kSuccess;
  result.grasp_time_s = 20.0;
  result.time_offset_s = result.grasp_time_s - s.phases.GraspTime();
  result.task = TaskAt(s.target, state.Motion(s.target), result.grasp_time_s);
  ApproachProblem problem(s, result.task);
  result.p1 = problem.StraightLineTo(s.theta_in + Eigen::VectorXd::Constant(7, 0.2));
  ManeuverParameters params;
  params.task = result.task;
  params.p1 = result.p1;
  result.trajectory = SimulateManeuver(s, params);
  dds::Owned<spingrasp_msg_PlanReply> reply;
  FillPlanReply(JobFor(CardanRequest().get()), result, 7, &reply.get());
  EXPECT_EQ(ValidatePlanReplyWithoutStabilisation(reply.get()), "");
  ASSERT_EQ(reply->phases._length, 2u) << "approach and tracking (no stabilisation planned)";
  const double tracking_start = s.phases.t0 + s.phases.approach + result.time_offset_s;
  EXPECT_NEAR(reply->phases._buffer[0].start_s, s.phases.t0 + result.time_offset_s, 1e-12);
  EXPECT_NEAR(reply->phases._buffer[0].end_s, tracking_start, 1e-12);
  EXPECT_NEAR(reply->phases._buffer[1].end_s, result.grasp_time_s, 1e-9);
  const std::vector<spingrasp_msg_PlanPhase> phases = SamplePhases(reply.get());
  for (uint32_t i = 0; i < reply->trajectory._length; ++i) {
    const double t = reply->trajectory._buffer[i].t_s;
    EXPECT_EQ(phases[i], t <= tracking_start + 1e-9 ? spingrasp_msg_PHASE_APPROACH : spingrasp_msg_PHASE_TRACKING)
        << "sample " << i << " at " << t;
  }
  const std::string csv = JointTrajectoryCsv(reply.get());
  EXPECT_NE(csv.find("\nt_s,phase,theta_1"), std::string::npos);
  EXPECT_EQ(CountOccurrences(csv, ",tracking,"), static_cast<int>(reply->phases._buffer[1].sample_count));
  EXPECT_EQ(CountOccurrences(csv, "# phase: "), 2);
}

}  // namespace
}  // namespace spingrasp::services::testing
