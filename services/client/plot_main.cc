// spingrasp-plot: remakes the pictures from files, without re-planning:
//   profile     a trajectory CSV (spingrasp simulate|solve --out, spingrasp-plan --csv) -> the
//               joint-velocity profile over the phases (as the paper's Fig. 3), SVG
//   evaluation  a spingrasp-evaluate --csv file -> planning-time histogram, success by region and by
//               spin, SVG files in a directory
// Exit codes: 0 written, 2 bad arguments or an unreadable/malformed input (the message names the file
// and line), 3 internal error.
#include <filesystem>
#include <iostream>

#include <CLI/CLI.hpp>

#include "runtime/cli_main.h"
#include "services/client/pictures.h"

namespace {

using namespace spingrasp::services;
using namespace spingrasp::runtime;

int Run(int argc, char** argv) {
  CLI::App app{
      "spingrasp-plot: pictures (standalone SVG) from existing files.\n"
      "  spingrasp-plot profile TRAJ.csv --out profile.svg\n"
      "      joint rates theta_dot_1..7 vs time, phases approach / tracking / stabilisation shaded, dashed\n"
      "      lines at the phase boundaries. TRAJ.csv: a trajectory file (spingrasp simulate|solve --out,\n"
      "      spingrasp-plan --csv; phases from its phase column) or an older joints-only spingrasp-plan --csv\n"
      "      file (t_s, ...; phases from its grasp_time_s comment and --tracking).\n"
      "  spingrasp-plot evaluation TRIALS.csv --dir DIR\n"
      "      from spingrasp-evaluate --csv: DIR/planning_time_histogram.svg (one panel per configuration),\n"
      "      DIR/success_by_region.svg (phi1 x phi2 bins), DIR/success_by_spin.svg (spin bins)."};
  app.require_subcommand(1);
  std::string in_path, out_path, title, dir;
  double tracking = 2.5;
  CLI::App* profile = app.add_subcommand("profile", "joint-velocity profile of a trajectory CSV -> SVG");
  profile->add_option("trajectory", in_path, "trajectory CSV")->required();
  profile->add_option("--out,-o", out_path, "SVG file to write")->required();
  profile->add_option("--title", title, "picture title; default 'Joint velocities'");
  profile->add_option("--tracking", tracking,
                      "joints-only files (t_s, ...) only: tracking duration before the grasp [s] (t_f2 of the scenario)")
      ->capture_default_str()
      ->check(Real(0.0, 1000.0));
  CLI::App* evaluation = app.add_subcommand("evaluation", "evaluation pictures of a spingrasp-evaluate --csv file -> SVGs");
  evaluation->add_option("trials", in_path, "spingrasp-evaluate --csv file")->required();
  evaluation->add_option("--dir,-d", dir, "directory for the SVG files (made if missing)")->required();
  evaluation->add_option("--title", title, "title suffix; default the CSV's file name");
  if (const std::optional<int> code = ParseCommandLine(app, argc, argv)) return *code;
  if (*profile) CheckOutputFile(out_path, "--out");
  const std::string made = *evaluation ? CheckOutputFolder(dir, "--dir") : std::string();

  if (*profile) {
    ProfileReadOptions options;
    options.tracking_s = tracking;
    const JointProfile p = ReadJointProfile(in_path, options);
    WriteFileAtomically(out_path, JointVelocityProfileSvg(p, title.empty() ? "Joint velocities" : title));
    std::cerr << "wrote " << out_path << " (" << p.t.size() << " samples, " << p.theta_dot.size() << " joints, "
              << p.phases.size() << " phases)\n";
    return 0;
  }
  std::vector<TrialRecord> trials;
  try {
    trials = ReadTrialCsv(in_path);
  } catch (...) {
    // Bad input leaves no folder behind: only the (empty) ones made above are removed.
    if (!made.empty()) std::filesystem::remove_all(made);
    throw;
  }
  for (const std::string& path : WriteEvaluationPictures(trials, dir, title.empty() ? in_path : title)) {
    std::cerr << "wrote " << path << "\n";
  }
  std::cerr << trials.size() << " trials, " << Configurations(trials).size() << " configurations\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return RunMain("spingrasp-plot", [&] { return Run(argc, argv); }); }
