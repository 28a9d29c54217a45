// libFuzzer target: scenario bundle text (what ScenarioAnnouncement.content carries over DDS) ->
// SplitScenarioBundle and ParseScenarioBundle (planner/model/scenario_bundle.h, scenario.h).
// Documented errors: ScenarioError; std::invalid_argument. Property: the format is byte-exact, so a
// bundle that splits is given back by MakeScenarioBundle of its files (the content hash names it).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz/fuzz_util.h"
#include "planner/model/scenario.h"
#include "planner/model/scenario_bundle.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bundle = spingrasp::fuzz::Text(data, size);
  try {
    const std::vector<spingrasp::BundleFile> files = spingrasp::SplitScenarioBundle(bundle, "fuzz");
    if (spingrasp::MakeScenarioBundle(files) != bundle) {
      spingrasp::fuzz::PropertyFailed("SplitScenarioBundle", "MakeScenarioBundle(Split(b)) != b");
    }
  } catch (const spingrasp::ScenarioError&) {
  } catch (const std::invalid_argument&) {
  }
  SPINGRASP_FUZZ_UNEXPECTED("SplitScenarioBundle")
  try {
    const spingrasp::Scenario scenario = spingrasp::ParseScenarioBundle(bundle, "fuzz");
    (void)scenario;
  } catch (const spingrasp::ScenarioError&) {
  } catch (const std::invalid_argument&) {
  }
  SPINGRASP_FUZZ_UNEXPECTED("ParseScenarioBundle")
  return 0;
}
