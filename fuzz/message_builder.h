// Builds protocol messages (the IDL's C structs, proto/messages.h) from fuzz bytes in a structured
// way: bounded strings terminated or not, unbounded strings null / empty / any bytes, doubles from a
// set of edge values (NaN, +-inf, -0, denormals, extremes) or any bit pattern, enums past their last
// value, sequences of any length up to past the bound, with a buffer of exactly that many elements
// (the contract of a sample), with no buffer, or, past the bound, a shorter buffer (a validator must
// not read past a bound it rejects). Everything is owned by the builder and lives as long as it.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <deque>
#include <limits>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include <fuzzer/FuzzedDataProvider.h>

#include "proto/messages.h"

namespace spingrasp::fuzz {

class MessageBuilder {
 public:
  explicit MessageBuilder(FuzzedDataProvider& in) : in_(in) {}

  double Double() {
    static constexpr double kEdges[] = {0.0,
                                        -0.0,
                                        1.0,
                                        -1.0,
                                        std::numeric_limits<double>::quiet_NaN(),
                                        -std::numeric_limits<double>::quiet_NaN(),
                                        std::numeric_limits<double>::infinity(),
                                        -std::numeric_limits<double>::infinity(),
                                        std::numeric_limits<double>::max(),
                                        std::numeric_limits<double>::lowest(),
                                        std::numeric_limits<double>::min(),
                                        std::numeric_limits<double>::denorm_min(),
                                        1e-300,
                                        1e300,
                                        0.5,
                                        90.0,
                                        -90.0,
                                        360.0,
                                        1e7};
    switch (in_.ConsumeIntegralInRange<int>(0, 3)) {
      case 0: return kEdges[in_.ConsumeIntegralInRange<size_t>(0, std::size(kEdges) - 1)];
      case 1: {
        const uint64_t bits = in_.ConsumeIntegral<uint64_t>();
        double d;
        std::memcpy(&d, &bits, sizeof d);
        return d;
      }
      case 2: return in_.ConsumeFloatingPointInRange<double>(-400.0, 400.0);
      default: return in_.ConsumeFloatingPoint<double>();
    }
  }
  template <size_t N>
  void Doubles(double (&values)[N]) {
    for (double& v : values) v = Double();
  }

  template <typename Int>
  Int Integer() {
    switch (in_.ConsumeIntegralInRange<int>(0, 2)) {
      case 0: return in_.ConsumeIntegralInRange<Int>(0, 8);
      case 1: return in_.ConsumeIntegralInRange<Int>(std::is_signed_v<Int> ? Int(-2) : Int(0), 200);
      default: return in_.ConsumeIntegral<Int>();
    }
  }

  // An enum value, in range or past its last enumerator. C++ leaves a value outside the enum's bit
  // range (0..3 for an enum whose last enumerator is 2) undefined, and UBSan reports it wherever it is
  // loaded, so values stop there; Cyclone's deserializer rejects out-of-range enums on receipt anyway.
  template <typename Enum, int kLast>
  Enum EnumValue() {
    int mask = 1;
    while (mask < kLast) mask = mask << 1 | 1;
    const int32_t v = in_.ConsumeIntegralInRange<int32_t>(0, mask);
    Enum e;
    static_assert(sizeof(Enum) == sizeof(v));
    std::memcpy(&e, &v, sizeof e);
    return e;
  }

  // A bounded string: terminated text (may be empty, may hold bytes of any value), the whole array
  // without a terminator, or text of exactly the bound.
  template <size_t N>
  void Bounded(char (&field)[N]) {
    std::memset(field, 0, N);
    switch (in_.ConsumeIntegralInRange<int>(0, 5)) {
      case 0: break;  // empty
      case 1: std::memset(field, 'x', N); break;
      case 2: std::memset(field, 'a', N - 1); break;
      default: {
        const std::string text = in_.ConsumeRandomLengthString(N - 1);
        std::memcpy(field, text.data(), text.size());
      }
    }
  }

