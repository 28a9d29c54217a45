// The cores this process may run on: its CPU affinity (what a cgroup cpuset, taskset or a batch
// scheduler gives it), not every core of the machine.
#pragma once

#include <sched.h>

#include <algorithm>
#include <thread>

namespace spingrasp::runtime {

inline int AvailableCores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
  return std::max(1u, std::thread::hardware_concurrency());
}

}  // namespace spingrasp::runtime
