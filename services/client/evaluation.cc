// Trials, CSV rows and summaries of the paper's evaluation protocol (evaluation.h).
#include "services/client/evaluation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>

namespace spingrasp::services {

namespace {
double Uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
}

std::string CsvField(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return out + "\"";
}

// Nearest-rank percentile of sorted values.
double Percentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return 0.0;
  const size_t rank = static_cast<size_t>(std::ceil(p * static_cast<double>(sorted.size())));
  return sorted[std::min(sorted.size() - 1, rank == 0 ? 0 : rank - 1)];
}
}  // namespace

std::vector<LookupKey> DrawTrials(std::uint64_t seed, int n, const TrialRanges& r) {
  std::mt19937_64 rng(seed);
  std::vector<LookupKey> out;
  for (int i = 0; i < n; ++i) {
    LookupKey k;
    k.phi1_deg = Uniform(rng, r.phi1_lo, r.phi1_hi);
    k.phi2_deg = Uniform(rng, r.phi2_lo, r.phi2_hi);
    k.phi3_deg = Uniform(rng, r.phi3_lo, r.phi3_hi);
    k.spin_deg_s = Uniform(rng, r.spin_lo, r.spin_hi);
    out.push_back(k);
  }
  return out;
}

std::string TrialCsvHeader() {
  return "trial,phi1_deg,phi2_deg,phi3_deg,spin_deg_s,mode,rule,status,success,approach_ok,rechecked,recheck_ok,grasp_time_s,"
         "entry_phi1_deg,entry_phi2_deg,entry_phi3_deg,entry_spin_deg_s,key_distance,attempts,lookup_s,solve_s,"
         "validation_s,total_s,gamma_margin,least_distance_m,message";
}

std::string TrialCsvRow(const TrialOutcome& t) {
  std::ostringstream o;
  o.precision(10);
  o << t.trial << "," << t.key.phi1_deg << "," << t.key.phi2_deg << "," << t.key.phi3_deg << "," << t.key.spin_deg_s
    << "," << t.mode << "," << t.rule << "," << t.status << "," << (t.success ? 1 : 0) << "," << (t.approach_ok ? 1 : 0)
    << "," << (t.rechecked ? 1 : 0)
    << "," << (t.recheck_ok ? 1 : 0) << "," << t.grasp_time_s << "," << t.entry_key.phi1_deg << ","
    << t.entry_key.phi2_deg << "," << t.entry_key.phi3_deg << "," << t.entry_key.spin_deg_s << "," << t.key_distance
    << "," << t.attempts << "," << t.lookup_s << "," << t.solve_s << "," << t.validation_s << "," << t.total_s << ","
    << t.gamma_margin << "," << t.least_distance << "," << CsvField(t.message);
  return o.str();
}

Summary Summarise(const std::vector<TrialOutcome>& outcomes) {
  Summary s;
  if (outcomes.empty()) return s;
  s.mode = outcomes.front().mode;
  s.rule = outcomes.front().rule;
  std::vector<double> times;
  for (const TrialOutcome& t : outcomes) {
    ++s.trials;
    s.successes += t.success ? 1 : 0;
    s.approach_successes += (t.success || t.approach_ok) ? 1 : 0;
    s.rechecked += t.rechecked ? 1 : 0;
    s.recheck_failures += (t.rechecked && !t.recheck_ok) ? 1 : 0;
    times.push_back(t.total_s);
  }
  std::sort(times.begin(), times.end());
  double sum = 0;
  for (double v : times) sum += v;
  s.mean_s = sum / static_cast<double>(times.size());
  const size_t n = times.size();
  s.median_s = n % 2 == 1 ? times[n / 2] : 0.5 * (times[n / 2 - 1] + times[n / 2]);
  s.p90_s = Percentile(times, 0.9);
  s.max_s = times.back();
  s.share_above_150_s =
      static_cast<double>(std::count_if(times.begin(), times.end(), [](double v) { return v > 150.0; })) / n;
  return s;
}

void PrintSummaries(std::ostream& out, const std::vector<Summary>& summaries) {
  char line[320];
  std::snprintf(line, sizeof line, "%-10s %-12s %6s %9s %9s %9s %9s %9s %9s %7s %s\n", "mode", "entries", "trials",
                "success", "appr+trk", "mean s", "median s", "p90 s", "max s", ">150 s", "re-check");
  out << line;
  for (const Summary& s : summaries) {
    const double n = s.trials > 0 ? s.trials : 1;
    std::string recheck = s.rechecked > 0 ? std::to_string(s.rechecked - s.recheck_failures) + "/" +
                                                std::to_string(s.rechecked) + " ok"
                                          : "-";
    std::snprintf(line, sizeof line, "%-10s %-12s %6d %8.1f%% %8.1f%% %9.3f %9.3f %9.3f %9.3f %6.1f%% %s\n",
                  s.mode.c_str(), s.rule.c_str(), s.trials, 100.0 * s.successes / n, 100.0 * s.approach_successes / n,
                  s.mean_s, s.median_s, s.p90_s, s.max_s, 100.0 * s.share_above_150_s, recheck.c_str());
    out << line;
  }
  std::snprintf(line, sizeof line, "%-10s %-12s %6d %8.1f%% %9s %9.1f %9s %9s %9s %6.1f%% %s\n", "paper", "best-margin",
                100, 90.0, "-", 102.0, "-", "-", "-", 10.0, "(Lampariello & Hirzinger 2013, Xeon W3520)");
  out << line;
  out << "success: the whole manoeuvre (approach, tracking, stabilisation) passed the dense validator;\n"
         "appr+trk: approach and tracking validated for some candidate (in-process; against the daemon only\n"
         "successes are known). Times: planning wall time per trial (in-process PlanOnline, or request to reply).\n";
}

}  // namespace spingrasp::services
