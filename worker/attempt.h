// The life of the worker's one attempt at a time, as a state machine on the steady clock with no
// DDS, thread or solver in it: which phase the attempt is in, when its deadline, its grace period
// and its result's re-sends fall due, and when a stopping worker stops waiting for its last
// acknowledgement. The steady clock because these are the worker's own intervals: a step of the wall
// clock (NTP, an operator) must neither fire a deadline early nor hold back a re-send. The service
// (service.cc) is its DDS shell: it tells the machine what happened and does what falls due.
#pragma once

#include <string_view>

#include "runtime/clock.h"

namespace spingrasp::worker {

enum class AttemptPhase {
  kIdle,       // no attempt: an assignment may be taken (unless stopping)
  kRunning,    // the solver thread runs it, within its deadline
  kAbandoned,  // past its deadline: its run will be discarded; the thread has the grace period to return
  kReporting,  // its result (or a refusal) goes out, re-sent with backoff, until it is acknowledged
};
std::string_view ToString(AttemptPhase phase);

struct AttemptTiming {
  // Past the deadline the coordinator sends: the coordinator (which sweeps deadlines once a second)
  // has counted the attempt as timed out by then, so the two sides agree on one reason.
  double deadline_margin_s = 2.0;
  double abandon_grace_s = 5.0;   // how long an abandoned solver thread may take to return
  double resend_initial_s = 1.0;  // first re-send of an unacknowledged result; doubles up to resend_max_s
  double resend_max_s = 8.0;
  double stop_grace_s = 10.0;  // how long a stopping worker waits for its last acknowledgement
  bool IsValid(std::string_view* why) const;
};

// What happened to an attempt whose solver thread returned.
enum class SolverOutcome {
  kReport,     // its result is to be sent (the machine is now reporting)
  kDiscarded,  // it had been abandoned: nothing is sent
  kCancelled,  // it stopped between starts because the worker is stopping: nothing is sent
};

// A caller's mistake (an event that its phase cannot have) throws std::logic_error naming both.
class AttemptLifecycle {
 public:
  using Time = runtime::SteadyTime;

  explicit AttemptLifecycle(AttemptTiming timing);

  AttemptPhase phase() const { return phase_; }
  bool stopping() const { return stopping_; }
  // Idle and not stopping: the worker asks for work and takes an assignment.
  bool accepting() const { return phase_ == AttemptPhase::kIdle && !stopping_; }
  // The solver thread is (or may still be) running.
  bool solving() const { return phase_ == AttemptPhase::kRunning || phase_ == AttemptPhase::kAbandoned; }

  // kIdle -> kRunning: the solver thread starts on an attempt with this deadline [s] from `now`.
  void Start(Time now, double attempt_timeout_s);
  // kIdle -> kReporting: an assignment refused without running it; its error result is due at once.
  void Refuse();
  // The solver thread returned (kRunning or kAbandoned). `cancelled`: it stopped on the cancel flag.
  SolverOutcome SolverReturned(Time now, bool cancelled);
  // kReporting -> kIdle: the coordinator acknowledged the result.
  void Acknowledged();
  // The worker is asked to stop: it takes no more work and waits stop_grace_s for its last ack.
  void Stop(Time now);

  // The deadline: at it a running attempt becomes abandoned (true once, at that moment).
  bool AbandonDue(Time now);
  // An abandoned attempt whose thread has not returned within the grace period: stuck.
  bool StuckDue(Time now) const;
  // A result (first send or re-send) is due.
  bool SendDue(Time now) const;
  // The result was written; returns true when it was a re-send (the backoff then doubles).
  bool Sent(Time now);
  // Stopping, and the wait for the last acknowledgement is over.
  bool StopGraceOver(Time now) const;

  // The earliest time at which one of the *Due queries above may change; a far time when none can.
  Time NextEvent() const;

 private:
  [[noreturn]] void Misuse(std::string_view event) const;

  AttemptTiming timing_;
  AttemptPhase phase_ = AttemptPhase::kIdle;
  bool stopping_ = false;
  Time deadline_{};       // kRunning: when the attempt is abandoned
  Time abandon_until_{};  // kAbandoned: when a thread that has not returned counts as stuck
  Time next_send_{};      // kReporting: when the result is (re-)sent
  bool sent_once_ = false;
  double backoff_s_ = 0.0;
  Time stop_deadline_{};  // stopping: when the wait for the last acknowledgement ends
};

}  // namespace spingrasp::worker
