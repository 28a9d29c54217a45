// The planning daemon's loop: take requests, check them, queue, plan one at a time, reply once the
// client's reader is matched (daemon.h).
#include "services/daemon/daemon.h"
#include "services/daemon/fair_queue.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <deque>
#include <list>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <unordered_map>
#include <unordered_set>

#include <sys/stat.h>
#include <unistd.h>

#include "protocol/result_codec.h"
#include "runtime/clock.h"
#include "runtime/cores.h"
#include "runtime/text_format.h"
#include "storage/entry_file.h"

namespace spingrasp::services {

using protocol::DecodePlanRequest;
using protocol::DifferingField;
using protocol::FillErrorReply;
using protocol::FillPlanReply;
using protocol::JobIdsOf;
using protocol::PlanJob;
using protocol::PlanTable;
using protocol::ReusedIdMessage;

namespace {

using Clock = std::chrono::steady_clock;
using runtime::Fixed;
using runtime::UnixNow;
using Request = spingrasp_msg_PlanRequest;
using Reply = spingrasp_msg_PlanReply;
using ReplyPtr = std::shared_ptr<dds::Owned<Reply>>;
using LegacyRequest = spingrasp_msg_v1_PlanRequest;
using LegacyReply = spingrasp_msg_v1_PlanReply;

constexpr dds_attach_t kRequestTag = 1;
constexpr dds_attach_t kGuardTag = 2;
constexpr dds_attach_t kLegacyRequestTag = 3;
constexpr dds_attach_t kGroupTag = 4;
// Replies go through one writer per client (in its reply partition); at most this many are kept,
// the least recently used without a reply still to write deleted first.
constexpr size_t kMaxClientWriters = 64;

void Log(const std::string& text) { LogLine("spingrasp-daemon", text); }
// A structured record (runtime/log.h) about one request; `text` is the text-format line.
void RequestEvent(logging::Level level, std::string_view event, const std::string& request, const std::string& text,
                  logging::Fields fields = {}) {
  fields.insert(fields.begin(), logging::Fields::value_type("request", request));
  logging::Record(level, "spingrasp-daemon", event, text, fields);
}

std::string KeyOf(const Request& r) {
  std::string k(dds::GetString(r.client_id));
  k += '\0';
  k += dds::GetString(r.request_id);
  return k;
}

std::string NameOf(const Request& r) {
  return std::string(dds::GetString(r.client_id)) + "/" + std::string(dds::GetString(r.request_id));
}

// A reply kept for repeats, with the request it answered: a repeat must be that request's copy.
struct CachedReply {
  Request request;  // the wire struct holds no pointers: copied whole
  ReplyPtr reply;
};

// Recent replies by request key, least recently used evicted first.
class ReplyCache {
 public:
  explicit ReplyCache(size_t capacity) : capacity_(capacity) {}
  const CachedReply* Find(const std::string& key) {
    auto it = index_.find(key);
    if (it == index_.end()) return nullptr;
    order_.splice(order_.begin(), order_, it->second);
    return &it->second->second;
  }
  void Put(const std::string& key, const Request& request, ReplyPtr reply) {
    if (capacity_ == 0) return;
    auto it = index_.find(key);
    if (it != index_.end()) order_.erase(it->second);
    order_.emplace_front(key, CachedReply{request, std::move(reply)});
    index_[key] = order_.begin();
    while (order_.size() > capacity_) {
      index_.erase(order_.back().first);
      order_.pop_back();
    }
  }

