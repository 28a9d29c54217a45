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

SearchResult RunSearchInProcesses(const Scenario& scenario, const GraspTask& task, const SearchOptions& options,
                                  int jobs, const std::function<void(const StartOutcome&)>& progress) {
  if (jobs <= 1) return RunSearch(scenario, task, options, progress);
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("SearchOptions: " + why);
  const auto t_begin = std::chrono::steady_clock::now();
  jobs = std::min(jobs, options.starts);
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
        for (int i = options.first_start + k; i < options.first_start + options.starts; i += jobs) {
          const std::string line = ToJson(RunStart(scenario, task, i, options)).dump() + "\n";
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
  SearchResult result;
  result.task = task;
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
      result.starts.push_back(StartOutcomeFromJson(nlohmann::json::parse(buf)));
      if (progress) progress(result.starts.back());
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
  if (failed || static_cast<int>(result.starts.size()) != options.starts)
    throw std::runtime_error("a search worker process failed; " + std::to_string(result.starts.size()) + " of " +
                             std::to_string(options.starts) + " starts came back");
  std::sort(result.starts.begin(), result.starts.end(),
            [](const StartOutcome& a, const StartOutcome& b) { return a.start_index < b.start_index; });
  result.Summarise();
  result.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_begin).count();
  return result;
}

}  // namespace spingrasp
