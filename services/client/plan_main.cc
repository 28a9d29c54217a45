// spingrasp-plan: sends one PlanRequest to spingrasp-daemon over DDS, waits for the reply, prints it,
// optionally re-checks the plan by the independent route (planner/validation/independent_check.h: its
// own re-simulation, distances and checks, not the validator that accepted the plan), writes the whole
// manoeuvre re-simulated here as a trajectory file (--csv, docs/trajectory-format.md), the reply's own
// joint samples with their phases (--reply-csv), its 3D replay (--view, replay_page.h) and its
// joint-velocity profile over the phases as SVG (--svg).
// Exit codes: 0 a success reply (and, with --recheck, the re-check passed), 1 any other reply, a
// failed re-check or a daemon of another protocol version, 2 bad arguments, 3 internal error, 4 no reply before --timeout.
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <iostream>
#include <memory>

#include <CLI/CLI.hpp>

#include "proto/bind_address.h"
#include "protocol/plan_codec.h"
#include "runtime/cli_main.h"
#include "services/client/pictures.h"
#include "services/client/replay_page.h"
#include "services/common/plan_client.h"
#include "services/common/plan_service.h"
#include "storage/database_exit.h"

namespace {

using namespace spingrasp;
using namespace spingrasp::services;
using namespace spingrasp::protocol;
using namespace spingrasp::runtime;
using spingrasp::storage::WithDatabaseExitCodes;

constexpr int kExitNotSuccess = kExitNegative, kExitTimeout = kExitStopped;  // bad input, internal errors: cli_main.h

std::shared_ptr<const Scenario> ScenarioFor(const std::string& db_path, const std::string& scenario_path,
                                            const std::string& table) {
  if (!scenario_path.empty()) return std::make_shared<Scenario>(LoadScenario(scenario_path));
  if (db_path.empty()) return nullptr;
  storage::DatabaseOptions o;
  o.mode = storage::OpenMode::kReadOnly;
  storage::Database db(db_path, o);
  return LoadTable(db, table, storage::LookupRule::kBestMargin).scenario;
}

// The reply's joint rates; phases from its grasp time and the scenario's tracking time (t_f2).
JointProfile ProfileOfReply(const spingrasp_msg_PlanReply& r, double tracking_s, const std::string& source) {
  JointProfile p;
  p.source = source;
  p.time_label = "time since the request's epoch [s]";
  p.theta_dot.resize(spingrasp_msg_NUM_JOINTS);
  for (uint32_t i = 0; i < r.trajectory._length; ++i) {
    const spingrasp_msg_JointSample& s = r.trajectory._buffer[i];
    p.t.push_back(s.t_s);
    for (int j = 0; j < spingrasp_msg_NUM_JOINTS; ++j) p.theta_dot[j].push_back(s.theta_dot_rad_s[j]);
  }
  p.phases = PhasesFromGraspTime(p.t, r.grasp_time_s, tracking_s, r.p3._length > 0);
  return p;
}

std::string Key(const double (&k)[4]) {
  std::ostringstream o;
  o << "(" << k[0] << ", " << k[1] << ", " << k[2] << ", " << k[3] << ")";
  return o.str();
}

void PrintReply(const spingrasp_msg_PlanReply& r, double round_trip_s) {
  std::cout << "status: " << dds::ToString(r.status) << "\n";
  std::cout << "epoch: " << std::setprecision(17) << r.epoch_unix_s << std::setprecision(6) << " (unix s, echoed)\n";
  if (r.request_key_known) {
    std::cout << "request key: " << Key(r.request_key) << " at " << r.request_key_time_s << " s after the epoch\n";
  } else {
    std::cout << "request key: unknown (the state or its table could not be read)\n";
  }
  if (!dds::GetString(r.message).empty()) {
    std::cout << "message: " << spingrasp::runtime::Printable(dds::GetString(r.message)) << "\n";
  }
  // Only a planned reply names the entry it came from; the others carry zeros, not task 0.
  if (r.status == spingrasp_msg_PLAN_SUCCESS || r.status == spingrasp_msg_PLAN_INFEASIBLE) {
    std::cout << "entry: task " << r.entry_task_id << " start " << r.entry_start_index << " key " << Key(r.entry_key)
              << "\n";
  } else {
    std::cout << "entry: none\n";
  }
  // Every status: to the entry used or last tried; for no-entry to the nearest one.
  if (r.entry_distance >= 0) std::cout << "entry distance: " << r.entry_distance << " (look-up metric)\n";
  if (r.status == spingrasp_msg_PLAN_SUCCESS) {
    std::cout << "grasp time: " << r.grasp_time_s << " s after the epoch\n"
              << "mating point: (" << r.mating_point_x << ", " << r.mating_point_z
              << ") m (x, z in O: where the Servicer starts the approach)\n"
              << "p1: " << r.p1._length << " parameters, p3: " << r.p3._length
              << (r.p3._length == 0 ? " (stabilisation not planned)" : "") << "\n"
              << "trajectory: " << r.trajectory._length << " samples";
    if (r.trajectory._length > 0) {
      std::cout << " from " << r.trajectory._buffer[0].t_s << " to " << r.trajectory._buffer[r.trajectory._length - 1].t_s
                << " s";
    }
    std::cout << "\n";
    for (uint32_t i = 0; i < r.phases._length; ++i) {
      const spingrasp_msg_PhaseSpan& p = r.phases._buffer[i];
      std::cout << "phase: " << dds::ToString(p.phase) << " " << p.start_s << " to " << p.end_s << " s, samples "
                << p.first_sample << ".." << int64_t{p.first_sample} + p.sample_count - 1 << "\n";
    }
    std::cout << "Gamma_energy: " << r.gamma_energy << ", Gamma_margin: " << r.gamma_margin
              << ", least signed distance: " << r.min_signed_distance << " m, worst violation: " << r.worst_violation
              << "\n";
  }
  std::cout << "times: look-up " << r.lookup_s << " s, solve " << r.solve_s << " s, validation " << r.validation_s
            << " s; round trip " << round_trip_s << " s\n";
}

int Run(int argc, char** argv) {
  CLI::App app{
      "spingrasp-plan: one plan request to spingrasp-daemon over DDS (same --domain and CYCLONEDDS_URI).\n"
      "The Target's state at the epoch (now, or --epoch): Cardan angles + spin (--phi, --spin), or a quaternion\n"
      "and angular velocity (--quaternion, --omega). With --key-at-grasp, --phi/--spin are the key at the\n"
      "paper-mode grasp time instead (as the evaluation draws them) and the state is sent as a quaternion\n"
      "(with --send-key: as the key itself, kind key-at-grasp); that needs the scenario (--db or --scenario).\n"
      "The request is re-sent every --resend s until its\n"
      "reply arrives (the daemon plans a repeated request id once).\n" +
      std::string(spingrasp::dds::kConfigurationHelp)};
  std::string table, client_id = "plan-" + std::to_string(getpid()), request_id, mode = "paper";
  std::string db_path, scenario_path, csv_path, svg_path, view_path, reply_csv_path;
  int domain = 0;
  std::vector<double> phi, quaternion, omega;
  double spin = 0.0, window = 100.0, budget = 10.0, deadline = 0.0, timeout = 0.0, resend = 2.0;
  double epoch = 0.0;
  bool key_at_grasp = false, send_key = false, recheck = false;
  app.add_option("--table", table, "table name the daemon serves")->required()->check(runtime::PlainText());
  app.add_option("--domain", domain, "DDS domain id")->capture_default_str()->check(Integer(0, 232));
  app.add_option("--client-id", client_id, "client id (reply reader USER_DATA); default plan-<pid>")
      ->check(runtime::PlainText());
  app.add_option("--request-id", request_id, "request id; default r<unix ms>; repeat one to get its cached reply")
      ->check(runtime::PlainText());
  auto* phi_opt = app.add_option("--phi", phi, "Cardan angles phi1 phi2 phi3 [deg]")->expected(3)->check(Real(-360.0, 360.0));
  app.add_option("--spin", spin, "spin rate about the major axis [deg/s]")->capture_default_str()->check(Real(-90.0, 90.0));
  auto* q_opt = app.add_option("--quaternion", quaternion, "orientation q_OT w x y z")
                    ->expected(4)
                    ->excludes(phi_opt)
                    ->check(Real(-1.0, 1.0));
  app.add_option("--omega", omega, "angular velocity in O [rad/s]")->expected(3)->needs(q_opt)->check(Real(-10.0, 10.0));
  auto* key_opt =
      app.add_flag("--key-at-grasp", key_at_grasp, "--phi/--spin are the key at the paper-mode grasp time")->needs(phi_opt);
  app.add_flag("--send-key", send_key,
               "send the key at the grasp time as it is (PlanRequest kind TARGET_KEY_AT_GRASP, the scenario's grasp "
               "time), not converted here into the epoch quaternion")
      ->needs(key_opt);
  app.add_option("--epoch", epoch, "the state's epoch [unix s]; default now")
      ->check(Real(0.0, spingrasp::protocol::RequestLimits().max_epoch_unix_s));
  app.add_option("--window", window, "prediction window [s]")->capture_default_str()->check(Real(1.0, 3600.0));
  app.add_option("--mode", mode, "paper (fixed grasp time, nearest entry) or extended (grasp-time choice, k nearest)")
      ->capture_default_str()
      ->check(CLI::IsMember({"paper", "extended"}));
  app.add_option("--budget", budget, "planning time budget [s]")->capture_default_str()->check(Real(0.01, 600.0));
  app.add_option("--deadline", deadline, "the reply is useless this many seconds from now; default budget + 5")
      ->check(Real(0.01, 86400.0));
  app.add_option("--timeout", timeout, "give up waiting after this many seconds; default deadline + 5")
      ->check(Real(0.01, 86400.0));
  app.add_option("--resend", resend, "re-send the request every this many seconds")
      ->capture_default_str()
      ->check(Real(0.01, 3600.0));
  app.add_option("--db", db_path, "table database, read for the scenario (--key-at-grasp, --recheck)");
  app.add_option("--scenario", scenario_path, "scenario YAML instead of --db");
  app.add_flag("--recheck", recheck,
               "re-check a returned plan here by the independent route (de Boor splines, second-order base dynamics, "
               "RK4, support-function distances, every check of the validator); it must pass (needs --db or --scenario)");
  app.add_option("--csv", csv_path,
                 "write the returned manoeuvre here as a trajectory file (docs/trajectory-format.md: phases, the "
                 "Servicer's pose, joints, tool and grasp frames, distances; re-simulated from the reply's parameters, "
                 "t from the start of the approach; needs --db or --scenario)");
  app.add_option("--view", view_path,
                 "write the returned manoeuvre's 3D replay here (one HTML file for any browser, offline; as "
                 "`spingrasp view` of the --csv file; needs --db or --scenario)");
  app.add_option("--reply-csv", reply_csv_path,
                 "write the reply's own joint samples here as CSV: t_s (since the epoch), phase (approach, tracking, "
                 "stabilisation: the reply's phase spans), theta_1..7, theta_dot_1..7; the spans as # comments");
  app.add_option("--svg", svg_path,
                 "write the plan's joint-velocity profile here (SVG, as the paper's Fig. 3: theta_dot vs time, phases "
                 "marked; tracking = the scenario's t_f2 before the grasp, from --db/--scenario, else 2.5 s)");
  if (const std::optional<int> code = ParseCommandLine(app, argc, argv)) return *code;
  if (!csv_path.empty()) CheckOutputFile(csv_path, "--csv");
  if (!svg_path.empty()) CheckOutputFile(svg_path, "--svg");
  if (!reply_csv_path.empty()) CheckOutputFile(reply_csv_path, "--reply-csv");
  if (!view_path.empty()) {
    CheckOutputFile(view_path, "--view");
    ReadThreeJs();  // before the request: a plan must not end in "three.js not found"
  }
  const bool trajectory_file = !csv_path.empty() || !view_path.empty();  if (phi.empty() && quaternion.empty()) throw std::invalid_argument("give the state: --phi (+ --spin) or --quaternion + --omega");
  if (!quaternion.empty() && omega.size() != 3) throw std::invalid_argument("--quaternion needs --omega");
  if (request_id.empty()) request_id = "r" + std::to_string(static_cast<long long>(UnixNow() * 1000));
  if (deadline <= 0) deadline = budget + 5.0;
  if (timeout <= 0) timeout = deadline + 5.0;

  std::shared_ptr<const Scenario> scenario;
  if (key_at_grasp || recheck || trajectory_file || !svg_path.empty()) {
    scenario = ScenarioFor(db_path, scenario_path, table);
    if (!scenario && (key_at_grasp || recheck || trajectory_file)) {
      throw std::invalid_argument("--key-at-grasp, --recheck, --csv and --view need --db or --scenario");
    }
  }
  dds::Owned<spingrasp_msg_PlanRequest> request;
  InitPlanRequest(&request.get(), client_id, request_id, table,
                  mode == "extended" ? spingrasp_msg_MODE_EXTENDED : spingrasp_msg_MODE_PAPER, window, budget, deadline);
  if (epoch > 0) request->epoch_unix_s = epoch;
  if (key_at_grasp && send_key) {
    SetKeyAtGraspState(&request.get(), LookupKey{phi[0], phi[1], phi[2], spin}, scenario->phases.GraspTime());
  } else if (key_at_grasp) {
    SetQuaternionState(&request.get(), scenario->target,
                       OnlineRequest::FromKeyAtPaperGraspTime(*scenario, LookupKey{phi[0], phi[1], phi[2], spin}, window));
  } else if (!phi.empty()) {
    SetCardanState(&request.get(), phi[0], phi[1], phi[2], spin);
  } else {
    for (int i = 0; i < 4; ++i) request->orientation_wxyz[i] = quaternion[i];
    for (int i = 0; i < 3; ++i) request->angular_velocity_rad_s[i] = omega[i];
    request->kind = spingrasp_msg_TARGET_QUATERNION;
  }

  PlanClient client(static_cast<dds_domainid_t>(domain), client_id);
  const double t0 = UnixNow();
  std::optional<dds::Owned<spingrasp_msg_PlanReply>> reply;
  try {
    reply = client.Plan(request.get(), std::chrono::duration_cast<dds::Duration>(std::chrono::duration<double>(timeout)),
                        std::chrono::duration_cast<dds::Duration>(std::chrono::duration<double>(resend)));
  } catch (const std::runtime_error& e) {
    if (client.DaemonVersionProblem().empty()) throw;
    std::cerr << "spingrasp-plan: " << e.what() << "\n";
    return kExitNotSuccess;
  }
  const double round_trip = UnixNow() - t0;
  if (!reply) {
    std::cerr << "spingrasp-plan: no reply to " << client_id << "/" << request_id << " within " << timeout
              << " s (is spingrasp-daemon running on domain " << domain << "?)\n";
    return kExitTimeout;
  }
  const std::string problem = ValidatePlanReplyWithoutStabilisation(reply->get());
  if (!problem.empty()) {
    // A reply of another protocol version (or no valid reply at all) is not read further.
    std::cerr << "spingrasp-plan: malformed reply: " << problem << "\n";
    if (reply->get().protocol_version != spingrasp_msg_PLAN_PROTOCOL_VERSION) return kExitNotSuccess;
  }
  PrintReply(reply->get(), round_trip);
  const PlanClient::Received& received = client.received();
  std::cout << "received: " << received.replies << " replies (" << received.bytes << " bytes of CDR), "
            << received.foreign_replies << " of other clients\n";
  int rc = reply->get().status == spingrasp_msg_PLAN_SUCCESS && problem.empty() ? 0 : kExitNotSuccess;
  // The client's own request, decoded as the daemon decodes it: the re-check and the trajectory
  // file read that job (its Target motion), not the wire struct.
  PlanJob job;
  if (scenario) {
    const PlanTable own{table, scenario, nullptr};
    const std::string error = DecodePlanRequest(request.get(), &own, RequestLimits(), &job);
    if (!error.empty()) std::cerr << "spingrasp-plan: own request: " << error << "\n";
    const std::string mismatch = ReplyAnswersJob(reply->get(), job);
    if (!mismatch.empty()) {
      std::cerr << "spingrasp-plan: the reply does not answer this request: " << mismatch << "\n";
      rc = kExitNotSuccess;
    }
  }
  if (!reply_csv_path.empty()) {
    WriteFileAtomically(reply_csv_path, JointTrajectoryCsv(reply->get()));
    std::cerr << "wrote the reply's " << reply->get().trajectory._length << " samples to " << reply_csv_path << "\n";
  }
  if (recheck && rc == 0) {
    const Recheck check = RecheckReply(job, reply->get());
    std::cout << check.BriefReport() << "\n";
    if (!check.feasible) rc = kExitNotSuccess;
  }
  if (trajectory_file && reply->get().status != spingrasp_msg_PLAN_SUCCESS) {
    std::cerr << "spingrasp-plan: no manoeuvre in a " << dds::ToString(reply->get().status) << " reply; "
              << (csv_path.empty() ? view_path : csv_path) << " not written\n";
  } else if (trajectory_file) {
    const ManeuverTrajectory trajectory = TrajectoryOfReply(*scenario, job.state, reply->get());
    const double epoch_offset = reply->get().grasp_time_s - scenario->phases.GraspTime();
    std::string csv;
    const ReplayTrajectory replay = ReplayOfManeuver(
        *scenario, trajectory,
        "plan " + client_id + "/" + request_id + " (table " + table + "): t = 0 is " + std::to_string(epoch_offset) +
            " s after the request's epoch\n" +
            TaskAt(scenario->target, job.state.Motion(scenario->target), reply->get().grasp_time_s).ToString(),
        csv_path.empty() ? "plan " + client_id + "/" + request_id : csv_path, &csv);
    if (!csv_path.empty()) {
      WriteFileAtomically(csv_path, csv);
      std::cerr << "wrote " << trajectory.samples.size() << " samples to " << csv_path << "\n";
    }
    if (!view_path.empty()) {
      WriteReplayPage(view_path, *scenario, replay);
      std::cerr << "wrote the replay to " << view_path << "\n";
    }
  }
  if (!svg_path.empty() && reply->get().trajectory._length == 0) {
    std::cerr << "spingrasp-plan: no trajectory in a " << dds::ToString(reply->get().status) << " reply; " << svg_path
              << " not written\n";
  } else if (!svg_path.empty()) {
    double tracking_s = 2.5;
    if (scenario) {
      tracking_s = scenario->phases.tracking;
    } else {
      std::cerr << "spingrasp-plan: --svg without --db/--scenario: tracking taken as 2.5 s before the grasp\n";
    }
    const JointProfile profile =
        ProfileOfReply(reply->get(), tracking_s, "plan " + client_id + "/" + request_id + " (table " + table + ")");
    WriteFileAtomically(svg_path, JointVelocityProfileSvg(profile, "Joint velocities of the returned plan"));
    std::cerr << "wrote the joint-velocity profile to " << svg_path << "\n";
  }
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  return RunMain("spingrasp-plan", [&] { return WithDatabaseExitCodes("spingrasp-plan", [&] { return Run(argc, argv); }); });
}
