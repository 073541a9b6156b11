// Worker processes for independent tasks (campaign cases, map cells): fork()ed from the caller
// before any MuJoCo state exists in it, each worker takes the next task from a shared counter,
// runs it, and reports one line to the parent through a pipe. A worker dies with its parent
// (PR_SET_PDEATHSIG), so a killed campaign leaves no process behind; what a task writes must
// be written atomically by the task itself. Configuration-time machinery (POSIX, Linux).
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace exorehab::campaign {

/// How a pool run ended.
struct PoolRun {
  bool interrupted = false;  ///< SIGINT or SIGTERM arrived: workers stopped, tasks left undone
  int signal = 0;            ///< that signal
  std::vector<std::string> failures;  ///< workers that died abnormally, with their last task
  double cpu_time = 0.0;              ///< user + system time of the workers [s]
  double wall_time = 0.0;             ///< [s]
};

/// Runs `work(task)` for every task on min(jobs, tasks) worker processes. `work` runs in a
/// worker (its exceptions are caught there and reported as "error: <message>"); its returned
/// line (no newline) is passed to `done(task, line)` in the parent, in completion order.
/// `tick(elapsed_seconds)` is called in the parent about every `tick_period` seconds and after
/// each task. On SIGINT / SIGTERM the workers are stopped and the run returns interrupted.
PoolRun runInWorkers(const std::vector<int>& tasks, int jobs,
                     const std::function<std::string(int task)>& work,
                     const std::function<void(int task, const std::string& line)>& done,
                     const std::function<void(double elapsed)>& tick, double tick_period = 1.0);

/// Cores this process may use (sched_getaffinity), at least 1.
int availableCores() noexcept;

}  // namespace exorehab::campaign
