// What the planning daemon and its clients share beyond the protocol (protocol/plan_codec.h): reading
// a table's look-up entries and scenario from the database, and the client's independent re-check
// of a returned plan. One library, so the daemon and the clients cannot drift apart.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "planner/lookup/online_planner.h"
#include "planner/model/scenario.h"
#include "planner/validation/independent_check.h"
#include "proto/messages.h"
#include "protocol/plan_codec.h"
#include "runtime/clock.h"
#include "runtime/log.h"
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

// ---- re-check -----------------------------------------------------------------------------------

// The client's check of a success, by the independent route (planner/validation/independent_check.h),
// never by the dense validator that declared the plan feasible: the GraspTask from the client's own
// state at the reply's grasp time, the reply's p1, p3 and mating point (the Servicer's manoeuvre to it
// checked too when it is not the scenario's Observation Point), the manoeuvre re-simulated and
// checked (stabilisation too when p3 is given), and the reply's joint samples compared with that
// re-simulation at the same times.
struct Recheck {
  bool feasible = false;
  IndependentReport report;
  double max_joint_error_rad = 0.0;  // |reply theta - re-simulated theta| over the reply's samples
  int samples_compared = 0;
  std::string BriefReport() const;
};
// The reply's manoeuvre as the re-check reads it. Throws std::invalid_argument if the reply is not a
// success or its p1 has the wrong length.
ManeuverParameters ParametersOfReply(const Scenario& scenario, const OnlineRequest& state,
                                     const spingrasp_msg_PlanReply& reply);
// The largest |reply theta - ours| over the reply's samples whose time (since the epoch, less
// `offset`) a sample of `ours` (time, theta) has within 1e-6 s; `compared` counts those samples.
double MaxJointDifference(const spingrasp_msg_PlanReply& reply, double offset,
                          const std::vector<std::pair<double, Eigen::VectorXd>>& ours, int* compared);
// Throws std::invalid_argument as ParametersOfReply does.
Recheck RecheckReply(const Scenario& scenario, const OnlineRequest& state, const spingrasp_msg_PlanReply& reply,
                     const IndependentCheckOptions& options = IndependentCheckOptions());
// The client's re-check of the reply to its own request, decoded as the daemon decodes it
// (protocol::DecodePlanRequest with the table's scenario): the job's scenario and Target motion.
// Throws std::invalid_argument when the reply does not answer the job (protocol::ReplyAnswersJob:
// its ids, its echo of the epoch and key) or as ParametersOfReply does.
Recheck RecheckReply(const protocol::PlanJob& job, const spingrasp_msg_PlanReply& reply,
                     const IndependentCheckOptions& options = IndependentCheckOptions());

// ---- the returned manoeuvre as a trajectory file ---------------------------------------------------

// The reply's manoeuvre (ParametersOfReply) re-simulated by the dense route, as `spingrasp simulate`
// does, for its trajectory file and replay (times from the start of the approach, the reply's own
// are since the request's epoch). Throws std::invalid_argument as ParametersOfReply does, and when
// the re-simulation's joint angles differ from the reply's samples by more than 1e-6 rad (the
// scenario given is not the one the plan was made in).
ManeuverTrajectory TrajectoryOfReply(const Scenario& scenario, const OnlineRequest& state,
                                     const spingrasp_msg_PlanReply& reply);

// ---- misc ---------------------------------------------------------------------------------------

// Log records (runtime/log.h) and the wall clock, under the names the services use.
using logging::LogLine;
using runtime::UnixNow;

}  // namespace spingrasp::services