 private:
  size_t capacity_;
  std::list<std::pair<std::string, CachedReply>> order_;
  std::unordered_map<std::string, std::list<std::pair<std::string, CachedReply>>::iterator> index_;
};

struct Queued {
  Request request;        // the wire struct, kept only to compare repeats with (DifferingField)
  PlanJob job;            // what the planning and the reply read
  double received_unix_s = 0.0;
};

struct PendingReply {
  std::string name;       // client/request, for the log
  std::string client_id;
  ReplyPtr reply;
  Clock::time_point give_up;
  bool first = true;      // the first write of this reply (not a re-send to a repeated request)
};

// The writer of one client's replies, in that client's reply partition (dds::ReplyPartition): DDS
// sends its samples to readers in that partition only, so no client receives another's replies.
struct ClientWriter {
  std::unique_ptr<dds::Writer<Reply>> writer;
  Clock::time_point last_used;
};

// A version-1 client's request, answered with an error in its own protocol.
struct LegacyPending {
  std::string client_id;
  std::shared_ptr<dds::Owned<LegacyReply>> reply;
  Clock::time_point give_up;
};

// 64-bit FNV-1a: the same ranks in every daemon of a group, whatever its build or host.
std::uint64_t Fnv1a(std::string_view text) {
  std::uint64_t h = 1469598103934665603ull;
  for (const char ch : text) {
    h ^= static_cast<unsigned char>(ch);
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace

bool DaemonOptions::IsValid(std::string* why) const {
  std::ostringstream e;
  std::string m;
  if (db_path.empty()) e << "db_path is empty";
  else if (!(refresh_s > 0)) e << "refresh_s must be positive, got " << refresh_s;
  else if (paper_neighbours < 1) e << "paper_neighbours must be >= 1, got " << paper_neighbours;
  else if (extended_neighbours < 1) e << "extended_neighbours must be >= 1, got " << extended_neighbours;
  else if (candidate_threads < 0 || candidate_threads > 256)
    e << "candidate_threads must be in [0, 256], got " << candidate_threads;
  else if (!(std::isfinite(grasp_shift_s) && grasp_shift_s >= 0))
    e << "grasp_shift_s must be finite and >= 0, got " << grasp_shift_s;
  else if (cold_starts < 0 || cold_starts > 100000) e << "cold_starts must be in [0, 100000], got " << cold_starts;
  else if (!(max_key_distance > 0)) e << "max_key_distance must be positive, got " << max_key_distance;
  else if (!metric.IsValid(&m)) e << "metric: " << m;
  else if (!(reply_wait_s >= 0)) e << "reply_wait_s must be >= 0, got " << reply_wait_s;
  else if (max_queued_per_client < 1) e << "max_queued_per_client must be >= 1, got " << max_queued_per_client;
  else if (!(reply_rate_hz > 0 && reply_rate_hz <= 100.0)) e << "reply_rate_hz must be in (0, 100], got " << reply_rate_hz;
  else if (!(deadline_margin_s >= 0)) e << "deadline_margin_s must be >= 0, got " << deadline_margin_s;
  else if (!(validation_reserve_s >= 0)) e << "validation_reserve_s must be >= 0, got " << validation_reserve_s;
  else if (!(learn_min_distance >= 0 && std::isfinite(learn_min_distance)))
    e << "learn_min_distance must be finite and >= 0, got " << learn_min_distance;
  if (why) *why = e.str();
  return e.str().empty();
}

// The file of a table's learned entries and failed requests (DaemonOptions::learn_dir).
std::string LearnedPath(const std::string& folder, const std::string& table) {
  std::string name;
  for (const char ch : table) name += std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '.' ? ch : '_';
  return folder + "/" + name + ".learned.json";
}

// Learned entries as the table's stored entries are: task ids -1, -2, ... (the file's order) say
// "learned". They then go through ToTableEntries with the table's, and its checks.
std::vector<storage::LookupEntry> LearnedLookupEntries(const std::vector<storage::FileEntry>& entries, size_t first) {
  std::vector<storage::LookupEntry> out;
  for (size_t i = first; i < entries.size(); ++i) {
    const storage::FileEntry& e = entries[i];
    storage::LookupEntry l;
    l.key = e.key;
    l.key.task_id = -1 - static_cast<std::int64_t>(i);
    l.start_index = 0;
    l.seed = e.start.seed;
    l.gamma_margin = e.start.gamma_margin.value_or(0.0);
    l.gamma_energy = e.start.gamma_energy.value_or(0.0);
    l.worst_violation = e.start.worst_violation;
    l.p1 = e.start.p1;
    l.p3 = e.start.p3;
    l.feasible_starts = e.feasible_starts;
    l.mating_point = e.start.mating_point;
    out.push_back(std::move(l));
  }
  return out;
}

struct Learned {
  std::string path;
  storage::EntryFile file;
};

struct PlanningDaemon::Context {
  DaemonOptions options;
  std::map<std::string, Learned> learned;  // by served table (learn_dir set)
  std::unique_ptr<storage::Database> db;
  std::map<std::string, LoadedTable> tables;
  // Each served table as jobs hold it: built on first use after the table changed (a refresh, a
  // learned entry), so a queued job keeps the entries it was decoded with.
  std::map<std::string, PlanTable> plan_tables;
  std::vector<std::shared_ptr<const Scenario>> scenarios;
  std::unique_ptr<dds::Participant> participant;
  std::unique_ptr<dds::Topic<Request>> request_topic;
  std::unique_ptr<dds::Topic<Reply>> reply_topic;
  std::unique_ptr<dds::Reader<Request>> request_reader;
  std::map<std::string, ClientWriter> client_writers;
  std::unique_ptr<dds::ReadCondition> request_condition;
  // Version 1 of the protocol on the same topics (proto/plan_v1.idl): only to refuse its clients.
  std::unique_ptr<dds::Topic<LegacyRequest>> legacy_request_topic;
  std::unique_ptr<dds::Topic<LegacyReply>> legacy_reply_topic;
  std::unique_ptr<dds::Reader<LegacyRequest>> legacy_request_reader;
  std::unique_ptr<dds::Writer<LegacyReply>> legacy_reply_writer;
  std::unique_ptr<dds::ReadCondition> legacy_request_condition;
  std::vector<LegacyPending> legacy_pending;
  // The group (options.group): every member's announcement, and the members alive, this one too.
  std::unique_ptr<dds::Topic<spingrasp_msg_PlanDaemonStatus>> group_topic;
  std::unique_ptr<dds::Writer<spingrasp_msg_PlanDaemonStatus>> group_writer;
  std::unique_ptr<dds::Reader<spingrasp_msg_PlanDaemonStatus>> group_reader;
  std::unique_ptr<dds::ReadCondition> group_condition;
  std::set<std::string> members;
  std::unique_ptr<dds::GuardCondition> guard;
  std::unique_ptr<dds::WaitSet> waitset;
  FairQueue<Queued> queue;
  // Test hook (SPINGRASP_TEST_HOLD_DIR=<folder>): while <folder>/hold exists, requests are queued
  // (and their positions logged) but none is planned, so a test can fill the queue by event.
  std::string hold_dir;
  std::unordered_map<std::string, Request> queued_requests;  // by KeyOf: what each queued id asked
  ReplyCache cache{128};
  std::vector<PendingReply> pending;
  DaemonCounters counters;
  Clock::time_point next_refresh;
  Clock::time_point last_on_demand_refresh;

  bool HeldByTest() const {
    struct stat st {};
    return !hold_dir.empty() && stat((hold_dir + "/hold").c_str(), &st) == 0;
  }

  std::string ServedTables() const {
    std::string s;
    for (const auto& [name, t] : tables) s += (s.empty() ? "" : ", ") + name;
    return s.empty() ? "none" : s;
  }

  // Re-reads every served table; `strict` (start-up) lets errors out, later they are logged and the
  // previous entries kept.
  void Refresh(bool strict) {
    std::vector<std::string> names = options.tables;
    if (names.empty()) {
      for (const storage::TableInfo& t : db->ListTables()) names.push_back(t.spec.name);
    }
    for (const std::string& name : names) {
      try {
        LoadedTable t = LoadTable(*db, name, options.rule, scenarios);
        if (!options.learn_dir.empty()) AddLearned(name, &t);
        bool known_scenario = false;
        for (const auto& s : scenarios) known_scenario = known_scenario || s == t.scenario;
        if (!known_scenario) scenarios.push_back(t.scenario);
        auto old = tables.find(name);
        if (old == tables.end() || old->second.entries.size() != t.entries.size() ||
            old->second.info.status != t.info.status) {
          Log("table '" + name + "' (" + std::string(storage::ToString(t.info.status)) + "): " +
              std::to_string(t.entries.size()) + " feasible entries (" + std::string(ToString(options.rule)) +
              "), " + std::to_string(t.skipped.size()) + " skipped, scenario " +
              t.info.spec.scenario_hash.substr(0, 12) + " '" + t.scenario->name + "'");
          for (const std::string& s : t.skipped) Log("table '" + name + "': skipped entry " + s);
        }
        tables[name] = std::move(t);
        plan_tables.erase(name);
      } catch (const std::exception& e) {
        if (strict) throw;
        Log("refresh of table '" + name + "' failed, keeping what was loaded: " + e.what());
      }
    }
    next_refresh = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options.refresh_s));
  }

  // The learned file of table `name` (read once, created empty if missing; a file for another
  // scenario throws, naming both) and its entries appended to t's.
  void AddLearned(const std::string& name, LoadedTable* t) {
    auto it = learned.find(name);
    if (it == learned.end()) {
      Learned l;
      l.path = LearnedPath(options.learn_dir, name);
      struct stat st {};
      if (stat(l.path.c_str(), &st) == 0) {
        l.file = storage::ReadEntryFile(l.path);
        if (l.file.scenario_hash != t->info.spec.scenario_hash) {
          throw std::invalid_argument(l.path + " holds entries for scenario " + l.file.scenario_hash + " ('" +
                                      l.file.scenario_name + "'), but table '" + name + "' is of scenario " +
                                      t->info.spec.scenario_hash + " ('" + t->scenario->name + "')");
        }
        Log("table '" + name + "': " + std::to_string(l.file.entries.size()) + " learned entries and " +
            std::to_string(l.file.failed.size()) + " failed requests from " + l.path);
      } else {
        l.file.scenario_hash = t->info.spec.scenario_hash;
        l.file.scenario_name = t->scenario->name;
        l.file.source = t->info.spec;
        l.file.rule = options.rule;
      }
      it = learned.emplace(name, std::move(l)).first;
    }
    const std::vector<TableEntry> learned_entries = ToTableEntries(
        LearnedLookupEntries(it->second.file.entries, 0), protocol::P1Size(*t->scenario), &t->skipped);
    t->entries.insert(t->entries.end(), learned_entries.begin(), learned_entries.end());
  }

  // After a plan: a validated one far enough from every entry becomes an entry; one that could not be
  // planned is noted. The file is rewritten whole (never half-written); a failure to write is logged
  // and the daemon goes on serving.
  void Learn(const PlanJob& job, const OnlinePlanResult& result) {
    const std::string& table_name = job.table.name;
    const OnlineMode mode = job.mode;
    auto it = learned.find(table_name);
    auto served = tables.find(table_name);
    if (it == learned.end() || served == tables.end()) return;
    storage::EntryFile& file = it->second.file;
    const std::string name = job.Name();
    if (result.status == OnlineStatus::kSuccess) {
      const LookupKey key = LookupKey::FromTask(result.task);
      const Neighbour nearest = NearestEntry(served->second.entries, key, options.metric);
      if (nearest.index >= 0 && nearest.distance < options.learn_min_distance) return;
      const TableEntry* from = result.entry >= 0 && result.entry < static_cast<int>(served->second.entries.size())
                                   ? &served->second.entries[result.entry]
                                   : nullptr;
      // The attempt that gave the plan (with parallel candidates not always the last one listed).
      const OnlineAttempt* won = nullptr;
      for (const OnlineAttempt& a : result.attempts)
        if (a.feasible && a.candidate.entry == result.entry) won = &a;
      storage::FileEntry e;
      e.key = storage::GridPoint{static_cast<std::int64_t>(file.entries.size()), key.phi1_deg, key.phi2_deg,
                                 key.phi3_deg, key.spin_deg_s};
      e.feasible_starts = 1;
      storage::StartRow& row = e.start;
      row.start_index = 0;
      row.approach_status = ToString(won != nullptr ? won->solve_status : SolveStatus::kSolved);
      row.stabilisation_status = result.p3.size() > 0 && won != nullptr ? ToString(won->stabilisation_status)
                                                                         : std::string(storage::kNotPlannedStatus);
      row.feasible = true;
      row.gamma_energy = result.gamma_energy;
      row.gamma_margin = result.validation.gamma_margin;
      row.p1.assign(result.p1.data(), result.p1.data() + result.p1.size());
      if (result.p3.size() > 0) row.p3 = std::vector<double>(result.p3.data(), result.p3.data() + result.p3.size());
      row.iterations_approach = won != nullptr ? won->iterations : 0;
      row.time_s = result.total_s;
      if (from != nullptr && from->mating_point)
        row.mating_point = storage::MatingPoint{result.mating_point(0), result.mating_point(1)};
      e.provenance = {{"kind", "online"},
                      {"client_id", job.client_id},
                      {"request_id", job.request_id},
                      {"mode", ToString(mode)},
                      {"key_distance", result.key_distance},
                      {"created_at", UnixNow()}};
      if (from != nullptr) {
        e.provenance["from_entry"] = {{"task_id", from->task_id},
                                      {"key", {from->key.phi1_deg, from->key.phi2_deg, from->key.phi3_deg,
                                               from->key.spin_deg_s}}};
      }
      file.entries.push_back(e);
      for (const TableEntry& t : ToTableEntries(LearnedLookupEntries(file.entries, file.entries.size() - 1),
                                                 protocol::P1Size(*served->second.scenario), nullptr))
        served->second.entries.push_back(t);
      plan_tables.erase(table_name);
      Log("request " + name + ": learned entry " + std::to_string(file.entries.size()) + " of table '" + table_name +
          "' at " + key.ToString() + " (nearest entry at " + Fixed(nearest.distance, 3) + ")");
    } else if (result.status == OnlineStatus::kInfeasible || result.status == OnlineStatus::kDeadline ||
               result.status == OnlineStatus::kNoEntry) {
      storage::FailedRequest f;
      f.key = storage::GridPoint{0, result.query_key.phi1_deg, result.query_key.phi2_deg, result.query_key.phi3_deg,
                                 result.query_key.spin_deg_s};
      f.mode = ToString(mode);
      f.status = ToString(result.status);
      f.message = result.message.substr(0, 300);
      f.client_id = job.client_id;
      f.request_id = job.request_id;
      f.created_at = UnixNow();
      file.failed.push_back(f);
      Log("request " + name + ": noted as failed for table '" + table_name + "' at " + result.query_key.ToString());
    } else {
      return;
    }
    try {
      storage::WriteEntryFile(file, it->second.path);
    } catch (const std::exception& e) {
      Log("could not write " + it->second.path + " (kept in memory): " + e.what());
    }
  }

  void QueueReply(const PlanJob& job, ReplyPtr reply) {
    PendingReply p;
    p.name = job.Name();
    p.client_id = job.client_id;
    p.reply = std::move(reply);
    p.give_up = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options.reply_wait_s));
    WriterFor(p.client_id);  // created now, so that its discovery runs while the reply waits
    pending.push_back(std::move(p));
  }

