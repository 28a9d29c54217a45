// The wall and steady clocks (clock.h).
#include "runtime/clock.h"

namespace spingrasp::runtime {

double UnixNow() { return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count(); }

SteadyTime Later(SteadyTime t, double seconds) {
  return t + std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(seconds));
}

double SecondsUntil(SteadyTime t) { return std::chrono::duration<double>(t - SteadyClock::now()).count(); }

}  // namespace spingrasp::runtime