  // An unbounded string: null, empty, or text (embedded NULs end it, as in C).
  char* Unbounded(size_t max_length = 4096) {
    switch (in_.ConsumeIntegralInRange<int>(0, 4)) {
      case 0: return nullptr;
      case 1: return Keep(std::string());
      default: return Keep(in_.ConsumeRandomLengthString(max_length));
    }
  }

  // A sequence of Seq's element type, each element made by `make`.
  template <typename Seq, typename Make>
  void Sequence(Seq& seq, uint32_t bound, Make make) {
    using Element = std::remove_pointer_t<decltype(seq._buffer)>;
    uint32_t length;
    switch (in_.ConsumeIntegralInRange<int>(0, 5)) {
      case 0: length = 0; break;
      case 1: length = bound; break;
      case 2: length = bound + 1; break;
      case 3: length = in_.ConsumeIntegral<uint32_t>(); break;
      default: length = in_.ConsumeIntegralInRange<uint32_t>(0, std::min<uint32_t>(bound, 16)); break;
    }
    seq._length = length;
    seq._maximum = length;
    seq._release = false;
    seq._buffer = nullptr;
    const bool no_buffer = in_.ConsumeIntegralInRange<int>(0, 15) == 0;
    if (no_buffer || length == 0) return;
    // Past the bound + 1 the buffer is shorter than the length: a validator that rejects the length
    // reads none of it; one that does not is caught by ASan.
    const uint32_t allocated = std::min<uint32_t>(length, bound + 1);
    auto buffer = std::make_unique<Element[]>(allocated);
    for (uint32_t i = 0; i < allocated; ++i) {
      if (in_.remaining_bytes() > 0) make(buffer[i]);
    }
    seq._buffer = buffer.get();
    keep_.push_back(std::shared_ptr<void>(buffer.release(), [](void* p) { delete[] static_cast<Element*>(p); }));
  }

  FuzzedDataProvider& in() { return in_; }

 private:
  char* Keep(std::string text) {
    strings_.push_back(std::move(text));
    return strings_.back().data();
  }