  // The client's reply writer, created in its reply partition on first use.
  dds::Writer<Reply>& WriterFor(const std::string& client_id) {
    auto it = client_writers.find(client_id);
    if (it == client_writers.end()) {
      EvictClientWriters();
      ClientWriter w;
      w.writer = std::make_unique<dds::Writer<Reply>>(
          *participant, *reply_topic,
          dds::MessageTraits<Reply>::DefaultQos().Partition(dds::ReplyPartition(client_id)));
      it = client_writers.emplace(client_id, std::move(w)).first;
    }
    it->second.last_used = Clock::now();
    return *it->second.writer;
  }

  void EvictClientWriters() {
    while (client_writers.size() >= kMaxClientWriters) {
      auto oldest = client_writers.end();
      for (auto it = client_writers.begin(); it != client_writers.end(); ++it) {
        bool busy = false;
        for (const PendingReply& p : pending) busy = busy || p.client_id == it->first;
        if (!busy && (oldest == client_writers.end() || it->second.last_used < oldest->second.last_used)) oldest = it;
      }
      if (oldest == client_writers.end()) return;
      client_writers.erase(oldest);
    }
  }

  void Reject(const PlanJob& job, const Request& r, const std::string& message) {
    ++counters.bad_requests;
    RequestEvent(logging::Level::kWarning, "request_rejected", job.Name(), "request " + job.Name() + ": bad-request: " + message,
                 {{"reason", message}});
    auto reply = std::make_shared<dds::Owned<Reply>>();
    FillErrorReply(job, spingrasp_msg_PLAN_BAD_REQUEST, message, &reply->get());
    cache.Put(KeyOf(r), r, reply);
    QueueReply(job, std::move(reply));
  }

