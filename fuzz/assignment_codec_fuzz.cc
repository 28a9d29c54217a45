// libFuzzer target: the worker's decoder of the TaskAssignment (protocol/assignment_codec.h) on the
// part of it that is free text, the solver_options: ParseAssignmentOptions, then SolverOptionsFromJson
// / MakeSearchOptions / DefaultAttemptTimeoutS (protocol/solver_options.h) on the JSON, as
// DecodeBudget does. The message's other fields are fixed-size and checked by ValidateTaskAssignment
// (dds_validate_fuzz). Documented errors: std::invalid_argument.
// Property: options that decode encode (SolverOptionsToJson) to JSON that decodes again to the same
// options (the same JSON text).
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "fuzz/fuzz_util.h"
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
    (void)protocol::MakeSearchOptions(starts, seed, j);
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
  try {
    const protocol::AssignmentOptions parsed = protocol::ParseAssignmentOptions(text);
    if (parsed.attempt_timeout_s) protocol::CheckAttemptTimeout(*parsed.attempt_timeout_s, "attempt_timeout_s");
    DecodeOptions(parsed.solver_options, starts, seed);
  } catch (const std::invalid_argument&) {
  }
  SPINGRASP_FUZZ_UNEXPECTED("ParseAssignmentOptions")
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return 0;
  DecodeOptions(j, starts, seed);
  return 0;
}
