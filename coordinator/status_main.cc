// spingrasp-status: what an operator asks of a table build — tables, progress, running and failed
// tasks with their reasons (from the SQLite file, read-only), and the live workers (heard on DDS).
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <map>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "proto/bind_address.h"
#include "proto/dds.h"
#include "proto/messages.h"
#include "proto/validate.h"
#include "runtime/cli_main.h"
#include "runtime/clock.h"
#include "runtime/exit_codes.h"
#include "runtime/text_format.h"
#include "storage/database.h"
#include "storage/database_exit.h"
#include "storage/errors.h"

namespace spingrasp::coordinator {
namespace {

using runtime::Fixed;
using runtime::Printable;  // stored and received text: its control characters escaped
using runtime::kExitBadInput;  // an internal error is RunServiceMain's
using runtime::kExitOk;
using runtime::UnixNow;
constexpr int kExitFailedTasks = runtime::kExitNegative;

constexpr char kDescription[] =
    "spingrasp-status: the state of the look-up tables in a SpinGrasp database and of the workers building\n"
    "them. From the database (opened read-only; safe while the coordinator writes): every table (or\n"
    "--table) with its status and progress (done, failed, running, pending, duplicates, feasible grid\n"
    "points, mean task time), the running tasks with the worker holding each lease and its deadline,\n"
    "and the failed tasks with their attempts and reasons. Live workers: with --live-s > 0 it joins DDS\n"
    "domain --domain for that long and lists the workers whose WorkerStatus heartbeats it hears (idle or\n"
    "busy with which task) and the coordinator's CoordinatorStatus; a worker that heartbeats less often\n"
    "than --live-s (its --heartbeat-s, default 2 s) may be missed. The database alone cannot say which\n"
    "workers are alive: it records only which worker holds each lease (and until when).\n"
    "A secured deployment: the 'operator' identity in CYCLONEDDS_URI.";

constexpr char kFooter[] =
    "Exit codes: 0 shown and no selected table has failed tasks, 1 shown and some task failed, 2 bad\n"
    "arguments, a missing or unusable database file or an unknown --table, 3 internal (SQLite, DDS) error\n"
    "(docs/exit-codes.md).";

std::string UtcTime(double unix_s) {
  const std::time_t t = static_cast<std::time_t>(unix_s);
  std::tm utc{};
  gmtime_r(&t, &utc);
  char buffer[64];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return buffer;
}

struct LiveWorker {
  std::string host;
  int pid = 0;
  std::string state;
  long long table_id = 0, task_id = 0;
  int attempt = 0;
  unsigned long long tasks_done = 0;
  double heard_at = 0;
};

struct LiveView {
  std::map<std::string, LiveWorker> workers;
  std::map<std::string, nlohmann::json> coordinators;  // by table name
};

std::string StateName(spingrasp_msg_WorkerState s) {
  switch (s) {
    case spingrasp_msg_WORKER_IDLE: return "idle";
    case spingrasp_msg_WORKER_BUSY: return "busy";
    case spingrasp_msg_WORKER_STOPPING: return "stopping";
  }
  return "unknown";
}

LiveView Listen(int domain, double seconds) {
  LiveView view;
  dds::Participant participant(domain);
  dds::Topic<spingrasp_msg_WorkerStatus> worker_topic(participant);
  dds::Topic<spingrasp_msg_CoordinatorStatus> coordinator_topic(participant);
  dds::Reader<spingrasp_msg_WorkerStatus> worker_reader(participant, worker_topic);
  dds::Reader<spingrasp_msg_CoordinatorStatus> coordinator_reader(participant, coordinator_topic);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < deadline) {
    for (const auto& s : worker_reader.Take()) {
      if (!dds::ValidateWorkerStatus(*s).empty()) continue;
      LiveWorker& w = view.workers[std::string(dds::GetString(s->worker_id))];
      w.host = dds::GetString(s->host);
      w.pid = s->pid;
      w.state = StateName(s->state);
      w.table_id = s->table_id;
      w.task_id = s->task_id;
      w.attempt = s->attempt;
      w.tasks_done = s->tasks_done;
      w.heard_at = UnixNow();
    }
    for (const auto& s : coordinator_reader.Take()) {
      if (!dds::ValidateCoordinatorStatus(*s).empty()) continue;
      view.coordinators[std::string(dds::GetString(s->table_name))] = {
          {"table_id", s->table_id},       {"done", s->done},
          {"total", s->total},             {"failed", s->failed},
          {"running", s->leased},          {"workers", s->workers},
          {"tasks_per_hour", s->rate_per_hour}, {"eta_s", s->eta_s},
          {"at", UtcTime(s->timestamp_unix_s)}, {"build", std::string(dds::GetString(s->build_version))}};
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return view;
}

int Run(int argc, char** argv) {
  CLI::App app{std::string(kDescription) + "\n" + dds::kConfigurationHelp};
  app.footer(kFooter);
  std::string db_path, table_name;
  int domain = 0;
  double live_s = 0.0;
  int failed_limit = 50;
  bool json = false;
  app.add_option("--db", db_path, "SQLite database written by spingrasp-coordinator (opened read-only)")->required();
  app.add_option("--table", table_name, "only this table (default: every table)")->check(runtime::PlainText());
  app.add_option("--live-s", live_s,
                 "listen this long on DDS for live workers and the coordinator's status (0: database only)")
      ->check(runtime::Real(0.0, 600.0))
      ->capture_default_str();
  app.add_option("--domain", domain, "DDS domain id for --live-s (0..230)")->check(runtime::Integer(0, 230))->capture_default_str();
  app.add_option("--failed-limit", failed_limit, "failed tasks listed per table (their count is always shown)")
      ->check(runtime::Integer(0, 1000000))
      ->capture_default_str();
  app.add_flag("--json", json, "one JSON document on stdout instead of text");
  if (const auto code = runtime::ParseCommandLine(app, argc, argv)) return *code;

  struct stat st {};
  if (stat(db_path.c_str(), &st) != 0) {
    std::cerr << "spingrasp-status: database '" << db_path << "' does not exist\n";
    return kExitBadInput;
  }
  std::optional<storage::Database> db;
  storage::DatabaseOptions options;
  options.mode = storage::OpenMode::kReadOnly;
  db.emplace(db_path, options);  // an unusable file: 2 (WithDatabaseExitCodes), other failures 3
  std::vector<storage::TableInfo> tables = db->ListTables();
  if (!table_name.empty()) {
    tables.erase(std::remove_if(tables.begin(), tables.end(), [&](const auto& t) { return t.spec.name != table_name; }),
                 tables.end());
    if (tables.empty()) {
      std::cerr << "spingrasp-status: " << db_path << ": no table '" << table_name << "'\n";
      return kExitBadInput;
    }
  }

  const double now = UnixNow();
  nlohmann::json out = {{"database", db_path}, {"time", UtcTime(now)}, {"tables", nlohmann::json::array()}};
  bool any_failed = false;
  for (const storage::TableInfo& t : tables) {
    const storage::TableProgress p = db->Progress(t.table_id);
    any_failed = any_failed || p.failed > 0;
    nlohmann::json running = nlohmann::json::array(), failed = nlohmann::json::array();
    for (const auto& k : db->TasksInState(t.table_id, storage::TaskState::kLeased)) {
      running.push_back({{"task_id", k.point.task_id},
                         {"attempt", k.attempts},
                         {"worker", k.worker.value_or("")},
                         {"lease_expires_in_s", k.lease_deadline ? *k.lease_deadline - now : 0.0}});
    }
    int listed = 0;
    for (const auto& k : db->TasksInState(t.table_id, storage::TaskState::kFailed)) {
      if (listed++ >= failed_limit) break;
      failed.push_back({{"task_id", k.point.task_id},
                        {"phi_deg", {k.point.phi1_deg, k.point.phi2_deg, k.point.phi3_deg}},
                        {"spin_deg_s", k.point.spin_deg_s},
                        {"attempts", k.attempts},
                        {"last_worker", k.worker.value_or("")},
                        {"reason", k.error.value_or("")}});
    }
    out["tables"].push_back({{"name", t.spec.name},
                             {"table_id", t.table_id},
                             {"status", std::string(storage::ToString(t.status))},
                             {"grid", t.spec.grid_name},
                             {"starts_per_task", t.spec.starts_per_task},
                             {"total", p.total},
                             {"done", p.done},
                             {"failed", p.failed},
                             {"running", p.leased},
                             {"pending", p.pending},
                             {"duplicates", p.duplicates},
                             {"feasible_points", p.feasible_points},
                             {"mean_task_s", p.mean_elapsed_s ? nlohmann::json(*p.mean_elapsed_s) : nlohmann::json()},
                             {"updated", UtcTime(t.updated_at)},
                             {"running_tasks", running},
                             {"failed_tasks", failed}});
  }
  if (live_s > 0) {
    const LiveView view = Listen(domain, live_s);
    nlohmann::json workers = nlohmann::json::array();
    for (const auto& [id, w] : view.workers) {
      workers.push_back({{"worker", id},     {"host", w.host},         {"pid", w.pid},
                         {"state", w.state}, {"table_id", w.table_id}, {"task_id", w.task_id},
                         {"attempt", w.attempt}, {"tasks_done", w.tasks_done}});
    }
    out["live"] = {{"domain", domain}, {"listened_s", live_s}, {"workers", workers}, {"coordinators", view.coordinators}};
  }

  if (json) {
    std::cout << out.dump(2) << "\n";
    return any_failed ? kExitFailedTasks : kExitOk;
  }
  std::cout << "database " << db_path << " at " << out["time"].get<std::string>() << ": " << tables.size()
            << (tables.size() == 1 ? " table\n" : " tables\n");
  for (const auto& t : out["tables"]) {
    std::cout << "table '" << Printable(t["name"].get<std::string>()) << "' (id " << t["table_id"] << ", grid "
              << Printable(t["grid"].get<std::string>()) << ", " << t["starts_per_task"] << " starts) "
              << t["status"].get<std::string>() << ": " << t["done"] << "/" << t["total"] << " done, " << t["failed"]
              << " failed, " << t["running"] << " running, " << t["pending"] << " pending, duplicates "
              << t["duplicates"] << ", feasible grid points " << t["feasible_points"];
    if (!t["mean_task_s"].is_null()) std::cout << ", mean task " << Fixed(t["mean_task_s"].get<double>(), 1) << " s";
    std::cout << "; updated " << t["updated"].get<std::string>() << "\n";
    for (const auto& r : t["running_tasks"]) {
      std::cout << "  running: task " << r["task_id"] << " attempt " << r["attempt"] << " by '"
                << Printable(r["worker"].get<std::string>()) << "', lease expires in "
                << Fixed(r["lease_expires_in_s"].get<double>(), 1) << " s\n";
    }
    for (const auto& f : t["failed_tasks"]) {
      std::cout << "  failed: task " << f["task_id"] << " (phi " << f["phi_deg"][0] << " " << f["phi_deg"][1] << " "
                << f["phi_deg"][2] << " deg, spin " << f["spin_deg_s"] << " deg/s) after " << f["attempts"]
                << " attempts, last by '" << Printable(f["last_worker"].get<std::string>())
                << "': " << Printable(f["reason"].get<std::string>()) << "\n";
    }
    if (t["failed"].get<long long>() > static_cast<long long>(t["failed_tasks"].size())) {
      std::cout << "  (" << t["failed"].get<long long>() - static_cast<long long>(t["failed_tasks"].size())
                << " more failed tasks; --failed-limit)\n";
    }
  }
  if (out.contains("live")) {
    const auto& live = out["live"];
    std::cout << "live workers (WorkerStatus heard on DDS domain " << domain << " within " << Fixed(live_s, 1)
              << " s): " << live["workers"].size() << "\n";
    for (const auto& w : live["workers"]) {
      std::cout << "  worker '" << Printable(w["worker"].get<std::string>()) << "' on "
                << Printable(w["host"].get<std::string>()) << " pid "
                << w["pid"] << ": " << w["state"].get<std::string>();
      if (w["state"] == "busy") std::cout << " (table " << w["table_id"] << " task " << w["task_id"] << " attempt " << w["attempt"] << ")";
      std::cout << ", " << w["tasks_done"] << " tasks done\n";
    }
    for (const auto& [name, c] : live["coordinators"].items()) {
      std::cout << "coordinator of '" << Printable(name) << "' (status at " << c["at"].get<std::string>()
                << "): " << c["done"] << "/"
                << c["total"] << " done, " << c["failed"] << " failed, " << c["running"] << " running, " << c["workers"]
                << " workers, " << Fixed(c["tasks_per_hour"].get<double>(), 1) << " tasks/h\n";
    }
  } else {
    std::cout << "live workers: not asked (--live-s S --domain D listens for their heartbeats)\n";
  }
  return any_failed ? kExitFailedTasks : kExitOk;
}

}  // namespace
}  // namespace spingrasp::coordinator

int main(int argc, char** argv) {
  return spingrasp::runtime::RunServiceMain<spingrasp::dds::DdsError>("spingrasp-status", "DDS", [&] {
    return spingrasp::storage::WithDatabaseExitCodes("spingrasp-status",
                                                      [&] { return spingrasp::coordinator::Run(argc, argv); });
  });
}
