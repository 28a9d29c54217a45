// The coordinator's DDS loop around the Dispatcher.
#include "coordinator/service.h"

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "coordinator/task_rows.h"
#include "planner/dynamics/autodiff.h"
#include "planner/problem/approach_problem.h"
#include "proto/messages.h"
#include "proto/validate.h"
#include "protocol/assignment_codec.h"
#include "protocol/build_version.h"
#include "protocol/result_codec.h"
#include "protocol/solver_options.h"
#include "runtime/clock.h"
#include "runtime/exit_codes.h"
#include "runtime/log.h"
#include "runtime/text_format.h"

namespace spingrasp::coordinator {
namespace {

constexpr char kLog[] = "coordinator";
constexpr dds_attach_t kTagStop = 1, kTagRequest = 2, kTagStatus = 3, kTagResult = 4;
constexpr double kTickPeriodS = 1.0;

using logging::Fields;
using protocol::BuildVersion;
using protocol::TableOptions;
using logging::Level;
using logging::LogLine;
using runtime::Fixed;
using runtime::UnixNow;

// A structured record of this component: `text` is the line in text format (tests read it).
void Event(Level level, std::string_view event, const std::string& text, const Fields& fields = {}) {
  logging::Record(level, kLog, event, text, fields);
}

std::string Duration(double s) {
  if (s < 0) return "?";
  if (s < 120) return Fixed(s, 0) + " s";
  if (s < 7200) return Fixed(s / 60.0, 1) + " min";
  return Fixed(s / 3600.0, 1) + " h";
}

std::string SweepText(const storage::LeaseSweep& sweep) {
  std::string text;
  for (const auto& r : sweep.requeued) {
    text += " task " + std::to_string(r.task_id) + " (attempt " + std::to_string(r.attempts) + " of " + r.worker + ") requeued;";
  }
  for (const auto& r : sweep.failed) {
    text += " task " + std::to_string(r.task_id) + " (attempt " + std::to_string(r.attempts) + " of " + r.worker +
            ") FAILED: attempt limit reached;";
  }
  return text;
}

spingrasp_msg_AckOutcome AckOutcomeOf(Verdict v) {
  switch (v) {
    case Verdict::kCommitted:
    case Verdict::kResent:
    case Verdict::kFailureRecorded: return spingrasp_msg_ACK_COMMITTED;
    case Verdict::kDuplicate: return spingrasp_msg_ACK_DUPLICATE;
    case Verdict::kRejected: return spingrasp_msg_ACK_REJECTED;
  }
  return spingrasp_msg_ACK_REJECTED;
}

}  // namespace

std::string DefaultTableName(const std::string& grid_name, const CoordinatorOptions& o) {
  std::string name = grid_name + "-s" + std::to_string(o.starts) + "-seed" + std::to_string(o.seed);
  if (o.max_iterations) name += "-it" + std::to_string(*o.max_iterations);
  if (o.mating_point == MatingPointMode::kFree) name += "-mp";
  if (o.mating_point == MatingPointMode::kFallback) name += "-mpf";
  const StallRule standard = TableStage1StallRule();
  if (!o.stage1_stall.enabled()) {
    name += "-nostall";
  } else if (o.stage1_stall.iterations != standard.iterations || o.stage1_stall.reduction != standard.reduction ||
             o.stage1_stall.infeasibility != standard.infeasibility) {
    name += "-stall" + std::to_string(o.stage1_stall.iterations);
  }
  if (o.linear_solver != SolverOptions::TableGeneration().linear_solver) name += std::string("-") + ToString(o.linear_solver);
  return name;
}

TableSetup PrepareTable(const CoordinatorOptions& o) {
  if (o.starts < 1 || o.starts > spingrasp_msg_MAX_STARTS) {
    throw std::invalid_argument("--starts must be in 1.." + std::to_string(spingrasp_msg_MAX_STARTS) + " (one TaskResult carries at most " +
                                std::to_string(spingrasp_msg_MAX_STARTS) + " starts), got " + std::to_string(o.starts));
  }
  std::string why;
  if (!o.dispatch.IsValid(&why)) throw std::invalid_argument(why);
  TableSetup setup;
  setup.grid = LoadGrid(o.grid_path);
  setup.scenario = LoadScenario(o.scenario_path);

  SolverOptions solver = SolverOptions::TableGeneration();
  if (o.max_iterations) solver.max_iterations = *o.max_iterations;
  solver.linear_solver = o.linear_solver;
  if (!solver.IsValid(&why)) throw std::invalid_argument("solver options: " + why);

  storage::TableSpec& spec = setup.spec;
  spec.name = o.table_name.empty() ? DefaultTableName(setup.grid.name, o) : o.table_name;
  // Stored and printed by every tool: a control character would forge their lines.
  if (const auto at = runtime::FirstControlCharacter(spec.name)) {
    throw std::invalid_argument("table name '" + runtime::Printable(spec.name) + "' holds a control character at " +
                                std::to_string(*at) + (o.table_name.empty() ? " (from the grid's name)" : ""));
  }
  spec.scenario_hash = setup.scenario.content_hash;
  spec.grid_name = setup.grid.name;
  spec.grid_spec = setup.grid.Spec();
  spec.starts_per_task = o.starts;
  // The fallback stores its second pass as further start indices of the same task (storage's rule).
  spec.search_passes = o.mating_point == MatingPointMode::kFallback ? 2 : 1;
  spec.seed = o.seed;
  TableOptions& table_options = setup.table_options;
  table_options.solver = solver;
  table_options.mating_point = o.mating_point;
  if (!o.stage1_stall.IsValid(&why)) throw std::invalid_argument("--stage1-stall: " + why);
  table_options.stage1_stall = o.stage1_stall;
  spec.solver_options = protocol::TableOptionsToJson(table_options);
  spec.build_version = BuildVersion();

  if (o.attempt_timeout_s) {
    protocol::CheckAttemptTimeout(*o.attempt_timeout_s, "--attempt-timeout-s");
    setup.attempt_timeout_s = *o.attempt_timeout_s;
    setup.attempt_timeout_origin = "--attempt-timeout-s";
  } else {
    // What the worker derives from the same options when an assignment carries no deadline.
    const int max_starts = MaxStartsRun(protocol::MakeSearchOptions(o.starts, o.seed, table_options));
    setup.attempt_timeout_s = protocol::DefaultAttemptTimeoutS(o.starts, table_options);
    setup.attempt_timeout_origin = "default: " + std::to_string(max_starts) + " starts" +
                                   (max_starts > o.starts ? " (two passes)" : "") + " x " +
                                   std::to_string(protocol::kSolvesPerStart) + " solves x max_cpu_time_s " +
                                   Fixed(solver.max_cpu_time_s, 1) + " s x " + Fixed(protocol::kWallPerCpu, 1) + " + " +
                                   Fixed(protocol::kAttemptSlackS, 0) + " s";
  }

  // Every point must make a valid planning task, and all share the parameter count.
  const std::vector<storage::GridPoint> points = setup.grid.Points();
  for (const storage::GridPoint& p : points) {
    try {
      GraspTask::FromDegrees(p.phi1_deg, p.phi2_deg, p.phi3_deg, p.spin_deg_s);
    } catch (const std::invalid_argument& e) {
      throw GridError(o.grid_path, 0, "(grid point " + std::to_string(p.task_id) + ")", e.what());
    }
  }
  // p1 holds the spline parameters only, the mating point travels apart. A problem the workers could
  // not build for its size (the forward-mode AD carries at most kMaxAdDirections variables) is bad
  // input here, before the database is opened.
  ApproachOptions approach;
  approach.free_mating_point = o.mating_point != MatingPointMode::kOff;  // the largest problem a start solves
  setup.p1_size = protocol::P1Size(setup.scenario, approach);
  const int variables = setup.p1_size + (approach.free_mating_point ? 2 : 0);
  if (variables > kMaxAdDirections) {
    throw std::invalid_argument(o.scenario_path + ": the approach problem has " + std::to_string(variables) +
                                " variables, above the AD limit of " + std::to_string(kMaxAdDirections));
  }
  return setup;
}

struct CoordinatorService::Context {
  Context(const CoordinatorOptions& o, TableSetup s)
      : options(o), setup(std::move(s)), db(Open(o.db_path)), table(CreateOrResume()),
        dispatcher(db, table, WithDeadline(o.dispatch, setup.attempt_timeout_s), BuildVersion()),
        participant(o.domain),
        announcement_topic(participant), status_topic(participant), request_topic(participant),
        assignment_topic(participant), result_topic(participant), ack_topic(participant),
        coordinator_status_topic(participant),
        announcement_writer(participant, announcement_topic), assignment_writer(participant, assignment_topic),
        ack_writer(participant, ack_topic), coordinator_status_writer(participant, coordinator_status_topic),
        status_reader(participant, status_topic), request_reader(participant, request_topic),
        result_reader(participant, result_topic),
        status_ready(status_reader), request_ready(request_reader), result_ready(result_reader),
        stop(participant), waitset(participant) {
    waitset.Attach(stop, kTagStop);
    waitset.Attach(request_ready, kTagRequest);
    waitset.Attach(status_ready, kTagStatus);
    waitset.Attach(result_ready, kTagResult);
  }

