// The worker's DDS loop (main thread) and its solver thread.
#include "worker/service.h"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <thread>
#include <tuple>

#include "planner/model/sha256.h"
#include "proto/messages.h"
#include "proto/validate.h"
#include "protocol/assignment_codec.h"
#include "protocol/build_version.h"
#include "protocol/result_codec.h"
#include "runtime/clock.h"
#include "runtime/exit_codes.h"
#include "runtime/log.h"
#include "runtime/text_format.h"
#include "worker/attempt.h"

namespace spingrasp::worker {
namespace {

using logging::LogLine;
using protocol::BuildVersion;
using runtime::kExitOk;
using runtime::kExitStuck;
using runtime::SecondsText;
using runtime::UnixNow;
using Key = std::tuple<std::int64_t, std::int64_t, int>;  // (table_id, task_id, attempt)

constexpr dds_attach_t kTagStop = 1, kTagAnnouncement = 2, kTagAssignment = 3, kTagAck = 4, kTagSolver = 5;
constexpr size_t kSeenLimit = 4096;    // assignments remembered, to ignore re-sent ones

std::string DefaultWorkerId() {
  char host[256] = {0};
  if (gethostname(host, sizeof host - 1) != 0) std::snprintf(host, sizeof host, "host");
  return std::string(host).substr(0, 100) + "-" + std::to_string(getpid());
}

using runtime::Later;
using runtime::SecondsUntil;
using runtime::SteadyClock;
using SteadyTime = runtime::SteadyTime;

// The machine's intervals from the options; the deadline margin and the stop grace are its defaults.
AttemptTiming TimingOf(const WorkerOptions& o) {
  AttemptTiming t;
  t.abandon_grace_s = o.abandon_grace_s;
  t.resend_initial_s = o.resend_initial_s;
  t.resend_max_s = o.resend_max_s;
  return t;
}

// Descriptors other than stdin, stdout and stderr (the log) must not leak into the re-executed image.
void CloseOnExecAbove2() {
  DIR* dir = opendir("/proc/self/fd");
  if (dir == nullptr) {
    for (int fd = 3; fd < 1024; ++fd) fcntl(fd, F_SETFD, FD_CLOEXEC);
    return;
  }
  const int dir_fd = dirfd(dir);
  while (const dirent* entry = readdir(dir)) {
    const int fd = std::atoi(entry->d_name);
    if (fd > 2 && fd != dir_fd) fcntl(fd, F_SETFD, FD_CLOEXEC);
  }
  closedir(dir);
}

std::string Hostname() {
  char host[256] = {0};
  if (gethostname(host, sizeof host - 1) != 0) return "unknown";
  return std::string(host).substr(0, spingrasp_msg_MAX_ID_LENGTH);
}

}  // namespace

bool WorkerOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& text) {
    if (why) *why = text;
    return false;
  };
  if (!(heartbeat_s > 0) || !std::isfinite(heartbeat_s)) return fail("heartbeat_s must be positive");
  if (!(request_s > 0) || !std::isfinite(request_s)) return fail("request_s must be positive");
  if (!(resend_initial_s > 0) || !(resend_max_s >= resend_initial_s)) {
    return fail("resend periods must satisfy 0 < resend_initial_s <= resend_max_s");
  }
  if (max_tasks < 0) return fail("max_tasks must be >= 0");
  if (!(abandon_grace_s > 0) || !std::isfinite(abandon_grace_s)) return fail("abandon_grace_s must be positive");
  if (restarts < 0) return fail("restarts must be >= 0");
  for (const char ch : worker_id) {
    if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f) return fail("worker_id contains a control character");
  }
  if (worker_id.size() > static_cast<size_t>(spingrasp_msg_MAX_ID_LENGTH)) {
    return fail("worker_id longer than " + std::to_string(spingrasp_msg_MAX_ID_LENGTH) + " characters");
  }
  return true;
}