  // Ids already used by a request of other content: refused, not cached (the cache keeps the
  // earlier request's reply for its re-sends).
  void RefuseReusedId(const Request& r, const Request& earlier) {
    ++counters.bad_requests;
    const PlanJob job = JobIdsOf(r);
    const std::string message = ReusedIdMessage(earlier, r);
    RequestEvent(logging::Level::kWarning, "request_rejected", job.Name(), "request " + job.Name() + ": bad-request: " + message,
                 {{"reason", message}});
    auto reply = std::make_shared<dds::Owned<Reply>>();
    FillErrorReply(job, spingrasp_msg_PLAN_BAD_REQUEST, message, &reply->get());
    QueueReply(job, std::move(reply));
  }

  // Not cached: the same request id may be sent again once the client's queue has room.
  void RefuseOverCap(const PlanJob& job) {
    ++counters.over_cap;
    const std::string message = "client '" + job.client_id + "' has " + std::to_string(queue.cap()) +
                                " requests queued (the daemon's --max-queued-per-client): not queued; send it again "
                                "once one is answered";
    RequestEvent(logging::Level::kWarning, "request_over_cap", job.Name(),
                 "request " + job.Name() + ": bad-request: " + message, {{"reason", message}});
    auto reply = std::make_shared<dds::Owned<Reply>>();
    FillErrorReply(job, spingrasp_msg_PLAN_BAD_REQUEST, message, &reply->get());
    QueueReply(job, std::move(reply));
  }

