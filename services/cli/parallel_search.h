// Running the starts of a search in N forked processes: Ipopt 3.11 with MUMPS is not thread-safe,
// so parallelism comes from processes. Each child runs starts i with i % N == k and streams one JSON
// line per start through a pipe; the parent merges them in start order. The result is identical to a
// serial run because every start is seeded independently.
#pragma once

#include <functional>

#include "planner/search/global_search.h"

namespace spingrasp {

SearchResult RunSearchInProcesses(const Scenario& scenario, const GraspTask& task, const SearchOptions& options,
                                  int jobs, const std::function<void(const StartOutcome&)>& progress);

}  // namespace spingrasp