void TakeReexecState(WorkerOptions* options) {
  const char* value = std::getenv(kReexecVariable);
  if (value == nullptr) return;
  const std::string text(value);
  unsetenv(kReexecVariable);
  const auto comma = text.find(',');
  try {
    if (comma == std::string::npos) throw std::invalid_argument("");
    size_t used_a = 0, used_b = 0;
    const std::string a = text.substr(0, comma), b = text.substr(comma + 1);
    const int restarts = std::stoi(a, &used_a);
    const unsigned long long done = std::stoull(b, &used_b);
    if (used_a != a.size() || used_b != b.size() || restarts < 0 || b.find('-') != std::string::npos) {
      throw std::invalid_argument("");
    }
    options->restarts = restarts;
    options->tasks_done = done;
  } catch (const std::exception&) {
    throw std::invalid_argument(std::string(kReexecVariable) + ": expected '<restarts>,<tasks_done>' (set by the worker "
                                "for its re-executed self), got '" + text + "'");
  }
}

struct WorkerService::Context {
  explicit Context(WorkerOptions o)
      : options(std::move(o)),
        worker_id(options.worker_id.empty() ? DefaultWorkerId() : options.worker_id),
        host(Hostname()),
        participant(options.domain),
        announcement_topic(participant), status_topic(participant), request_topic(participant),
        assignment_topic(participant), result_topic(participant), ack_topic(participant),
        status_writer(participant, status_topic), request_writer(participant, request_topic),
        result_writer(participant, result_topic),
        announcement_reader(participant, announcement_topic), assignment_reader(participant, assignment_topic),
        ack_reader(participant, ack_topic),
        announcement_ready(announcement_reader), assignment_ready(assignment_reader), ack_ready(ack_reader),
        stop(participant), solver_done(participant), waitset(participant), attempt(TimingOf(options)) {
    waitset.Attach(stop, kTagStop);
    waitset.Attach(announcement_ready, kTagAnnouncement);
    waitset.Attach(assignment_ready, kTagAssignment);
    waitset.Attach(ack_ready, kTagAck);
    waitset.Attach(solver_done, kTagSolver);
  }

  ~Context() {
    if (running && running->thread.joinable()) {
      cancel = true;
      if (attempt.phase() == AttemptPhase::kAbandoned && !running->finished) {
        // Stuck: joining would never return. The thread keeps using *running, so it is leaked.
        running->thread.detach();
        running.release();
        return;
      }
      running->thread.join();
    }
  }

  struct Running {
    TaskSpec spec;
    std::shared_ptr<const Scenario> scenario;
    std::thread thread;
    TaskRun run;                      // written by the solver thread before `finished`
    std::atomic<bool> finished{false};
  };

  struct Pending {
    dds::Owned<spingrasp_msg_TaskResult> message;
    Key key;
    std::string name;
  };

  void Log(const std::string& text) const { LogLine("worker " + worker_id, text); }
  // A structured record (runtime/log.h); `text` is the text-format line the tests read.
  void Event(logging::Level level, std::string_view event, const std::string& text, const TaskSpec& spec,
             logging::Fields fields = {}) const {
    fields.insert(fields.begin(), {{"table_id", static_cast<long long>(spec.table_id)},
                                   {"task_id", static_cast<long long>(spec.task_id)},
                                   {"attempt", static_cast<long long>(spec.attempt)}});
    logging::Record(level, "worker " + worker_id, event, text, fields);
  }

  void SendStatus(spingrasp_msg_WorkerState state) {
    spingrasp_msg_WorkerStatus s{};
    dds::SetString(s.worker_id, worker_id, "worker_id");
    dds::SetString(s.host, host, "host");
    s.pid = static_cast<int32_t>(getpid());
    dds::SetString(s.build_version, BuildVersion(), "build_version");
    s.state = state;
    if (running && state != spingrasp_msg_WORKER_IDLE) {
      s.table_id = running->spec.table_id;
      s.task_id = running->spec.task_id;
      s.attempt = running->spec.attempt;
    }
    s.timestamp_unix_s = UnixNow();
    s.tasks_done = tasks_done;
    status_writer.Write(s);
  }