  // A client of protocol version 1: answered in its own types with its PLAN_BAD_REQUEST (3), the
  // message naming both versions; never planned, never cached.
  void AcceptLegacy() {
    for (dds::Owned<LegacyRequest>& sample : legacy_request_reader->Take(16)) {
      const LegacyRequest& r = sample.get();
      ++counters.received;
      ++counters.bad_requests;
      const std::string client(dds::GetString(r.client_id));
      const std::string name = client + "/" + std::string(dds::GetString(r.request_id));
      if (client.empty()) continue;
      const std::string message =
          "PlanRequest: this client speaks plan protocol 1 (a PlanRequest without protocol_version); this daemon "
          "speaks plan protocol " + std::to_string(spingrasp_msg_PLAN_PROTOCOL_VERSION) +
          ": rebuild the client from the daemon's proto/spingrasp.idl (docs/client-protocol.md, \"Versions\")";
      RequestEvent(logging::Level::kWarning, "request_rejected", name, "request " + name + ": bad-request: " + message,
                   {{"reason", message}});
      auto reply = std::make_shared<dds::Owned<LegacyReply>>();
      dds::SetString(reply->get().client_id, client, "PlanReply.client_id");
      dds::SetString(reply->get().request_id, dds::GetString(r.request_id), "PlanReply.request_id");
      reply->get().status = spingrasp_msg_v1_PLAN_BAD_REQUEST;
      reply->get().entry_distance = -1.0;
      dds::SetString(reply->get().message, message, "PlanReply.message");
      legacy_pending.push_back({client, std::move(reply),
                                Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                   std::chrono::duration<double>(options.reply_wait_s))});
    }
  }

  // Version 1 addressed a reply by the reply reader's USER_DATA (the client id's bytes).
  void FlushLegacy() {
    for (auto it = legacy_pending.begin(); it != legacy_pending.end();) {
      bool done = Clock::now() > it->give_up;
      try {
        if (!done && dds::WaitForReaderWithUserData(*legacy_reply_writer, it->client_id, dds::Duration::zero())) {
          legacy_reply_writer->Write(it->reply->get());
          legacy_reply_writer->Unregister(it->reply->get());
          done = true;
        }
      } catch (const dds::DdsError& e) {
        Log("a protocol-1 reply to client '" + it->client_id + "' failed: " + e.what());
        done = true;
      }
      it = done ? legacy_pending.erase(it) : it + 1;
    }
  }

  // The served table `name` as jobs hold it; nullptr when it is not served.
  const PlanTable* FindPlanTable(const std::string& name) {
    const LoadedTable* table = FindTable(name);
    if (table == nullptr) return nullptr;
    auto it = plan_tables.find(name);
    if (it == plan_tables.end()) {
      PlanTable t;
      t.name = name;
      t.scenario = table->scenario;
      t.entries = std::make_shared<const std::vector<TableEntry>>(table->entries);
      it = plan_tables.emplace(name, std::move(t)).first;
    }
    return &it->second;
  }

  const LoadedTable* FindTable(const std::string& name) {
    auto it = tables.find(name);
    if (it != tables.end()) return &it->second;
    // A table created after the last refresh: look once, at most every second.
    const bool served = options.tables.empty() ||
                        std::find(options.tables.begin(), options.tables.end(), name) != options.tables.end();
    if (served && Clock::now() - last_on_demand_refresh > std::chrono::seconds(1)) {
      last_on_demand_refresh = Clock::now();
      Refresh(false);
      it = tables.find(name);
      if (it != tables.end()) return &it->second;
    }
    return nullptr;
  }

  // The group's members alive, from their announcements; logged when they change.
  void UpdateMembers() {
    if (!group_reader) return;
    bool changed = false;
    for (const dds::Received<spingrasp_msg_PlanDaemonStatus>& s : group_reader->TakeWithInfo()) {
      const std::string id(dds::GetString(s.sample->daemon_id));
      if (id == options.daemon_id) continue;
      const bool alive = s.info.instance_state == DDS_IST_ALIVE;
      if (alive && s.info.valid_data && dds::GetString(s.sample->group) != options.group) continue;
      changed = alive ? members.insert(id).second || changed : members.erase(id) > 0 || changed;
    }
    if (changed) {
      std::string list;
      for (const std::string& m : members) list += (list.empty() ? "" : ", ") + m;
      Log("group '" + options.group + "': " + std::to_string(members.size()) + " daemons alive (" + list + ")");
    }
  }

  // The member that plans request `key`: the one that ranks it highest (rendezvous hashing, so a
  // member's coming or going moves only its own share).
  std::string OwnerOf(const std::string& key) const {
    std::string best;
    std::uint64_t best_rank = 0;
    for (const std::string& m : members) {
      const std::uint64_t rank = Fnv1a(m + '\0' + key);
      if (best.empty() || rank > best_rank || (rank == best_rank && m < best)) {
        best = m;
        best_rank = rank;
      }
    }
    return best;
  }
  bool Owns(const std::string& key) const { return options.group.empty() || OwnerOf(key) == options.daemon_id; }

  void Accept() {
    while (true) {
      std::vector<dds::Owned<Request>> samples = request_reader->Take(16);
      if (samples.empty()) return;
      for (dds::Owned<Request>& sample : samples) {
        ++counters.received;
        const Request& r = sample.get();
        if (dds::GetString(r.client_id).empty()) {
          ++counters.bad_requests;
          Log("request with an empty client_id dropped: no reader to address a reply to");
          continue;
        }
        const std::string key = KeyOf(r);
        if (!Owns(key)) {
          ++counters.others;
          continue;
        }
        if (const CachedReply* cached = cache.Find(key)) {
          if (!DifferingField(cached->request, r).empty()) {
            RefuseReusedId(r, cached->request);
            continue;
          }
          ++counters.repeated;
          Log("request " + NameOf(r) + ": repeated; re-sending the cached " + dds::ToString(cached->reply->get().status) +
              " reply (computed once)");
          bool already_pending = false;
          for (const PendingReply& p : pending) already_pending = already_pending || p.reply == cached->reply;
          if (!already_pending) {
            QueueReply(JobIdsOf(r), cached->reply);
            pending.back().first = false;
          }
          continue;
        }
        if (auto queued = queued_requests.find(key); queued != queued_requests.end()) {
          if (!DifferingField(queued->second, r).empty()) {
            RefuseReusedId(r, queued->second);
            continue;
          }
          ++counters.repeated;
          Log("request " + NameOf(r) + ": repeated while queued; planned once");
          continue;
        }
        const std::string table_name(dds::GetString(r.table_name));
        const PlanTable* table = table_name.empty() ? nullptr : FindPlanTable(table_name);
        Queued q;
        std::string error = DecodePlanRequest(r, table, options.limits, &q.job);
        if (table == nullptr && error.rfind("PlanRequest.table_name: unknown table", 0) == 0) {
          error += " (served: " + ServedTables() + ")";
        }
        if (!error.empty()) {
          Reject(q.job, r, error);
          continue;
        }
        if (options.mode == ModeOverride::kPaper) q.job.mode = OnlineMode::kPaper;
        if (options.mode == ModeOverride::kExtended) q.job.mode = OnlineMode::kExtended;
        const std::string client = q.job.client_id;  // a copy: q moves into the queue
        if (queue.Full(client)) {
          RefuseOverCap(q.job);
          continue;
        }
        const std::string name = q.job.Name();
        q.request = r;  // the wire struct holds no pointers: copied whole
        q.received_unix_s = UnixNow();
        queued_requests.emplace(key, r);
        WriterFor(client);  // its discovery runs while the request waits and is planned
        queue.Push(client, std::move(q));
        Log("request " + name + ": queued, " + std::to_string(queue.PlannedBeforeLatestOf(client)) +
            " planned before it (" + std::to_string(queue.size()) + " queued)");
      }
    }
  }

  // Plans one job: everything read from q.job (the decoded request), nothing from the wire struct
  // but the key the reply is cached under.
  void Compute(Queued& q) {
    const PlanJob& job = q.job;
    const std::string name = job.Name();
    if (!Owns(KeyOf(q.request))) {
      // A member joined while it waited and ranks it higher: that one plans it from the re-sends.
      Log("request " + name + ": left to daemon '" + OwnerOf(KeyOf(q.request)) + "' of group '" + options.group + "'");
      return;
    }
    auto reply = std::make_shared<dds::Owned<Reply>>();
    bool cacheable = true;
    const double now = UnixNow();
    const double to_deadline = job.deadline_unix_s - now - options.deadline_margin_s;
    const double budget = job.BudgetAt(now, options.deadline_margin_s);
    const OnlineMode mode = job.mode;
    if (budget <= 0.0) {
      FillErrorReply(job, spingrasp_msg_PLAN_DEADLINE,
                     "the deadline left no time to plan (" + Fixed(now - q.received_unix_s, 3) + " s queued, " +
                         Fixed(job.deadline_unix_s - now, 3) + " s to the deadline, margin " +
                         Fixed(options.deadline_margin_s, 3) + " s)",
                     &reply->get());
      Log("request " + name + ": deadline before planning started");
    } else {
      ++counters.computed;
      OnlineOptions o = mode == OnlineMode::kPaper ? OnlineOptions::Paper() : OnlineOptions::Extended();
      o.neighbours = mode == OnlineMode::kPaper ? options.paper_neighbours : options.extended_neighbours;
      o.parallel_candidates = options.candidate_threads > 0 ? options.candidate_threads : runtime::AvailableCores();
      o.grasp_shift_s = options.grasp_shift_s;
      o.cold_starts = options.cold_starts;
      o.metric = options.metric;
      o.max_key_distance = options.max_key_distance;
      o.time_budget_s = budget;
      o.validation_reserve_s = options.validation_reserve_s;
      Log("request " + name + ": computing (solve #" + std::to_string(counters.computed) + ", " + ToString(mode) +
          " mode, table '" + job.table.name + "', budget " + Fixed(budget, 3) + " s" +
          (to_deadline < job.time_budget_s ? " set by the deadline" : "") + ", " + std::to_string(queue.size()) +
          " more queued)");
      try {
        const OnlinePlanResult result = PlanOnline(*job.table.scenario, *job.table.entries, job.state, o,
                                                   [this] { return guard->Triggered(); });
        const int stride = std::max(1, static_cast<int>(std::lround(o.simulation.rate_hz / options.reply_rate_hz)));
        FillPlanReply(job, result, stride, &reply->get());
        if (result.status == OnlineStatus::kCancelled) {
          cacheable = false;
          dds::SetString(reply->get().message, "the daemon is shutting down; send the request again",
                         "PlanReply.message");
        }
        if (result.status == OnlineStatus::kDeadline && to_deadline < job.time_budget_s) {
          dds::SetString(reply->get().message, result.message + " (the request's deadline set the budget)",
                         "PlanReply.message");
        }
        Log("request " + name + ": " + result.BriefReport());
        if (!options.learn_dir.empty()) Learn(job, result);
      } catch (const std::invalid_argument& e) {
        FillErrorReply(job, spingrasp_msg_PLAN_BAD_REQUEST, e.what(), &reply->get());
        Log("request " + name + ": bad-request: " + e.what());
      } catch (const std::exception& e) {
        FillErrorReply(job, spingrasp_msg_PLAN_INTERNAL_ERROR, std::string("internal error: ") + e.what(), &reply->get());
        Log("request " + name + ": internal error: " + e.what());
      }
    }
    if (cacheable) cache.Put(KeyOf(q.request), q.request, reply);
    QueueReply(job, std::move(reply));
  }

  void Flush() {
    for (auto it = pending.begin(); it != pending.end();) {
      bool done = false;
      try {
        dds::Writer<Reply>& writer = WriterFor(it->client_id);
        if (writer.MatchedReaders() > 0) {
          writer.Write(it->reply->get());
          // Each request is its own instance: unregister it, or the writer keeps every one.
          writer.Unregister(it->reply->get());
          ++counters.replies_written;
          RequestEvent(logging::Level::kInfo, "reply_written", it->name,
                       "request " + it->name + ": " + dds::ToString(it->reply->get().status) + " reply written",
                       {{"status", std::string(dds::ToString(it->reply->get().status))}});
          done = true;
        } else if (Clock::now() > it->give_up) {
          ++counters.replies_dropped;
          RequestEvent(logging::Level::kWarning, "reply_dropped", it->name,
                       "request " + it->name + ": no reply reader in the partition of client '" + it->client_id +
                           "' (" + dds::ReplyPartition(it->client_id) + ") matched within " +
                           Fixed(options.reply_wait_s, 1) + " s; reply dropped (kept in the cache for a repeat)",
                       {{"client", it->client_id}});
          done = true;
        }
      } catch (const dds::DdsError& e) {
        ++counters.replies_dropped;
        Log("request " + it->name + ": writing the reply failed: " + e.what());
        done = true;
      }
      it = done ? pending.erase(it) : it + 1;
    }
  }

  // Before a long plan: give replies not yet written a moment to find their client's reader (it is
  // normally matched already; a new client's discovery takes milliseconds), so that they do not wait
  // for the whole plan. Re-sends to repeated requests do not hold the queue up, and a reply is waited
  // for before one plan only: a client that never reads its replies must not slow every plan.
  void FlushBeforePlanning() {
    const auto end = Clock::now() + std::chrono::milliseconds(500);
    while (true) {
      Flush();
      bool waiting = false;
      for (const PendingReply& p : pending) waiting = waiting || p.first;
      if (!waiting || Clock::now() >= end) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    for (PendingReply& p : pending) p.first = false;
  }

  std::string CountersLine() const {
    return "received " + std::to_string(counters.received) + ", computed " + std::to_string(counters.computed) +
           ", repeated " + std::to_string(counters.repeated) + ", bad " + std::to_string(counters.bad_requests) +
           ", over the client cap " + std::to_string(counters.over_cap) +
           ", replies written " + std::to_string(counters.replies_written) + ", dropped " +
           std::to_string(counters.replies_dropped) +
           (options.group.empty() ? "" : ", left to the group's others " + std::to_string(counters.others));
  }
};

