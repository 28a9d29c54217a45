// Both directions of the PlanRequest and the PlanReply (plan_codec.h).
#include "protocol/plan_codec.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string_view>
#include <utility>
#include <sstream>
#include <stdexcept>

#include "proto/validate.h"
#include "runtime/clock.h"
#include "runtime/text_format.h"

namespace spingrasp::protocol {

namespace {
using runtime::General;

std::string OutsideRange(const char* field, double v, double lo, double hi) {
  return std::string("PlanRequest.") + field + ": " + General(v) + " is outside [" + General(lo) + ", " + General(hi) +
         "]";
}
}  // namespace

// ---- requests -----------------------------------------------------------------------------------

namespace {
// The checks of the target state's own fields (after ValidatePlanRequest): "" when it can be read.
std::string CheckTargetState(const spingrasp_msg_PlanRequest& r, const RequestLimits& limits) {
  if (r.kind == spingrasp_msg_TARGET_CARDAN || r.kind == spingrasp_msg_TARGET_KEY_AT_GRASP) {
    if (std::abs(r.phi1_deg) > 360.0) return OutsideRange("phi1_deg", r.phi1_deg, -360, 360);
    if (std::abs(r.phi2_deg) > 90.0) return OutsideRange("phi2_deg", r.phi2_deg, -90, 90);
    if (std::abs(r.phi3_deg) > 360.0) return OutsideRange("phi3_deg", r.phi3_deg, -360, 360);
    if (std::abs(r.spin_deg_s) > limits.max_spin_deg_s)
      return OutsideRange("spin_deg_s", r.spin_deg_s, -limits.max_spin_deg_s, limits.max_spin_deg_s);
    if (r.kind == spingrasp_msg_TARGET_KEY_AT_GRASP &&
        !(r.key_grasp_time_s >= 0 && r.key_grasp_time_s <= r.prediction_window_s)) {
      return OutsideRange("key_grasp_time_s", r.key_grasp_time_s, 0, r.prediction_window_s) +
             " (the key's time, inside the prediction window)";
    }
  } else {
    double w = 0;
    for (double v : r.angular_velocity_rad_s) w += v * v;
    const double max_rate = limits.max_spin_deg_s * M_PI / 180.0;
    if (std::sqrt(w) > max_rate) {
      return "PlanRequest.angular_velocity_rad_s: |omega| = " + General(std::sqrt(w)) + " rad/s exceeds " +
             General(max_rate);
    }
  }
  return "";
}
}  // namespace

std::string CheckPlanRequest(const spingrasp_msg_PlanRequest& r, const RequestLimits& limits, double min_window_s) {
  std::string error = dds::ValidatePlanRequest(r);
  if (!error.empty()) return error;
  error = CheckTargetState(r, limits);
  if (!error.empty()) return error;
  if (!(r.epoch_unix_s >= 0 && r.epoch_unix_s <= limits.max_epoch_unix_s))
    return OutsideRange("epoch_unix_s", r.epoch_unix_s, 0, limits.max_epoch_unix_s);
  if (!(r.deadline_unix_s >= 0 && r.deadline_unix_s <= limits.max_epoch_unix_s))
    return OutsideRange("deadline_unix_s", r.deadline_unix_s, 0, limits.max_epoch_unix_s);
  if (r.prediction_window_s < min_window_s || r.prediction_window_s > limits.max_prediction_window_s) {
    return OutsideRange("prediction_window_s", r.prediction_window_s, min_window_s, limits.max_prediction_window_s) +
           " (a grasp needs the scenario's approach and tracking time inside the window)";
  }
  if (r.time_budget_s > limits.max_time_budget_s)
    return OutsideRange("time_budget_s", r.time_budget_s, 0, limits.max_time_budget_s);
  return "";
}

namespace {
bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
}  // namespace

std::string DifferingField(const spingrasp_msg_PlanRequest& a, const spingrasp_msg_PlanRequest& b) {
  if (std::string_view(dds::GetString(a.table_name)) != dds::GetString(b.table_name)) return "table_name";
  if (a.protocol_version != b.protocol_version) return "protocol_version";
  if (a.kind != b.kind) return "kind";
  for (int i = 0; i < 4; ++i)
    if (!SameBits(a.orientation_wxyz[i], b.orientation_wxyz[i])) return "orientation_wxyz[" + std::to_string(i) + "]";
  for (int i = 0; i < 3; ++i)
    if (!SameBits(a.angular_velocity_rad_s[i], b.angular_velocity_rad_s[i]))
      return "angular_velocity_rad_s[" + std::to_string(i) + "]";
  const std::pair<const char*, double spingrasp_msg_PlanRequest::*> doubles[] = {
      {"phi1_deg", &spingrasp_msg_PlanRequest::phi1_deg},
      {"phi2_deg", &spingrasp_msg_PlanRequest::phi2_deg},
      {"phi3_deg", &spingrasp_msg_PlanRequest::phi3_deg},
      {"spin_deg_s", &spingrasp_msg_PlanRequest::spin_deg_s},
      {"key_grasp_time_s", &spingrasp_msg_PlanRequest::key_grasp_time_s},
      {"epoch_unix_s", &spingrasp_msg_PlanRequest::epoch_unix_s},
      {"prediction_window_s", &spingrasp_msg_PlanRequest::prediction_window_s},
      {"time_budget_s", &spingrasp_msg_PlanRequest::time_budget_s},
      {"deadline_unix_s", &spingrasp_msg_PlanRequest::deadline_unix_s}};
  for (const auto& [name, field] : doubles)
    if (!SameBits(a.*field, b.*field)) return name;
  if (a.mode != b.mode) return "mode";
  return "";
}

std::string ReusedIdMessage(const spingrasp_msg_PlanRequest& earlier, const spingrasp_msg_PlanRequest& later) {
  return "PlanRequest.request_id: '" + std::string(dds::GetString(later.request_id)) + "' of client '" +
         std::string(dds::GetString(later.client_id)) + "' was used for a request with another " +
         DifferingField(earlier, later) +
         "; a request id names one request: send a new one (the earlier request is answered as it was)";
}

OnlineRequest ToOnlineRequest(const spingrasp_msg_PlanRequest& r, const TargetSpec& target) {
  if (r.kind == spingrasp_msg_TARGET_CARDAN) {
    return OnlineRequest::FromCardanAtEpoch(target, r.phi1_deg, r.phi2_deg, r.phi3_deg, r.spin_deg_s,
                                            r.prediction_window_s);
  }
  OnlineRequest out;
  out.prediction_window_s = r.prediction_window_s;
  if (r.kind == spingrasp_msg_TARGET_KEY_AT_GRASP) {
    // The key's orientation at key_grasp_time_s, spun back to the epoch (as FromKeyAtPaperGraspTime
    // does for the scenario's grasp time).
    const GraspTask task = GraspTask::FromDegrees(r.phi1_deg, r.phi2_deg, r.phi3_deg, r.spin_deg_s);
    const TargetMotion motion = TargetMotion::FromCardan(target, task.phi, r.key_grasp_time_s, task.spin_rate);
    out.R_OT_epoch = motion.Orientation(0.0);
    out.spin_rate = task.spin_rate;
    return out;
  }
  const Eigen::Vector4d q(r.orientation_wxyz[0], r.orientation_wxyz[1], r.orientation_wxyz[2], r.orientation_wxyz[3]);
  const Vector3d w(r.angular_velocity_rad_s[0], r.angular_velocity_rad_s[1], r.angular_velocity_rad_s[2]);
  // proto accepts |q| within 1e-3 of 1; the flat-spin check wants a unit quaternion.
  FlatSpinCheck check;
  check.quaternion_norm_tolerance = 1e-3;
  const FlatSpinState state = FlatSpinFromState(target, q, w, 0.0, check);
  out.R_OT_epoch = state.motion.Orientation(0.0);
  out.spin_rate = state.spin_rate;
  return out;
}

double PlanJob::BudgetAt(double now_unix_s, double margin_s) const {
  return std::min(time_budget_s, deadline_unix_s - now_unix_s - margin_s);
}

PlanJob JobIdsOf(const spingrasp_msg_PlanRequest& r) {
  PlanJob job;
  job.client_id = std::string(dds::GetString(r.client_id));
  job.request_id = std::string(dds::GetString(r.request_id));
  job.epoch_unix_s = std::isfinite(r.epoch_unix_s) ? r.epoch_unix_s : 0.0;
  return job;
}

std::string DecodePlanRequest(const spingrasp_msg_PlanRequest& r, const PlanTable* table, const RequestLimits& limits,
                              PlanJob* job) {
  *job = JobIdsOf(r);
  const double min_window = table != nullptr && table->scenario ? table->scenario->phases.GraspTime() : 0.0;
  std::string error = CheckPlanRequest(r, limits, min_window);
  if (table == nullptr || !table->scenario) {
    if (error.empty()) {
      error = "PlanRequest.table_name: unknown table '" + std::string(dds::GetString(r.table_name)) + "'";
    }
    return error;
  }
  job->table = *table;
  job->mode = r.mode == spingrasp_msg_MODE_EXTENDED ? OnlineMode::kExtended : OnlineMode::kPaper;
  job->time_budget_s = r.time_budget_s;
  job->deadline_unix_s = r.deadline_unix_s;
  job->kind = r.kind;
  job->key_time_s = table->scenario->phases.GraspTime();
  // The state is read whenever its own fields allow, so that a refusal for another field still
  // echoes the key.
  if (dds::ValidatePlanRequest(r).empty() && CheckTargetState(r, limits).empty()) {
    try {
      job->state = ToOnlineRequest(r, table->scenario->target);
      job->key = LookupKey::FromTask(TaskAt(table->scenario->target, job->state.Motion(table->scenario->target),
                                            job->key_time_s));
      job->key_known = true;
    } catch (const std::invalid_argument& e) {
      if (error.empty()) error = std::string("PlanRequest: target state: ") + e.what();
    }
  }
  return error;
}

void InitPlanRequest(spingrasp_msg_PlanRequest* r, const std::string& client_id, const std::string& request_id,
                     const std::string& table, spingrasp_msg_PlanMode mode, double window_s, double budget_s,
                     double deadline_s) {
  dds::SetString(r->client_id, client_id, "PlanRequest.client_id");
  dds::SetString(r->request_id, request_id, "PlanRequest.request_id");
  r->protocol_version = spingrasp_msg_PLAN_PROTOCOL_VERSION;
  dds::SetString(r->table_name, table, "PlanRequest.table_name");
  r->mode = mode;
  r->prediction_window_s = window_s;
  r->time_budget_s = budget_s;
  r->epoch_unix_s = runtime::UnixNow();
  r->deadline_unix_s = r->epoch_unix_s + deadline_s;
  r->orientation_wxyz[0] = 1.0;
  for (int i = 1; i < 4; ++i) r->orientation_wxyz[i] = 0.0;
  for (double& v : r->angular_velocity_rad_s) v = 0.0;
}

void SetCardanState(spingrasp_msg_PlanRequest* r, double phi1_deg, double phi2_deg, double phi3_deg,
                    double spin_deg_s) {
  r->kind = spingrasp_msg_TARGET_CARDAN;
  r->phi1_deg = phi1_deg;
  r->phi2_deg = phi2_deg;
  r->phi3_deg = phi3_deg;
  r->spin_deg_s = spin_deg_s;
}

void SetKeyAtGraspState(spingrasp_msg_PlanRequest* r, const LookupKey& key, double key_grasp_time_s) {
  SetCardanState(r, key.phi1_deg, key.phi2_deg, key.phi3_deg, key.spin_deg_s);
  r->kind = spingrasp_msg_TARGET_KEY_AT_GRASP;
  r->key_grasp_time_s = key_grasp_time_s;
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

void FillErrorReply(const PlanJob& job, spingrasp_msg_PlanStatus status, const std::string& message,
                    spingrasp_msg_PlanReply* reply) {
  dds::SetString(reply->client_id, job.client_id, "PlanReply.client_id");
  dds::SetString(reply->request_id, job.request_id, "PlanReply.request_id");
  reply->protocol_version = spingrasp_msg_PLAN_PROTOCOL_VERSION;
  reply->status = status;
  reply->entry_distance = -1.0;
  reply->epoch_unix_s = job.epoch_unix_s;
  reply->request_key_known = job.key_known;
  if (job.key_known) {
    reply->request_key[0] = job.key.phi1_deg;
    reply->request_key[1] = job.key.phi2_deg;
    reply->request_key[2] = job.key.phi3_deg;
    reply->request_key[3] = job.key.spin_deg_s;
    reply->request_key_time_s = job.key_time_s;
  }
  dds::SetString(reply->message, message.empty() ? std::string(dds::ToString(status)) : message, "PlanReply.message");
}

namespace {
spingrasp_msg_PlanPhase WirePhase(Phase phase) {
  switch (phase) {
    case Phase::kApproach: return spingrasp_msg_PHASE_APPROACH;
    case Phase::kTracking: return spingrasp_msg_PHASE_TRACKING;
    case Phase::kStabilisation: return spingrasp_msg_PHASE_STABILISATION;
  }
  return spingrasp_msg_PHASE_UNKNOWN;
}
}  // namespace

void FillPlanReply(const PlanJob& job, const OnlinePlanResult& result, int stride, spingrasp_msg_PlanReply* reply) {
  FillErrorReply(job, ToPlanStatus(result.status), result.status == OnlineStatus::kSuccess ? "" : result.message, reply);
  if (result.status == OnlineStatus::kSuccess) dds::SetString(reply->message, "", "PlanReply.message");
  static const std::vector<TableEntry> kNone;
  const std::vector<TableEntry>& entries = job.table.entries ? *job.table.entries : kNone;
  if (result.entry >= 0 && result.entry < static_cast<int>(entries.size())) {
    const TableEntry& e = entries[result.entry];
    reply->entry_task_id = e.task_id;
    reply->entry_start_index = e.start_index;
    reply->entry_key[0] = e.key.phi1_deg;
    reply->entry_key[1] = e.key.phi2_deg;
    reply->entry_key[2] = e.key.phi3_deg;
    reply->entry_key[3] = e.key.spin_deg_s;
    reply->entry_distance = result.key_distance;
  } else if (result.status == OnlineStatus::kNoEntry && !entries.empty()) {
    reply->entry_distance = result.key_distance;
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
  dds::SetSequence(reply->p1, std::vector<double>(result.p1.data(), result.p1.data() + result.p1.size()),
                   "PlanReply.p1");
  dds::SetSequence(reply->p3, std::vector<double>(result.p3.data(), result.p3.data() + result.p3.size()),
                   "PlanReply.p3");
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
  std::vector<spingrasp_msg_PlanPhase> row_phases;
  rows.reserve(picked.size());
  for (size_t i : picked) {
    const ManeuverSample& s = samples[i];
    const double t = s.t + result.time_offset_s;
    if (!rows.empty() && !(t > rows.back().t_s)) continue;  // a phase boundary sampled twice: the earlier phase's
    spingrasp_msg_JointSample row{};
    row.t_s = t;
    for (int j = 0; j < spingrasp_msg_NUM_JOINTS && j < s.q.size(); ++j) {
      row.theta_rad[j] = s.q(j);
      row.theta_dot_rad_s[j] = s.qd(j);
    }
    rows.push_back(row);
    row_phases.push_back(WirePhase(s.phase));
  }
  spingrasp_msg_JointSample* out = dds::ResizeSequence(reply->trajectory, rows.size(), "PlanReply.trajectory");
  std::copy(rows.begin(), rows.end(), out);

  // Phase spans: the scenario's phase times (shifted to the epoch), the samples by their own phase.
  const PhaseTimes& times = job.table.scenario->phases;
  const double approach_start = times.t0 + result.time_offset_s;
  const double tracking_start = times.t0 + times.approach + result.time_offset_s;
  const double grasp = times.GraspTime() + result.time_offset_s;
  std::vector<spingrasp_msg_PhaseSpan> spans;
  for (size_t i = 0; i < rows.size(); ++i) {
    if (!spans.empty() && spans.back().phase == row_phases[i]) {
      ++spans.back().sample_count;
      continue;
    }
    spingrasp_msg_PhaseSpan span{};
    span.phase = row_phases[i];
    span.first_sample = static_cast<int32_t>(i);
    span.sample_count = 1;
    switch (span.phase) {
      case spingrasp_msg_PHASE_APPROACH: span.start_s = approach_start; span.end_s = tracking_start; break;
      case spingrasp_msg_PHASE_TRACKING: span.start_s = tracking_start; span.end_s = grasp; break;
      default: span.start_s = grasp; span.end_s = grasp + times.stabilisation; break;
    }
    spans.push_back(span);
  }
  if (!spans.empty()) spans.back().end_s = std::max(spans.back().end_s, rows.back().t_s);
  spingrasp_msg_PhaseSpan* phases = dds::ResizeSequence(reply->phases, spans.size(), "PlanReply.phases");
  std::copy(spans.begin(), spans.end(), phases);
}

std::string ReplyAnswersJob(const spingrasp_msg_PlanReply& reply, const PlanJob& job) {
  if (dds::GetString(reply.client_id) != job.client_id || dds::GetString(reply.request_id) != job.request_id) {
    return "the reply is to " + std::string(dds::GetString(reply.client_id)) + "/" +
           std::string(dds::GetString(reply.request_id)) + ", not to " + job.Name();
  }
  if (!SameBits(reply.epoch_unix_s, job.epoch_unix_s)) {
    return "PlanReply.epoch_unix_s: " + General(reply.epoch_unix_s) + " is not the request's " +
           General(job.epoch_unix_s);
  }
  if (reply.request_key_known && job.key_known) {
    const double ours[4] = {job.key.phi1_deg, job.key.phi2_deg, job.key.phi3_deg, job.key.spin_deg_s};
    for (int i = 0; i < 4; ++i) {
      if (!(std::abs(reply.request_key[i] - ours[i]) <= 1e-9)) {
        return "PlanReply.request_key[" + std::to_string(i) + "]: " + General(reply.request_key[i]) +
               " is not the request's key " + job.key.ToString() + " at " + General(job.key_time_s) + " s";
      }
    }
  }
  return "";
}

std::string ValidatePlanReplyWithoutStabilisation(const spingrasp_msg_PlanReply& reply) {
  const std::string error = dds::ValidatePlanReply(reply);
  if (error == "PlanReply.p3: empty in a success") return "";
  return error;
}

std::vector<spingrasp_msg_PlanPhase> SamplePhases(const spingrasp_msg_PlanReply& reply) {
  std::vector<spingrasp_msg_PlanPhase> phases(reply.trajectory._length, spingrasp_msg_PHASE_UNKNOWN);
  for (uint32_t k = 0; k < reply.phases._length; ++k) {
    const spingrasp_msg_PhaseSpan& span = reply.phases._buffer[k];
    for (int64_t i = span.first_sample; i < static_cast<int64_t>(span.first_sample) + span.sample_count; ++i) {
      if (i >= 0 && i < static_cast<int64_t>(phases.size())) phases[static_cast<size_t>(i)] = span.phase;
    }
  }
  return phases;
}

std::string JointTrajectoryCsv(const spingrasp_msg_PlanReply& reply) {
  std::ostringstream o;
  o.precision(17);
  o << "# client_id: " << dds::GetString(reply.client_id) << "\n# request_id: " << dds::GetString(reply.request_id)
    << "\n# status: " << dds::ToString(reply.status) << "\n# epoch_unix_s: " << reply.epoch_unix_s
    << "\n# grasp_time_s: " << reply.grasp_time_s << "\n";
  for (uint32_t k = 0; k < reply.phases._length; ++k) {
    const spingrasp_msg_PhaseSpan& span = reply.phases._buffer[k];
    o << "# phase: " << dds::ToString(span.phase) << " from " << span.start_s << " to " << span.end_s << " s, samples "
      << span.first_sample << ".." << int64_t{span.first_sample} + span.sample_count - 1 << "\n";
  }
  o << "# time: seconds since the request's epoch; angles in rad\n";
  o << "t_s,phase";
  for (int j = 1; j <= spingrasp_msg_NUM_JOINTS; ++j) o << ",theta_" << j;
  for (int j = 1; j <= spingrasp_msg_NUM_JOINTS; ++j) o << ",theta_dot_" << j;
  o << "\n";
  const std::vector<spingrasp_msg_PlanPhase> phases = SamplePhases(reply);
  for (uint32_t i = 0; i < reply.trajectory._length; ++i) {
    const spingrasp_msg_JointSample& s = reply.trajectory._buffer[i];
    o << s.t_s << "," << dds::ToString(phases[i]);
    for (double v : s.theta_rad) o << "," << v;
    for (double v : s.theta_dot_rad_s) o << "," << v;
    o << "\n";
  }
  return o.str();
}

}  // namespace spingrasp::protocol