  void SendRequest() {
    spingrasp_msg_WorkRequest r{};
    dds::SetString(r.worker_id, worker_id, "worker_id");
    dds::SetString(r.build_version, BuildVersion(), "build_version");
    std::vector<std::string> hashes;
    for (const auto& h : scenario_order) hashes.push_back(h);
    dds::SetScenarioHashes(r, hashes);
    r.timestamp_unix_s = UnixNow();
    request_writer.Write(r);
    dds::ClearSequence(r.scenario_hashes);
  }

  void HandleAnnouncements() {
    for (;;) {
      auto samples = announcement_reader.Take();
      if (samples.empty()) return;
      for (const auto& a : samples) {
        const std::string hash(dds::GetString(a->scenario_hash));
        if (scenarios.count(hash)) continue;
        const std::string problem = dds::ValidateScenarioAnnouncement(*a);
        if (!problem.empty()) {
          Log("rejected scenario announcement: " + problem);
          continue;
        }
        const std::string content(dds::GetString(a->content));
        const std::string actual = Sha256Hex(content);
        if (actual != hash) {
          Log("rejected scenario announcement " + hash + ": the content's SHA-256 is " + actual);
          continue;
        }
        try {
          auto scenario = std::make_shared<const Scenario>(ParseScenarioBundle(content, "announcement " + hash));
          scenarios[hash] = scenario;
          scenario_order.push_back(hash);
          if (scenario_order.size() > static_cast<size_t>(spingrasp_msg_MAX_SCENARIO_HASHES)) {
            scenarios.erase(scenario_order.front());
            scenario_order.pop_front();
          }
          Log("holds scenario '" + scenario->name + "' " + hash);
          if (dds::GetString(a->build_version) != BuildVersion()) {
            Log("note: the announcing coordinator's build is '" + std::string(dds::GetString(a->build_version)) +
                "', this worker's is '" + BuildVersion() + "': its tasks will be refused");
          }
        } catch (const std::exception& e) {
          Log("rejected scenario announcement " + hash + ": " + e.what());
        }
      }
    }
  }

  // An error result for an assignment the worker will not run.
  void Refuse(const TaskSpec& spec, const std::string& reason) {
    Log("refused " + spec.Name() + ": " + reason);
    TaskRun run;
    run.error = "refused by " + worker_id + ": " + reason;
    attempt.Refuse();
    QueueResult(spec, run);
  }

  void HandleAssignments() {
    for (;;) {
      auto samples = assignment_reader.Take();
      if (samples.empty()) return;
      for (const auto& a : samples) {
        if (dds::GetString(a->worker_id) != worker_id) continue;
        const Key key{a->table_id, a->task_id, a->attempt};
        if (seen.count(key) || (running && Key{running->spec.table_id, running->spec.task_id, running->spec.attempt} == key) ||
            (pending && pending->key == key)) {
          continue;  // a re-sent copy of an assignment already taken
        }
        const std::string problem = dds::ValidateTaskAssignment(*a);
        if (!problem.empty()) {
          Log("ignored malformed assignment: " + problem);
          continue;
        }
        TaskSpec spec = protocol::TaskOf(*a);
        if (!attempt.accepting()) {
          if (busy_logged.insert(key).second) {
            Log(std::string("ignored ") + spec.Name() + ": " +
                (attempt.stopping() ? "stopping" : "busy with another task"));
          }
          continue;
        }
        Remember(key);
        const std::string build(dds::GetString(a->build_version));
        if (build != BuildVersion()) {
          Refuse(spec, "build version '" + build + "' differs from this worker's '" + BuildVersion() + "'");
          continue;
        }
        auto scenario = scenarios.find(spec.scenario_hash);
        if (scenario == scenarios.end()) {
          Refuse(spec, "scenario " + spec.scenario_hash + " is not held by this worker");
          continue;
        }
        try {
          const protocol::TaskBudget budget = protocol::DecodeBudget(*a);
          spec.options = budget.options;
          spec.attempt_timeout_s = budget.attempt_timeout_s;
        } catch (const std::exception& e) {
          Refuse(spec, std::string("unusable solver options: ") + e.what());
          continue;
        }
        Start(spec, scenario->second);
      }
    }
  }

