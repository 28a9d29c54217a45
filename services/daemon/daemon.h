// The online planning daemon (paper III-E; docs/reliability.md items 9 and 10): answers PlanRequests over
// DDS from a look-up table read from SQLite.
//
// - Database: one read-only connection; every read (tables, scenario, look-up entries) is one short
//   read transaction, so the coordinator's WAL can be checkpointed while it writes. Entries are
//   loaded at start and re-read every refresh period (and at once, rate-limited, when a request
//   names a table not loaded yet).
// - Requests: checked (proto's ValidatePlanRequest plus the domain limits of protocol/plan_codec.h and the
//   table's existence); a malformed one gets a bad-request reply naming the field, and the daemon
//   goes on. Accepted requests wait in a fair queue (fair_queue.h: a FIFO per client, the clients in
//   turn, at most max_queued_per_client each; one more gets an immediate bad-request reply, not
//   cached, so that it can be sent again) and are planned one at a time (Ipopt with MUMPS is not
//   thread-safe): one client's flood delays another's request by at most one plan per queued client.
// - Exactly-once computation: a repeated (client_id, request_id) is not planned again: while queued
//   it is ignored, once answered its cached reply is re-sent (LRU cache of recent replies).
// - Replies go through one writer per client in that client's reply partition (dds::ReplyPartition),
//   so a client receives its own replies only; a reply is written once a reader is matched there,
//   and waits for it up to reply_wait_s, without blocking the loop.
// - Requests are decoded once into a protocol::PlanJob (the checks, the table, the Target's motion,
//   the key); the planning and the reply read that job.
// - Group (DaemonOptions::group): the daemons of one group split the requests by rendezvous hashing
//   of (client_id, request_id) over the members alive, so each request is planned by one of them; a
//   member that dies (its lease expires) leaves its share, queued requests included, to the others,
//   which plan them from the clients' re-sends.
// - Clients of plan protocol version 1 (proto/plan_v1.idl) are answered in their own types with a
//   bad-request naming both versions, and never planned.
// - Deadlines: each request's budget is min(time_budget_s, deadline - now - margin); the planner's
//   Ipopt max_cpu_time comes from what is left. A request whose deadline passed while it was queued,
//   or whose budget ran out, gets a deadline reply.
// - SIGINT/SIGTERM trigger a guard condition on the waitset (ShutdownSignal): the loop ends; a plan
//   in progress stops between candidates (a running Ipopt solve ends at its max_cpu_time).
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "protocol/plan_codec.h"
#include "services/common/plan_service.h"

namespace spingrasp::services {

enum class ModeOverride { kFromRequest, kPaper, kExtended };

struct DaemonOptions {
  std::string db_path;                  // the table database (opened read-only; must exist)
  std::vector<std::string> tables;      // tables to serve; empty: every table in the database
  dds_domainid_t domain = 0;
  storage::LookupRule rule = storage::LookupRule::kBestMargin;
  ModeOverride mode = ModeOverride::kFromRequest;
  double refresh_s = 30.0;              // re-read the look-up entries this often
  int paper_neighbours = 1;             // entries tried in paper mode (the paper: 1)
  int extended_neighbours = 4;          // entries tried in extended mode
  // Candidates solved at once on threads (OnlineOptions::parallel_candidates); 0: one per core this
  // process may run on (its CPU affinity: what a cgroup, taskset or Slurm gives it).
  int candidate_threads = 0;
  // OnlineOptions::grasp_shift_s: how far each candidate's NLP may move its grasp time [s]; 0: off.
  double grasp_shift_s = 0.0;
  // OnlineOptions::cold_starts: global-search starts at the request's key once the table's fail; 0: off.
  int cold_starts = 0;
  // A table that learns from its use: with a folder, every validated plan at least
  // learn_min_distance (in the look-up metric) from the served table's entries becomes an entry of
  // its own, and every request that could not be planned is noted for the next search, both in
  // <learn_dir>/<table>.learned.json (an entry file, storage/entry_file.h, rewritten whole after each
  // change). The daemon adds that file's entries to the table's when it loads the table (a file for
  // another scenario is refused, naming both hashes). Empty: off.
  std::string learn_dir;
  double learn_min_distance = 1.0;
  double max_key_distance = std::numeric_limits<double>::infinity();
  LookupMetric metric;
  protocol::RequestLimits limits;
  double reply_wait_s = 10.0;           // a computed reply waits this long for the client's reader
  size_t cache_size = 128;              // replies kept for repeated request ids
  size_t max_queued_per_client = 4;     // requests of one client waiting to be planned
  double reply_rate_hz = 100.0;         // joint samples per second in a reply (<= the 100 Hz check)
  double deadline_margin_s = 0.2;       // planning stops this long before a request's deadline
  double validation_reserve_s = 0.5;    // see OnlineOptions
  // Daemons with the same non-empty group on a domain split the requests between the ones alive
  // (PlanDaemonStatus; each request planned by the one that ranks it highest); empty: plan every
  // request. daemon_id names this one in the group (default <host>:<pid>).
  std::string group;
  std::string daemon_id;
  bool IsValid(std::string* why) const;
};

// Counters, logged at shutdown and on request (tests read the log).
struct DaemonCounters {
  std::int64_t received = 0;    // valid samples taken
  std::int64_t computed = 0;    // requests planned (PlanOnline called)
  std::int64_t repeated = 0;    // repeated request ids (cached reply re-sent, or still queued)
  std::int64_t bad_requests = 0;
  std::int64_t over_cap = 0;    // refused: the client had max_queued_per_client queued
  std::int64_t replies_written = 0;
  std::int64_t replies_dropped = 0;  // the client's reader never matched within reply_wait_s
  std::int64_t others = 0;      // requests left to another daemon of the group
};

class PlanningDaemon {
 public:
  // Opens the database and loads the tables; throws std::invalid_argument for invalid options, a
  // missing database or an unknown table, storage errors as they come, dds::DdsError when DDS fails.
  explicit PlanningDaemon(const DaemonOptions& options);
  ~PlanningDaemon();
  PlanningDaemon(const PlanningDaemon&) = delete;
  PlanningDaemon& operator=(const PlanningDaemon&) = delete;

  // Serves until SIGINT or SIGTERM; returns the signal number.
  int Run();
  const DaemonCounters& counters() const;

 private:
  struct Context;
  std::unique_ptr<Context> context_;
};

}  // namespace spingrasp::services
