// Process-parallel search (see parallel_search.h).
#include "services/cli/parallel_search.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "planner/search/search_json.h"

namespace spingrasp {

namespace {

// One pass's starts (draws [first_start, first_start + starts) with the pass's options) in `jobs`
// forked processes, merged in start-index order; progress as they come back.
std::vector<StartOutcome> RunPassInProcesses(const Scenario& scenario, const GraspTask& task, const SearchOptions& pass,
                                             int jobs, const std::function<void(const StartOutcome&)>& progress) {
  jobs = std::min(jobs, pass.starts);
  std::vector<pid_t> children;
  std::vector<FILE*> pipes;
  for (int k = 0; k < jobs; ++k) {
    int fd[2];
    if (pipe(fd) != 0) throw std::runtime_error("pipe() failed");
    const pid_t pid = fork();
    if (pid < 0) throw std::runtime_error("fork() failed");
    if (pid == 0) {
      close(fd[0]);
      FILE* out = fdopen(fd[1], "w");
      int code = 0;
      try {
        for (int i = pass.first_start + k; i < pass.first_start + pass.starts; i += jobs) {
          const std::string line = ToJson(RunStart(scenario, task, i, pass)).dump() + "\n";
          fputs(line.c_str(), out);
          fflush(out);
        }
      } catch (const std::exception& e) {
        fprintf(stderr, "search worker %d: %s\n", k, e.what());
        code = 1;
      }
      fclose(out);
      _exit(code);
    }
    close(fd[1]);
    children.push_back(pid);
    pipes.push_back(fdopen(fd[0], "r"));
  }
  std::vector<StartOutcome> starts;
  // Read the pipes round-robin by line so that progress shows as starts finish.
  std::vector<bool> open(jobs, true);
  int remaining = jobs;
  char* buf = nullptr;
  size_t cap = 0;
  while (remaining > 0) {
    for (int k = 0; k < jobs; ++k) {
      if (!open[k]) continue;
      if (getline(&buf, &cap, pipes[k]) < 0) {
        open[k] = false;
        --remaining;
        continue;
      }
      starts.push_back(StartOutcomeFromJson(nlohmann::json::parse(buf)));
      if (progress) progress(starts.back());
    }
  }
  free(buf);
  bool failed = false;
  for (int k = 0; k < jobs; ++k) {
    fclose(pipes[k]);
    int status = 0;
    waitpid(children[k], &status, 0);
    failed |= !(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  }
  if (failed || static_cast<int>(starts.size()) != pass.starts)
    throw std::runtime_error("a search worker process failed; " + std::to_string(starts.size()) + " of " +
                             std::to_string(pass.starts) + " starts came back");
  std::sort(starts.begin(), starts.end(),
            [](const StartOutcome& a, const StartOutcome& b) { return a.start_index < b.start_index; });
  return starts;
}

}  // namespace

SearchResult RunSearchInProcesses(const Scenario& scenario, const GraspTask& task, const SearchOptions& options,
                                  int jobs, const std::function<void(const StartOutcome&)>& progress,
                                  const std::function<void()>& on_second_pass) {
  SearchHooks hooks;
  hooks.on_start = progress;
  if (on_second_pass) hooks.on_second_pass = [&](const std::vector<StartOutcome>&) { on_second_pass(); };
  if (jobs <= 1) return RunSearch(scenario, task, options, hooks);
  return RunSearchPasses(
      task, options,
      [&](const SearchOptions& pass) { return RunPassInProcesses(scenario, task, pass, jobs, progress); }, hooks);
}

}  // namespace spingrasp
