// Both feasibility checks' reports, every field as exact (hex) text, for every start with parameters in
// `spingrasp search` JSON files: the dense validator (ValidateTrajectory of SimulateManeuver) and the
// independent route (IndependentCheck), each for the whole manoeuvre and for approach and tracking
// alone. The search JSON carries only the validator's summary line, so a refactoring of
// planner/validation can change a figure's last bits without changing the search's output; diffing this
// before and after catches it (bench/behaviour_fingerprint.sh runs it). Asserts nothing.
//   build/bin/report_fingerprint SCENARIO_YAML SEARCH_JSON... > OUT
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "planner/model/scenario.h"
#include "planner/search/search_json.h"
#include "planner/validation/independent_check.h"
#include "planner/validation/maneuver.h"

using namespace spingrasp;

namespace {

void Field(const char* name, double v) { std::printf(" %s=%a", name, v); }
void Field(const char* name, const Eigen::VectorXd& v) {
  std::printf(" %s=[", name);
  for (int i = 0; i < v.size(); ++i) std::printf("%s%a", i ? "," : "", v(i));
  std::printf("]");
}
template <typename Report>
void Verdicts(const Report& r) {
  std::printf(" verdicts=%d%d%d%d%d%d%d", r.feasible, r.approach_ok, r.tracking_ok, r.stabilisation_checked,
              r.stabilisation_ok, r.servicer_maneuver_planned, r.servicer_maneuver_ok);
}
template <typename Report>
void FiredAndViolations(const Report& r) {
  for (const auto& f : r.fired) std::printf(" fired:%s", f.ToString().c_str());
  std::printf("\n");
  for (const std::string& v : r.violations) std::printf("  violation %s\n", v.c_str());
}

void PrintValidator(const ValidationReport& v) {
  Verdicts(v);
  Field("servicer_delta_v", v.servicer_maneuver_delta_v);
  Field("servicer_least_margin", v.servicer_maneuver_least_margin);
  Field("pregrasp_position", v.pregrasp_position_error);
  Field("pregrasp_orientation_deg", v.pregrasp_orientation_error_deg);
  Field("pregrasp_cone_deg", v.pregrasp_cone_angle_deg);
  Field("grasp_position", v.grasp_position_error);
  Field("grasp_orientation_deg", v.grasp_orientation_error_deg);
  Field("least_distance", v.least_distance);
  std::printf(" least_pair=%s", v.least_distance_pair.c_str());
  Field("max_joint_speed", v.max_joint_speed);
  Field("max_joint_acceleration", v.max_joint_acceleration);
  Field("max_boundary_rate_jump", v.max_boundary_rate_jump);
  Field("max_abs_torque", v.max_abs_torque);
  Field("max_torque_ratio", v.max_torque_ratio);
  Field("base_rotation_approach_deg", v.base_rotation_approach_deg);
  Field("max_base_rotation_deg", v.max_base_rotation_deg);
  Field("gamma_margin", v.gamma_margin);
  Field("worst_violation", v.worst_violation);
  FiredAndViolations(v);
}

void PrintIndependent(const IndependentReport& r) {
  Verdicts(r);
  Field("servicer_peak_speed", r.servicer_peak_speed);
  Field("servicer_least_margin", r.servicer_least_margin);
  Field("pregrasp_position", r.pregrasp_position_error);
  Field("pregrasp_closing_deg", r.pregrasp_closing_deg);
  Field("pregrasp_cone_deg", r.pregrasp_cone_deg);
  Field("grasp_position", r.grasp_position_error);
  Field("grasp_closing_deg", r.grasp_closing_deg);
  Field("max_joint_speed", r.max_joint_speed);
  Field("max_joint_acceleration", r.max_joint_acceleration);
  Field("max_boundary_rate_jump", r.max_boundary_rate_jump);
  Field("max_abs_torque", r.max_abs_torque);
  Field("max_torque_ratio", r.max_torque_ratio);
  Field("least_slack", r.least_slack);
  std::printf(" least_slack_pair=%s", r.least_slack_pair.c_str());
  Field("max_base_rotation_deg", r.max_base_rotation_deg);
  Field("max_force", r.max_force);
  Field("max_torque", r.max_torque);
  Field("end_speed", r.end_speed);
  Field("end_position", r.end_position_error);
  Field("momentum_drift_approach", r.momentum_drift_approach);
  Field("momentum_drift_stabilisation", r.momentum_drift_stabilisation);
  Field("gamma_margin", r.gamma_margin);
  std::printf(" samples=%d distance_queries=%d unconverged=%d", r.samples, r.distance_queries, r.distances_unconverged);
  Field("worst_distance_bound_gap", r.worst_distance_bound_gap);
  FiredAndViolations(r);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s SCENARIO_YAML SEARCH_JSON...\n", argv[0]);
    return 2;
  }
  try {
    const Scenario scenario = LoadScenario(argv[1]);
    for (int a = 2; a < argc; ++a) {
      std::ifstream in(argv[a]);
      if (!in) throw std::runtime_error(std::string("cannot read ") + argv[a]);
      const nlohmann::json search = nlohmann::json::parse(in);
      const std::string file = std::string(argv[a]).substr(std::string(argv[a]).find_last_of('/') + 1);  // runs in different folders compare
      const nlohmann::json& g = search.at("grid_point");
      const GraspTask task = GraspTask::FromDegrees(g.at("phi1_deg"), g.at("phi2_deg"), g.at("phi3_deg"), g.at("spin_deg_s"));
      for (nlohmann::json start : search.at("starts")) {
        // behaviour_fingerprint.sh strips the timings from its files; a timing changes no report.
        if (!start.contains("time_s")) start["time_s"] = 0.0;
        const StartOutcome outcome = StartOutcomeFromJson(start);
        if (outcome.p1.size() == 0) continue;  // a start that ended without parameters
        ManeuverParameters p;
        p.task = task;
        p.p1 = outcome.p1;
        p.p3 = outcome.p3;
        p.mating_point = outcome.mating_point;
        for (const bool whole : {true, false}) {
          if (!whole) p.p3.resize(0);  // approach and tracking alone
          const char* part = whole ? "whole" : "approach";
          std::printf("%s start %d %s validator", file.c_str(), outcome.start_index, part);
          PrintValidator(ValidateTrajectory(scenario, SimulateManeuver(scenario, p)));
          std::printf("%s start %d %s independent", file.c_str(), outcome.start_index, part);
          PrintIndependent(IndependentCheck(scenario, p));
        }
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "report_fingerprint: %s\n", e.what());
    return 2;
  }
  return 0;
}
