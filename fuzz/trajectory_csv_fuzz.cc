// libFuzzer target: trajectory CSV files (docs/trajectory-format.md) and spingrasp-plan --csv files ->
// ParseJointProfile (services/client/pictures.h), then the picture spingrasp-plot makes of what it
// read (JointVelocityProfileSvg). Documented errors: std::invalid_argument.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <stdexcept>

#include "fuzz/fuzz_util.h"
#include "services/client/pictures.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace spingrasp;
  std::istringstream in(fuzz::Text(data, size));
  try {
    const services::JointProfile profile = services::ParseJointProfile(in, "fuzz.csv");
    try {
      (void)services::JointVelocityProfileSvg(profile);
    } catch (const std::invalid_argument&) {
    }
    SPINGRASP_FUZZ_UNEXPECTED("JointVelocityProfileSvg")
  } catch (const std::invalid_argument&) {
  }
  SPINGRASP_FUZZ_UNEXPECTED("ParseJointProfile")
  return 0;
}
