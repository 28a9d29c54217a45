// Field checks of protocol messages (see validate.h).
#include "proto/validate.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <set>
#include <sstream>

namespace spingrasp::dds {

namespace {

// Collects the first problem of one message, prefixed with the message type.
class Checker {
 public:
  explicit Checker(const char* type) : type_(type) {}

  const std::string& error() const { return error_; }
  bool ok() const { return error_.empty(); }

  void Fail(const std::string& field, const std::string& what) {
    if (error_.empty()) error_ = type_ + "." + field + ": " + what;
  }

  void Finite(const std::string& field, double value) {
    if (!std::isfinite(value)) {
      std::ostringstream os;
      os << "not finite (" << value << ")";
      Fail(field, os.str());
    }
  }
  void NonNegative(const std::string& field, double value) {
    Finite(field, value);
    if (value < 0) Fail(field, "negative (" + Format(value) + ")");
  }
  void Positive(const std::string& field, double value) {
    Finite(field, value);
    if (!(value > 0)) Fail(field, "not positive (" + Format(value) + ")");
  }
  template <size_t N>
  void FiniteArray(const std::string& field, const double (&values)[N]) {
    for (size_t i = 0; i < N; ++i) Finite(field + "[" + std::to_string(i) + "]", values[i]);
  }
  void AtLeast(const std::string& field, int64_t value, int64_t minimum) {
    if (value < minimum) Fail(field, std::to_string(value) + " < " + std::to_string(minimum));
  }

  // A bounded string: terminated inside its array (hand-built samples may not be).
  template <size_t N>
  bool Terminated(const std::string& field, const char (&text)[N]) {
    if (std::memchr(text, '\0', N) == nullptr) {
      Fail(field, "not terminated within its bound " + std::to_string(N - 1));
      return false;
    }
    return true;
  }
  // Ids (of workers, clients, requests, tables, builds, hashes) end up in log lines, SQL rows and
  // file names: a control character (a newline could forge a log line) is refused, never stored.
  template <size_t N>
  void Id(const std::string& field, const char (&text)[N]) {
    if (!Terminated(field, text)) return;
    if (text[0] == '\0') Fail(field, "empty");
    for (size_t i = 0; text[i] != '\0'; ++i) {
      const unsigned char ch = static_cast<unsigned char>(text[i]);
      if (ch < 0x20 || ch == 0x7f) {
        char code[8];
        std::snprintf(code, sizeof code, "0x%02x", ch);
        Fail(field, std::string("control character ") + code + " at offset " + std::to_string(i));
        return;
      }
    }
  }

  template <typename Enum>
  void EnumRange(const std::string& field, Enum value, int last) {
    const int v = static_cast<int>(value);
    if (v < 0 || v > last) Fail(field, "unknown value " + std::to_string(v));
  }

  // Length within the IDL bound and a buffer behind it; returns whether the elements may be read.
  template <typename Seq>
  bool Sequence(const std::string& field, const Seq& seq) {
    if (seq._length > SequenceTraits<Seq>::kBound) {
      Fail(field, "length " + std::to_string(seq._length) + " exceeds the bound " +
                      std::to_string(SequenceTraits<Seq>::kBound));
      return false;
    }
    if (seq._length > 0 && seq._buffer == nullptr) {
      Fail(field, "length " + std::to_string(seq._length) + " without a buffer");
      return false;
    }
    return true;
  }
  template <typename Seq>
  void FiniteSequence(const std::string& field, const Seq& seq) {
    if (!Sequence(field, seq)) return;
    for (uint32_t i = 0; i < seq._length; ++i) Finite(field + "[" + std::to_string(i) + "]", seq._buffer[i]);
  }
  void Length(const std::string& field, uint32_t length, uint32_t expected, const char* why) {
    if (length != expected) {
      Fail(field, "length " + std::to_string(length) + " != " + std::to_string(expected) + " " + why);
    }
  }

 private:
  static std::string Format(double value) {
    std::ostringstream os;
    os << value;
    return os.str();
  }

