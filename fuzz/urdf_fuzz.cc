// libFuzzer target: URDF text -> ParseUrdf (planner/model/urdf_loader.h), the robot half of every
// scenario file and bundle. Documented errors: ScenarioError (a std::runtime_error).
#include <cstddef>
#include <cstdint>

#include "fuzz/fuzz_util.h"
#include "planner/model/urdf_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const spingrasp::UrdfRobot robot = spingrasp::ParseUrdf(spingrasp::fuzz::Text(data, size), "fuzz.urdf");
    (void)robot;
  } catch (const spingrasp::ScenarioError&) {
  }
  SPINGRASP_FUZZ_UNEXPECTED("ParseUrdf")
  return 0;
}
