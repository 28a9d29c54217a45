// libFuzzer target: the task JSON of coordinator/task_codec.h, what a worker decodes from every
// TaskAssignment: ParseAssignmentOptions (the solver_options text, when this tree has it), then
// SolverOptionsFromJson / MakeSearchOptions / DefaultAttemptTimeoutS on the JSON, and the status
// name decoders. Documented errors: std::invalid_argument.
// Property: options that decode encode (SolverOptionsToJson) to JSON that decodes again to the same
// options (the same JSON text).
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "coordinator/task_codec.h"
#include "fuzz/fuzz_util.h"

namespace {

void DecodeOptions(const nlohmann::json& j, int starts, std::uint64_t seed) {
  using namespace spingrasp;
  try {
    const SolverOptions o = coordinator::SolverOptionsFromJson(j);
    try {
      const nlohmann::json once = coordinator::SolverOptionsToJson(o);
      const std::string twice = coordinator::SolverOptionsToJson(coordinator::SolverOptionsFromJson(once)).dump();
      if (twice != once.dump())
        fuzz::PropertyFailed("SolverOptionsToJson(SolverOptionsFromJson(SolverOptionsToJson(o))) == SolverOptionsToJson(o)",
                             once.dump() + " vs " + twice);
      (void)coordinator::DefaultAttemptTimeoutS(1, o);
    } catch (const std::invalid_argument& e) {
      fuzz::PropertyFailed("SolverOptionsFromJson(SolverOptionsToJson(o))", e.what());
    }
  } catch (const std::invalid_argument&) {
  }
  SPINGRASP_FUZZ_UNEXPECTED("SolverOptionsFromJson")
  try {
    (void)coordinator::MakeSearchOptions(starts, seed, j);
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
#ifdef SPINGRASP_HAVE_ASSIGNMENT_OPTIONS
  try {
    const coordinator::AssignmentOptions parsed = coordinator::ParseAssignmentOptions(text);
    if (parsed.attempt_timeout_s) coordinator::CheckAttemptTimeout(*parsed.attempt_timeout_s, "attempt_timeout_s");
    DecodeOptions(parsed.solver_options, starts, seed);
  } catch (const std::invalid_argument&) {
  }
  SPINGRASP_FUZZ_UNEXPECTED("ParseAssignmentOptions")
#endif
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return 0;
  DecodeOptions(j, starts, seed);
  if (j.is_string()) {
    try {
      (void)coordinator::StabilisationStatusCode(j.get<std::string>());
    } catch (const std::invalid_argument&) {
    }
    SPINGRASP_FUZZ_UNEXPECTED("StabilisationStatusCode")
  }
  if (j.is_number_integer()) {
    const auto code = static_cast<std::int32_t>(j.get<std::int64_t>());
    (void)coordinator::ApproachStatusName(code);
    (void)coordinator::StabilisationStatusName(code);
  }
  return 0;
}
