// Task dispatch over storage: leases, renewals, sweeps and result verdicts.
#include "coordinator/dispatcher.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <tuple>
#include <utility>

namespace spingrasp::coordinator {

namespace {
std::string TaskName(std::int64_t task_id, int attempt) {
  return "task " + std::to_string(task_id) + " attempt " + std::to_string(attempt);
}
}  // namespace

bool DispatchOptions::IsValid(std::string* why) const {
  if (max_attempts < 1) {
    if (why) *why = "max_attempts must be >= 1, got " + std::to_string(max_attempts);
    return false;
  }
  if (!(lease_s > 0.0) || !std::isfinite(lease_s)) {
    if (why) *why = "lease_s must be positive and finite, got " + std::to_string(lease_s);
    return false;
  }
  if (attempt_timeout_s && (!(*attempt_timeout_s > 0.0) || !std::isfinite(*attempt_timeout_s))) {
    if (why) *why = "attempt_timeout_s must be positive and finite, got " + std::to_string(*attempt_timeout_s);
    return false;
  }
  return true;
}

const char* ToString(Verdict verdict) {
  switch (verdict) {
    case Verdict::kCommitted: return "committed";
    case Verdict::kResent: return "re-sent";
    case Verdict::kDuplicate: return "duplicate";
    case Verdict::kFailureRecorded: return "failure-recorded";
    case Verdict::kRejected: return "rejected";
  }
  return "unknown";
}

Dispatcher::Dispatcher(storage::Database& db, storage::TableInfo table, DispatchOptions options,
                       std::string build_version)
    : db_(db), table_(std::move(table)), options_(options), build_version_(std::move(build_version)) {
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument("DispatchOptions: " + why);
  if (build_version_.empty()) throw std::invalid_argument("Dispatcher: build_version is empty");
  // Only a previous coordinator can have left leases behind: this instance has handed out none yet.
  for (const storage::TaskRecord& task : db_.TasksInState(table_.table_id, storage::TaskState::kLeased)) {
    if (task.worker) inherited_[task.point.task_id] = Inherited{task.attempts, *task.worker};
  }
}

int Dispatcher::AttemptLimit(std::int64_t task_id) const {
  const auto it = not_counted_.find(task_id);
  return options_.max_attempts + (it == not_counted_.end() ? 0 : it->second);
}

void Dispatcher::FailAgainstOwnLimit(std::int64_t task_id, int attempt, const std::string& worker,
                                     const std::string& reason, storage::LeaseSweep& sweep) {
  const storage::AttemptOutcome outcome =
      db_.FailAttempt(table_.table_id, task_id, worker, attempt, reason, AttemptLimit(task_id));
  if (outcome == storage::AttemptOutcome::kNotHeld) return;
  auto& list = outcome == storage::AttemptOutcome::kFailed ? sweep.failed : sweep.requeued;
  list.push_back(storage::TaskRef{table_.table_id, task_id, attempt, worker});
}

storage::LeaseSweep Dispatcher::SweepOwnLimits(double now) {
  storage::LeaseSweep sweep;
  std::vector<std::int64_t> ids;
  for (const auto& [id, inherited] : inherited_) ids.push_back(id);
  for (const auto& [id, n] : not_counted_) {
    if (!inherited_.count(id)) ids.push_back(id);
  }
  for (const std::int64_t id : ids) {
    const auto task = db_.Task(table_.table_id, id);
    const auto inherited = inherited_.find(id);
    const bool still_inherited = inherited != inherited_.end() && task && task->state == storage::TaskState::kLeased &&
                                 task->attempts == inherited->second.attempt && task->worker == inherited->second.worker;
    // Committed, swept by a lost worker, or renewed by its worker: no longer the previous coordinator's.
    if (inherited != inherited_.end() && !still_inherited) inherited_.erase(inherited);
    // Done or failed for good: no attempt of it is judged any more.
    if (!task || task->state == storage::TaskState::kDone || task->state == storage::TaskState::kFailed) {
      not_counted_.erase(id);
    }
    if (!task || task->state != storage::TaskState::kLeased || !task->worker || !task->lease_deadline ||
        *task->lease_deadline > now) {
      continue;
    }
    std::string reason = "lease expired";
    if (still_inherited) {
      inherited_.erase(id);
      ++not_counted_[id];
      not_counted_since_.push_back(storage::TaskRef{table_.table_id, id, task->attempts, *task->worker});
      reason = "lease of a previous coordinator expired unreported";
    }
    FailAgainstOwnLimit(id, task->attempts, *task->worker, reason, sweep);
  }
  return sweep;
}

std::vector<storage::TaskRef> Dispatcher::TakeNotCounted() {
  std::vector<storage::TaskRef> out;
  out.swap(not_counted_since_);
  return out;
}

WorkDecision Dispatcher::OnWorkRequest(const std::string& worker, const std::string& build_version,
                                       const std::vector<std::string>& scenario_hashes, double now) {
  WorkDecision decision;
  if (build_version != build_version_) {
    decision.reason = "worker build '" + build_version + "' differs from the coordinator's '" + build_version_ + "'";
    return decision;
  }
  if (std::find(scenario_hashes.begin(), scenario_hashes.end(), table_.spec.scenario_hash) == scenario_hashes.end()) {
    decision.reason = "worker does not hold scenario " + table_.spec.scenario_hash + " (yet)";
    return decision;
  }
  // A worker asking for work while holding a lease did not get (or lost) its assignment: the
  // topic is volatile, so an assignment written before the worker's reader matched is gone.
  if (auto it = held_.find(worker); it != held_.end()) {
    Held& held = it->second;
    const double deadline = now + options_.lease_s;
    if (db_.RenewLease(table_.table_id, held.lease.point.task_id, worker, held.lease.attempt, deadline)) {
      held.lease.lease_deadline = deadline;
      held.renewed_at = now;
      decision.lease = held.lease;
      decision.resend = true;
      return decision;
    }
    held_.erase(it);
  }
  decision.lease = db_.LeaseNextPending(table_.table_id, worker, now + options_.lease_s, now);
  if (!decision.lease) {
    decision.reason = "no pending task";
    return decision;
  }
  held_[worker] = Held{*decision.lease, now};
  return decision;
}

bool Dispatcher::OnHeartbeat(const std::string& worker, std::int64_t table_id, std::int64_t task_id, int attempt,
                             double now) {
  if (table_id != table_.table_id) return false;
  auto it = held_.find(worker);
  if (it != held_.end() && it->second.lease.point.task_id == task_id && it->second.lease.attempt == attempt &&
      now - it->second.renewed_at < 0.5 * options_.lease_s) {
    return true;  // renewed recently enough: spare the database a write
  }
  const double deadline = now + options_.lease_s;
  if (!db_.RenewLease(table_id, task_id, worker, attempt, deadline)) return false;
  // Its worker reported it: adopted, and from now on lost only as this instance sees it lost.
  if (auto in = inherited_.find(task_id); in != inherited_.end() && in->second.attempt == attempt) inherited_.erase(in);
  if (it != held_.end() && it->second.lease.point.task_id == task_id && it->second.lease.attempt == attempt) {
    it->second.lease.lease_deadline = deadline;
    it->second.renewed_at = now;
  }
  // A lease this instance did not hand out (a previous coordinator's, kept at startup by
  // KeepLeasedOnStartup) is renewed all the same: the restarted coordinator adopts the running task.
  return true;
}

namespace {
// Appends `more` to `sweep`, each list kept sorted by (table_id, task_id) as storage gives them.
void Merge(storage::LeaseSweep& sweep, const storage::LeaseSweep& more) {
  const auto by_task = [](const storage::TaskRef& a, const storage::TaskRef& b) {
    return std::tie(a.table_id, a.task_id) < std::tie(b.table_id, b.task_id);
  };
  for (auto [to, from] : {std::pair{&sweep.requeued, &more.requeued}, std::pair{&sweep.failed, &more.failed}}) {
    to->insert(to->end(), from->begin(), from->end());
    std::sort(to->begin(), to->end(), by_task);
  }
}
}  // namespace

storage::LeaseSweep Dispatcher::OnWorkerLost(const std::string& worker) {
  storage::LeaseSweep own;
  if (auto it = held_.find(worker); it != held_.end() && not_counted_.count(it->second.lease.point.task_id)) {
    FailAgainstOwnLimit(it->second.lease.point.task_id, it->second.lease.attempt, worker, "worker lost", own);
  }
  storage::LeaseSweep sweep = db_.ReleaseWorkerTasks(worker, options_.max_attempts);
  Merge(sweep, own);
  held_.erase(worker);
  Forget(sweep);
  return sweep;
}

storage::LeaseSweep Dispatcher::OnWorkerStopping(const std::string& worker) {
  storage::LeaseSweep sweep;
  for (const storage::TaskRecord& task : db_.TasksInState(table_.table_id, storage::TaskState::kLeased)) {
    if (task.worker != worker) continue;
    ++not_counted_[task.point.task_id];
    FailAgainstOwnLimit(task.point.task_id, task.attempts, worker, "given back by its stopping worker", sweep);
  }
  held_.erase(worker);
  return sweep;
}

storage::LeaseSweep Dispatcher::Tick(double now) {
  const storage::LeaseSweep own = SweepOwnLimits(now);
  storage::LeaseSweep sweep = db_.ExpireLeases(table_.table_id, now, options_.max_attempts);
  Merge(sweep, own);
  Forget(sweep);
  return sweep;
}

std::vector<TimedOutAttempt> Dispatcher::ExpireDeadlines(double now) {
  std::vector<TimedOutAttempt> timed_out;
  if (!options_.attempt_timeout_s) return timed_out;
  const double timeout = *options_.attempt_timeout_s;
  for (const storage::TaskRecord& task : db_.TasksInState(table_.table_id, storage::TaskState::kLeased)) {
    if (!task.started_at || !task.worker || now - *task.started_at < timeout) continue;
    TimedOutAttempt t;
    t.task_id = task.point.task_id;
    t.attempt = task.attempts;
    t.worker = *task.worker;
    t.ran_s = now - *task.started_at;
    std::ostringstream reason;
    reason.setf(std::ios::fixed);
    reason.precision(1);
    reason << "timed out: attempt " << t.attempt << " on " << t.worker << " ran " << t.ran_s
           << " s, past its deadline of " << timeout << " s";
    t.reason = reason.str();
    // Conditional on the worker still holding this attempt: a result or a sweep that came in
    // between wins, and then nothing is counted twice.
    t.outcome = db_.FailAttempt(table_.table_id, t.task_id, t.worker, t.attempt, t.reason, AttemptLimit(t.task_id));
    if (t.outcome == storage::AttemptOutcome::kNotHeld) continue;
    ForgetIfHeld(t.worker, t.task_id, t.attempt);
    timed_out.push_back(std::move(t));
  }
  return timed_out;
}

void Dispatcher::Forget(const storage::LeaseSweep& sweep) {
  for (const auto* list : {&sweep.requeued, &sweep.failed}) {
    for (const storage::TaskRef& ref : *list) {
      if (ref.table_id == table_.table_id) ForgetIfHeld(ref.worker, ref.task_id, ref.attempts);
    }
  }
}

void Dispatcher::ForgetIfHeld(const std::string& worker, std::int64_t task_id, int attempt) {
  auto it = held_.find(worker);
  if (it != held_.end() && it->second.lease.point.task_id == task_id && it->second.lease.attempt == attempt) {
    held_.erase(it);
  }
}

ResultDecision Dispatcher::RecordFailure(const std::string& worker, std::int64_t task_id, int attempt,
                                         const std::string& reason, bool rejected) {
  const storage::AttemptOutcome outcome =
      db_.FailAttempt(table_.table_id, task_id, worker, attempt, reason, AttemptLimit(task_id));
  ForgetIfHeld(worker, task_id, attempt);
  ResultDecision d;
  d.verdict = rejected ? Verdict::kRejected : Verdict::kFailureRecorded;
  switch (outcome) {
    case storage::AttemptOutcome::kRequeued:
      d.message = reason + "; " + TaskName(task_id, attempt) + " counted as failed, task requeued";
      break;
    case storage::AttemptOutcome::kFailed:
      d.message = reason + "; " + TaskName(task_id, attempt) + " was the last allowed attempt (max " +
                  std::to_string(AttemptLimit(task_id)) + "): task failed";
      break;
    case storage::AttemptOutcome::kNotHeld:
      d.verdict = Verdict::kRejected;
      d.message = reason + "; " + worker + " does not hold " + TaskName(task_id, attempt) + ", nothing recorded";
      break;
  }
  return d;
}

ResultDecision Dispatcher::OnMalformedResult(std::int64_t table_id, std::int64_t task_id, int attempt,
                                             const std::string& worker, const std::string& problem) {
  if (table_id != table_.table_id || worker.empty() || attempt < 1 || task_id < 0) {
    return {Verdict::kRejected, "malformed result: " + problem + "; nothing recorded"};
  }
  return RecordFailure(worker, task_id, attempt, "malformed result from " + worker + ": " + problem, true);
}

ResultDecision Dispatcher::OnResult(const ResultSubmission& r, double now) {
  if (r.table_id != table_.table_id) {
    return {Verdict::kRejected, "table " + std::to_string(r.table_id) + " is not served here (this coordinator serves table " +
                                    std::to_string(table_.table_id) + " '" + table_.spec.name + "')"};
  }
  if (r.build_version != build_version_) {
    return RecordFailure(r.worker, r.task_id, r.attempt,
                         "result from build '" + r.build_version + "', the coordinator's is '" + build_version_ + "'", true);
  }
  if (r.scenario_hash != table_.spec.scenario_hash) {
    return RecordFailure(r.worker, r.task_id, r.attempt,
                         "result for scenario " + r.scenario_hash + ", the table's is " + table_.spec.scenario_hash, true);
  }
  if (!r.error.empty()) {
    return RecordFailure(r.worker, r.task_id, r.attempt, "worker " + r.worker + " reported: " + r.error, false);
  }
  // A re-send of the result that was committed (its ack was lost, or the coordinator restarted
  // after committing): acknowledge again without counting a duplicate execution.
  if (const auto task = db_.Task(table_.table_id, r.task_id);
      task && task->state == storage::TaskState::kDone && task->result_attempt == r.attempt) {
    ForgetIfHeld(r.worker, r.task_id, r.attempt);
    ++resends_;
    return {Verdict::kResent, TaskName(r.task_id, r.attempt) + " was already committed (re-sent result)"};
  }
  storage::CommitOutcome outcome;
  try {
    outcome = db_.CommitResult(table_.table_id, r.task_id, r.worker, r.attempt, r.rows, {now, r.elapsed_s});
  } catch (const std::invalid_argument& e) {
    return RecordFailure(r.worker, r.task_id, r.attempt, std::string("invalid result: ") + e.what(), true);
  }
  ForgetIfHeld(r.worker, r.task_id, r.attempt);
  switch (outcome) {
    case storage::CommitOutcome::kCommitted:
      ++commits_;
      return {Verdict::kCommitted, TaskName(r.task_id, r.attempt) + " committed (" + std::to_string(r.rows.size()) +
                                       " starts, from " + r.worker + ")"};
    case storage::CommitOutcome::kDuplicate:
      ++duplicates_;
      return {Verdict::kDuplicate,
              TaskName(r.task_id, r.attempt) + " from " + r.worker + " is a duplicate: the task was already done"};
    case storage::CommitOutcome::kUnknownTask:
      return {Verdict::kRejected, "no task " + std::to_string(r.task_id) + " in table " + std::to_string(r.table_id)};
    case storage::CommitOutcome::kUnknownAttempt:
      return {Verdict::kRejected, TaskName(r.task_id, r.attempt) + " was never handed out"};
  }
  return {Verdict::kRejected, "unexpected commit outcome"};
}

bool Dispatcher::Finished() {
  const storage::TableProgress p = Progress();
  return p.pending == 0 && p.leased == 0;
}

}  // namespace spingrasp::coordinator
