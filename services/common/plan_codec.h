// What the planning daemon and its clients share beyond the IDL: reading a table's look-up entries
// and scenario from the database, the domain checks of a PlanRequest, the conversions between the
// DDS messages and the planner's OnlineRequest / OnlinePlanResult, and the client's independent
// re-check of a returned plan. One library, so the daemon and the clients cannot drift apart.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "planner/lookup/online_planner.h"
#include "planner/model/scenario.h"
#include "proto/messages.h"
#include "services/common/log.h"
#include "storage/database.h"

namespace spingrasp::services {

// ---- tables -------------------------------------------------------------------------------------

// One table as the online planner uses it.
struct LoadedTable {
  storage::TableInfo info;
  std::shared_ptr<const Scenario> scenario;  // parsed from the exact bundle the table was built from
  std::vector<TableEntry> entries;           // feasible grid points (LookupEntries, with their mating
                                             // points), p1 sizes checked
  std::vector<std::string> skipped;          // entries dropped at load, each with its reason
};

// p1 length of the approach problem of `scenario` with `options` (what a usable entry must carry).
int ApproachParameterCount(const Scenario& scenario, const ApproachOptions& options = ApproachOptions());

// Converts the database's entries; entries whose p1 length differs from expected_p1_size (or whose
// values are not finite) go to `skipped` with the reason instead.
std::vector<TableEntry> ToTableEntries(const std::vector<storage::LookupEntry>& entries, int expected_p1_size,
                                       std::vector<std::string>* skipped);

// Reads the table named `name`: its info, its scenario (GetScenario + ParseScenarioBundle; a parsed
// scenario from `scenario_cache` with the same hash is reused) and its entries under `rule`. Each
// read is one short read transaction of `db`. Throws std::invalid_argument for an unknown table and
// std::runtime_error when the table's scenario is missing or its hash does not match its content.
LoadedTable LoadTable(storage::Database& db, const std::string& name, storage::LookupRule rule,
                      const std::vector<std::shared_ptr<const Scenario>>& scenario_cache = {});

// "best-margin" / "first-found" <-> LookupRule; std::invalid_argument for anything else.
storage::LookupRule ParseLookupRule(std::string_view text);
std::string_view ToString(storage::LookupRule rule);

// ---- requests -----------------------------------------------------------------------------------

// Domain limits of a request (beyond proto's ValidatePlanRequest, which checks finiteness, ids,
// enums, the quaternion's norm and positive times).
struct RequestLimits {
  double max_prediction_window_s = 3600.0;
  double max_time_budget_s = 600.0;
  double max_spin_deg_s = 90.0;  // GraspTask's limit; the table's own range is +-4 deg/s
};

// "" when `request` is acceptable; otherwise the first problem, naming the field, e.g.
// "PlanRequest.phi2_deg: 120 is outside [-90, 90]". Cardan requests: phi1, phi3 in [-360, 360],
// phi2 in [-90, 90] (the Cardan branch), |spin| <= max_spin_deg_s; the prediction window at least
// `min_window_s` (the scenario's grasp time, when known) and at most the limit.
std::string CheckPlanRequest(const spingrasp_msg_PlanRequest& request, const RequestLimits& limits = RequestLimits(),
                             double min_window_s = 0.0);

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

// A reply with `status` and `message` (ids copied from the request), every other field zero.
void FillErrorReply(const spingrasp_msg_PlanRequest& request, spingrasp_msg_PlanStatus status,
                    const std::string& message, spingrasp_msg_PlanReply* reply);

// A reply from the planner's result. The trajectory is the validated one at every `stride`-th
// sample (and the last), times since the epoch; cut to the IDL bound by a larger stride if needed.
// The mating point is the plan's (OnlinePlanResult::mating_point: its entry's, else the Observation
// Point); 0, 0 in a reply that is not a success.
void FillPlanReply(const spingrasp_msg_PlanRequest& request, const OnlinePlanResult& result,
                   const std::vector<TableEntry>& entries, int stride, spingrasp_msg_PlanReply* reply);

// proto's ValidatePlanReply, except that an empty p3 in a success is accepted (a plan made with
// OnlineOptions::plan_stabilisation false; ValidatePlanReply asks for p3 in every success).
std::string ValidatePlanReplyWithoutStabilisation(const spingrasp_msg_PlanReply& reply);

// The client's check of a success, by its own route: the GraspTask from its own state at the reply's
// grasp time, the reply's p1, p3 and mating point (the Servicer's manoeuvre to it checked too when it
// is not the scenario's Observation Point), the manoeuvre re-simulated and validated (stabilisation
// too when p3 is given), and the reply's joint samples compared with the re-simulation at the same times.
struct Recheck {
  bool feasible = false;
  ValidationReport report;
  double max_joint_error_rad = 0.0;  // |reply theta - re-simulated theta| over the reply's samples
  int samples_compared = 0;
  std::string BriefReport() const;
};
// Throws std::invalid_argument if the reply is not a success or its p1 has the wrong length.
Recheck RecheckReply(const Scenario& scenario, const OnlineRequest& state, const spingrasp_msg_PlanReply& reply,
                     const SimulationOptions& simulation = SimulationOptions());

// The reply's joint trajectory as CSV: "t_s,theta_1..theta_7,theta_dot_1..theta_dot_7" (time since
// the epoch, radians), one row per sample, preceded by "# key: value" comment lines.
std::string JointTrajectoryCsv(const spingrasp_msg_PlanReply& reply);

// ---- misc ---------------------------------------------------------------------------------------

// Log records (services/common/log.h) and the wall clock, under the names the services use.
using logging::LogLine;
using logging::UnixNow;

}  // namespace spingrasp::services
