// Tests of the message validators: well-formed messages pass, and each kind of defect is reported
// with the offending field's name.
#include "proto/validate.h"

#include <cmath>
#include <cstring>
#include <limits>

#include "tests/proto/test_support.h"

namespace spingrasp::dds {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// The error names `field` (and so is not empty).
::testing::AssertionResult Names(const std::string& error, const std::string& field) {
  if (error.find(field) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "error \"" << error << "\" does not name " << field;
}

TEST(Validate, WellFormedMessagesPass) {
  EXPECT_EQ(ValidateScenarioAnnouncement(*testing::MakeScenarioAnnouncement(1)), "");
  EXPECT_EQ(ValidateWorkerStatus(*testing::MakeWorkerStatus(1)), "");
  EXPECT_EQ(ValidateWorkRequest(*testing::MakeWorkRequest(1)), "");
  EXPECT_EQ(ValidateTaskAssignment(*testing::MakeTaskAssignment(1)), "");
  EXPECT_EQ(ValidateTaskResult(*testing::MakeTaskResult(1, 100, 14)), "");
  EXPECT_EQ(ValidateTaskResult(*testing::MakeTaskResult(1, 100, 14), {100, 14, 14}), "");
  EXPECT_EQ(ValidateResultAck(*testing::MakeResultAck(1)), "");
  EXPECT_EQ(ValidateCoordinatorStatus(*testing::MakeCoordinatorStatus(1)), "");
  EXPECT_EQ(ValidatePlanRequest(*testing::MakePlanRequest(1)), "");
  EXPECT_EQ(ValidatePlanReply(*testing::MakePlanReply(1, 100, 14), {14, 14}), "");
}

TEST(Validate, NanOrInfinityNamesTheField) {
  auto result = testing::MakeTaskResult(1, 10, 14);
  result->starts._buffer[3].p1._buffer[7] = kNaN;
  EXPECT_TRUE(Names(ValidateTaskResult(*result), "TaskResult.starts[3].p1[7]"));

  result = testing::MakeTaskResult(1, 10, 14);
  result->starts._buffer[9].gamma_margin = -kInf;
  EXPECT_TRUE(Names(ValidateTaskResult(*result), "TaskResult.starts[9].gamma_margin"));

  // A mating point must be finite when it is there; without has_mating_point its fields are not read.
  result = testing::MakeTaskResult(1, 10, 14);
  ASSERT_TRUE(result->starts._buffer[5].has_mating_point);
  result->starts._buffer[5].mating_point_z = kNaN;
  EXPECT_TRUE(Names(ValidateTaskResult(*result), "TaskResult.starts[5].mating_point_z"));
  result->starts._buffer[5].has_mating_point = false;
  EXPECT_EQ(ValidateTaskResult(*result), "");
  result->starts._buffer[5].has_mating_point = true;
  result->starts._buffer[5].mating_point_z = 0.0;
  result->starts._buffer[5].mating_point_x = kInf;
  EXPECT_TRUE(Names(ValidateTaskResult(*result), "TaskResult.starts[5].mating_point_x"));

  auto assignment = testing::MakeTaskAssignment(1);
  assignment->phi3_deg = kNaN;
  EXPECT_TRUE(Names(ValidateTaskAssignment(*assignment), "TaskAssignment.phi3_deg"));

  auto request = testing::MakePlanRequest(1);
  request->angular_velocity_rad_s[2] = kInf;
  EXPECT_TRUE(Names(ValidatePlanRequest(*request), "PlanRequest.angular_velocity_rad_s[2]"));

  request = testing::MakePlanRequest(1);
  request->kind = spingrasp_msg_TARGET_CARDAN;
  request->spin_deg_s = kNaN;
  EXPECT_TRUE(Names(ValidatePlanRequest(*request), "PlanRequest.spin_deg_s"));

  auto reply = testing::MakePlanReply(1, 20, 14);
  reply->trajectory._buffer[11].theta_dot_rad_s[6] = kNaN;
  EXPECT_TRUE(Names(ValidatePlanReply(*reply), "PlanReply.trajectory[11].theta_dot_rad_s[6]"));
}

TEST(Validate, OversizeSequenceNamesTheField) {
  // Built by hand: the setters refuse oversize sequences, a buggy sender might not use them.
  auto result = testing::MakeTaskResult(1, 2, 14);
  std::vector<double> buffer(spingrasp_msg_MAX_PARAMS + 1, 0.0);
  spingrasp_msg_ParamSeq saved = result->starts._buffer[1].p3;
  result->starts._buffer[1].p3 = {static_cast<uint32_t>(buffer.size()), static_cast<uint32_t>(buffer.size()),
                                  buffer.data(), false};
  const std::string error = ValidateTaskResult(*result);
  result->starts._buffer[1].p3 = saved;  // restore what Owned frees
  EXPECT_TRUE(Names(error, "TaskResult.starts[1].p3"));
  EXPECT_NE(error.find("exceeds the bound 64"), std::string::npos) << error;

  auto reply = testing::MakePlanReply(1, 2, 14);
  const uint32_t length = reply->trajectory._length;
  reply->trajectory._length = spingrasp_msg_MAX_TRAJECTORY_SAMPLES + 1;
  const std::string reply_error = ValidatePlanReply(*reply);
  reply->trajectory._length = length;
  EXPECT_TRUE(Names(reply_error, "PlanReply.trajectory"));
}

TEST(Validate, ParameterCountsMustBeConsistentOrAsExpected) {
  auto result = testing::MakeTaskResult(1, 5, 14);
  SetSequence(result->starts._buffer[2].p1, std::vector<double>(13, 0.5), "p1");
  EXPECT_TRUE(Names(ValidateTaskResult(*result), "TaskResult.starts[2].p1"));

  result = testing::MakeTaskResult(1, 5, 14);
  EXPECT_EQ(ValidateTaskResult(*result), "");
  EXPECT_TRUE(Names(ValidateTaskResult(*result, {std::nullopt, 15, std::nullopt}), "TaskResult.starts[0].p1"));
  EXPECT_TRUE(Names(ValidateTaskResult(*result, {std::nullopt, std::nullopt, 13}), "TaskResult.starts[0].p3"));
  EXPECT_TRUE(Names(ValidateTaskResult(*result, {6, std::nullopt, std::nullopt}), "TaskResult.starts"));

  // An empty p3 (stabilisation not planned for that start) is allowed beside full ones; a non-empty
  // p3 of another size is not.
  result = testing::MakeTaskResult(1, 5, 14);
  SetSequence(result->starts._buffer[0].p3, std::vector<double>(), "p3");
  SetSequence(result->starts._buffer[3].p3, std::vector<double>(), "p3");
  EXPECT_EQ(ValidateTaskResult(*result), "");
  EXPECT_EQ(ValidateTaskResult(*result, {std::nullopt, std::nullopt, 14}), "");
  SetSequence(result->starts._buffer[4].p3, std::vector<double>(13, 0.5), "p3");
  EXPECT_TRUE(Names(ValidateTaskResult(*result), "TaskResult.starts[4].p3"));

  auto reply = testing::MakePlanReply(1, 10, 14);
  EXPECT_TRUE(Names(ValidatePlanReply(*reply, {15, std::nullopt}), "PlanReply.p1"));
}

TEST(Validate, StartIndicesDistinctAndInRange) {
  auto result = testing::MakeTaskResult(1, 4, 14);
  result->starts._buffer[3].start_index = 1;
  EXPECT_TRUE(Names(ValidateTaskResult(*result), "TaskResult.starts[3].start_index"));
  result->starts._buffer[3].start_index = 4;
  EXPECT_EQ(ValidateTaskResult(*result), "");
  EXPECT_TRUE(Names(ValidateTaskResult(*result, {4, 14, 14}), "TaskResult.starts[3].start_index"));
}

TEST(Validate, FailedTaskMayCarryNoStarts) {
  auto result = testing::MakeTaskResult(1, 0, 0);
  SetString(result->error, "poison task", "error");
  EXPECT_EQ(ValidateTaskResult(*result, {100, 14, 14}), "");
  SetString(result->error, "", "error");
  EXPECT_TRUE(Names(ValidateTaskResult(*result, {100, 14, 14}), "TaskResult.starts"));
}

TEST(Validate, IdsMustBePresentAndTerminated) {
  auto status = testing::MakeWorkerStatus(1);
  SetString(status->worker_id, "", "worker_id");
  EXPECT_TRUE(Names(ValidateWorkerStatus(*status), "WorkerStatus.worker_id"));

  auto request = testing::MakePlanRequest(1);
  std::memset(request->request_id, 'r', sizeof(request->request_id));  // no terminator
  EXPECT_TRUE(Names(ValidatePlanRequest(*request), "PlanRequest.request_id"));
  EXPECT_EQ(GetString(request->request_id).size(), sizeof(request->request_id));  // read safely anyway

  auto work = testing::MakeWorkRequest(1);
  SetString(work->scenario_hashes._buffer[1], "", "scenario_hashes[1]");
  EXPECT_TRUE(Names(ValidateWorkRequest(*work), "WorkRequest.scenario_hashes[1]"));
}

TEST(Validate, EnumsMustBeKnownValues) {
  auto ack = testing::MakeResultAck(1);
  ack->outcome = static_cast<spingrasp_msg_AckOutcome>(3);
  EXPECT_TRUE(Names(ValidateResultAck(*ack), "ResultAck.outcome"));
  auto request = testing::MakePlanRequest(1);
  request->mode = static_cast<spingrasp_msg_PlanMode>(-1);
  EXPECT_TRUE(Names(ValidatePlanRequest(*request), "PlanRequest.mode"));
  // One status type for both of a start's solves, but an approach is never unplanned.
  auto result = testing::MakeTaskResult(1, 4, 14);
  result->starts._buffer[2].stabilisation_status = spingrasp_msg_SOLVE_NOT_PLANNED;
  EXPECT_EQ(ValidateTaskResult(*result), "");
  result->starts._buffer[2].approach_status = spingrasp_msg_SOLVE_NOT_PLANNED;
  EXPECT_TRUE(Names(ValidateTaskResult(*result), "TaskResult.starts[2].approach_status: SOLVE_NOT_PLANNED"));
}

TEST(Validate, PlanRequestQuaternionAndPositiveWindows) {
  auto request = testing::MakePlanRequest(1);
  request->orientation_wxyz[0] = 0.9;
  EXPECT_TRUE(Names(ValidatePlanRequest(*request), "PlanRequest.orientation_wxyz"));
  request->kind = spingrasp_msg_TARGET_CARDAN;  // the quaternion is not used: only finiteness counts
  EXPECT_EQ(ValidatePlanRequest(*request), "");
  request->prediction_window_s = 0;
  EXPECT_TRUE(Names(ValidatePlanRequest(*request), "PlanRequest.prediction_window_s"));
}

TEST(Validate, PlanReplyConsistency) {
  auto reply = testing::MakePlanReply(1, 10, 14);
  reply->trajectory._buffer[5].t_s = reply->trajectory._buffer[4].t_s;
  EXPECT_TRUE(Names(ValidatePlanReply(*reply), "PlanReply.trajectory[5].t_s"));

  reply = testing::MakePlanReply(1, 0, 14);
  EXPECT_TRUE(Names(ValidatePlanReply(*reply), "PlanReply.trajectory"));  // a success without a plan
  reply->status = spingrasp_msg_PLAN_NO_ENTRY;
  EXPECT_EQ(ValidatePlanReply(*reply), "");
  SetString(reply->message, "", "message");
  EXPECT_TRUE(Names(ValidatePlanReply(*reply), "PlanReply.message"));
}

TEST(Validate, CoordinatorCountsAddUp) {
  auto status = testing::MakeCoordinatorStatus(1);
  status->total = status->done + status->failed + status->leased - 1;
  EXPECT_TRUE(Names(ValidateCoordinatorStatus(*status), "CoordinatorStatus.total"));
}

// Found by fuzz/dds_validate_fuzz: counts near the int64 limit overflowed the sum (undefined
// behaviour); they are compared without forming it, and negative counts are named, not summed.
TEST(Validate, CoordinatorCountsNearTheLimitsDoNotOverflow) {
  auto status = testing::MakeCoordinatorStatus(1);
  status->total = INT64_MAX;
  status->done = INT64_MAX;
  status->failed = INT64_MAX;
  status->leased = 0;
  EXPECT_TRUE(Names(ValidateCoordinatorStatus(*status), "CoordinatorStatus.total"));
  status->done = -5945264786027711236;
  status->failed = -8149489932555944163;
  EXPECT_TRUE(Names(ValidateCoordinatorStatus(*status), "CoordinatorStatus.done"));
}

}  // namespace
}  // namespace spingrasp::dds