  void Remember(const Key& key) {
    seen.insert(key);
    seen_order.push_back(key);
    if (seen_order.size() > kSeenLimit) {
      seen.erase(seen_order.front());
      seen_order.pop_front();
    }
  }

  void Start(const TaskSpec& spec, std::shared_ptr<const Scenario> scenario) {
    const double attempt_timeout_s = spec.attempt_timeout_s;
    running = std::make_unique<Running>();
    running->spec = spec;
    running->scenario = std::move(scenario);
    attempt.Start(SteadyClock::now(), attempt_timeout_s);
    Running* r = running.get();
    const PoisonHook* poison = options.poison ? &*options.poison : nullptr;
    Event(logging::Level::kInfo, "task_started",
          "running " + spec.Name() + ", " + std::to_string(spec.n_starts) + " starts, deadline " +
              SecondsText(attempt_timeout_s),
          spec, {{"starts", static_cast<long long>(spec.n_starts)}, {"attempt_timeout_s", attempt_timeout_s}});
    r->thread = std::thread([this, r, poison] {
      if (options.hold && options.hold->before_search) options.hold->Hold(worker_id, r->spec, cancel);
      r->run = RunTask(*r->scenario, r->spec, cancel, poison, nullptr, [this, r](const std::vector<StartOutcome>&) {
        Event(logging::Level::kInfo, "second_pass",
              "no start of " + std::to_string(r->spec.n_starts) + " of " + r->spec.Name() +
                  " feasible from the Observation Point: running them again with the mating point free",
              r->spec, {{"starts", static_cast<long long>(r->spec.n_starts)}});
      });
      if (options.hold && !options.hold->before_search) options.hold->Hold(worker_id, r->spec, cancel);
      r->finished = true;
      try {
        solver_done.Trigger();
      } catch (const std::exception&) {
        // The loop also polls `finished` on its timeout.
      }
    });
    SendStatus(spingrasp_msg_WORKER_BUSY);
    next_heartbeat = Later(SteadyClock::now(), options.heartbeat_s);
  }

  // The result of the attempt that is now reporting (a refusal or a finished run), sent at once.
  void QueueResult(const TaskSpec& spec, TaskRun run) {
    auto m = std::make_unique<Pending>();
    m->key = Key{spec.table_id, spec.task_id, spec.attempt};
    m->name = spec.Name();
    std::string error = run.error;
    m->message = protocol::EncodeResult(spec, worker_id, run.starts, run.elapsed_s, &error);
    if (run.error.empty() && !error.empty()) Log(spec.Name() + ": " + error);
    pending = std::move(m);
    SendPending();
  }

  void SendPending() {
    if (!pending) return;
    const SteadyTime now = SteadyClock::now();
    try {
      result_writer.Write(*pending->message);
    } catch (const dds::DdsError& e) {
      Log("could not send the result of " + pending->name + " (will retry): " + e.what());
    }
    if (attempt.Sent(now)) Log("re-sent the result of " + pending->name + " (no acknowledgement yet)");
  }

  void HandleAcks() {
    for (;;) {
      auto samples = ack_reader.Take();
      if (samples.empty()) return;
      for (const auto& a : samples) {
        if (!pending || dds::GetString(a->worker_id) != worker_id) continue;
        if (Key{a->table_id, a->task_id, a->attempt} != pending->key) continue;
        Log("ack " + dds::ToString(a->outcome) + " table=" + std::to_string(a->table_id) + " task=" +
            std::to_string(a->task_id) + " attempt=" + std::to_string(a->attempt) + ": " +
            std::string(dds::GetString(a->message)));
        try {
          result_writer.Unregister(*pending->message);  // frees the instance (and its ~30 kB) everywhere
        } catch (const dds::DdsError&) {
        }
        pending.reset();
        attempt.Acknowledged();
        ++tasks_done;
        next_request = SteadyTime{};  // ask for the next task at once
      }
    }
  }

