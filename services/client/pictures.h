// The pictures of an evaluation: a plan's joint-velocity profile over the three phases (as the
// paper's Fig. 3), and an evaluation's planning-time histogram and success rates per region and per
// spin, as standalone SVG. Readers for the files they are made from: trajectory CSVs
// (docs/trajectory-format.md, also spingrasp-plan --csv; or its older joints-only files) and spingrasp-evaluate --csv files, so that
// pictures can be remade without re-planning. No planner dependencies.
#pragma once

#include <istream>
#include <string>
#include <vector>

#include "services/common/output_file.h"  // WriteFileAtomically, CheckOutputFile, CheckOutputFolder

namespace spingrasp::services {

// ---- joint-velocity profile -----------------------------------------------------------------------

struct PhaseInterval {
  int phase = 1;             // 1 approach, 2 tracking, 3 stabilisation, 0 after the grasp (not planned)
  double t_begin = 0.0, t_end = 0.0;
};
std::string PhaseName(int phase);

struct JointProfile {
  std::vector<double> t;                         // s, increasing
  std::vector<std::vector<double>> theta_dot;    // [joint][sample], rad/s
  std::vector<PhaseInterval> phases;             // contiguous, in time order; empty: not known
  std::string source;                            // where the samples came from (the subtitle)
  std::string time_label = "time since the start of the approach [s]";
};

// Phase intervals from the phase of each sample: an interval runs from the previous boundary to the
// last sample of its phase, so a boundary lies at the last sample before the phase changes (trajectory
// files sample the boundary itself in the earlier phase). Throws std::invalid_argument for lengths
// that differ, phases outside 1..3 or a phase that goes back.
std::vector<PhaseInterval> PhasesFromLabels(const std::vector<double>& t, const std::vector<int>& phase);
// Phase intervals of a plan known by its grasp time: approach up to grasp - tracking_s, tracking up to
// the grasp, then stabilisation (or phase 0 "after the grasp" when it was not planned) if samples
// follow. Intervals that would be empty are left out.
std::vector<PhaseInterval> PhasesFromGraspTime(const std::vector<double>& t, double grasp_time_s, double tracking_s,
                                               bool stabilisation_planned);

struct ProfileReadOptions {
  // Joints-only files (spingrasp-plan --csv before it wrote trajectory files) have no phase column: the tracking phase is taken to last this long
  // before the `# grasp_time_s:` comment's time (the reference scenario's t_f2).
  double tracking_s = 2.5;
};
// Reads a trajectory file (columns t, phase, theta_dot1..N, any others ignored) or a joints-only file
// (t_s, theta_dot_1..N; phases from its grasp time). Throws std::invalid_argument
// "<name>:<line>: ..." for a missing column, a row of the wrong width, a value that is not a finite
// number, times that do not increase; "<name>: no samples" for a file without rows.
JointProfile ParseJointProfile(std::istream& in, const std::string& name, const ProfileReadOptions& options = {});
JointProfile ReadJointProfile(const std::string& path, const ProfileReadOptions& options = {});

// Fig. 3: theta_dot_j(t) of every joint, the phases shaded and labelled, dashed separators at the
// phase boundaries with their times. Throws std::invalid_argument for an empty profile or non-finite
// samples.
std::string JointVelocityProfileSvg(const JointProfile& profile, const std::string& title = "Joint velocities");

// ---- evaluation pictures --------------------------------------------------------------------------

// The columns of a spingrasp-evaluate --csv row that the pictures use.
struct TrialRecord {
  int trial = 0;
  double phi1_deg = 0, phi2_deg = 0, phi3_deg = 0, spin_deg_s = 0;
  std::string mode, rule, status;
  bool success = false;
  double total_s = 0.0;
  std::string Configuration() const { return mode + " / " + rule; }
};
// Throws std::invalid_argument "<name>:<line>: ..." for a missing column, a row of the wrong width,
// an unterminated quote, a success that is not 0/1, a value that is not a finite number.
std::vector<TrialRecord> ParseTrialCsv(std::istream& in, const std::string& name);
std::vector<TrialRecord> ReadTrialCsv(const std::string& path);

// Configurations ("mode / rule") in the order of their first trial.
std::vector<std::string> Configurations(const std::vector<TrialRecord>& trials);

// Bins of the region and spin pictures; a trial outside them is counted in the panel's note.
struct RegionBins {
  std::vector<double> phi1_edges{30, 40, 50, 60};
  std::vector<double> phi2_edges{0, 15, 30, 45};
  std::vector<double> spin_edges{-4, -3, -2, -1, 0, 1, 2, 3, 4};
};

// One panel per configuration, shared bins: planning time (total_s) of every trial.
std::string PlanningTimeHistogramSvg(const std::vector<TrialRecord>& trials, const std::string& title);
// One panel per configuration: success rate in phi1 (columns) x phi2 (rows) bins.
std::string SuccessByRegionSvg(const std::vector<TrialRecord>& trials, const std::string& title,
                               const RegionBins& bins = RegionBins());
// One row per configuration: success rate per spin bin.
std::string SuccessBySpinSvg(const std::vector<TrialRecord>& trials, const std::string& title,
                             const RegionBins& bins = RegionBins());

// Writes planning_time_histogram.svg, success_by_region.svg and success_by_spin.svg into dir (made
// if missing); returns their paths.
std::vector<std::string> WriteEvaluationPictures(const std::vector<TrialRecord>& trials, const std::string& dir,
                                                 const std::string& title);

}  // namespace spingrasp::services
