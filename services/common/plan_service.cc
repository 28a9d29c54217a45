// Tables and the client's re-check (plan_service.h).
#include "services/common/plan_service.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "proto/validate.h"
#include "protocol/plan_codec.h"
#include "protocol/result_codec.h"
#include "storage/entry_file.h"

namespace spingrasp::services {

// ---- tables -------------------------------------------------------------------------------------

std::vector<TableEntry> ToTableEntries(const std::vector<storage::LookupEntry>& entries, int expected_p1_size,
                                       std::vector<std::string>* skipped) {
  std::vector<TableEntry> out;
  for (const storage::LookupEntry& e : entries) {
    const std::string name = "task " + std::to_string(e.key.task_id) + " start " + std::to_string(e.start_index);
    if (static_cast<int>(e.p1.size()) != expected_p1_size) {
      if (skipped) {
        skipped->push_back(name + ": p1 has " + std::to_string(e.p1.size()) + " parameters, the approach problem " +
                           std::to_string(expected_p1_size));
      }
      continue;
    }
    bool finite = std::isfinite(e.key.phi1_deg) && std::isfinite(e.key.phi2_deg) && std::isfinite(e.key.phi3_deg) &&
                  std::isfinite(e.key.spin_deg_s);
    for (double v : e.p1) finite = finite && std::isfinite(v);
    if (e.mating_point) finite = finite && std::isfinite(e.mating_point->x) && std::isfinite(e.mating_point->z);
    if (!finite) {
      if (skipped) skipped->push_back(name + ": key, p1 or mating point not finite");
      continue;
    }
    TableEntry t;
    t.key = LookupKey{e.key.phi1_deg, e.key.phi2_deg, e.key.phi3_deg, e.key.spin_deg_s};
    t.task_id = e.key.task_id;
    t.start_index = e.start_index;
    t.gamma_margin = e.gamma_margin;
    t.gamma_energy = e.gamma_energy;
    t.p1 = Eigen::Map<const Eigen::VectorXd>(e.p1.data(), static_cast<Eigen::Index>(e.p1.size()));
    if (e.p3) t.p3 = Eigen::Map<const Eigen::VectorXd>(e.p3->data(), static_cast<Eigen::Index>(e.p3->size()));
    if (e.mating_point) t.mating_point = Vector2d(e.mating_point->x, e.mating_point->z);
    out.push_back(std::move(t));
  }
  return out;
}

LoadedTable LoadTable(storage::Database& db, const std::string& name, storage::LookupRule rule,
                      const std::vector<std::shared_ptr<const Scenario>>& scenario_cache) {
  const std::optional<storage::TableInfo> info = db.FindTable(name);
  if (!info) throw std::invalid_argument("unknown table '" + name + "' in " + db.path());
  LoadedTable t;
  t.info = *info;
  for (const auto& s : scenario_cache) {
    if (s && s->content_hash == info->spec.scenario_hash) t.scenario = s;
  }
  if (!t.scenario) {
    const std::optional<storage::Scenario> stored = db.GetScenario(info->spec.scenario_hash);
    if (!stored) {
      throw storage::CorruptRowError("table '" + name + "': scenario " + info->spec.scenario_hash + " is not in " +
                                     db.path());
    }
    std::shared_ptr<Scenario> parsed;
    try {
      parsed = std::make_shared<Scenario>(
          ParseScenarioBundle(stored->content, db.path() + ":scenario " + info->spec.scenario_hash.substr(0, 12)));
    } catch (const ScenarioError& e) {
      throw storage::CorruptRowError(std::string("the stored scenario of table '") + name + "' does not load: " +
                                     e.what());
    }
    if (parsed->content_hash != info->spec.scenario_hash) {
      throw storage::CorruptRowError("table '" + name + "' in " + db.path() + ": the stored scenario hashes to " +
                                     parsed->content_hash + ", not " + info->spec.scenario_hash);
    }
    t.scenario = std::move(parsed);
  }
  const std::vector<storage::LookupEntry> stored = db.LookupEntries(info->table_id, rule, &t.skipped);
  t.entries = ToTableEntries(stored, protocol::P1Size(*t.scenario), &t.skipped);
  return t;
}

storage::LookupRule ParseLookupRule(std::string_view text) { return storage::LookupRuleFromName(text); }

std::string_view ToString(storage::LookupRule rule) { return storage::LookupRuleName(rule); }

std::string Recheck::BriefReport() const {
  std::ostringstream o;
  o << (feasible ? "re-check passed" : "re-check FAILED") << ": " << report.BriefReport() << "; " << samples_compared
    << " reply samples within " << max_joint_error_rad << " rad of the re-simulation";
  return o.str();
}

ManeuverParameters ParametersOfReply(const Scenario& scenario, const OnlineRequest& state,
                                     const spingrasp_msg_PlanReply& reply) {
  if (reply.status != spingrasp_msg_PLAN_SUCCESS) {
    throw std::invalid_argument("RecheckReply: the reply is " + dds::ToString(reply.status) + ", not a success");
  }
  const std::vector<double> p1 = dds::ToVector(reply.p1);
  ManeuverParameters params;
  params.task = TaskAt(scenario.target, state.Motion(scenario.target), reply.grasp_time_s);
  params.p1 = Eigen::Map<const Eigen::VectorXd>(p1.data(), static_cast<Eigen::Index>(p1.size()));
  const std::vector<double> p3 = dds::ToVector(reply.p3);
  params.p3 = Eigen::Map<const Eigen::VectorXd>(p3.data(), static_cast<Eigen::Index>(p3.size()));
  // Unset at the Observation Point, as a plan from a table that keeps the Servicer there is simulated.
  const Vector2d mating_point(reply.mating_point_x, reply.mating_point_z);
  if (mating_point != scenario.servicer_maneuver.observation_point) params.mating_point = mating_point;
  // A plan that grasps later than the paper-mode grasp time waits at the Observation Point first.
  else params.wait_s = WaitBeforeApproach(scenario, reply.grasp_time_s);
  const int expected = protocol::P1Size(scenario);
  if (params.p1.size() != expected) {
    throw std::invalid_argument("RecheckReply: p1 has " + std::to_string(params.p1.size()) + " parameters, expected " +
                                std::to_string(expected));
  }
  return params;
}

double MaxJointDifference(const spingrasp_msg_PlanReply& reply, double offset,
                          const std::vector<std::pair<double, Eigen::VectorXd>>& ours, int* compared) {
  double worst = 0.0;
  *compared = 0;
  for (uint32_t i = 0; i < reply.trajectory._length; ++i) {
    const spingrasp_msg_JointSample& r = reply.trajectory._buffer[i];
    const double t = r.t_s - offset;
    auto it = std::min_element(ours.begin(), ours.end(), [&](const auto& a, const auto& b) {
      return std::abs(a.first - t) < std::abs(b.first - t);
    });
    if (it == ours.end() || std::abs(it->first - t) > 1e-6) continue;
    for (int j = 0; j < it->second.size() && j < spingrasp_msg_NUM_JOINTS; ++j) {
      worst = std::max(worst, std::abs(it->second(j) - r.theta_rad[j]));
    }
    ++*compared;
  }
  return worst;
}

Recheck RecheckReply(const Scenario& scenario, const OnlineRequest& state, const spingrasp_msg_PlanReply& reply,
                     const IndependentCheckOptions& options) {
  const ManeuverParameters params = ParametersOfReply(scenario, state, reply);
  IndependentCheckOptions recording = options;
  recording.record_joints = true;
  Recheck out;
  out.report = IndependentCheck(scenario, params, recording);
  out.feasible = out.report.feasible;
  // The reply's samples against ours: the same time (since the epoch) must give the same joints.
  out.max_joint_error_rad = MaxJointDifference(reply, reply.grasp_time_s - scenario.phases.GraspTime(),
                                               out.report.joints, &out.samples_compared);
  out.report.joints.clear();  // compared; not kept with the report
  return out;
}

Recheck RecheckReply(const protocol::PlanJob& job, const spingrasp_msg_PlanReply& reply,
                     const IndependentCheckOptions& options) {
  if (!job.table.scenario || !job.key_known) {
    throw std::invalid_argument("RecheckReply: request " + job.Name() + " was not decoded for its table's scenario");
  }
  const std::string mismatch = protocol::ReplyAnswersJob(reply, job);
  if (!mismatch.empty()) throw std::invalid_argument("RecheckReply: " + mismatch);
  return RecheckReply(*job.table.scenario, job.state, reply, options);
}

ManeuverTrajectory TrajectoryOfReply(const Scenario& scenario, const OnlineRequest& state,
                                     const spingrasp_msg_PlanReply& reply) {
  ManeuverTrajectory trajectory = SimulateManeuver(scenario, ParametersOfReply(scenario, state, reply));
  std::vector<std::pair<double, Eigen::VectorXd>> ours;
  for (const ManeuverSample& s : trajectory.samples) ours.emplace_back(s.t, s.q);
  int compared = 0;
  const double difference =
      MaxJointDifference(reply, reply.grasp_time_s - scenario.phases.GraspTime(), ours, &compared);
  if (compared == 0 || difference > 1e-6) {
    throw std::invalid_argument("the plan re-simulated in scenario '" + scenario.name + "' (" + scenario.source_path +
                                ") differs from the reply's joint samples by " + std::to_string(difference) +
                                " rad over " + std::to_string(compared) +
                                " samples: give the table's scenario (--db, or its --scenario)");
  }
  return trajectory;
}

}  // namespace spingrasp::services