  static DispatchOptions WithDeadline(DispatchOptions d, double attempt_timeout_s) {
    d.attempt_timeout_s = attempt_timeout_s;
    return d;
  }

  static storage::Database Open(const std::string& path) {
    const std::filesystem::path parent = std::filesystem::path(path).parent_path();
    if (!parent.empty()) std::filesystem::create_directories(parent);
    return storage::Database(path);
  }

  storage::TableInfo CreateOrResume() {
    db.PutScenario(setup.spec.scenario_hash, setup.scenario.name, setup.scenario.content);
    storage::TableInfo info;
    if (db.FindTable(setup.spec.name)) {
      info = db.ResumeTable(setup.spec);
      // Adopt, do not reset: a worker may still be running a task of the previous coordinator (it
      // ran twice when reset); its heartbeats renew the kept lease, a dead worker's lease runs out.
      const int kept = db.KeepLeasedOnStartup(info.table_id, UnixNow() + options.dispatch.lease_s);
      const storage::TableProgress p = db.Progress(info.table_id);
      LogLine(kLog, "resuming table '" + info.spec.name + "' (id " + std::to_string(info.table_id) + "): " +
                        std::to_string(p.done) + "/" + std::to_string(p.total) + " done, " + std::to_string(p.failed) +
                        " failed, " + std::to_string(kept) +
                        " leased tasks kept for one lease (adopted when their workers report them, else back to "
                        "pending)");
      if (info.status != storage::TableStatus::kBuilding && (p.pending > 0 || p.leased > 0)) {
        db.SetTableStatus(info.table_id, storage::TableStatus::kBuilding);
      }
    } else {
      const std::int64_t id = db.CreateTable(setup.spec, setup.grid.Points());
      info = *db.FindTable(setup.spec.name);
      LogLine(kLog, "created table '" + info.spec.name + "' (id " + std::to_string(id) + "): " +
                        std::to_string(setup.grid.size()) + " grid points of grid '" + setup.grid.name + "', " +
                        std::to_string(setup.spec.starts_per_task) + " starts each, seed " +
                        std::to_string(setup.spec.seed));
    }
    return info;
  }

