// The 3D replay of a manoeuvre: one self-contained HTML file (three.js inlined, no network at view
// time) made from a trajectory file (docs/trajectory-format.md) and its scenario. The page poses the
// arm by its own forward kinematics in three.js from the joint angles and the model's joint frames, so
// that its tool frame is a second computation next to the file's (the planner's) and a test can hold
// the two against each other; the C++ side checks the file against the scenario (content hash, tool
// frame by forward kinematics) and adds what the page cannot derive: the least-distance pair's
// witness segment and the base's rotation so far. docs/replay.md describes the page.
#pragma once

#include <istream>
#include <string>
#include <vector>

#include "planner/model/scenario.h"
#include "planner/validation/maneuver.h"

namespace spingrasp::services {

/// One row of a trajectory file, as the replay reads it.
struct ReplaySample {
  double t = 0.0;
  int phase = 1;
  Posed X_OB, X_OE, X_OG;        ///< base, tool frame (the file's), grasp frame
  Eigen::VectorXd q;             ///< joint angles [rad]
  double least_distance = 0.0;   ///< [m]
  std::string least_pair;        ///< "bodyA-bodyB", empty where the row has none
};

/// A trajectory file read for the replay.
struct ReplayTrajectory {
  std::string source;                  ///< the name it was read under
  std::vector<std::string> comments;   ///< '#' lines without the '#' and one following space
  std::vector<ReplaySample> samples;
};

/// Reads a trajectory file written for `scenario`. Throws std::invalid_argument "<name>:<line>: ..."
/// for a missing column, a row of the wrong width, a value that is not a finite number, a quaternion
/// that is not of unit norm, times that do not increase, a phase outside 1..3 or going back, an
/// unknown least_pair; "<name>: ..." for a file without rows, without its "# scenario:" comment or
/// written for another scenario (content hash), and a tool frame that is not the forward kinematics
/// of its row's base pose and joint angles (more than 1e-6 m or 1e-6 rad off).
ReplayTrajectory ParseReplayTrajectory(std::istream& in, const std::string& name, const Scenario& scenario);
ReplayTrajectory ReadReplayTrajectory(const std::string& path, const Scenario& scenario);

/// A simulated manoeuvre as its trajectory file (WriteTrajectoryCsv with `comment`, into *csv_text if
/// given) read back by ParseReplayTrajectory under the name `source`: plans get their pages by the
/// route a file takes.
ReplayTrajectory ReplayOfManeuver(const Scenario& scenario, const ManeuverTrajectory& trajectory,
                                  const std::string& comment, const std::string& source,
                                  std::string* csv_text = nullptr);

/// Where three.js is read from: $SPINGRASP_THREE_JS if set, else the build's default (Debian's
/// libjs-three, deploy/install-deps.sh).
std::string ThreeJsPath();
/// The text of three.js at ThreeJsPath(); throws std::invalid_argument naming that path when it cannot
/// be read.
std::string ReadThreeJs();

/// The page. three_js: the library's text (ReadThreeJs()), inlined.
std::string ReplayPageHtml(const Scenario& scenario, const ReplayTrajectory& trajectory, const std::string& three_js);

/// Reads three.js and writes the page of `trajectory` to `path` atomically.
void WriteReplayPage(const std::string& path, const Scenario& scenario, const ReplayTrajectory& trajectory);

}  // namespace spingrasp::services
