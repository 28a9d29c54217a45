// Tables, request checks, message conversions and the client's re-check (plan_codec.h).
#include "services/common/plan_codec.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <sstream>
#include <stdexcept>

#include "proto/validate.h"

namespace spingrasp::services {

namespace {
std::string Num(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

std::string OutsideRange(const char* field, double v, double lo, double hi) {
  return std::string("PlanRequest.") + field + ": " + Num(v) + " is outside [" + Num(lo) + ", " + Num(hi) + "]";
}
}  // namespace

// ---- tables -------------------------------------------------------------------------------------

int ApproachParameterCount(const Scenario& scenario, const ApproachOptions& options) {
  ApproachOptions o = options;
  o.constrain_tracking = false;  // the count does not depend on it; construction is cheaper
  return ApproachProblem(scenario, GraspTask(), o).num_variables();
}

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
      throw std::runtime_error("table '" + name + "': scenario " + info->spec.scenario_hash + " is not in " + db.path());
    }
    auto parsed = std::make_shared<Scenario>(
        ParseScenarioBundle(stored->content, db.path() + ":scenario " + info->spec.scenario_hash.substr(0, 12)));
    if (parsed->content_hash != info->spec.scenario_hash) {
      throw std::runtime_error("table '" + name + "': the stored scenario hashes to " + parsed->content_hash +
                               ", not " + info->spec.scenario_hash);
    }
    t.scenario = std::move(parsed);
  }
  const std::vector<storage::LookupEntry> stored = db.LookupEntries(info->table_id, rule, &t.skipped);
  t.entries = ToTableEntries(stored, ApproachParameterCount(*t.scenario), &t.skipped);
  return t;
}

storage::LookupRule ParseLookupRule(std::string_view text) {
  if (text == "best-margin") return storage::LookupRule::kBestMargin;
  if (text == "first-found") return storage::LookupRule::kFirstFound;
  throw std::invalid_argument("unknown look-up rule '" + std::string(text) + "' (best-margin or first-found)");
}

std::string_view ToString(storage::LookupRule rule) {
  return rule == storage::LookupRule::kBestMargin ? "best-margin" : "first-found";
}

// ---- requests -----------------------------------------------------------------------------------

std::string CheckPlanRequest(const spingrasp_msg_PlanRequest& r, const RequestLimits& limits, double min_window_s) {
  std::string error = dds::ValidatePlanRequest(r);
  if (!error.empty()) return error;
  if (r.kind == spingrasp_msg_TARGET_CARDAN) {
    if (std::abs(r.phi1_deg) > 360.0) return OutsideRange("phi1_deg", r.phi1_deg, -360, 360);
    if (std::abs(r.phi2_deg) > 90.0) return OutsideRange("phi2_deg", r.phi2_deg, -90, 90);
    if (std::abs(r.phi3_deg) > 360.0) return OutsideRange("phi3_deg", r.phi3_deg, -360, 360);
    if (std::abs(r.spin_deg_s) > limits.max_spin_deg_s)
      return OutsideRange("spin_deg_s", r.spin_deg_s, -limits.max_spin_deg_s, limits.max_spin_deg_s);
  } else {
    double w = 0;
    for (double v : r.angular_velocity_rad_s) w += v * v;
    const double max_rate = limits.max_spin_deg_s * M_PI / 180.0;
    if (std::sqrt(w) > max_rate) {
      return "PlanRequest.angular_velocity_rad_s: |omega| = " + Num(std::sqrt(w)) + " rad/s exceeds " + Num(max_rate);
    }
  }
  if (r.prediction_window_s < min_window_s || r.prediction_window_s > limits.max_prediction_window_s) {
    return OutsideRange("prediction_window_s", r.prediction_window_s, min_window_s, limits.max_prediction_window_s) +
           " (a grasp needs the scenario's approach and tracking time inside the window)";
  }
  if (r.time_budget_s > limits.max_time_budget_s)
    return OutsideRange("time_budget_s", r.time_budget_s, 0, limits.max_time_budget_s);
  return "";
}

OnlineRequest ToOnlineRequest(const spingrasp_msg_PlanRequest& r, const TargetSpec& target) {
  if (r.kind == spingrasp_msg_TARGET_CARDAN) {
    return OnlineRequest::FromCardanAtEpoch(target, r.phi1_deg, r.phi2_deg, r.phi3_deg, r.spin_deg_s,
                                            r.prediction_window_s);
  }
  const Eigen::Vector4d q(r.orientation_wxyz[0], r.orientation_wxyz[1], r.orientation_wxyz[2], r.orientation_wxyz[3]);
  const Vector3d w(r.angular_velocity_rad_s[0], r.angular_velocity_rad_s[1], r.angular_velocity_rad_s[2]);
  // proto accepts |q| within 1e-3 of 1; the flat-spin check wants a unit quaternion.
  FlatSpinCheck check;
  check.quaternion_norm_tolerance = 1e-3;
  const FlatSpinState state = FlatSpinFromState(target, q, w, 0.0, check);
  OnlineRequest out;
  out.R_OT_epoch = state.motion.Orientation(0.0);
  out.spin_rate = state.spin_rate;
  out.prediction_window_s = r.prediction_window_s;
  return out;
}

