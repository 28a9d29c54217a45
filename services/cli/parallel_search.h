// Running the starts of a search in N forked processes: Ipopt 3.11 with MUMPS is not thread-safe,
// so parallelism comes from processes. Each child runs starts i with i % N == k and streams one JSON
// line per start through a pipe; the parent merges them in start order. The result is identical to a
// serial run because every start is seeded independently. With the mating-point fallback each pass
// is spread over the processes in turn (RunSearchPasses decides whether the second one runs).
#pragma once

#include <functional>

#include "planner/search/global_search.h"

namespace spingrasp {

// on_second_pass: called when the fallback's second pass begins.
SearchResult RunSearchInProcesses(const Scenario& scenario, const GraspTask& task, const SearchOptions& options,
                                  int jobs, const std::function<void(const StartOutcome&)>& progress,
                                  const std::function<void()>& on_second_pass = nullptr);

}  // namespace spingrasp