PlanningDaemon::PlanningDaemon(const DaemonOptions& options) : context_(std::make_unique<Context>()) {
  Context& c = *context_;
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("daemon options: " + why);
  c.options = options;
  if (c.options.daemon_id.empty()) {
    char host[256] = {};
    gethostname(host, sizeof host - 1);
    c.options.daemon_id = std::string(host) + ":" + std::to_string(getpid());
  }
  c.cache = ReplyCache(options.cache_size);
  c.queue = FairQueue<Queued>(options.max_queued_per_client);
  if (const char* hold = std::getenv("SPINGRASP_TEST_HOLD_DIR"); hold != nullptr && *hold != '\0') {
    c.hold_dir = hold;
    Log("TEST HOOK ACTIVE: SPINGRASP_TEST_HOLD_DIR " + c.hold_dir + " (no plan while its 'hold' file exists)");
  }
  struct stat st {};
  if (stat(options.db_path.c_str(), &st) != 0) {
    throw std::invalid_argument("database '" + options.db_path + "' does not exist (build a table with spingrasp-coordinator)");
  }
  storage::DatabaseOptions db_options;
  db_options.mode = storage::OpenMode::kReadOnly;
  c.db = std::make_unique<storage::Database>(options.db_path, db_options);
  if (c.db->immutable()) {
    Log("database " + options.db_path + " opened immutable: its folder is not writable by this process and no "
        "coordinator writes it (no -wal file); reopened normally once one does");
  }
  for (const std::string& name : options.tables) {
    if (!c.db->FindTable(name)) {
      std::string known;
      for (const storage::TableInfo& t : c.db->ListTables()) known += (known.empty() ? "" : ", ") + t.spec.name;
      throw std::invalid_argument("table '" + name + "' is not in " + options.db_path + " (tables: " +
                                  (known.empty() ? "none" : known) + ")");
    }
  }
  c.Refresh(true);
  c.participant = std::make_unique<dds::Participant>(options.domain);
  c.request_topic = std::make_unique<dds::Topic<Request>>(*c.participant);
  c.reply_topic = std::make_unique<dds::Topic<Reply>>(*c.participant);
  c.request_reader = std::make_unique<dds::Reader<Request>>(*c.participant, *c.request_topic);
  c.request_condition = std::make_unique<dds::ReadCondition>(*c.request_reader);
  c.legacy_request_topic = std::make_unique<dds::Topic<LegacyRequest>>(*c.participant);
  c.legacy_reply_topic = std::make_unique<dds::Topic<LegacyReply>>(*c.participant);
  c.legacy_request_reader = std::make_unique<dds::Reader<LegacyRequest>>(*c.participant, *c.legacy_request_topic);
  c.legacy_reply_writer = std::make_unique<dds::Writer<LegacyReply>>(*c.participant, *c.legacy_reply_topic);
  c.legacy_request_condition = std::make_unique<dds::ReadCondition>(*c.legacy_request_reader);
  c.guard = std::make_unique<dds::GuardCondition>(*c.participant);
  c.waitset = std::make_unique<dds::WaitSet>(*c.participant);
  c.waitset->Attach(*c.request_condition, kRequestTag);
  c.waitset->Attach(*c.guard, kGuardTag);
  c.waitset->Attach(*c.legacy_request_condition, kLegacyRequestTag);
  if (!c.options.group.empty()) {
    c.members.insert(c.options.daemon_id);
    c.group_topic = std::make_unique<dds::Topic<spingrasp_msg_PlanDaemonStatus>>(*c.participant);
    c.group_reader = std::make_unique<dds::Reader<spingrasp_msg_PlanDaemonStatus>>(*c.participant, *c.group_topic);
    c.group_writer = std::make_unique<dds::Writer<spingrasp_msg_PlanDaemonStatus>>(*c.participant, *c.group_topic);
    c.group_condition = std::make_unique<dds::ReadCondition>(*c.group_reader);
    c.waitset->Attach(*c.group_condition, kGroupTag);
    dds::Owned<spingrasp_msg_PlanDaemonStatus> status;
    dds::SetString(status->daemon_id, c.options.daemon_id, "PlanDaemonStatus.daemon_id");
    dds::SetString(status->group, c.options.group, "PlanDaemonStatus.group");
    status->protocol_version = spingrasp_msg_PLAN_PROTOCOL_VERSION;
    status->timestamp_unix_s = UnixNow();
    c.group_writer->Write(status.get());
  }
}