void InitPlanRequest(spingrasp_msg_PlanRequest* r, const std::string& client_id, const std::string& request_id,
                     const std::string& table, spingrasp_msg_PlanMode mode, double window_s, double budget_s,
                     double deadline_s) {
  dds::SetString(r->client_id, client_id, "PlanRequest.client_id");
  dds::SetString(r->request_id, request_id, "PlanRequest.request_id");
  dds::SetString(r->table_name, table, "PlanRequest.table_name");
  r->mode = mode;
  r->prediction_window_s = window_s;
  r->time_budget_s = budget_s;
  r->epoch_unix_s = UnixNow();
  r->deadline_unix_s = r->epoch_unix_s + deadline_s;
  r->orientation_wxyz[0] = 1.0;
  for (int i = 1; i < 4; ++i) r->orientation_wxyz[i] = 0.0;
  for (double& v : r->angular_velocity_rad_s) v = 0.0;
}

void SetCardanState(spingrasp_msg_PlanRequest* r, double phi1_deg, double phi2_deg, double phi3_deg, double spin_deg_s) {
  r->kind = spingrasp_msg_TARGET_CARDAN;
  r->phi1_deg = phi1_deg;
  r->phi2_deg = phi2_deg;
  r->phi3_deg = phi3_deg;
  r->spin_deg_s = spin_deg_s;
}

void SetQuaternionState(spingrasp_msg_PlanRequest* r, const TargetSpec& target, const OnlineRequest& state) {
  const TargetMotion m = state.Motion(target);
  const Eigen::Vector4d q = m.Quaternion(0.0);
  const Vector3d w = m.AngularVelocity_O();
  r->kind = spingrasp_msg_TARGET_QUATERNION;
  for (int i = 0; i < 4; ++i) r->orientation_wxyz[i] = q(i);
  for (int i = 0; i < 3; ++i) r->angular_velocity_rad_s[i] = w(i);
}

// ---- replies ------------------------------------------------------------------------------------

spingrasp_msg_PlanStatus ToPlanStatus(OnlineStatus status) {
  switch (status) {
    case OnlineStatus::kSuccess: return spingrasp_msg_PLAN_SUCCESS;
    case OnlineStatus::kInfeasible: return spingrasp_msg_PLAN_INFEASIBLE;
    case OnlineStatus::kNoEntry: return spingrasp_msg_PLAN_NO_ENTRY;
    case OnlineStatus::kDeadline: return spingrasp_msg_PLAN_DEADLINE;
    case OnlineStatus::kCancelled: return spingrasp_msg_PLAN_INTERNAL_ERROR;
  }
  return spingrasp_msg_PLAN_INTERNAL_ERROR;
}

void FillErrorReply(const spingrasp_msg_PlanRequest& request, spingrasp_msg_PlanStatus status,
                    const std::string& message, spingrasp_msg_PlanReply* reply) {
  dds::SetString(reply->client_id, dds::GetString(request.client_id), "PlanReply.client_id");
  dds::SetString(reply->request_id, dds::GetString(request.request_id), "PlanReply.request_id");
  reply->status = status;
  dds::SetString(reply->message, message.empty() ? std::string(dds::ToString(status)) : message, "PlanReply.message");
}

