// libFuzzer target: grid files (grids/*, coordinator/grid.h) -> ParseGrid, then the grid's points and
// spec as the coordinator stores them. Documented errors: GridError (a std::runtime_error).
#include <cstddef>
#include <cstdint>

#include "coordinator/grid.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace spingrasp;
  try {
    const coordinator::Grid grid = coordinator::ParseGrid(fuzz::Text(data, size), "fuzz.yaml", "fuzz");
    if (grid.Points().size() != grid.size()) fuzz::PropertyFailed("Grid::Points", "size() disagrees");
    (void)grid.Spec().dump();
  } catch (const coordinator::GridError&) {
  }
  SPINGRASP_FUZZ_UNEXPECTED("ParseGrid")
  return 0;
}
