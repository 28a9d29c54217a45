// The attempt state machine (worker/attempt.h) on made-up steady-clock times: every phase change,
// when each interval falls due (deadline, grace period, re-sends with backoff, stop grace), and
// events that a phase cannot have are refused.
#include "worker/attempt.h"

#include <gtest/gtest.h>

#include <chrono>
#include <stdexcept>

namespace spingrasp::worker {
namespace {

using Time = AttemptLifecycle::Time;

// A fixed origin far from the clock's epoch, so that no time below is "at once" by accident.
const Time kT0 = Time{} + std::chrono::hours(1000);

Time At(double seconds) {
  return kT0 + std::chrono::duration_cast<runtime::SteadyClock::duration>(std::chrono::duration<double>(seconds));
}

AttemptTiming Timing() {
  AttemptTiming t;
  t.deadline_margin_s = 2.0;
  t.abandon_grace_s = 5.0;
  t.resend_initial_s = 1.0;
  t.resend_max_s = 3.0;
  t.stop_grace_s = 10.0;
  return t;
}

TEST(AttemptLifecycle, AFinishedRunIsReportedUntilAcknowledged) {
  AttemptLifecycle a(Timing());
  EXPECT_EQ(a.phase(), AttemptPhase::kIdle);
  EXPECT_TRUE(a.accepting());
  EXPECT_EQ(a.NextEvent(), Time::max());  // nothing can fall due
  a.Start(At(0), 100.0);
  EXPECT_EQ(a.phase(), AttemptPhase::kRunning);
  EXPECT_FALSE(a.accepting());
  EXPECT_TRUE(a.solving());
  EXPECT_EQ(a.NextEvent(), At(102));  // the deadline plus the margin
  EXPECT_FALSE(a.AbandonDue(At(50)));
  EXPECT_EQ(a.SolverReturned(At(50), false), SolverOutcome::kReport);
  EXPECT_EQ(a.phase(), AttemptPhase::kReporting);
  EXPECT_FALSE(a.solving());
  EXPECT_TRUE(a.SendDue(At(50)));  // at once
  EXPECT_FALSE(a.Sent(At(50)));    // the first send is not a re-send
  EXPECT_FALSE(a.SendDue(At(50.5)));
  a.Acknowledged();
  EXPECT_EQ(a.phase(), AttemptPhase::kIdle);
  EXPECT_TRUE(a.accepting());
}

TEST(AttemptLifecycle, ReSendsBackOffUpToTheirLimit) {
  AttemptLifecycle a(Timing());
  a.Refuse();  // a refused assignment reports its error result like a run
  ASSERT_EQ(a.phase(), AttemptPhase::kReporting);
  ASSERT_TRUE(a.SendDue(At(0)));
  EXPECT_FALSE(a.Sent(At(0)));
  // Waits 1, then 2, then 3 (the limit) seconds between sends.
  const double expected_gaps[] = {1.0, 2.0, 3.0, 3.0};
  double t = 0.0;
  for (const double gap : expected_gaps) {
    EXPECT_EQ(a.NextEvent(), At(t + gap));
    EXPECT_FALSE(a.SendDue(At(t + gap - 0.001)));
    ASSERT_TRUE(a.SendDue(At(t + gap)));
    t += gap;
    EXPECT_TRUE(a.Sent(At(t)));  // a re-send
  }
}

TEST(AttemptLifecycle, PastItsDeadlineAnAttemptIsAbandonedThenStuck) {
  AttemptLifecycle a(Timing());
  a.Start(At(0), 10.0);
  EXPECT_FALSE(a.AbandonDue(At(11.999)));
  EXPECT_TRUE(a.AbandonDue(At(12)));
  EXPECT_FALSE(a.AbandonDue(At(12)));  // once
  EXPECT_EQ(a.phase(), AttemptPhase::kAbandoned);
  EXPECT_TRUE(a.solving());
  EXPECT_FALSE(a.accepting());
  EXPECT_EQ(a.NextEvent(), At(17));  // the grace period from the abandonment
  EXPECT_FALSE(a.StuckDue(At(16.999)));
  EXPECT_TRUE(a.StuckDue(At(17)));
}

TEST(AttemptLifecycle, AnAbandonedRunThatReturnsIsDiscarded) {
  AttemptLifecycle a(Timing());
  a.Start(At(0), 10.0);
  ASSERT_TRUE(a.AbandonDue(At(20)));
  EXPECT_EQ(a.SolverReturned(At(21), false), SolverOutcome::kDiscarded);
  EXPECT_EQ(a.phase(), AttemptPhase::kIdle);
  EXPECT_FALSE(a.StuckDue(At(100)));
  EXPECT_TRUE(a.accepting());
}

TEST(AttemptLifecycle, StoppingTakesNoWorkAndWaitsForTheLastAcknowledgement) {
  AttemptLifecycle a(Timing());
  a.Start(At(0), 100.0);
  a.Stop(At(5));
  EXPECT_TRUE(a.stopping());
  EXPECT_FALSE(a.accepting());
  // A run stopped between starts by the cancel flag sends nothing.
  AttemptLifecycle cancelled(Timing());
  cancelled.Start(At(0), 100.0);
  cancelled.Stop(At(5));
  EXPECT_EQ(cancelled.SolverReturned(At(6), true), SolverOutcome::kCancelled);
  EXPECT_EQ(cancelled.phase(), AttemptPhase::kIdle);
  EXPECT_FALSE(cancelled.accepting());
  EXPECT_THROW(cancelled.Start(At(7), 100.0), std::logic_error);
  // A run that finishes while stopping is reported, and its acknowledgement awaited for the stop
  // grace from its end, not from the stop request.
  EXPECT_EQ(a.SolverReturned(At(30), false), SolverOutcome::kReport);
  EXPECT_FALSE(a.StopGraceOver(At(39.999)));
  EXPECT_TRUE(a.StopGraceOver(At(40)));
  EXPECT_TRUE(a.SendDue(At(30)));  // the result, due at once, comes first
  EXPECT_LE(a.NextEvent(), At(30));
}

TEST(AttemptLifecycle, EventsThatThePhaseCannotHaveAreRefused) {
  AttemptLifecycle a(Timing());
  EXPECT_THROW(a.SolverReturned(At(0), false), std::logic_error);
  EXPECT_THROW(a.Acknowledged(), std::logic_error);
  EXPECT_THROW(a.Sent(At(0)), std::logic_error);
  a.Start(At(0), 10.0);
  EXPECT_THROW(a.Start(At(1), 10.0), std::logic_error);
  EXPECT_THROW(a.Refuse(), std::logic_error);
  EXPECT_THROW(a.Acknowledged(), std::logic_error);
  AttemptTiming bad = Timing();
  bad.resend_max_s = 0.5;  // below the first re-send
  EXPECT_THROW(AttemptLifecycle{bad}, std::invalid_argument);
}

}  // namespace
}  // namespace spingrasp::worker
