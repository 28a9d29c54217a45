// libFuzzer target: JSON text -> the search JSON decoders (planner/search/search_json.h):
// StartOutcomeFromJson (start outcomes of `spingrasp search` output) and ManeuverParametersFromJson
// (`simulate --params` files). The text is parsed as the callers do (nlohmann::json::parse; its
// parse_error is the caller's to catch). Documented errors: std::invalid_argument.
// Property: what the decoders accept, ToJson gives back in a form they accept again, and that decodes
// to the same value (its JSON text is the same).
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "fuzz/fuzz_util.h"
#include "planner/search/search_json.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const nlohmann::json j = nlohmann::json::parse(data, data + size, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return 0;
  try {
    const spingrasp::StartOutcome s = spingrasp::StartOutcomeFromJson(j);
    try {
      const nlohmann::json once = spingrasp::ToJson(s);
      const std::string twice = spingrasp::ToJson(spingrasp::StartOutcomeFromJson(once)).dump();
      if (twice != once.dump())
        spingrasp::fuzz::PropertyFailed("ToJson(StartOutcomeFromJson(ToJson(s))) == ToJson(s)", once.dump() + " vs " + twice);
    } catch (const std::invalid_argument& e) {
      spingrasp::fuzz::PropertyFailed("StartOutcomeFromJson(ToJson(s))", e.what());
    }
  } catch (const std::invalid_argument&) {
  }
  SPINGRASP_FUZZ_UNEXPECTED("StartOutcomeFromJson")
  try {
    const spingrasp::ManeuverParameters p = spingrasp::ManeuverParametersFromJson(j, "fuzz.json");
    try {
      const nlohmann::json once = spingrasp::ToJson(p);
      const std::string twice = spingrasp::ToJson(spingrasp::ManeuverParametersFromJson(once, "ToJson")).dump();
      if (twice != once.dump())
        spingrasp::fuzz::PropertyFailed("ToJson(ManeuverParametersFromJson(ToJson(p))) == ToJson(p)",
                                        once.dump() + " vs " + twice);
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
    try {
      (void)spingrasp::StabilisationStatusFromString(j.get<std::string>());
    } catch (const std::invalid_argument&) {
    }
    SPINGRASP_FUZZ_UNEXPECTED("StabilisationStatusFromString")
  }
  return 0;
}