  FuzzedDataProvider& in_;
  std::deque<std::string> strings_;  // deque: stable addresses
  std::vector<std::shared_ptr<void>> keep_;
};

inline void Fill(MessageBuilder& b, spingrasp_msg_ParamSeq& seq) {
  b.Sequence(seq, spingrasp_msg_MAX_PARAMS, [&](double& d) { d = b.Double(); });
}

inline void Fill(MessageBuilder& b, spingrasp_msg_StartOutcome& s) {
  s.start_index = b.Integer<int32_t>();
  s.seed = b.Integer<uint64_t>();
  s.approach_status = b.EnumValue<spingrasp_msg_SolveStatus, spingrasp_msg_SOLVE_NOT_PLANNED>();
  s.stabilisation_status = b.EnumValue<spingrasp_msg_SolveStatus, spingrasp_msg_SOLVE_NOT_PLANNED>();
  s.feasible = b.in().ConsumeBool();
  s.gamma_energy = b.Double();
  s.gamma_margin = b.Double();
  Fill(b, s.p1);
  Fill(b, s.p3);
  s.iterations_approach = b.Integer<int32_t>();
  s.iterations_stabilisation = b.Integer<int32_t>();
  s.time_s = b.Double();
  s.worst_violation = b.Double();
  s.has_mating_point = b.in().ConsumeBool();
  s.mating_point_x = b.Double();
  s.mating_point_z = b.Double();
}

inline void Fill(MessageBuilder& b, spingrasp_msg_TaskResult& m) {
  m.table_id = b.Integer<int64_t>();
  m.task_id = b.Integer<int64_t>();
  m.attempt = b.Integer<int32_t>();
  b.Bounded(m.worker_id);
  b.Bounded(m.scenario_hash);
  b.Bounded(m.build_version);
  m.elapsed_s = b.Double();
  m.error = b.Unbounded();
  b.Sequence(m.starts, spingrasp_msg_MAX_RESULT_STARTS, [&](spingrasp_msg_StartOutcome& s) { Fill(b, s); });
}

inline void Fill(MessageBuilder& b, spingrasp_msg_PlanRequest& m) {
  b.Bounded(m.client_id);
  b.Bounded(m.request_id);
  // Mostly this build's version, so that the checks after it are reached; sometimes any value.
  m.protocol_version = b.in().ConsumeIntegralInRange<int>(0, 7) == 0 ? b.Integer<int32_t>() : spingrasp_msg_PLAN_PROTOCOL_VERSION;
  b.Bounded(m.table_name);
  m.kind = b.EnumValue<spingrasp_msg_TargetStateKind, spingrasp_msg_TARGET_KEY_AT_GRASP>();
  b.Doubles(m.orientation_wxyz);
  b.Doubles(m.angular_velocity_rad_s);
  m.phi1_deg = b.Double();
  m.phi2_deg = b.Double();
  m.phi3_deg = b.Double();
  m.spin_deg_s = b.Double();
  m.key_grasp_time_s = b.Double();
  m.epoch_unix_s = b.Double();
  m.prediction_window_s = b.Double();
  m.mode = b.EnumValue<spingrasp_msg_PlanMode, spingrasp_msg_MODE_EXTENDED>();
  m.time_budget_s = b.Double();
  m.deadline_unix_s = b.Double();
}

inline void Fill(MessageBuilder& b, spingrasp_msg_PlanReply& m) {
  b.Bounded(m.client_id);
  b.Bounded(m.request_id);
  m.protocol_version = b.in().ConsumeIntegralInRange<int>(0, 7) == 0 ? b.Integer<int32_t>() : spingrasp_msg_PLAN_PROTOCOL_VERSION;
  m.status = b.EnumValue<spingrasp_msg_PlanStatus, spingrasp_msg_PLAN_INTERNAL_ERROR>();
  m.message = b.Unbounded();
  m.epoch_unix_s = b.Double();
  m.request_key_known = b.in().ConsumeBool();
  b.Doubles(m.request_key);
  m.request_key_time_s = b.Double();
  m.grasp_time_s = b.Double();
  m.mating_point_x = b.Double();
  m.mating_point_z = b.Double();
  Fill(b, m.p1);
  Fill(b, m.p3);
  // Sample times: mostly increasing (so that the checks after the first pass), sometimes any value.
  double t = 0.0;
  b.Sequence(m.trajectory, spingrasp_msg_MAX_TRAJECTORY_SAMPLES, [&](spingrasp_msg_JointSample& s) {
    t += b.in().ConsumeIntegralInRange<int>(0, 3) == 0 ? b.Double() : 0.01;
    s.t_s = t;
    b.Doubles(s.theta_rad);
    b.Doubles(s.theta_dot_rad_s);
  });
  // Phase spans: mostly consecutive over the samples (so that the checks after them pass), sometimes any.
  int64_t next = 0;
  b.Sequence(m.phases, spingrasp_msg_MAX_PHASES, [&](spingrasp_msg_PhaseSpan& p) {
    p.phase = b.EnumValue<spingrasp_msg_PlanPhase, spingrasp_msg_PHASE_STABILISATION>();
    p.first_sample = b.in().ConsumeIntegralInRange<int>(0, 3) == 0 ? b.Integer<int32_t>() : static_cast<int32_t>(next);
    p.sample_count = b.Integer<int32_t>();
    next = std::min<int64_t>(int64_t{p.first_sample} + (p.sample_count > 0 && p.sample_count < 8192 ? p.sample_count : 0),
                             spingrasp_msg_MAX_TRAJECTORY_SAMPLES);
    p.start_s = b.Double();
    p.end_s = b.Double();
  });
  m.gamma_energy = b.Double();
  m.gamma_margin = b.Double();
  m.min_signed_distance = b.Double();
  m.worst_violation = b.Double();
  m.entry_task_id = b.Integer<int64_t>();
  m.entry_start_index = b.Integer<int32_t>();
  b.Doubles(m.entry_key);
  m.lookup_s = b.Double();
  m.solve_s = b.Double();
  m.validation_s = b.Double();
}

}  // namespace spingrasp::fuzz
