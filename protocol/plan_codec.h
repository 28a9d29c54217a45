// Both directions of the planning daemon's messages beyond the IDL's own checks (proto/validate.h):
// a client fills a PlanRequest (InitPlanRequest, Set*State); the daemon decodes it once into a typed
// PlanJob (DecodePlanRequest: the checks, the table, the Target's motion, the key) that its planning
// and its reply read (FillPlanReply, FillErrorReply), never the wire struct again; the client checks
// and decodes the reply (ValidatePlanReplyWithoutStabilisation, JointTrajectoryCsv) and decodes its
// own request the same way for its re-check.
#pragma once

#include <memory>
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

// The table a job is planned on, as the planner reads it (shared: a refresh of the daemon's tables
// does not change a job already decoded).
struct PlanTable {
  std::string name;
  std::shared_ptr<const Scenario> scenario;
  std::shared_ptr<const std::vector<TableEntry>> entries;  // may be empty (a client's own decoding)
};

// One request, decoded once: what the planning and the reply read.
struct PlanJob {
  std::string client_id, request_id;
  PlanTable table;                      // unset (no scenario) when the request's table is not served
  OnlineMode mode = OnlineMode::kPaper;
  double time_budget_s = 0.0;
  double deadline_unix_s = 0.0;
  double epoch_unix_s = 0.0;            // 0 when the request's was not finite
  spingrasp_msg_TargetStateKind kind = spingrasp_msg_TARGET_QUATERNION;
  OnlineRequest state;                  // the Target's motion from the epoch (valid when key_known)
  bool key_known = false;               // the state could be read (its fields and the table's Target)
  LookupKey key;                        // the state's key at key_time_s: what the table is looked up on
  double key_time_s = 0.0;              // the scenario's paper-mode grasp time, s after the epoch

  std::string Name() const { return client_id + "/" + request_id; }
  // min(time_budget_s, deadline - now - margin): what is left to plan at `now_unix_s`.
  double BudgetAt(double now_unix_s, double margin_s) const;
};

// Decodes `request` for `table` (nullptr: its table_name is not served). Returns "" when the job is
// plannable, else the first problem naming the field, as CheckPlanRequest does, then
// "PlanRequest.table_name: unknown table '...'", then the target state's ("PlanRequest: target
// state: ..."). `job` is filled as far as the request allows in either case (ids and epoch always;
// the state and key whenever its fields and the table's Target can be read), so that every reply can
// echo them.
std::string DecodePlanRequest(const spingrasp_msg_PlanRequest& request, const PlanTable* table,
                              const RequestLimits& limits, PlanJob* job);

// Fills the fields of a request that a client sets: ids, table, mode, window, budget and deadline
// (deadline = now + deadline_s), epoch = now; the state is set by one of the two helpers after it.
void InitPlanRequest(spingrasp_msg_PlanRequest* request, const std::string& client_id, const std::string& request_id,
                     const std::string& table, spingrasp_msg_PlanMode mode, double window_s, double budget_s,
                     double deadline_s);
void SetCardanState(spingrasp_msg_PlanRequest* request, double phi1_deg, double phi2_deg, double phi3_deg,
                    double spin_deg_s);
// TARGET_KEY_AT_GRASP: the Cardan angles and spin at key_grasp_time_s after the epoch (with the
// scenario's grasp time there, the table's key).
void SetKeyAtGraspState(spingrasp_msg_PlanRequest* request, const LookupKey& key, double key_grasp_time_s);
// Quaternion + angular velocity of `request` at its epoch (e.g. from OnlineRequest::FromKeyAtPaperGraspTime).
void SetQuaternionState(spingrasp_msg_PlanRequest* request, const TargetSpec& target, const OnlineRequest& state);

// ---- replies ------------------------------------------------------------------------------------

spingrasp_msg_PlanStatus ToPlanStatus(OnlineStatus status);

// The ids and epoch of a request that is not decoded (a refusal before DecodePlanRequest).
PlanJob JobIdsOf(const spingrasp_msg_PlanRequest& request);

// A reply with `status` and `message`: the protocol version, the job's ids, its epoch and (when
// known) its key echoed, entry_distance -1 (no entry looked up), every other field zero.
void FillErrorReply(const PlanJob& job, spingrasp_msg_PlanStatus status, const std::string& message,
                    spingrasp_msg_PlanReply* reply);

// A reply from the planner's result for `job` (entries: the job's table's). The trajectory is the
// validated one at every `stride`-th sample (and the last), times since the epoch; cut to the IDL
// bound by a larger stride if needed; its phase spans from the scenario's phase times and each
// sample's phase. The mating point is the plan's (OnlinePlanResult::mating_point: its entry's, else
// the Observation Point); 0, 0 in a reply that is not a success. entry_distance: to the entry used
// or last tried, for no-entry to the nearest one, for every status.
void FillPlanReply(const PlanJob& job, const OnlinePlanResult& result, int stride, spingrasp_msg_PlanReply* reply);

// "" when `reply` answers `job` (its ids, and its echo of the epoch and, when both know it, the key
// to 1e-9), else what differs: a client's check that a reply is to the request it sent.
std::string ReplyAnswersJob(const spingrasp_msg_PlanReply& reply, const PlanJob& job);

// proto's ValidatePlanReply, except that an empty p3 in a success is accepted (a plan made with
// OnlineOptions::plan_stabilisation false; ValidatePlanReply asks for p3 in every success).
std::string ValidatePlanReplyWithoutStabilisation(const spingrasp_msg_PlanReply& reply);

// The phase of each trajectory sample by the reply's spans (PHASE_UNKNOWN outside every span).
std::vector<spingrasp_msg_PlanPhase> SamplePhases(const spingrasp_msg_PlanReply& reply);

// The reply's joint trajectory as CSV: "t_s,phase,theta_1..theta_7,theta_dot_1..theta_dot_7" (time
// since the epoch, the phase's name, radians), one row per sample, preceded by "# key: value"
// comment lines (the phase spans among them).
std::string JointTrajectoryCsv(const spingrasp_msg_PlanReply& reply);

}  // namespace spingrasp::protocol