  std::string type_;
  std::string error_;
};

std::string Indexed(const char* name, uint32_t i) { return std::string(name) + "[" + std::to_string(i) + "]"; }

}  // namespace

std::string ValidateScenarioAnnouncement(const spingrasp_msg_ScenarioAnnouncement& m) {
  Checker c("ScenarioAnnouncement");
  c.Id("scenario_hash", m.scenario_hash);
  c.Id("name", m.name);
  c.Id("build_version", m.build_version);
  if (GetString(m.content).empty()) c.Fail("content", "empty");
  return c.error();
}

std::string ValidateWorkerStatus(const spingrasp_msg_WorkerStatus& m) {
  Checker c("WorkerStatus");
  c.Id("worker_id", m.worker_id);
  c.Id("host", m.host);
  c.AtLeast("pid", m.pid, 1);
  c.Id("build_version", m.build_version);
  c.EnumRange("state", m.state, spingrasp_msg_WORKER_STOPPING);
  c.AtLeast("table_id", m.table_id, 0);
  c.AtLeast("task_id", m.task_id, 0);
  c.AtLeast("attempt", m.attempt, 0);
  c.Finite("timestamp_unix_s", m.timestamp_unix_s);
  return c.error();
}

std::string ValidateWorkRequest(const spingrasp_msg_WorkRequest& m) {
  Checker c("WorkRequest");
  c.Id("worker_id", m.worker_id);
  c.Id("build_version", m.build_version);
  if (c.Sequence("scenario_hashes", m.scenario_hashes)) {
    for (uint32_t i = 0; i < m.scenario_hashes._length; ++i) {
      c.Id(Indexed("scenario_hashes", i), m.scenario_hashes._buffer[i]);
    }
  }
  c.Finite("timestamp_unix_s", m.timestamp_unix_s);
  return c.error();
}

std::string ValidateTaskAssignment(const spingrasp_msg_TaskAssignment& m) {
  Checker c("TaskAssignment");
  c.Id("worker_id", m.worker_id);
  c.AtLeast("table_id", m.table_id, 0);
  c.AtLeast("task_id", m.task_id, 0);
  c.AtLeast("attempt", m.attempt, 1);
  c.Finite("phi1_deg", m.phi1_deg);
  c.Finite("phi2_deg", m.phi2_deg);
  c.Finite("phi3_deg", m.phi3_deg);
  c.Finite("spin_deg_s", m.spin_deg_s);
  c.AtLeast("n_starts", m.n_starts, 1);
  if (m.n_starts > spingrasp_msg_MAX_STARTS) {
    c.Fail("n_starts", std::to_string(m.n_starts) + " exceeds MAX_STARTS " + std::to_string(spingrasp_msg_MAX_STARTS));
  }
  c.Id("scenario_hash", m.scenario_hash);
  c.Positive("lease_deadline_unix_s", m.lease_deadline_unix_s);
  c.Id("build_version", m.build_version);
  return c.error();
}

std::string ValidateTaskResult(const spingrasp_msg_TaskResult& m, const TaskResultExpectations& expect) {
  Checker c("TaskResult");
  c.AtLeast("table_id", m.table_id, 0);
  c.AtLeast("task_id", m.task_id, 0);
  c.AtLeast("attempt", m.attempt, 1);
  c.Id("worker_id", m.worker_id);
  c.Id("scenario_hash", m.scenario_hash);
  c.Id("build_version", m.build_version);
  c.NonNegative("elapsed_s", m.elapsed_s);
  if (!c.Sequence("starts", m.starts)) return c.error();
  const bool ran = GetString(m.error).empty();
  // The count the start indices must stay below: n_starts, or twice that for a result with the
  // fallback's second pass (any other length fails the length check first).
  std::optional<uint32_t> index_bound = expect.n_starts;
  if (ran && expect.n_starts) {
    if (expect.second_pass_allowed && m.starts._length == 2 * *expect.n_starts) {
      index_bound = 2 * *expect.n_starts;
    } else {
      c.Length("starts", m.starts._length, *expect.n_starts,
               expect.second_pass_allowed ? "(the assignment's n_starts, or twice it with the second pass)"
                                          : "(the assignment's n_starts)");
    }
  }

  std::set<int32_t> indices;
  uint32_t first_p3_size = 0;
  for (uint32_t i = 0; i < m.starts._length && c.ok(); ++i) {
    const spingrasp_msg_StartOutcome& s = m.starts._buffer[i];
    const std::string f = Indexed("starts", i) + ".";
    c.AtLeast(f + "start_index", s.start_index, 0);
    if (index_bound && s.start_index >= 0 && static_cast<uint32_t>(s.start_index) >= *index_bound) {
      c.Fail(f + "start_index", std::to_string(s.start_index) + " >= " +
                                    (*index_bound == *expect.n_starts ? "n_starts " : "2 x n_starts ") +
                                    std::to_string(*index_bound));
    }
    if (!indices.insert(s.start_index).second) c.Fail(f + "start_index", "duplicate " + std::to_string(s.start_index));
    // The wire type has both fields' values; an approach is always attempted, so it cannot be unplanned.
    c.EnumRange(f + "approach_status", s.approach_status, spingrasp_msg_SOLVE_NOT_PLANNED);
    if (s.approach_status == spingrasp_msg_SOLVE_NOT_PLANNED) {
      c.Fail(f + "approach_status", "SOLVE_NOT_PLANNED (" + std::to_string(s.approach_status) +
                                        ") is a stabilisation status only");
    }
    c.EnumRange(f + "stabilisation_status", s.stabilisation_status, spingrasp_msg_SOLVE_NOT_PLANNED);
    c.Finite(f + "gamma_energy", s.gamma_energy);
    c.Finite(f + "gamma_margin", s.gamma_margin);
    c.FiniteSequence(f + "p1", s.p1);
    c.FiniteSequence(f + "p3", s.p3);
    if (expect.p1_size) {
      c.Length(f + "p1", s.p1._length, *expect.p1_size, "(expected)");
    } else if (i > 0) {
      c.Length(f + "p1", s.p1._length, m.starts._buffer[0].p1._length, "(starts[0].p1)");
    }
    // p3 is empty for a start whose stabilisation was not planned (its approach did not validate);
    // every non-empty p3 has the expected size, or the size of the first non-empty one.
    if (s.p3._length > 0) {
      if (expect.p3_size) {
        c.Length(f + "p3", s.p3._length, *expect.p3_size, "(expected)");
      } else if (first_p3_size == 0) {
        first_p3_size = s.p3._length;
      } else {
        c.Length(f + "p3", s.p3._length, first_p3_size, "(the first non-empty p3)");
      }
    }
    c.AtLeast(f + "iterations_approach", s.iterations_approach, 0);
    c.AtLeast(f + "iterations_stabilisation", s.iterations_stabilisation, 0);
    c.NonNegative(f + "time_s", s.time_s);
    c.Finite(f + "worst_violation", s.worst_violation);
    if (s.has_mating_point) {
      c.Finite(f + "mating_point_x", s.mating_point_x);
      c.Finite(f + "mating_point_z", s.mating_point_z);
    }
  }
  return c.error();
}

std::string ValidateResultAck(const spingrasp_msg_ResultAck& m) {
  Checker c("ResultAck");
  c.AtLeast("table_id", m.table_id, 0);
  c.AtLeast("task_id", m.task_id, 0);
  c.AtLeast("attempt", m.attempt, 1);
  c.Id("worker_id", m.worker_id);
  c.EnumRange("outcome", m.outcome, spingrasp_msg_ACK_REJECTED);
  return c.error();
}

std::string ValidateCoordinatorStatus(const spingrasp_msg_CoordinatorStatus& m) {
  Checker c("CoordinatorStatus");
  c.Id("table_name", m.table_name);
  c.AtLeast("table_id", m.table_id, 0);
  c.AtLeast("done", m.done, 0);
  c.AtLeast("total", m.total, 0);
  c.AtLeast("failed", m.failed, 0);
  c.AtLeast("leased", m.leased, 0);
  // Compared without forming the sum, which overflows int64 for counts near its limit; the counts are
  // non-negative here (checked above), so the differences cannot overflow.
  if (c.ok() && (m.done > m.total || m.failed > m.total - m.done || m.leased > m.total - m.done - m.failed)) {
    c.Fail("total", "done + failed + leased = " + std::to_string(m.done) + " + " + std::to_string(m.failed) + " + " +
                        std::to_string(m.leased) + " > total " + std::to_string(m.total));
  }
  c.NonNegative("rate_per_hour", m.rate_per_hour);
  c.Finite("eta_s", m.eta_s);
  c.AtLeast("feasible_points", m.feasible_points, 0);
  c.AtLeast("duplicates", m.duplicates, 0);
  c.AtLeast("workers", m.workers, 0);
  c.Finite("timestamp_unix_s", m.timestamp_unix_s);
  c.Id("build_version", m.build_version);
  return c.error();
}

namespace {
// A peer of another protocol version: the first problem reported, naming both versions.
template <typename Message>
bool SameProtocolVersion(Checker& c, const Message& m, const char* peer) {
  if (m.protocol_version == spingrasp_msg_PLAN_PROTOCOL_VERSION) return true;
  std::string what = std::to_string(m.protocol_version) + " but this build speaks plan protocol " +
                     std::to_string(spingrasp_msg_PLAN_PROTOCOL_VERSION);
  if (m.protocol_version == 0) what += " (0: a zeroed sample, or a " + std::string(peer) + " that did not set it)";
  else what += std::string(": rebuild the ") + (m.protocol_version < spingrasp_msg_PLAN_PROTOCOL_VERSION ? peer : "receiver") +
               " from the same proto/spingrasp.idl";
  c.Fail("protocol_version", what);
  return false;
}
}  // namespace

std::string ValidatePlanRequest(const spingrasp_msg_PlanRequest& m) {
  Checker c("PlanRequest");
  c.Id("client_id", m.client_id);
  c.Id("request_id", m.request_id);
  if (c.ok() && !SameProtocolVersion(c, m, "client")) return c.error();
  c.Id("table_name", m.table_name);
  c.EnumRange("kind", m.kind, spingrasp_msg_TARGET_KEY_AT_GRASP);
  c.FiniteArray("orientation_wxyz", m.orientation_wxyz);
  c.FiniteArray("angular_velocity_rad_s", m.angular_velocity_rad_s);
  c.Finite("phi1_deg", m.phi1_deg);
  c.Finite("phi2_deg", m.phi2_deg);
  c.Finite("phi3_deg", m.phi3_deg);
  c.Finite("spin_deg_s", m.spin_deg_s);
  c.Finite("key_grasp_time_s", m.key_grasp_time_s);
  c.Finite("epoch_unix_s", m.epoch_unix_s);
  if (c.ok() && m.kind == spingrasp_msg_TARGET_QUATERNION) {
    double norm2 = 0;
    for (double q : m.orientation_wxyz) norm2 += q * q;
    const double norm = std::sqrt(norm2);
    if (std::abs(norm - 1.0) > 1e-3) c.Fail("orientation_wxyz", "norm " + std::to_string(norm) + " is not 1");
  }
  c.Positive("prediction_window_s", m.prediction_window_s);
  c.EnumRange("mode", m.mode, spingrasp_msg_MODE_EXTENDED);
  c.Positive("time_budget_s", m.time_budget_s);
  c.Positive("deadline_unix_s", m.deadline_unix_s);
  return c.error();
}

std::string ValidatePlanReply(const spingrasp_msg_PlanReply& m, const PlanReplyExpectations& expect) {
  Checker c("PlanReply");
  c.Id("client_id", m.client_id);
  c.Id("request_id", m.request_id);
  if (c.ok() && !SameProtocolVersion(c, m, "daemon")) return c.error();
  c.EnumRange("status", m.status, spingrasp_msg_PLAN_INTERNAL_ERROR);
  if (m.status == spingrasp_msg_PLAN_STATUS_UNKNOWN) c.Fail("status", "PLAN_STATUS_UNKNOWN (0), which no daemon writes");
  const bool success = m.status == spingrasp_msg_PLAN_SUCCESS;
  if (!success && GetString(m.message).empty()) c.Fail("message", "empty for status " + ToString(m.status));
  c.Finite("epoch_unix_s", m.epoch_unix_s);
  c.FiniteArray("request_key", m.request_key);
  c.Finite("request_key_time_s", m.request_key_time_s);
  c.Finite("grasp_time_s", m.grasp_time_s);
  c.Finite("mating_point_x", m.mating_point_x);
  c.Finite("mating_point_z", m.mating_point_z);
  c.FiniteSequence("p1", m.p1);
  c.FiniteSequence("p3", m.p3);
  if (c.Sequence("trajectory", m.trajectory)) {
    for (uint32_t i = 0; i < m.trajectory._length && c.ok(); ++i) {
      const spingrasp_msg_JointSample& s = m.trajectory._buffer[i];
      const std::string f = Indexed("trajectory", i) + ".";
      c.Finite(f + "t_s", s.t_s);
      c.FiniteArray(f + "theta_rad", s.theta_rad);
      c.FiniteArray(f + "theta_dot_rad_s", s.theta_dot_rad_s);
      if (i > 0 && !(s.t_s > m.trajectory._buffer[i - 1].t_s)) {
        c.Fail(f + "t_s", "not after the previous sample's time");
      }
    }
  }
  // Phase spans: known phases in time order, covering consecutive samples of the trajectory.
  if (c.Sequence("phases", m.phases)) {
    int64_t next_sample = 0;
    for (uint32_t i = 0; i < m.phases._length && c.ok(); ++i) {
      const spingrasp_msg_PhaseSpan& p = m.phases._buffer[i];
      const std::string f = Indexed("phases", i) + ".";
      c.EnumRange(f + "phase", p.phase, spingrasp_msg_PHASE_STABILISATION);
      if (p.phase == spingrasp_msg_PHASE_UNKNOWN) c.Fail(f + "phase", "PHASE_UNKNOWN (0)");
      if (i > 0 && !(p.phase > m.phases._buffer[i - 1].phase)) c.Fail(f + "phase", "not after the previous span's");
      c.Finite(f + "start_s", p.start_s);
      c.Finite(f + "end_s", p.end_s);
      if (!(p.end_s >= p.start_s)) c.Fail(f + "end_s", "before start_s");
      if (i > 0 && p.start_s != m.phases._buffer[i - 1].end_s) c.Fail(f + "start_s", "not the previous span's end_s");
      if (p.first_sample != next_sample) c.Fail(f + "first_sample", std::to_string(p.first_sample) + ", expected " + std::to_string(next_sample));
      c.AtLeast(f + "sample_count", p.sample_count, 0);
      next_sample = static_cast<int64_t>(p.first_sample) + p.sample_count;
    }
    if (c.ok() && m.phases._length > 0 && next_sample != static_cast<int64_t>(m.trajectory._length)) {
      c.Fail("phases", "cover " + std::to_string(next_sample) + " samples of the trajectory's " +
                           std::to_string(m.trajectory._length));
    }
  }
  c.Finite("gamma_energy", m.gamma_energy);
  c.Finite("gamma_margin", m.gamma_margin);
  c.Finite("min_signed_distance", m.min_signed_distance);
  c.Finite("worst_violation", m.worst_violation);
  c.AtLeast("entry_start_index", m.entry_start_index, 0);
  c.FiniteArray("entry_key", m.entry_key);
  c.NonNegative("lookup_s", m.lookup_s);
  c.NonNegative("solve_s", m.solve_s);
  c.NonNegative("validation_s", m.validation_s);
  c.Finite("entry_distance", m.entry_distance);
  if (success && c.ok()) {
    if (m.p1._length == 0) c.Fail("p1", "empty in a success");
    if (m.p3._length == 0) c.Fail("p3", "empty in a success");
    if (m.trajectory._length == 0) c.Fail("trajectory", "empty in a success");
    if (m.phases._length == 0) c.Fail("phases", "empty in a success");
    if (expect.p1_size) c.Length("p1", m.p1._length, *expect.p1_size, "(expected)");
    if (expect.p3_size) c.Length("p3", m.p3._length, *expect.p3_size, "(expected)");
  }
  return c.error();
}

}  // namespace spingrasp::dds