  void Announce() {
    spingrasp_msg_ScenarioAnnouncement a{};
    dds::SetString(a.scenario_hash, setup.scenario.content_hash, "scenario_hash");
    dds::SetString(a.name, setup.scenario.name.substr(0, spingrasp_msg_MAX_ID_LENGTH), "name");
    a.content = const_cast<char*>(setup.scenario.content.c_str());
    dds::SetString(a.build_version, BuildVersion(), "build_version");
    announcement_writer.Write(a);
    LogLine(kLog, "announced scenario '" + setup.scenario.name + "' " + setup.scenario.content_hash + " (" +
                      std::to_string(setup.scenario.content.size()) + " bytes), build " + BuildVersion() +
                      ", domain " + std::to_string(options.domain));
  }

  void SendAssignment(const storage::Lease& lease) {
    assignment_writer.Write(
        *protocol::EncodeAssignment(AssignmentOf(lease, table.spec, setup.table_options, setup.attempt_timeout_s)));
  }

  void SendAck(std::int64_t table_id, std::int64_t task_id, int attempt, const std::string& worker,
               spingrasp_msg_AckOutcome outcome, const std::string& message) {
    spingrasp_msg_ResultAck ack{};
    ack.table_id = table_id;
    ack.task_id = task_id;
    ack.attempt = attempt;
    dds::SetString(ack.worker_id, worker.substr(0, spingrasp_msg_MAX_ID_LENGTH), "worker_id");
    ack.outcome = outcome;
    ack.message = const_cast<char*>(message.c_str());
    ack_writer.Write(ack);
  }