  // Collects a finished task from the solver thread.
  void CollectFinished() {
    if (!running || !running->finished) return;
    running->thread.join();
    std::unique_ptr<Running> r = std::move(running);
    const SolverOutcome outcome = attempt.SolverReturned(SteadyClock::now(), r->run.cancelled);
    if (outcome == SolverOutcome::kDiscarded) {
      // The coordinator has counted the attempt as timed out: what the thread brings back is not sent.
      Log("the solver thread of the abandoned " + r->spec.Name() +
          " returned within the grace period; its run is discarded and this process goes on");
      if (!attempt.stopping()) cancel = false;
      SendStatus(attempt.stopping() ? spingrasp_msg_WORKER_STOPPING : spingrasp_msg_WORKER_IDLE);
      return;
    }
    if (outcome == SolverOutcome::kCancelled) {
      Log("stopped " + r->spec.Name() + " after " + std::to_string(r->run.starts.size()) + " of " +
          std::to_string(r->spec.n_starts) + " starts (worker stopping); the coordinator will requeue it");
      return;
    }
    int feasible = 0;
    for (const auto& s : r->run.starts) feasible += s.feasible ? 1 : 0;
    if (r->run.error.empty()) {
      Event(logging::Level::kInfo, "task_finished",
            "finished " + r->spec.Name() + ": " + std::to_string(feasible) + "/" +
                std::to_string(r->run.starts.size()) + " feasible" +
                (r->run.second_pass ? " (with the mating point's second pass)" : "") + ", " +
                std::to_string(r->run.elapsed_s) + " s (cpu " + std::to_string(r->run.cpu_s) + " s)",
            r->spec,
            {{"feasible", static_cast<long long>(feasible)},
             {"starts", static_cast<long long>(r->run.starts.size())},
             {"second_pass", r->run.second_pass},
             {"elapsed_s", r->run.elapsed_s},
             {"cpu_s", r->run.cpu_s}});
    } else {
      Event(logging::Level::kWarning, "task_failed", "failed " + r->spec.Name() + ": " + r->run.error, r->spec,
            {{"reason", r->run.error}});
    }
    QueueResult(r->spec, std::move(r->run));
    SendStatus(attempt.stopping() ? spingrasp_msg_WORKER_STOPPING : spingrasp_msg_WORKER_IDLE);
  }

  // The attempt deadline (see service.h): abandons the attempt at its deadline, then re-executes the
  // process if the solver thread has not returned within the grace period.
  void CheckDeadline() {
    const SteadyTime now = SteadyClock::now();
    if (attempt.AbandonDue(now)) Abandon();
    if (attempt.StuckDue(now) && !running->finished) Stuck();
  }

  void Abandon() {
    Running& r = *running;
    cancel = true;  // a solver that is only slow stops before its next start
    // No result is sent: the coordinator has counted the attempt as timed out at its deadline.
    Event(logging::Level::kWarning, "attempt_abandoned",
          r.spec.Name() + " ran past its deadline of " + SecondsText(r.spec.attempt_timeout_s) +
              ": abandoned (the solver thread has " + SecondsText(options.abandon_grace_s) + " to return)",
          r.spec, {{"attempt_timeout_s", r.spec.attempt_timeout_s}});
  }

