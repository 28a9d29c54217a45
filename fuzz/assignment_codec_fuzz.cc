// libFuzzer target: the worker's decoder of the TaskAssignment's budget (protocol/assignment_codec.h,
// DecodeBudget) on the part of it that is free text, the solver_options (TableOptionsFromText,
// MakeSearchOptions, DefaultAttemptTimeoutS of protocol/solver_options.h), with an attempt_timeout_s
// drawn from the first byte among valid, unset (0) and invalid values; and SolverOptionsFromJson on
// the same JSON. The message's other fields are fixed-size and checked by ValidateTaskAssignment
// (dds_validate_fuzz). Documented errors: std::invalid_argument.
// Properties: a decoded budget's deadline is in [1, 1e7] s and its options encode (TableOptionsToJson)
// to JSON that decodes again to the same JSON text; likewise for SolverOptionsToJson.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "fuzz/fuzz_util.h"
#include "proto/messages.h"
#include "protocol/assignment_codec.h"
#include "protocol/solver_options.h"

namespace {

void DecodeOptions(const nlohmann::json& j, int starts, std::uint64_t seed) {
  using namespace spingrasp;
  try {
    const SolverOptions o = protocol::SolverOptionsFromJson(j);
    try {
      const nlohmann::json once = protocol::SolverOptionsToJson(o);
      const std::string twice = protocol::SolverOptionsToJson(protocol::SolverOptionsFromJson(once)).dump();
      if (twice != once.dump())
        fuzz::PropertyFailed("SolverOptionsToJson(SolverOptionsFromJson(SolverOptionsToJson(o))) == SolverOptionsToJson(o)",
                             once.dump() + " vs " + twice);
      (void)protocol::DefaultAttemptTimeoutS(1, o);
    } catch (const std::invalid_argument& e) {
      fuzz::PropertyFailed("SolverOptionsFromJson(SolverOptionsToJson(o))", e.what());
    }
  } catch (const std::invalid_argument&) {
  }
  SPINGRASP_FUZZ_UNEXPECTED("SolverOptionsFromJson")
  try {
    (void)protocol::MakeSearchOptions(starts, seed, protocol::TableOptionsFromJson(j));
  } catch (const std::invalid_argument&) {
  }
  SPINGRASP_FUZZ_UNEXPECTED("MakeSearchOptions")
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace spingrasp;
  // The task's n_starts and seed (as in a TaskAssignment) from the last byte, so that the rest of the
  // bytes stay valid JSON text: trailing whitespace varies them.
  const int starts = size == 0 ? 1 : static_cast<int>(data[size - 1]) - 27;  // -27..228, the limits inside
  const std::uint64_t seed = size;
  const std::string text = fuzz::Text(data, size);
  constexpr double kTimeouts[] = {0.0, 1.0, 42.0, 1e7, 0.5, -1.0, 2e7, NAN, INFINITY};
  const double timeout = size == 0 ? 0.0 : kTimeouts[data[0] % (sizeof(kTimeouts) / sizeof(kTimeouts[0]))];
  try {
    dds::Owned<spingrasp_msg_TaskAssignment> m;
    m->n_starts = starts;
    m->seed = seed;
    dds::SetString(m->solver_options, text, "solver_options");
    m->attempt_timeout_s = timeout;
    const protocol::TaskBudget budget = protocol::DecodeBudget(*m);
    if (!(budget.attempt_timeout_s >= protocol::kMinAttemptTimeoutS && budget.attempt_timeout_s <= protocol::kMaxAttemptTimeoutS))
      fuzz::PropertyFailed("DecodeBudget: a deadline in [1, 1e7] s", std::to_string(budget.attempt_timeout_s));
    const nlohmann::json once = protocol::TableOptionsToJson(budget.options);
    try {
      const std::string twice = protocol::TableOptionsToJson(protocol::TableOptionsFromJson(once)).dump();
      if (twice != once.dump())
        fuzz::PropertyFailed("TableOptionsToJson(TableOptionsFromJson(TableOptionsToJson(o))) == TableOptionsToJson(o)",
                             once.dump() + " vs " + twice);
    } catch (const std::invalid_argument& e) {
      fuzz::PropertyFailed("TableOptionsFromJson(TableOptionsToJson(o))", e.what());
    }
  } catch (const std::invalid_argument&) {
  }
  SPINGRASP_FUZZ_UNEXPECTED("DecodeBudget")
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return 0;
  DecodeOptions(j, starts, seed);
  return 0;
}