  void HandleResults() {
    for (;;) {
      auto samples = result_reader.Take();
      if (samples.empty()) return;
      for (const auto& sample : samples) HandleResult(*sample);
    }
  }

  void HandleResult(const spingrasp_msg_TaskResult& m) {
    const double now = UnixNow();
    const std::string worker(dds::GetString(m.worker_id));
    dds::TaskResultExpectations expect;
    expect.n_starts = static_cast<uint32_t>(table.spec.starts_per_task);
    expect.second_pass_allowed = mating_point == MatingPointMode::kFallback;
    expect.p1_size = static_cast<uint32_t>(setup.p1_size);
    std::string problem = dds::ValidateTaskResult(m, expect);
    ResultDecision decision;
    if (problem.empty()) {
      ResultSubmission r;
      r.table_id = m.table_id;
      r.task_id = m.task_id;
      r.attempt = m.attempt;
      r.worker = worker;
      r.scenario_hash = dds::GetString(m.scenario_hash);
      r.build_version = dds::GetString(m.build_version);
      r.elapsed_s = m.elapsed_s;
      r.error = dds::GetString(m.error);
      try {
        r.rows = RowsOf(protocol::StartRecordsOf(m, mating_point, table.spec.starts_per_task));
      } catch (const std::invalid_argument& e) {
        problem = e.what();
      }
      if (problem.empty()) decision = dispatcher.OnResult(r, now);
    }
    if (!problem.empty()) {
      decision = dispatcher.OnMalformedResult(m.table_id, m.task_id, m.attempt, worker, problem);
    }
    const std::string ids = "result table " + std::to_string(m.table_id) + " task " + std::to_string(m.task_id) +
                            " attempt " + std::to_string(m.attempt) + " from '" + worker + "'";
    const bool bad = decision.verdict != Verdict::kCommitted && decision.verdict != Verdict::kDuplicate;
    std::string event = "result_" + std::string(ToString(decision.verdict));
    std::replace(event.begin(), event.end(), '-', '_');
    Event(bad ? Level::kWarning : Level::kInfo, event,
          std::string(ToString(decision.verdict)) + ": " + ids + ": " + decision.message,
          {{"table_id", static_cast<long long>(m.table_id)}, {"task_id", static_cast<long long>(m.task_id)},
           {"attempt", static_cast<long long>(m.attempt)}, {"worker", worker}, {"reason", decision.message}});
    if (m.attempt >= 1 && !worker.empty()) {
      SendAck(m.table_id, m.task_id, m.attempt, worker, AckOutcomeOf(decision.verdict), decision.message);
    }
    if (decision.verdict == Verdict::kCommitted) LogSecondPass(m);
    if (decision.verdict == Verdict::kCommitted || decision.verdict == Verdict::kFailureRecorded) progress_dirty = true;
  }