  // The solver thread did not return: this process cannot run another solve safely (service.h).
  [[noreturn]] void Stuck() {
    const std::string name = running->spec.Name();
    if (attempt.stopping() || options.argv.empty()) {
      Log("the solver thread of " + name + " is stuck; " +
          (attempt.stopping() ? std::string("exiting (stop requested)")
                              : "exiting for a supervisor to restart the worker"));
      Goodbye();
      std::cerr.flush();
      std::_Exit(attempt.stopping() ? kExitOk : kExitStuck);
    }
    Log("the solver thread of " + name + " is stuck: re-executing (same pid and worker id, restart " +
        std::to_string(options.restarts + 1) + ")");
    Goodbye();
    // Deleting the participant tells the peers at once that its endpoints are gone (rather than
    // at its lease expiry) and closes Cyclone's sockets. The stuck thread touches no DDS entity.
    participant.Reset();
    const std::string state = std::to_string(options.restarts + 1) + "," + std::to_string(tasks_done);
    setenv(kReexecVariable, state.c_str(), 1);
    CloseOnExecAbove2();
    sigset_t none;
    sigemptyset(&none);
    pthread_sigmask(SIG_SETMASK, &none, nullptr);  // the mask survives execv
    std::vector<char*> argv;
    for (std::string& a : options.argv) argv.push_back(a.data());
    argv.push_back(nullptr);
    std::cerr.flush();
    std::fflush(nullptr);
    execv("/proc/self/exe", argv.data());
    const int proc_errno = errno;
    execv(argv[0], argv.data());
    Log(std::string("could not re-execute (/proc/self/exe: ") + std::strerror(proc_errno) + "; " + argv[0] + ": " +
        std::strerror(errno) + "): exiting for a supervisor to restart the worker");
    std::cerr.flush();
    std::_Exit(kExitStuck);
  }

  void Goodbye() {
    try {
      spingrasp_msg_WorkerStatus s{};
      dds::SetString(s.worker_id, worker_id, "worker_id");
      status_writer.Dispose(s);
    } catch (const dds::DdsError& e) {
      Log(std::string("could not say goodbye: ") + e.what());
    }
  }

  WorkerOptions options;
  std::string worker_id;
  std::string host;

  dds::Participant participant;
  dds::Topic<spingrasp_msg_ScenarioAnnouncement> announcement_topic;
  dds::Topic<spingrasp_msg_WorkerStatus> status_topic;
  dds::Topic<spingrasp_msg_WorkRequest> request_topic;
  dds::Topic<spingrasp_msg_TaskAssignment> assignment_topic;
  dds::Topic<spingrasp_msg_TaskResult> result_topic;
  dds::Topic<spingrasp_msg_ResultAck> ack_topic;
  dds::Writer<spingrasp_msg_WorkerStatus> status_writer;
  dds::Writer<spingrasp_msg_WorkRequest> request_writer;
  dds::Writer<spingrasp_msg_TaskResult> result_writer;
  dds::Reader<spingrasp_msg_ScenarioAnnouncement> announcement_reader;
  dds::Reader<spingrasp_msg_TaskAssignment> assignment_reader;
  dds::Reader<spingrasp_msg_ResultAck> ack_reader;
  dds::ReadCondition announcement_ready, assignment_ready, ack_ready;
  dds::GuardCondition stop;
  dds::GuardCondition solver_done;
  dds::WaitSet waitset;

  std::map<std::string, std::shared_ptr<const Scenario>> scenarios;  // by content hash
  std::deque<std::string> scenario_order;                             // oldest first
  std::set<Key> seen;
  std::deque<Key> seen_order;
  std::set<Key> busy_logged;
  // The attempt's phase and timing; `running` holds its solver thread while it solves, `pending` its
  // result while it reports.
  AttemptLifecycle attempt;
  std::unique_ptr<Running> running;
  std::unique_ptr<Pending> pending;
  std::atomic<bool> cancel{false};
  std::uint64_t tasks_done = options.tasks_done;
  SteadyTime next_heartbeat{};
  SteadyTime next_request{};
  bool waiting_logged = false;
};

WorkerService::WorkerService(WorkerOptions options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("worker options: " + why);
  context_ = std::make_unique<Context>(std::move(options));
}

WorkerService::~WorkerService() = default;

