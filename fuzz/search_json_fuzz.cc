// libFuzzer target: JSON text -> the search JSON decoders (planner/search/search_json.h):
// StartOutcomeFromJson (start outcomes of `spingrasp search` output) and ManeuverParametersFromJson
// (`simulate --params` files). The text is parsed as the callers do (nlohmann::json::parse; its
// parse_error is the caller's to catch). Documented errors: std::invalid_argument.
// Property: what the decoders accept, ToJson gives back in a form they accept again.
#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "fuzz/fuzz_util.h"
#include "planner/search/search_json.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const nlohmann::json j = nlohmann::json::parse(data, data + size, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return 0;
  try {
    const spingrasp::StartOutcome s = spingrasp::StartOutcomeFromJson(j);
    try {
      (void)spingrasp::StartOutcomeFromJson(spingrasp::ToJson(s));
    } catch (const std::invalid_argument& e) {
      spingrasp::fuzz::PropertyFailed("StartOutcomeFromJson(ToJson(s))", e.what());
    }
  } catch (const std::invalid_argument&) {
  }
  SPINGRASP_FUZZ_UNEXPECTED("StartOutcomeFromJson")
  try {
    const spingrasp::ManeuverParameters p = spingrasp::ManeuverParametersFromJson(j, "fuzz.json");
    try {
      (void)spingrasp::ManeuverParametersFromJson(spingrasp::ToJson(p), "ToJson");
    } catch (const std::invalid_argument& e) {
      spingrasp::fuzz::PropertyFailed("ManeuverParametersFromJson(ToJson(p))", e.what());
    }
  } catch (const std::invalid_argument&) {
  }
  SPINGRASP_FUZZ_UNEXPECTED("ManeuverParametersFromJson")
  if (j.is_string()) {
    try {
      (void)spingrasp::SolveStatusFromString(j.get<std::string>());
    } catch (const std::invalid_argument&) {
    }
    SPINGRASP_FUZZ_UNEXPECTED("SolveStatusFromString")
  }
  return 0;
}
