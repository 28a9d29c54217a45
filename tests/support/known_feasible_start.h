// The one fact about the reference scenario that several tests rely on: a start of the global search
// known to give a feasible manoeuvre, so that tests of the search, the look-up, the daemon and the
// deployment can build a real table entry without searching. Found by the region scan of the revised
// scenario (docs/history/2026-12-17-scenario-study-and-region-scan.md, docs/scans/): at (30, 0, 45), +4 deg/s,
// table seed 1, start 2 is feasible (the scenario with solar wings, December 2026; before them starts 2, 7
// and 8 were). When the scenario changes, rerun
//   build/bin/region_scan run --csv F --starts 10 --phi1 30 --phi2 0 --phi3 45 --spin 4
// and take a start whose row says feasible.
#pragma once

namespace spingrasp::testing {

inline constexpr double kKnownFeasiblePhiDeg[3] = {30.0, 0.0, 45.0};
inline constexpr double kKnownFeasibleSpinDegS = 4.0;
inline constexpr int kKnownFeasibleStart = 2;

}  // namespace spingrasp::testing
