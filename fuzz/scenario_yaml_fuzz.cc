// libFuzzer target: scenario YAML (scenarios/<name>/scenario.yaml) -> the scenario loader, with the
// reference URDF beside it, so that the bytes reach every YAML field check and the checks against the
// robot. The bytes go through ParseScenarioBundle, which LoadScenario uses for the files' bytes too.
// Documented errors: ScenarioError; std::invalid_argument.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz/fuzz_util.h"
#include "planner/model/scenario.h"
#include "planner/model/scenario_bundle.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string urdf = spingrasp::fuzz::ReadRepoFile("scenarios/reference/servicer.urdf");
  const std::string bundle =
      spingrasp::MakeScenarioBundle({{"scenario.yaml", spingrasp::fuzz::Text(data, size)}, {"servicer.urdf", urdf}});
  try {
    const spingrasp::Scenario scenario = spingrasp::ParseScenarioBundle(bundle, "fuzz");
    if (scenario.content != bundle) spingrasp::fuzz::PropertyFailed("ParseScenarioBundle", "content is not the bundle");
  } catch (const spingrasp::ScenarioError&) {
  } catch (const std::invalid_argument&) {
  }
  SPINGRASP_FUZZ_UNEXPECTED("ParseScenarioBundle")
  return 0;
}