  // A committed result of a fallback table whose search ran its second pass: which point fell back
  // and what the mating point found there.
  void LogSecondPass(const spingrasp_msg_TaskResult& m) {
    const int n = table.spec.starts_per_task;
    if (static_cast<int>(m.starts._length) <= n) return;
    int feasible = 0;
    for (uint32_t i = 0; i < m.starts._length; ++i) feasible += m.starts._buffer[i].feasible ? 1 : 0;
    Event(Level::kInfo, "second_pass",
          "task " + std::to_string(m.task_id) + " fell back to the mating point: no start of " + std::to_string(n) +
              " feasible from the Observation Point, " + std::to_string(feasible) + " of " + std::to_string(n) +
              " with the mating point free",
          {{"table_id", static_cast<long long>(m.table_id)},
           {"task_id", static_cast<long long>(m.task_id)},
           {"second_pass_feasible", static_cast<long long>(feasible)},
           {"starts_per_pass", static_cast<long long>(n)}});
  }

  void HandleStatuses() {
    const double now = UnixNow();
    for (;;) {
      auto samples = status_reader.TakeWithInfo();
      if (samples.empty()) return;
      for (const auto& r : samples) {
        const std::string worker(dds::GetString(r.sample->worker_id));
        if (!r.valid()) {
          if (r.info.instance_state == DDS_IST_ALIVE || worker.empty()) continue;
          const bool goodbye = r.info.instance_state == DDS_IST_NOT_ALIVE_DISPOSED;
          const storage::LeaseSweep sweep = dispatcher.OnWorkerLost(worker);
          workers_seen.erase(worker);
          stopping_logged.erase(worker);  // a new process may take the same worker id
          Event(goodbye ? Level::kInfo : Level::kWarning, goodbye ? "worker_goodbye" : "worker_lost",
                "worker '" + worker + "' " + (goodbye ? "said goodbye" : "lost (liveliness expired)") +
                    (sweep.requeued.empty() && sweep.failed.empty() ? ": it held no task" : ":" + SweepText(sweep)),
                {{"worker", worker},
                 {"requeued", static_cast<long long>(sweep.requeued.size())},
                 {"failed", static_cast<long long>(sweep.failed.size())}});
          continue;
        }
        const std::string problem = dds::ValidateWorkerStatus(*r.sample);
        if (!problem.empty()) {
          LogLine(kLog, "rejected worker status from '" + worker + "': " + problem);
          continue;
        }
        if (workers_seen.emplace(worker, now).second) {
          Event(Level::kInfo, "worker_joined",
                "worker '" + worker + "' joined (host " + std::string(dds::GetString(r.sample->host)) + ", pid " +
                    std::to_string(r.sample->pid) + ", build " + std::string(dds::GetString(r.sample->build_version)) +
                    ")",
                {{"worker", worker},
                 {"host", std::string(dds::GetString(r.sample->host))},
                 {"pid", static_cast<long long>(r.sample->pid)},
                 {"build", std::string(dds::GetString(r.sample->build_version))}});
        }
        workers_seen[worker] = now;
        if (r.sample->state == spingrasp_msg_WORKER_STOPPING && stopping_logged.insert(worker).second) {
          // It abandons its task after the current start: requeue it now rather than at lease expiry,
          // and uncounted (a clean stop is not the task's failure).
          const storage::LeaseSweep sweep = dispatcher.OnWorkerStopping(worker);
          LogLine(kLog, "worker '" + worker + "' is stopping" +
                            (sweep.requeued.empty() && sweep.failed.empty()
                                 ? ": it held no task"
                                 : ": given back, not counted against --max-attempts:" + SweepText(sweep)));
          continue;
        }
        if (r.sample->state != spingrasp_msg_WORKER_BUSY || r.sample->table_id != table.table_id) continue;
        const bool held = dispatcher.OnHeartbeat(worker, r.sample->table_id, r.sample->task_id, r.sample->attempt, now);
        const std::string key = worker + "/" + std::to_string(r.sample->task_id) + "/" + std::to_string(r.sample->attempt);
        if (!held && stale_heartbeats_logged.insert(key).second) {
          LogLine(kLog, "heartbeat of '" + worker + "' for task " + std::to_string(r.sample->task_id) + " attempt " +
                            std::to_string(r.sample->attempt) +
                            ": lease not held (expired or reset); its result is still taken if it comes first");
        }
      }
    }
  }

