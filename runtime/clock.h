// The two clocks of the services, one home each. The wall clock (CLOCK_REALTIME) is for what other
// processes and the database compare: lease deadlines, epochs, message timestamps. The steady
// clock is for what one process times for itself (attempt deadlines, periods), which a step of the
// wall clock (NTP, an operator) must not stretch or cut short.
#pragma once

#include <chrono>

namespace spingrasp::runtime {

/// Wall clock as unix seconds.
double UnixNow();

using SteadyClock = std::chrono::steady_clock;
using SteadyTime = SteadyClock::time_point;

/// `seconds` (finite) after `t` on the steady clock.
SteadyTime Later(SteadyTime t, double seconds);
/// Seconds from now until `t` on the steady clock (negative once it has passed).
double SecondsUntil(SteadyTime t);

}  // namespace spingrasp::runtime
