// spingrasp-daemon: the online planning daemon (services/daemon/daemon.h). Exit codes: 0 stopped by
// SIGINT/SIGTERM, 2 bad arguments, a missing database or an unknown table, 3 internal error.
#include <cmath>
#include <iostream>
#include <limits>

#include <CLI/CLI.hpp>

#include "proto/bind_address.h"
#include "runtime/cli_main.h"
#include "runtime/log.h"
#include "runtime/log_option.h"
#include "services/daemon/daemon.h"
#include "storage/database_exit.h"

namespace {

int Run(int argc, char** argv) {
  using namespace spingrasp;
  using namespace spingrasp::services;
  using namespace spingrasp::runtime;
  CLI::App app{
      "spingrasp-daemon: answers PlanRequests over DDS from a look-up table (paper III-E).\n"
      "For each request: the key of the Target's predicted motion, the nearest table entries (Euclidean on\n"
      "(phi1, phi2, phi3, spin) in deg and deg/s, phi3 periodic, spin weighted by --spin-weight), a local\n"
      "solve warm-started from the entry's p1 (Ipopt, online accuracy, max_cpu_time from the request's\n"
      "budget), the dense validator; success only for a validated plan. One plan at a time; requests from\n"
      "any number of clients are queued; a repeated (client_id, request_id) is planned once and its cached\n"
      "reply re-sent. Each client's replies go out in its own reply partition once its reader is matched\n"
      "there (docs/client-protocol.md); clients of plan protocol 1 get a bad-request naming both versions.\n"
      "Stops cleanly on SIGINT/SIGTERM. Log lines go to stderr.\n" +
      std::string(spingrasp::dds::kConfigurationHelp)};
  DaemonOptions o;
  std::string rule = "best-margin", mode = "request";
  int domain = 0;
  app.add_option("--db", o.db_path, "table database (SQLite, written by spingrasp-coordinator); opened read-only")
      ->required();
  app.add_option("--group", o.group,
                 "serve together with the other daemons of this group on the domain: each request is planned by one "
                 "of the group's daemons alive (docs/client-protocol.md, \"Several daemons\"); default: plan every request")
      ->check(PlainText());
  app.add_option("--daemon-id", o.daemon_id, "this daemon's name in its group; default <host>:<pid>")->check(PlainText());
  app.add_option("--table", o.tables,
                 "table name(s) to serve (repeatable); default: every table in the database, new ones picked up "
                 "at the next refresh")
      ->check(PlainText());
  app.add_option("--domain", domain, "DDS domain id (clients must use the same)")->capture_default_str()->check(Integer(0, 232));
  app.add_option("--rule", rule, "which feasible start represents a grid point: best-margin (lowest Gamma_margin) or "
                                 "first-found (lowest start index)")
      ->capture_default_str()
      ->check(CLI::IsMember({"best-margin", "first-found"}));
  app.add_option("--mode", mode, "request: plan in the mode each request asks for; paper: always the fixed grasp time "
                                 "and nearest entry; extended: always the grasp-time choice and k nearest")
      ->capture_default_str()
      ->check(CLI::IsMember({"request", "paper", "extended"}));
  app.add_option("--paper-neighbours", o.paper_neighbours, "entries tried in paper mode, nearest first (the paper: 1)")
      ->capture_default_str()
      ->check(Integer(1, 64));
  app.add_option("--extended-neighbours", o.extended_neighbours, "entries tried in extended mode, nearest first")
      ->capture_default_str()
      ->check(Integer(1, 64));
  app.add_option("--learn", o.learn_dir,
                 "a folder (it must exist) where the served tables learn from their use: each validated plan "
                 "farther than --learn-min-distance from every entry becomes an entry of its own, and each request "
                 "that could not be planned is noted, in <folder>/<table>.learned.json (an entry file: "
                 "spingrasp-table import serves it elsewhere, spingrasp-table failures makes a grid of the failures "
                 "for the coordinator); its entries are added to the table's at start")
      ->check(CLI::ExistingDirectory);
  app.add_option("--learn-min-distance", o.learn_min_distance,
                 "a plan this close to an entry (look-up metric) is not learned")
      ->capture_default_str()
      ->check(Real(0.0, 1000.0));
  app.add_option("--candidate-threads", o.candidate_threads,
                 "candidates solved at once, one thread each; the first validated plan wins and the others "
                 "stop (0: one per core this process may run on)")
      ->capture_default_str()
      ->check(Integer(0, 256));
  app.add_option("--grasp-shift", o.grasp_shift_s,
                 "seconds each candidate's NLP may move its grasp time, earlier or later (never before the paper-mode "
                 "grasp time nor past the prediction window), as a variable beside the spline parameters; 0: the "
                 "look-up's grasp time")
      ->capture_default_str()
      ->check(Real(0.0, 3600.0));
  app.add_option("--cold-starts", o.cold_starts,
                 "once every table candidate of a request has failed, up to this many seeded global-search starts "
                 "at its key (as many at once as --candidate-threads) within its budget; the first that validates is "
                 "the plan. Raises the success rate where no entry's solution carries over, at the price of time on "
                 "the requests that fail; 0: off")
      ->capture_default_str()
      ->check(Integer(0, 100000));
  app.add_option("--spin-weight", o.metric.spin_weight, "look-up metric: degrees per deg/s of spin-rate difference")
      ->capture_default_str()
      ->check(Real(0.0, 1000.0));
  double max_key_distance = 0.0;
  app.add_option("--max-key-distance", max_key_distance,
                 "entries farther than this from the key are not tried (no-entry); 0 = no limit")
      ->capture_default_str()
      ->check(Real(0.0, 1e6));
  app.add_option("--refresh", o.refresh_s, "re-read the look-up entries every this many seconds")
      ->capture_default_str()
      ->check(Real(0.1, 86400.0));
  app.add_option("--max-budget", o.limits.max_time_budget_s, "largest time_budget_s a request may ask for [s]")
      ->capture_default_str()
      ->check(Real(0.01, 86400.0));
  app.add_option("--deadline-margin", o.deadline_margin_s, "planning stops this long before a request's deadline [s]")
      ->capture_default_str()
      ->check(Real(0.0, 60.0));
  app.add_option("--reply-wait", o.reply_wait_s, "a reply waits this long for the client's reply reader [s]")
      ->capture_default_str()
      ->check(Real(0.0, 3600.0));
  app.add_option("--reply-rate", o.reply_rate_hz, "joint samples per second in a reply (validation runs at 100 Hz)")
      ->capture_default_str()
      ->check(Real(0.1, 100.0));
  app.add_option("--max-queued-per-client", o.max_queued_per_client,
                 "requests of one client (client_id) waiting to be planned; one more gets a bad-request reply at "
                 "once. Clients are planned in turn, so one client's flood delays another's request by at most "
                 "one plan per client queued")
      ->capture_default_str()
      ->check(Integer(1, 100000));
  app.add_option("--cache", o.cache_size, "replies kept for repeated request ids")
      ->capture_default_str()
      ->check(Unsigned(1000000));
  logging::AddLogFormatOption(app);
  app.footer(
      "Exit codes: 0 stopped by SIGINT/SIGTERM, 2 bad arguments, a missing or unusable database file, an unknown\n"
      "table or a bad scenario, 3 internal (DDS, SQLite) error (docs/exit-codes.md). A database in a folder this\n"
      "process cannot write is read immutable while no coordinator writes it; rows that do not decode are\n"
      "skipped and logged.");
  if (const std::optional<int> code = ParseCommandLine(app, argc, argv)) return *code;

  o.domain = domain;
  o.rule = ParseLookupRule(rule);
  o.mode = mode == "paper" ? ModeOverride::kPaper : mode == "extended" ? ModeOverride::kExtended : ModeOverride::kFromRequest;
  o.max_key_distance = max_key_distance > 0 ? max_key_distance : std::numeric_limits<double>::infinity();
  PlanningDaemon daemon(o);
  daemon.Run();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // A bad stored scenario is bad input; its what() names the database and the scenario's hash.
  return spingrasp::runtime::RunMain<spingrasp::ScenarioError>("spingrasp-daemon", [&] {
    return spingrasp::storage::WithDatabaseExitCodes("spingrasp-daemon", [&] { return Run(argc, argv); });
  });
}
