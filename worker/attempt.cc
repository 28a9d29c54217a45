// The attempt state machine (attempt.h).
#include "worker/attempt.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace spingrasp::worker {
namespace {

bool Positive(double v) { return v > 0 && std::isfinite(v); }

}  // namespace

std::string_view ToString(AttemptPhase phase) {
  switch (phase) {
    case AttemptPhase::kIdle: return "idle";
    case AttemptPhase::kRunning: return "running";
    case AttemptPhase::kAbandoned: return "abandoned";
    case AttemptPhase::kReporting: return "reporting";
  }
  return "?";
}

bool AttemptTiming::IsValid(std::string_view* why) const {
  const auto fail = [&](std::string_view text) {
    if (why) *why = text;
    return false;
  };
  if (!(deadline_margin_s >= 0) || !std::isfinite(deadline_margin_s)) return fail("deadline_margin_s must be >= 0");
  if (!Positive(abandon_grace_s)) return fail("abandon_grace_s must be positive");
  if (!Positive(resend_initial_s) || !(resend_max_s >= resend_initial_s) || !std::isfinite(resend_max_s)) {
    return fail("resend periods must satisfy 0 < resend_initial_s <= resend_max_s");
  }
  if (!Positive(stop_grace_s)) return fail("stop_grace_s must be positive");
  return true;
}

AttemptLifecycle::AttemptLifecycle(AttemptTiming timing) : timing_(timing) {
  std::string_view why;
  if (!timing_.IsValid(&why)) throw std::invalid_argument("AttemptTiming: " + std::string(why));
}

void AttemptLifecycle::Misuse(std::string_view event) const {
  throw std::logic_error("AttemptLifecycle: " + std::string(event) + " while " + std::string(ToString(phase_)));
}

void AttemptLifecycle::Start(Time now, double attempt_timeout_s) {
  if (!accepting()) Misuse(stopping_ ? "Start (stopping)" : "Start");
  phase_ = AttemptPhase::kRunning;
  deadline_ = runtime::Later(now, attempt_timeout_s + timing_.deadline_margin_s);
}

void AttemptLifecycle::Refuse() {
  if (!accepting()) Misuse(stopping_ ? "Refuse (stopping)" : "Refuse");
  phase_ = AttemptPhase::kReporting;
  sent_once_ = false;
  backoff_s_ = timing_.resend_initial_s;
  next_send_ = Time{};  // at once: the clock's epoch has passed
}

SolverOutcome AttemptLifecycle::SolverReturned(Time now, bool cancelled) {
  if (phase_ == AttemptPhase::kAbandoned) {
    phase_ = AttemptPhase::kIdle;
    return SolverOutcome::kDiscarded;
  }
  if (phase_ != AttemptPhase::kRunning) Misuse("SolverReturned");
  if (cancelled) {
    phase_ = AttemptPhase::kIdle;
    return SolverOutcome::kCancelled;
  }
  phase_ = AttemptPhase::kReporting;
  sent_once_ = false;
  backoff_s_ = timing_.resend_initial_s;
  next_send_ = Time{};
  // A worker that was asked to stop during the solve waits for this result's acknowledgement.
  if (stopping_) stop_deadline_ = runtime::Later(now, timing_.stop_grace_s);
  return SolverOutcome::kReport;
}

void AttemptLifecycle::Acknowledged() {
  if (phase_ != AttemptPhase::kReporting) Misuse("Acknowledged");
  phase_ = AttemptPhase::kIdle;
}

void AttemptLifecycle::Stop(Time now) {
  stopping_ = true;
  stop_deadline_ = runtime::Later(now, timing_.stop_grace_s);
}

bool AttemptLifecycle::AbandonDue(Time now) {
  if (phase_ != AttemptPhase::kRunning || now < deadline_) return false;
  phase_ = AttemptPhase::kAbandoned;
  abandon_until_ = runtime::Later(now, timing_.abandon_grace_s);
  return true;
}

bool AttemptLifecycle::StuckDue(Time now) const { return phase_ == AttemptPhase::kAbandoned && now >= abandon_until_; }

bool AttemptLifecycle::SendDue(Time now) const { return phase_ == AttemptPhase::kReporting && now >= next_send_; }

bool AttemptLifecycle::Sent(Time now) {
  if (phase_ != AttemptPhase::kReporting) Misuse("Sent");
  const bool resend = sent_once_;
  if (resend) backoff_s_ = std::min(2.0 * backoff_s_, timing_.resend_max_s);
  sent_once_ = true;
  next_send_ = runtime::Later(now, backoff_s_);
  return resend;
}

bool AttemptLifecycle::StopGraceOver(Time now) const { return stopping_ && now >= stop_deadline_; }

AttemptLifecycle::Time AttemptLifecycle::NextEvent() const {
  Time next = Time::max();
  switch (phase_) {
    case AttemptPhase::kIdle: break;
    case AttemptPhase::kRunning: next = deadline_; break;
    case AttemptPhase::kAbandoned: next = abandon_until_; break;
    case AttemptPhase::kReporting: next = next_send_; break;
  }
  if (stopping_) next = std::min(next, stop_deadline_);
  return next;
}

}  // namespace spingrasp::worker