  void HandleRequests() {
    const double now = UnixNow();
    for (;;) {
      auto samples = request_reader.Take();
      if (samples.empty()) return;
      for (const auto& sample : samples) {
        const std::string worker(dds::GetString(sample->worker_id));
        const std::string problem = dds::ValidateWorkRequest(*sample);
        if (!problem.empty()) {
          LogLine(kLog, "rejected work request from '" + worker + "': " + problem);
          continue;
        }
        const WorkDecision d = dispatcher.OnWorkRequest(worker, std::string(dds::GetString(sample->build_version)),
                                                        dds::GetScenarioHashes(*sample), now);
        if (!d.lease) {
          if (last_refusal[worker] != d.reason) {
            last_refusal[worker] = d.reason;
            LogLine(kLog, "no task for '" + worker + "': " + d.reason);
          }
          continue;
        }
        last_refusal.erase(worker);
        SendAssignment(*d.lease);
        Event(Level::kInfo, d.resend ? "task_resent" : "task_assigned",
              std::string(d.resend ? "re-sent" : "assigned") + " task " + std::to_string(d.lease->point.task_id) +
                  " attempt " + std::to_string(d.lease->attempt) + " to '" + worker + "' (lease " +
                  Fixed(options.dispatch.lease_s, 1) + " s)",
              {{"table_id", static_cast<long long>(d.lease->table_id)},
               {"task_id", static_cast<long long>(d.lease->point.task_id)},
               {"attempt", static_cast<long long>(d.lease->attempt)},
               {"worker", worker},
               {"lease_s", options.dispatch.lease_s}});
        progress_dirty = true;
      }
    }
  }