void FillPlanReply(const spingrasp_msg_PlanRequest& request, const OnlinePlanResult& result,
                   const std::vector<TableEntry>& entries, int stride, spingrasp_msg_PlanReply* reply) {
  FillErrorReply(request, ToPlanStatus(result.status), result.status == OnlineStatus::kSuccess ? "" : result.message,
                 reply);
  if (result.status == OnlineStatus::kSuccess) dds::SetString(reply->message, "", "PlanReply.message");
  if (result.entry >= 0 && result.entry < static_cast<int>(entries.size())) {
    const TableEntry& e = entries[result.entry];
    reply->entry_task_id = e.task_id;
    reply->entry_start_index = e.start_index;
    reply->entry_key[0] = e.key.phi1_deg;
    reply->entry_key[1] = e.key.phi2_deg;
    reply->entry_key[2] = e.key.phi3_deg;
    reply->entry_key[3] = e.key.spin_deg_s;
  }
  reply->lookup_s = result.lookup_s;
  reply->solve_s = result.solve_s;
  reply->validation_s = result.validation_s;
  reply->mating_point_x = 0.0;
  reply->mating_point_z = 0.0;
  if (result.status != OnlineStatus::kSuccess) return;
  reply->grasp_time_s = result.grasp_time_s;
  reply->mating_point_x = result.mating_point(0);
  reply->mating_point_z = result.mating_point(1);
  dds::SetSequence(reply->p1, std::vector<double>(result.p1.data(), result.p1.data() + result.p1.size()), "PlanReply.p1");
  dds::SetSequence(reply->p3, std::vector<double>(result.p3.data(), result.p3.data() + result.p3.size()), "PlanReply.p3");
  reply->gamma_energy = result.gamma_energy;
  reply->gamma_margin = result.validation.gamma_margin;
  reply->min_signed_distance = result.validation.least_distance;
  reply->worst_violation = result.validation.worst_violation;

  const std::vector<ManeuverSample>& samples = result.trajectory.samples;
  const size_t bound = spingrasp_msg_MAX_TRAJECTORY_SAMPLES;
  size_t step = static_cast<size_t>(std::max(1, stride));
  while (samples.size() / step + 2 > bound) ++step;
  std::vector<size_t> picked;
  for (size_t i = 0; i < samples.size(); i += step) picked.push_back(i);
  if (!samples.empty() && picked.back() != samples.size() - 1) picked.push_back(samples.size() - 1);
  std::vector<spingrasp_msg_JointSample> rows;
  rows.reserve(picked.size());
  for (size_t i : picked) {
    const ManeuverSample& s = samples[i];
    const double t = s.t + result.time_offset_s;
    if (!rows.empty() && !(t > rows.back().t_s)) continue;  // a phase boundary sampled twice
    spingrasp_msg_JointSample row{};
    row.t_s = t;
    for (int j = 0; j < spingrasp_msg_NUM_JOINTS && j < s.q.size(); ++j) {
      row.theta_rad[j] = s.q(j);
      row.theta_dot_rad_s[j] = s.qd(j);
    }
    rows.push_back(row);
  }
  spingrasp_msg_JointSample* out = dds::ResizeSequence(reply->trajectory, rows.size(), "PlanReply.trajectory");
  std::copy(rows.begin(), rows.end(), out);
}

std::string ValidatePlanReplyWithoutStabilisation(const spingrasp_msg_PlanReply& reply) {
  const std::string error = dds::ValidatePlanReply(reply);
  if (error == "PlanReply.p3: empty in a success") return "";
  return error;
}

std::string Recheck::BriefReport() const {
  std::ostringstream o;
  o << (feasible ? "re-check passed" : "re-check FAILED") << ": " << report.BriefReport() << "; " << samples_compared
    << " reply samples within " << max_joint_error_rad << " rad of the re-simulation";
  return o.str();
}

Recheck RecheckReply(const Scenario& scenario, const OnlineRequest& state, const spingrasp_msg_PlanReply& reply,
                     const SimulationOptions& simulation) {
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
  const int expected = ApproachParameterCount(scenario);
  if (params.p1.size() != expected) {
    throw std::invalid_argument("RecheckReply: p1 has " + std::to_string(params.p1.size()) + " parameters, expected " +
                                std::to_string(expected));
  }
  Recheck out;
  const ManeuverTrajectory traj = SimulateManeuver(scenario, params, simulation);
  out.report = ValidateTrajectory(scenario, traj);
  out.feasible = out.report.feasible;
  // The reply's samples against ours: the same time (since the epoch) must give the same joints.
  const double offset = reply.grasp_time_s - scenario.phases.GraspTime();
  for (uint32_t i = 0; i < reply.trajectory._length; ++i) {
    const spingrasp_msg_JointSample& r = reply.trajectory._buffer[i];
    const double t = r.t_s - offset;
    auto it = std::min_element(traj.samples.begin(), traj.samples.end(), [&](const ManeuverSample& a, const ManeuverSample& b) {
      return std::abs(a.t - t) < std::abs(b.t - t);
    });
    if (it == traj.samples.end() || std::abs(it->t - t) > 1e-6) continue;
    for (int j = 0; j < it->q.size() && j < spingrasp_msg_NUM_JOINTS; ++j) {
      out.max_joint_error_rad = std::max(out.max_joint_error_rad, std::abs(it->q(j) - r.theta_rad[j]));
    }
    ++out.samples_compared;
  }
  return out;
}

std::string JointTrajectoryCsv(const spingrasp_msg_PlanReply& reply) {
  std::ostringstream o;
  o.precision(17);
  o << "# client_id: " << dds::GetString(reply.client_id) << "\n# request_id: " << dds::GetString(reply.request_id)
    << "\n# status: " << dds::ToString(reply.status) << "\n# grasp_time_s: " << reply.grasp_time_s
    << "\n# time: seconds since the request's epoch; angles in rad\n";
  o << "t_s";
  for (int j = 1; j <= spingrasp_msg_NUM_JOINTS; ++j) o << ",theta_" << j;
  for (int j = 1; j <= spingrasp_msg_NUM_JOINTS; ++j) o << ",theta_dot_" << j;
  o << "\n";
  for (uint32_t i = 0; i < reply.trajectory._length; ++i) {
    const spingrasp_msg_JointSample& s = reply.trajectory._buffer[i];
    o << s.t_s;
    for (double v : s.theta_rad) o << "," << v;
    for (double v : s.theta_dot_rad_s) o << "," << v;
    o << "\n";
  }
  return o.str();
}

}  // namespace spingrasp::services
