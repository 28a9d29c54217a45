// Running one task: the assignment's typed options, RunStart per start, failures as values.
#include "worker/task_runner.h"

#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "protocol/solver_options.h"

namespace spingrasp::worker {
namespace {
double ThreadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}
}  // namespace

PoisonHook PoisonHook::Parse(const std::string& text) {
  PoisonHook hook;
  std::stringstream in(text);
  std::string item;
  std::vector<std::string> items;
  while (std::getline(in, item, ',')) items.push_back(item);
  if (items.size() != 4 && items.size() != 5) {
    throw std::invalid_argument("SPINGRASP_TEST_POISON_TASK: expected 'phi1,phi2,phi3,spin[,abort|throw|hang]', got '" + text + "'");
  }
  for (int i = 0; i < 4; ++i) {
    try {
      size_t used = 0;
      hook.key[i] = std::stod(items[i], &used);
      if (used != items[i].size() || !std::isfinite(hook.key[i])) throw std::invalid_argument("");
    } catch (const std::exception&) {
      throw std::invalid_argument("SPINGRASP_TEST_POISON_TASK: '" + items[i] + "' is not a finite number");
    }
  }
  if (items.size() == 5) {
    if (items[4] == "abort") {
      hook.mode = Mode::kAbort;
    } else if (items[4] == "throw") {
      hook.mode = Mode::kThrow;
    } else if (items[4] == "hang") {
      hook.mode = Mode::kHang;
    } else {
      throw std::invalid_argument("SPINGRASP_TEST_POISON_TASK: mode must be abort, throw or hang, got '" + items[4] + "'");
    }
  }
  return hook;
}

std::optional<PoisonHook> PoisonHook::FromEnvironment() {
  const char* value = std::getenv("SPINGRASP_TEST_POISON_TASK");
  if (value == nullptr || *value == '\0') return std::nullopt;
  return Parse(value);
}

bool PoisonHook::Matches(const TaskSpec& t) const {
  const double v[4] = {t.phi1_deg, t.phi2_deg, t.phi3_deg, t.spin_deg_s};
  for (int i = 0; i < 4; ++i) {
    if (std::abs(v[i] - key[i]) > 1e-9) return false;
  }
  return true;
}

std::string PoisonHook::ToString() const {
  std::ostringstream o;
  o << "(" << key[0] << ", " << key[1] << ", " << key[2] << ", " << key[3] << ") "
    << (mode == Mode::kAbort ? "abort" : mode == Mode::kThrow ? "throw" : "hang");
  return o.str();
}

std::optional<HoldHook> HoldHook::FromEnvironment() {
  const char* value = std::getenv("SPINGRASP_TEST_HOLD_DIR");
  if (value == nullptr || *value == '\0') return std::nullopt;
  struct stat st {};
  if (stat(value, &st) != 0 || !S_ISDIR(st.st_mode) || access(value, W_OK) != 0) {
    throw std::invalid_argument(std::string("SPINGRASP_TEST_HOLD_DIR: '") + value + "' is not a writable folder");
  }
  const char* at = std::getenv("SPINGRASP_TEST_HOLD_AT");
  const std::string point = at != nullptr ? at : "";
  if (!point.empty() && point != "before-search" && point != "after-search") {
    throw std::invalid_argument("SPINGRASP_TEST_HOLD_AT: '" + point + "' is neither before-search nor after-search");
  }
  return HoldHook{value, point == "before-search"};
}

std::string HoldHook::AttemptName(const std::string& worker_id, const TaskSpec& task) {
  return worker_id + "." + std::to_string(task.task_id) + "." + std::to_string(task.attempt);
}

void HoldHook::Hold(const std::string& worker_id, const TaskSpec& task, const std::atomic<bool>& stop) const {
  const std::string base = folder + "/" + AttemptName(worker_id, task);
  {
    // Written under a temporary name and renamed, so that a reader never sees a half-written file.
    std::ofstream(base + ".held.tmp") << task.Name() << "\n";
    std::rename((base + ".held.tmp").c_str(), (base + ".held").c_str());
  }
  const auto exists = [](const std::string& path) {
    struct stat st {};
    return stat(path.c_str(), &st) == 0;
  };
  while (!stop.load() && !exists(base + ".release") && !exists(folder + "/open")) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

TaskRun RunTask(const Scenario& scenario, const TaskSpec& task, const std::atomic<bool>& cancel,
                const PoisonHook* poison, const std::function<void(const StartOutcome&)>& on_start,
                const std::function<void(const std::vector<StartOutcome>&)>& on_second_pass) {
  const auto begin = std::chrono::steady_clock::now();
  const double cpu_begin = ThreadCpuSeconds();
  TaskRun run;
  try {
    const SearchOptions options = protocol::MakeSearchOptions(task.n_starts, task.seed, task.options);
    const GraspTask grasp = GraspTask::FromDegrees(task.phi1_deg, task.phi2_deg, task.phi3_deg, task.spin_deg_s);
    if (poison != nullptr && poison->Matches(task)) {
      if (poison->mode == PoisonHook::Mode::kAbort) std::abort();
      if (poison->mode == PoisonHook::Mode::kHang) {
        // Deliberately deaf to `cancel`: a solver stuck inside one solve never looks at it either.
        for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));
      }
      throw std::runtime_error("test hook SPINGRASP_TEST_POISON_TASK: this grid point always fails");
    }
    SearchHooks hooks;
    hooks.on_start = on_start;
    hooks.on_second_pass = on_second_pass;
    hooks.stop = [&cancel] { return cancel.load(); };
    SearchResult result = RunSearch(scenario, grasp, options, hooks);
    run.starts = std::move(result.starts);
    run.second_pass = result.second_pass;
    run.cancelled = result.stopped;
  } catch (const std::exception& e) {
    run.starts.clear();
    run.error = std::string("task failed: ") + e.what();
  } catch (...) {
    run.starts.clear();
    run.error = "task failed: an exception that is not a std::exception";
  }
  run.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  run.cpu_s = ThreadCpuSeconds() - cpu_begin;
  return run;
}

}  // namespace spingrasp::worker
