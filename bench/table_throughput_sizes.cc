// Part of bench/table_throughput.sh: the CDR sizes of the table service's messages (as the writers
// serialize them) and the coordinator's database work per task (lease, renewals, commit of a full
// result with synchronous=FULL) on a temporary file. Prints "key value" lines the script reads.
//
// Usage: table_throughput_sizes <scenario.yaml> <starts> <tasks> <db-folder>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>

#include "planner/model/scenario.h"
#include "proto/messages.h"
#include "protocol/build_version.h"
#include "protocol/solver_options.h"
#include "storage/database.h"

namespace spingrasp {
namespace {

using Clock = std::chrono::steady_clock;

dds::Owned<spingrasp_msg_TaskResult> FullResult(int starts, int params) {
  dds::Owned<spingrasp_msg_TaskResult> r;
  r->table_id = 1;
  r->task_id = 559;
  r->attempt = 1;
  dds::SetString(r->worker_id, "node01.cluster-12345", "worker_id");
  dds::SetString(r->scenario_hash, std::string(64, 'a'), "scenario_hash");
  dds::SetString(r->build_version, protocol::BuildVersion(), "build_version");
  spingrasp_msg_StartOutcome* s = dds::ResizeSequence(r->starts, starts, "starts");
  for (int i = 0; i < starts; ++i) {
    s[i].start_index = i;
    dds::SetSequence(s[i].p1, std::vector<double>(params, 0.1), "p1");
    dds::SetSequence(s[i].p3, std::vector<double>(params, 0.2), "p3");
  }
  return r;
}

int Run(int argc, char** argv) {
  if (argc != 5) {
    std::cerr << "usage: table_throughput_sizes <scenario.yaml> <starts> <tasks> <db-folder>\n";
    return 2;
  }
  const Scenario scenario = LoadScenario(argv[1]);
  const int starts = std::stoi(argv[2]);
  const int tasks = std::stoi(argv[3]);
  const std::string folder = argv[4];
  constexpr int kParams = 14;

  spingrasp_msg_ScenarioAnnouncement a{};
  dds::SetString(a.scenario_hash, scenario.content_hash, "scenario_hash");
  dds::SetString(a.name, scenario.name, "name");
  a.content = const_cast<char*>(scenario.content.c_str());
  dds::SetString(a.build_version, protocol::BuildVersion(), "build_version");
  std::cout << "size_announcement " << dds::SerializedSize(a) << "\n";

  spingrasp_msg_TaskAssignment t{};
  dds::SetString(t.worker_id, "node01.cluster-12345", "worker_id");
  dds::SetString(t.scenario_hash, scenario.content_hash, "scenario_hash");
  const std::string solver = protocol::SolverOptionsToJson(SolverOptions::TableGeneration()).dump();
  t.solver_options = const_cast<char*>(solver.c_str());
  dds::SetString(t.build_version, protocol::BuildVersion(), "build_version");
  std::cout << "size_assignment " << dds::SerializedSize(t) << "\n";

  spingrasp_msg_WorkerStatus w{};
  dds::SetString(w.worker_id, "node01.cluster-12345", "worker_id");
  dds::SetString(w.host, "node01.cluster", "host");
  dds::SetString(w.build_version, protocol::BuildVersion(), "build_version");
  std::cout << "size_heartbeat " << dds::SerializedSize(w) << "\n";

  spingrasp_msg_WorkRequest q{};
  dds::SetString(q.worker_id, "node01.cluster-12345", "worker_id");
  dds::SetString(q.build_version, protocol::BuildVersion(), "build_version");
  dds::SetScenarioHashes(q, {scenario.content_hash});
  std::cout << "size_request " << dds::SerializedSize(q) << "\n";
  dds::ClearSequence(q.scenario_hashes);

  spingrasp_msg_ResultAck k{};
  dds::SetString(k.worker_id, "node01.cluster-12345", "worker_id");
  const std::string message = "task 559 attempt 1 committed (100 starts, from node01.cluster-12345)";
  k.message = const_cast<char*>(message.c_str());
  std::cout << "size_ack " << dds::SerializedSize(k) << "\n";
  for (int n : {starts, 100, static_cast<int>(spingrasp_msg_MAX_STARTS)}) {
    std::cout << "size_result_" << n << " " << dds::SerializedSize(*FullResult(n, kParams)) << "\n";
  }

  // The coordinator's storage work per task: lease, two renewals, commit (synchronous=FULL).
  std::filesystem::create_directories(folder);
  const std::string path = folder + "/sizes-" + std::to_string(getpid()) + ".db";
  {
    storage::Database db(path);
    db.PutScenario(scenario.content_hash, scenario.name, scenario.content);
    storage::TableSpec spec;
    spec.name = "bench";
    spec.scenario_hash = scenario.content_hash;
    spec.grid_name = "bench";
    spec.starts_per_task = 100;
    spec.seed = 1;
    spec.build_version = protocol::BuildVersion();
    std::vector<storage::GridPoint> points;
    for (int i = 0; i < tasks; ++i) points.push_back({i, 30.0, 0.0, static_cast<double>(i), 4.0});
    const std::int64_t table = db.CreateTable(spec, points);
    std::vector<storage::StartRow> rows(100);
    for (int i = 0; i < 100; ++i) {
      rows[i].start_index = i;
      rows[i].approach_status = "solved";
      rows[i].stabilisation_status = "not_planned";
      rows[i].feasible = i % 3 == 0;
      rows[i].gamma_energy = 1.0 + i;
      rows[i].gamma_margin = 0.5 + i;
      rows[i].p1 = std::vector<double>(kParams, 0.125 * i);
      rows[i].iterations_approach = 40;
      rows[i].time_s = 0.3;
      rows[i].worst_violation = 0.0;
      rows[i].found_order = i;
    }
    const auto begin = Clock::now();
    for (int i = 0; i < tasks; ++i) {
      const auto lease = db.LeaseNextPending(table, "w", 2e9, 1e9);
      db.RenewLease(table, lease->point.task_id, "w", lease->attempt, 2e9 + 1);
      db.RenewLease(table, lease->point.task_id, "w", lease->attempt, 2e9 + 2);
      db.CommitResult(table, lease->point.task_id, "w", lease->attempt, rows, {1e9, 1.0});
    }
    const double s = std::chrono::duration<double>(Clock::now() - begin).count();
    std::cout << "db_ms_per_task_100_starts " << 1e3 * s / tasks << "\n";
  }
  std::filesystem::remove(path);
  std::filesystem::remove(path + "-wal");
  std::filesystem::remove(path + "-shm");
  return 0;
}

}  // namespace
}  // namespace spingrasp

int main(int argc, char** argv) {
  try {
    return spingrasp::Run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "table_throughput_sizes: " << e.what() << "\n";
    return 3;
  }
}