  // Sweeps leases, publishes CoordinatorStatus and prints progress; returns the current progress.
  storage::TableProgress TickAndReport(double now, bool force_line) {
    const storage::LeaseSweep sweep = dispatcher.Tick(now);
    for (const storage::TaskRef& r : dispatcher.TakeNotCounted()) {
      Event(Level::kWarning, "attempt_not_counted",
            "task " + std::to_string(r.task_id) + " attempt " + std::to_string(r.attempts) + " of " + r.worker +
                " was lost with the previous coordinator (its lease ran out unreported): not counted against "
                "--max-attempts",
            {{"table_id", static_cast<long long>(r.table_id)},
             {"task_id", static_cast<long long>(r.task_id)},
             {"attempt", static_cast<long long>(r.attempts)},
             {"worker", r.worker}});
    }
    if (!sweep.requeued.empty() || !sweep.failed.empty()) {
      Event(Level::kWarning, "leases_expired", "leases expired:" + SweepText(sweep),
            {{"requeued", static_cast<long long>(sweep.requeued.size())},
             {"failed", static_cast<long long>(sweep.failed.size())}});
      progress_dirty = true;
    }
    for (const TimedOutAttempt& t : dispatcher.ExpireDeadlines(now)) {
      const bool failed = t.outcome == storage::AttemptOutcome::kFailed;
      Event(Level::kWarning, "attempt_timed_out",
            "task " + std::to_string(t.task_id) + " " + t.reason + ": " +
                (failed ? "FAILED: attempt limit reached" : "counted as failed, task requeued"),
            {{"table_id", static_cast<long long>(table.table_id)},
             {"task_id", static_cast<long long>(t.task_id)},
             {"attempt", static_cast<long long>(t.attempt)},
             {"worker", t.worker},
             {"ran_s", t.ran_s},
             {"attempt_timeout_s", setup.attempt_timeout_s},
             {"outcome", std::string(failed ? "failed" : "requeued")}});
      progress_dirty = true;
    }
    for (auto it = workers_seen.begin(); it != workers_seen.end();) {
      it = now - it->second > 3.0 * options.dispatch.lease_s ? workers_seen.erase(it) : std::next(it);
    }
    const storage::TableProgress p = dispatcher.Progress();
    const double elapsed = now - started_at;
    const double rate_per_s = elapsed > 0 && dispatcher.commits() > 0 ? dispatcher.commits() / elapsed : 0.0;
    const std::int64_t remaining = p.total - p.done - p.failed;
    const double eta = rate_per_s > 0 ? remaining / rate_per_s : (remaining == 0 ? 0.0 : -1.0);

    spingrasp_msg_CoordinatorStatus s{};
    dds::SetString(s.table_name, table.spec.name.substr(0, spingrasp_msg_MAX_ID_LENGTH), "table_name");
    s.table_id = table.table_id;
    s.done = p.done;
    s.total = p.total;
    s.failed = p.failed;
    s.leased = p.leased;
    s.rate_per_hour = rate_per_s * 3600.0;
    s.eta_s = eta;
    s.feasible_points = p.feasible_points;
    s.duplicates = p.duplicates;
    s.workers = static_cast<int32_t>(workers_seen.size());
    s.timestamp_unix_s = now;
    dds::SetString(s.build_version, BuildVersion(), "build_version");
    coordinator_status_writer.Write(s);

    if (force_line || progress_dirty || now - last_line_at >= options.progress_period_s) {
      if (force_line || now - last_line_at >= options.progress_period_s || p.done != last_done || p.failed != last_failed) {
        Event(Level::kInfo, "progress",
              "progress: " + std::to_string(p.done) + "/" + std::to_string(p.total) + " done, " +
                  std::to_string(p.failed) + " failed, " + std::to_string(p.leased) + " running, " +
                  std::to_string(workers_seen.size()) + " workers, " + Fixed(rate_per_s * 3600.0, 1) +
                  " tasks/h, ETA " + Duration(eta) + ", feasible grid points " + std::to_string(p.feasible_points) +
                  (mating_point == MatingPointMode::kFallback
                       ? ", fell back to the mating point at " + std::to_string(p.second_pass_points)
                       : std::string()) +
                  ", duplicates " + std::to_string(p.duplicates),
              {{"table", table.spec.name},
               {"done", static_cast<long long>(p.done)},
               {"total", static_cast<long long>(p.total)},
               {"failed", static_cast<long long>(p.failed)},
               {"running", static_cast<long long>(p.leased)},
               {"workers", static_cast<long long>(workers_seen.size())},
               {"tasks_per_hour", rate_per_s * 3600.0},
               {"eta_s", eta},
               {"feasible_points", static_cast<long long>(p.feasible_points)},
               {"second_pass_points", static_cast<long long>(p.second_pass_points)},
               {"duplicates", static_cast<long long>(p.duplicates)}});
        last_line_at = now;
        last_done = p.done;
        last_failed = p.failed;
      }
      progress_dirty = false;
    }
    return p;
  }

  CoordinatorOptions options;
  TableSetup setup;
  storage::Database db;
  storage::TableInfo table;
  Dispatcher dispatcher;
  // The stored table's (equal to this run's: ResumeTable refuses other solver_options).
  MatingPointMode mating_point = setup.table_options.mating_point;

  dds::Participant participant;
  dds::Topic<spingrasp_msg_ScenarioAnnouncement> announcement_topic;
  dds::Topic<spingrasp_msg_WorkerStatus> status_topic;
  dds::Topic<spingrasp_msg_WorkRequest> request_topic;
  dds::Topic<spingrasp_msg_TaskAssignment> assignment_topic;
  dds::Topic<spingrasp_msg_TaskResult> result_topic;
  dds::Topic<spingrasp_msg_ResultAck> ack_topic;
  dds::Topic<spingrasp_msg_CoordinatorStatus> coordinator_status_topic;
  dds::Writer<spingrasp_msg_ScenarioAnnouncement> announcement_writer;
  dds::Writer<spingrasp_msg_TaskAssignment> assignment_writer;
  dds::Writer<spingrasp_msg_ResultAck> ack_writer;
  dds::Writer<spingrasp_msg_CoordinatorStatus> coordinator_status_writer;
  dds::Reader<spingrasp_msg_WorkerStatus> status_reader;
  dds::Reader<spingrasp_msg_WorkRequest> request_reader;
  dds::Reader<spingrasp_msg_TaskResult> result_reader;
  dds::ReadCondition status_ready, request_ready, result_ready;
  dds::GuardCondition stop;
  dds::WaitSet waitset;

