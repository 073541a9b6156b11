#include "exorehab/campaign/worker_pool.hpp"

#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <map>
#include <stdexcept>

namespace exorehab::campaign {
namespace {

volatile sig_atomic_t g_stop_signal = 0;

void onStopSignal(int signal) {
  g_stop_signal = signal;
}

// The lines a worker writes are shorter than PIPE_BUF, so writes from several workers into one
// pipe never interleave.
constexpr std::size_t kMaxLine = 512;
constexpr int kPollMilliseconds = 200;

void writeAll(int fd, const std::string& text) {
  std::size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = ::write(fd, text.data() + written, text.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;
    written += static_cast<std::size_t>(n);
  }
}

[[noreturn]] void workerMain(pid_t parent, int out, std::atomic<int>* next,
                             const std::vector<int>& tasks,
                             const std::function<std::string(int)>& work) {
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != parent) ::_exit(1);  // the parent died before prctl
  ::signal(SIGINT, SIG_DFL);
  ::signal(SIGTERM, SIG_DFL);
  for (;;) {
    const int k = next->fetch_add(1);
    if (k >= static_cast<int>(tasks.size())) break;
    const int task = tasks[static_cast<std::size_t>(k)];
    writeAll(out, "start " + std::to_string(task) + "\n");
    std::string line;
    try {
      line = work(task);
    } catch (const std::exception& e) {
      line = std::string("error: ") + e.what();
    }
    for (char& c : line) c = c == '\n' ? ' ' : c;
    if (line.size() > kMaxLine) line.resize(kMaxLine);
    writeAll(out, "done " + std::to_string(task) + " " + line + "\n");
  }
  ::close(out);
  ::_exit(0);
}

// Splits complete lines out of `buffer`.
std::vector<std::string> takeLines(std::string& buffer) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  for (std::size_t end; (end = buffer.find('\n', start)) != std::string::npos; start = end + 1) {
    lines.push_back(buffer.substr(start, end - start));
  }
  buffer.erase(0, start);
  return lines;
}

double childrenCpuTime() {
  rusage usage{};
  ::getrusage(RUSAGE_CHILDREN, &usage);
  const auto seconds = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_usec) * 1e-6;
  };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

struct SignalGuard {
  struct sigaction old_int {
  }, old_term{};
  SignalGuard() {
    g_stop_signal = 0;
    struct sigaction action {};
    action.sa_handler = onStopSignal;
    sigemptyset(&action.sa_mask);
    ::sigaction(SIGINT, &action, &old_int);
    ::sigaction(SIGTERM, &action, &old_term);
  }
  ~SignalGuard() {
    ::sigaction(SIGINT, &old_int, nullptr);
    ::sigaction(SIGTERM, &old_term, nullptr);
  }
};

}  // namespace

int availableCores() noexcept {
  cpu_set_t set;
  if (::sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
  return 1;
}

PoolRun runInWorkers(const std::vector<int>& tasks, int jobs,
                     const std::function<std::string(int)>& work,
                     const std::function<void(int, const std::string&)>& done,
                     const std::function<void(double)>& tick, double tick_period) {
  PoolRun run;
  if (tasks.empty()) return run;
  if (jobs < 1) throw std::invalid_argument("--jobs: expected at least 1 worker");
  const auto start = std::chrono::steady_clock::now();
  const auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  void* shared = ::mmap(nullptr, sizeof(std::atomic<int>), PROT_READ | PROT_WRITE,
                        MAP_SHARED | MAP_ANONYMOUS, -1, 0);
  if (shared == MAP_FAILED) throw std::runtime_error("campaign: cannot map the task counter");
  auto* next = new (shared) std::atomic<int>(0);
  int pipe_fds[2];
  if (::pipe(pipe_fds) != 0) throw std::runtime_error("campaign: cannot open a pipe");
  const double cpu_before = childrenCpuTime();
  SignalGuard guard;
  std::map<pid_t, int> running;  // worker -> its current task (-1 between tasks)
  const int workers = std::min<int>(jobs, static_cast<int>(tasks.size()));
  const pid_t parent = ::getpid();
  for (int w = 0; w < workers; ++w) {
    const pid_t pid = ::fork();
    if (pid < 0) throw std::runtime_error("campaign: fork failed: " + std::string(strerror(errno)));
    if (pid == 0) {
      ::close(pipe_fds[0]);
      workerMain(parent, pipe_fds[1], next, tasks, work);
    }
    running[pid] = -1;
  }
  ::close(pipe_fds[1]);
  std::map<int, pid_t> started;  // task -> nothing useful but its start, for crash reports
  std::string buffer;
  double last_tick = -tick_period;
  for (bool open = true; open;) {
    if (g_stop_signal != 0) {
      run.interrupted = true;
      run.signal = g_stop_signal;
      for (const auto& [pid, task] : running) ::kill(pid, SIGKILL);
      break;
    }
    pollfd fd{pipe_fds[0], POLLIN, 0};
    const int ready = ::poll(&fd, 1, kPollMilliseconds);
    if (ready > 0) {
      char chunk[4096];
      const ssize_t n = ::read(pipe_fds[0], chunk, sizeof chunk);
      if (n == 0) open = false;
      if (n > 0) buffer.append(chunk, static_cast<std::size_t>(n));
      for (const std::string& line : takeLines(buffer)) {
        const std::size_t space = line.find(' ', 5);
        if (line.rfind("start ", 0) == 0) {
          started[std::stoi(line.substr(6))] = 0;
        } else if (line.rfind("done ", 0) == 0) {
          const int task = std::stoi(line.substr(5, space - 5));
          started.erase(task);
          done(task, space == std::string::npos ? "" : line.substr(space + 1));
          if (tick) tick(elapsed());
        }
      }
    }
    if (tick && elapsed() - last_tick >= tick_period) {
      last_tick = elapsed();
      tick(last_tick);
    }
  }
  ::close(pipe_fds[0]);
  for (const auto& [pid, task] : running) {
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    if (!run.interrupted && !(WIFEXITED(status) && WEXITSTATUS(status) == 0)) {
      std::string what = WIFSIGNALED(status) ? "signal " + std::to_string(WTERMSIG(status))
                                             : "exit " + std::to_string(WEXITSTATUS(status));
      run.failures.push_back("a worker died (" + what + ")");
    }
  }
  for (const auto& [task, unused] : started) {
    if (!run.interrupted)
      run.failures.push_back("task " + std::to_string(task) + " never finished");
  }
  ::munmap(shared, sizeof(std::atomic<int>));
  run.cpu_time = childrenCpuTime() - cpu_before;
  run.wall_time = elapsed();
  return run;
}

}  // namespace exorehab::campaign