PlanningDaemon::~PlanningDaemon() = default;

const DaemonCounters& PlanningDaemon::counters() const { return context_->counters; }

int PlanningDaemon::Run() {
  Context& c = *context_;
  dds::ShutdownSignal signal(*c.guard);
  Log("serving tables " + c.ServedTables() + " from " + c.options.db_path + " (read-only) on DDS domain " +
      std::to_string(c.options.domain) + "; entries: " + std::string(ToString(c.options.rule)) + ", refresh every " +
      Fixed(c.options.refresh_s, 1) + " s; ready");
  if (!c.options.group.empty()) {
    Log("daemon '" + c.options.daemon_id + "' of group '" + c.options.group + "': plans the requests it ranks highest");
  }
  while (!c.guard->Triggered()) {
    c.UpdateMembers();
    c.Accept();
    c.AcceptLegacy();
    c.Flush();
    c.FlushLegacy();
    if (!c.queue.empty() && !c.HeldByTest()) {
      c.FlushBeforePlanning();
      Queued q = c.queue.Pop();
      c.Compute(q);
      c.queued_requests.erase(KeyOf(q.request));
      c.Flush();
      continue;
    }
    if (Clock::now() >= c.next_refresh) c.Refresh(false);
    const auto until_refresh = c.next_refresh - Clock::now();
    dds::Duration timeout = c.pending.empty() && c.legacy_pending.empty() && c.queue.empty()
                                ? std::chrono::duration_cast<dds::Duration>(std::chrono::seconds(1))
                                              : std::chrono::duration_cast<dds::Duration>(std::chrono::milliseconds(10));
    timeout = std::max(dds::Duration::zero(), std::min(timeout, std::chrono::duration_cast<dds::Duration>(until_refresh)));
    c.waitset->Wait(timeout);
  }
  c.Flush();
  const int signo = signal.signal_number();
  Log("stopping on signal " + std::to_string(signo) + ": " + c.CountersLine() + "; " +
      std::to_string(c.queue.size()) + " queued request(s) not planned");
  return signo;
}

}  // namespace spingrasp::services
