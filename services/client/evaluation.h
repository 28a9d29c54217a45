// The paper's statistical evaluation (IV-B): N seeded random trials, each a Target key at the paper-mode
// grasp time with phi1 in [30, 60], phi2 in [0, 45], phi3 in [0, 45] deg and spin in [-4, 4] deg/s;
// per configuration (mode, entry rule) the success rate and the planning-time statistics, printed
// next to the paper's figures (90% success, 102 s mean, 10% of runs above 150 s).
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "planner/lookup/lookup_key.h"

namespace spingrasp::services {

struct TrialRanges {
  double phi1_lo = 30, phi1_hi = 60;
  double phi2_lo = 0, phi2_hi = 45;
  double phi3_lo = 0, phi3_hi = 45;
  double spin_lo = -4, spin_hi = 4;
};

// Trial i's key, from std::mt19937_64(seed) with our own uniform map (not
// std::uniform_real_distribution, whose output is library-specific): the same seed gives the same
// trials on every platform.
std::vector<LookupKey> DrawTrials(std::uint64_t seed, int n, const TrialRanges& ranges = TrialRanges());

// One trial's outcome in one configuration (a CSV row).
struct TrialOutcome {
  int trial = 0;
  LookupKey key;
  std::string mode, rule;   // "paper"/"extended", "best-margin"/"first-found" (or "daemon")
  std::string status;       // "success", "infeasible", ...
  bool success = false;     // a validated plan of the whole manoeuvre (approach, tracking, stabilisation)
  bool approach_ok = false; // some candidate's approach and tracking validated (in-process only;
                            // against the daemon known only through a success)
  bool rechecked = false, recheck_ok = false;  // the client's own re-validation, when run
  double grasp_time_s = 0.0;
  LookupKey entry_key;
  double key_distance = 0.0;
  int attempts = 0;
  double lookup_s = 0.0, solve_s = 0.0, validation_s = 0.0;
  double total_s = 0.0;     // planning time: in-process PlanOnline, or request-to-reply wall time
  double gamma_margin = 0.0, least_distance = 0.0;
  std::string message;
};

std::string TrialCsvHeader();
std::string TrialCsvRow(const TrialOutcome& t);

struct Summary {
  std::string mode, rule;
  int trials = 0, successes = 0, approach_successes = 0, rechecked = 0, recheck_failures = 0;
  double mean_s = 0, median_s = 0, p90_s = 0, max_s = 0;
  double share_above_150_s = 0;
};
Summary Summarise(const std::vector<TrialOutcome>& outcomes);  // outcomes of one configuration

// The table: one row per configuration and the paper's row.
void PrintSummaries(std::ostream& out, const std::vector<Summary>& summaries);

}  // namespace spingrasp::services
