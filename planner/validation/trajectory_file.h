// Trajectory files: one CSV row per sample of a manoeuvre, columns documented in
// docs/trajectory-format.md and stable (outside tools re-verify these files).
#pragma once

#include <ostream>

#include "planner/validation/maneuver.h"

namespace spingrasp {

/// The header line (column names), without a trailing newline.
std::string TrajectoryCsvHeader(int num_joints);
/// Writes "# key: value" comment lines (the format and scenario, each line of `comment`, the Servicer
/// manoeuvre where one was planned), the header and every sample.
void WriteTrajectoryCsv(std::ostream& out, const Scenario& scenario, const ManeuverTrajectory& trajectory,
                        const std::string& comment);

}  // namespace spingrasp