  std::map<std::string, double> workers_seen;         // worker -> last heartbeat (unix s)
  std::map<std::string, std::string> last_refusal;    // worker -> last "no task" reason logged
  std::set<std::string> stale_heartbeats_logged;
  std::set<std::string> stopping_logged;              // workers whose STOPPING state was handled
  double started_at = UnixNow();
  double last_line_at = 0.0;
  std::int64_t last_done = -1, last_failed = -1;
  bool progress_dirty = true;
  bool completion_logged = false;
};

CoordinatorService::CoordinatorService(const CoordinatorOptions& options, TableSetup setup)
    : context_(std::make_unique<Context>(options, std::move(setup))) {}

CoordinatorService::~CoordinatorService() = default;

const storage::TableInfo& CoordinatorService::table() const { return context_->table; }

int CoordinatorService::Run() {
  Context& c = *context_;
  dds::ShutdownSignal signals(c.stop);
  LogLine(kLog, "attempt deadline " + Fixed(c.setup.attempt_timeout_s, 1) + " s (" + c.setup.attempt_timeout_origin + ")");
  c.Announce();
  double next_tick = 0.0;
  storage::TableProgress progress = c.TickAndReport(UnixNow(), true);
  int signal = 0;
  for (;;) {
    const double now = UnixNow();
    const double wait_s = std::max(0.0, std::min(kTickPeriodS, next_tick - now));
    // Which condition fired does not matter: every reader is drained each turn.
    c.waitset.Wait(std::chrono::microseconds(static_cast<int64_t>(wait_s * 1e6)));
    if (c.stop.TakeTriggered()) {
      signal = signals.signal_number();
      break;
    }
    c.HandleResults();
    c.HandleStatuses();
    c.HandleRequests();
    if (UnixNow() >= next_tick || c.progress_dirty) {
      progress = c.TickAndReport(UnixNow(), false);
      next_tick = UnixNow() + kTickPeriodS;
      const bool finished = progress.pending == 0 && progress.leased == 0;
      if (finished && !c.completion_logged) {
        c.completion_logged = true;
        if (c.table.status != storage::TableStatus::kComplete) {
          c.db.SetTableStatus(c.table.table_id, storage::TableStatus::kComplete);
          c.table.status = storage::TableStatus::kComplete;
        }
        const auto lookup = c.db.LookupEntries(c.table.table_id);
        LogLine(kLog, "table '" + c.table.spec.name + "' complete: " + std::to_string(progress.done) + " done, " +
                          std::to_string(progress.failed) + " failed, " + std::to_string(lookup.size()) +
                          " look-up entries, " + std::to_string(progress.duplicates) + " duplicates dropped");
        if (c.options.exit_when_done) break;
      }
    }
  }
  progress = c.TickAndReport(UnixNow(), true);
  if (signal != 0) LogLine(kLog, "stopping on signal " + std::to_string(signal));
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) == 0) {
    const double cpu_s = usage.ru_utime.tv_sec + usage.ru_stime.tv_sec +
                         1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
    LogLine(kLog, "coordinator CPU time " + Fixed(cpu_s, 3) + " s (user+sys) for " +
                      std::to_string(c.dispatcher.commits()) + " commits, " +
                      std::to_string(c.dispatcher.duplicates()) + " duplicates, " +
                      std::to_string(c.dispatcher.resends()) + " re-sent results");
  }
  const bool finished = progress.pending == 0 && progress.leased == 0;
  if (!finished) return runtime::kExitStopped;
  return progress.failed > 0 ? runtime::kExitNegative : runtime::kExitOk;
}

}  // namespace spingrasp::coordinator