const std::string& WorkerService::worker_id() const { return context_->worker_id; }

int WorkerService::Run() {
  Context& c = *context_;
  dds::ShutdownSignal signals(c.stop);
  c.Log(std::string("started: build ") + BuildVersion() + ", domain " + std::to_string(c.options.domain) +
        ", pid " + std::to_string(getpid()));
  if (c.options.restarts > 0) {
    c.Log("re-executed after a stuck attempt (restart " + std::to_string(c.options.restarts) + ", " +
          std::to_string(c.tasks_done) + " tasks acknowledged before)");
  }
  if (c.options.poison) c.Log("TEST HOOK ACTIVE: SPINGRASP_TEST_POISON_TASK " + c.options.poison->ToString());
  if (c.options.hold) {
    c.Log("TEST HOOK ACTIVE: SPINGRASP_TEST_HOLD_DIR " + c.options.hold->folder +
          (c.options.hold->before_search ? " (before the search)" : ""));
  }
  c.SendStatus(spingrasp_msg_WORKER_IDLE);
  c.next_heartbeat = Later(SteadyClock::now(), c.options.heartbeat_s);
  int signals_seen = 0;
  for (;;) {
    SteadyTime wake = std::min(c.next_heartbeat, c.attempt.NextEvent());
    if (c.attempt.accepting() && !c.scenarios.empty()) wake = std::min(wake, c.next_request);
    const double wait_s = std::clamp(SecondsUntil(wake), 0.0, 1.0);
    c.waitset.Wait(std::chrono::microseconds(static_cast<int64_t>(wait_s * 1e6)));

    if (c.stop.TakeTriggered()) {
      ++signals_seen;
      if (signals_seen >= 2) {
        c.Log("second stop signal: exiting now");
        c.Goodbye();
        std::_Exit(kExitOk);
      }
      c.attempt.Stop(SteadyClock::now());
      c.cancel = true;
      c.Log("stopping on signal " + std::to_string(signals.signal_number()) +
            (c.running ? " after the current start" : ""));
      c.SendStatus(spingrasp_msg_WORKER_STOPPING);
    }
    c.solver_done.TakeTriggered();
    c.HandleAnnouncements();
    c.HandleAcks();
    c.CollectFinished();
    c.CheckDeadline();
    c.HandleAssignments();

    const SteadyTime now = SteadyClock::now();
    if (c.attempt.SendDue(now)) c.SendPending();
    if (now >= c.next_heartbeat) {
      try {
        c.SendStatus(c.attempt.stopping() ? spingrasp_msg_WORKER_STOPPING
                                          : (c.running ? spingrasp_msg_WORKER_BUSY : spingrasp_msg_WORKER_IDLE));
      } catch (const dds::DdsError& e) {
        c.Log(std::string("heartbeat failed: ") + e.what());
      }
      c.next_heartbeat = Later(now, c.options.heartbeat_s);
    }
    if (c.attempt.accepting()) {
      if (c.options.max_tasks > 0 && c.tasks_done >= static_cast<std::uint64_t>(c.options.max_tasks)) {
        c.Log("done " + std::to_string(c.tasks_done) + " tasks (--max-tasks): exiting");
        break;
      }
      if (c.scenarios.empty()) {
        if (!c.waiting_logged) c.Log("waiting for a scenario announcement");
        c.waiting_logged = true;
      } else if (now >= c.next_request) {
        c.SendRequest();
        c.next_request = Later(now, c.options.request_s);
      }
    }
    if (c.attempt.stopping() && !c.attempt.solving()) {
      if (!c.pending) break;
      if (c.attempt.StopGraceOver(now)) {
        c.Log("no acknowledgement for " + c.pending->name + " before the stop deadline; exiting without it");
        break;
      }
    }
  }
  c.Goodbye();
  c.Log("stopped after " + std::to_string(c.tasks_done) + " acknowledged tasks");
  return kExitOk;
}

}  // namespace spingrasp::worker
