// Small helpers shared by the benchmarks: timing loops and a machine/settings banner.
#pragma once

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <string>

namespace spingrasp::bench {

inline std::string CpuModel() {
  std::ifstream f("/proc/cpuinfo");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown";
}

inline void PrintMachine(const char* what) {
  std::printf("# %s\n# machine: %s, %ld cores online; build: %s\n", what, CpuModel().c_str(),
              sysconf(_SC_NPROCESSORS_ONLN),
#ifdef NDEBUG
              "release (NDEBUG)"
#else
              "debug"
#endif
  );
}

/// Median time per call [s] over `rounds` rounds of `calls` calls each.
inline double TimePerCall(const std::function<void()>& f, int calls, int rounds = 7) {
  std::vector<double> t;
  for (int r = 0; r < rounds; ++r) {
    const auto a = std::chrono::steady_clock::now();
    for (int i = 0; i < calls; ++i) f();
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count() / calls);
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

}  // namespace spingrasp::bench
