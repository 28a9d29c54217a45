// libFuzzer target: spingrasp-evaluate --csv files -> ParseTrialCsv (services/client/pictures.h), then
// the three evaluation pictures spingrasp-plot makes of what it read. Documented errors:
// std::invalid_argument.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "fuzz/fuzz_util.h"
#include "services/client/pictures.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace spingrasp;
  std::istringstream in(fuzz::Text(data, size));
  try {
    const std::vector<services::TrialRecord> trials = services::ParseTrialCsv(in, "fuzz.csv");
    try {
      (void)services::PlanningTimeHistogramSvg(trials, "fuzz");
      (void)services::SuccessByRegionSvg(trials, "fuzz");
      (void)services::SuccessBySpinSvg(trials, "fuzz");
    } catch (const std::invalid_argument&) {
    }
    SPINGRASP_FUZZ_UNEXPECTED("evaluation pictures")
  } catch (const std::invalid_argument&) {
  }
  SPINGRASP_FUZZ_UNEXPECTED("ParseTrialCsv")
  return 0;
}
