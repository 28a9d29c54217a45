// Both directions of the planning daemon's messages beyond the IDL's own checks (proto/validate.h):
// a client fills a PlanRequest (InitPlanRequest, Set*State), the daemon checks and decodes it
// (CheckPlanRequest, ToOnlineRequest) and encodes its PlanReply (FillPlanReply, FillErrorReply), the
// client checks and decodes the reply (ValidatePlanReplyWithoutStabilisation, JointTrajectoryCsv).
#pragma once

#include <string>
#include <vector>

#include "planner/lookup/online_planner.h"
#include "proto/messages.h"

namespace spingrasp::protocol {

// ---- requests -----------------------------------------------------------------------------------

// Domain limits of a request (beyond proto's ValidatePlanRequest, which checks finiteness, ids,
// enums, the quaternion's norm and positive times).
struct RequestLimits {
  double max_prediction_window_s = 3600.0;
  double max_time_budget_s = 600.0;
  double max_spin_deg_s = 90.0;  // GraspTask's limit; the table's own range is +-4 deg/s
  double max_epoch_unix_s = 1e10;  // epochs and deadlines (year 2286), as spingrasp-plan --epoch takes them
};

// "" when `request` is acceptable; otherwise the first problem, naming the field, e.g.
// "PlanRequest.phi2_deg: 120 is outside [-90, 90]". Cardan requests: phi1, phi3 in [-360, 360],
// phi2 in [-90, 90] (the Cardan branch), |spin| <= max_spin_deg_s; epoch and deadline in
// [0, max_epoch_unix_s]; the prediction window at least
// `min_window_s` (the scenario's grasp time, when known) and at most the limit.
std::string CheckPlanRequest(const spingrasp_msg_PlanRequest& request, const RequestLimits& limits = RequestLimits(),
                             double min_window_s = 0.0);

// The first field, by its name ("phi1_deg", "orientation_wxyz[2]"), in which two requests with the
// same ids differ; "" when their contents are the same to the bit (a re-send is a copy of the
// sample, so a NaN field equals itself). The ids themselves are not compared.
std::string DifferingField(const spingrasp_msg_PlanRequest& earlier, const spingrasp_msg_PlanRequest& later);

// The bad-request message for a request whose ids an earlier request of other content used, naming
// the field that differs.
std::string ReusedIdMessage(const spingrasp_msg_PlanRequest& earlier, const spingrasp_msg_PlanRequest& later);

// The planner's view of a request (call after CheckPlanRequest). Throws std::invalid_argument when
// the state is not a flat spin about the Target's major axis (quaternion requests).
OnlineRequest ToOnlineRequest(const spingrasp_msg_PlanRequest& request, const TargetSpec& target);

// Fills the fields of a request that a client sets: ids, table, mode, window, budget and deadline
// (deadline = now + deadline_s), epoch = now; the state is set by one of the two helpers after it.
void InitPlanRequest(spingrasp_msg_PlanRequest* request, const std::string& client_id, const std::string& request_id,
                     const std::string& table, spingrasp_msg_PlanMode mode, double window_s, double budget_s,
                     double deadline_s);
void SetCardanState(spingrasp_msg_PlanRequest* request, double phi1_deg, double phi2_deg, double phi3_deg,
                    double spin_deg_s);
// Quaternion + angular velocity of `request` at its epoch (e.g. from OnlineRequest::FromKeyAtPaperGraspTime).
void SetQuaternionState(spingrasp_msg_PlanRequest* request, const TargetSpec& target, const OnlineRequest& state);

// ---- replies ------------------------------------------------------------------------------------

spingrasp_msg_PlanStatus ToPlanStatus(OnlineStatus status);

// A reply with `status` and `message` (ids copied from the request), entry_distance -1 (no entry
// looked up), every other field zero.
void FillErrorReply(const spingrasp_msg_PlanRequest& request, spingrasp_msg_PlanStatus status,
                    const std::string& message, spingrasp_msg_PlanReply* reply);

// A reply from the planner's result. The trajectory is the validated one at every `stride`-th
// sample (and the last), times since the epoch; cut to the IDL bound by a larger stride if needed.
// The mating point is the plan's (OnlinePlanResult::mating_point: its entry's, else the Observation
// Point); 0, 0 in a reply that is not a success. entry_distance: to the entry used or last tried, for
// no-entry to the nearest one, for every status.
void FillPlanReply(const spingrasp_msg_PlanRequest& request, const OnlinePlanResult& result,
                   const std::vector<TableEntry>& entries, int stride, spingrasp_msg_PlanReply* reply);

// proto's ValidatePlanReply, except that an empty p3 in a success is accepted (a plan made with
// OnlineOptions::plan_stabilisation false; ValidatePlanReply asks for p3 in every success).
std::string ValidatePlanReplyWithoutStabilisation(const spingrasp_msg_PlanReply& reply);

// The reply's joint trajectory as CSV: "t_s,theta_1..theta_7,theta_dot_1..theta_dot_7" (time since
// the epoch, radians), one row per sample, preceded by "# key: value" comment lines.
std::string JointTrajectoryCsv(const spingrasp_msg_PlanReply& reply);

}  // namespace spingrasp::protocol
