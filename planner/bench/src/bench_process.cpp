// Runs child processes in parallel with a wall-clock watchdog (posix_spawn + wait4 polling).
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "omniplan/bench/bench.hpp"

extern char** environ;

namespace omniplan::bench {
namespace {

using Clock = std::chrono::steady_clock;

constexpr std::size_t kErrTailBytes = 4096;

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string tailLines(const std::string& text, std::size_t max_bytes) {
  if (text.size() <= max_bytes) return text;
  std::string tail = text.substr(text.size() - max_bytes);
  const auto newline = tail.find('\n');
  return newline == std::string::npos ? tail : tail.substr(newline + 1);
}

// A temporary file opened for writing, close-on-exec (so other children do not inherit it).
struct TempFile {
  std::string path;
  int fd = -1;
  TempFile() {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "omniplan_bench_XXXXXX").string();
    fd = ::mkostemp(pattern.data(), O_CLOEXEC);
    if (fd < 0)
      throw std::runtime_error("cannot create a temporary file: " +
                               std::string(std::strerror(errno)));
    path = pattern;
  }
  void close() {
    if (fd >= 0) ::close(fd);
    fd = -1;
  }
  ~TempFile() {
    close();
    if (!path.empty()) ::unlink(path.c_str());
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
};

struct Running {
  std::size_t job = 0;
  pid_t pid = -1;
  Clock::time_point start;
  std::unique_ptr<TempFile> out, err;
  bool timed_out = false;
};

std::vector<std::string> childEnvironment(const std::vector<std::string>& overrides) {
  std::map<std::string, std::string> by_name;
  std::vector<std::string> order;
  auto put = [&](const std::string& entry) {
    const std::string name = entry.substr(0, entry.find('='));
    if (!by_name.count(name)) order.push_back(name);
    by_name[name] = entry;
  };
  for (char** e = environ; e && *e; ++e) put(*e);
  for (const auto& entry : overrides) put(entry);
  std::vector<std::string> result;
  for (const auto& name : order) result.push_back(by_name[name]);
  return result;
}

std::vector<char*> pointers(std::vector<std::string>& strings) {
  std::vector<char*> p;
  for (auto& s : strings) p.push_back(s.data());
  p.push_back(nullptr);
  return p;
}

// Starts a job; on failure returns a Running with pid −1 and the reason in `error`.
Running start(std::size_t index, const ProcessJob& job, std::vector<std::string>& environment,
              std::string& error) {
  Running r;
  r.job = index;
  r.out = std::make_unique<TempFile>();
  r.err = std::make_unique<TempFile>();
  if (job.argv.empty()) {
    error = "empty command";
    return r;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, r.out->fd, 1);
  posix_spawn_file_actions_adddup2(&actions, r.err->fd, 2);
  std::vector<std::string> argv = job.argv;
  auto argv_p = pointers(argv);
  auto env_p = pointers(environment);
  r.start = Clock::now();
  const int rc =
      ::posix_spawn(&r.pid, argv[0].c_str(), &actions, nullptr, argv_p.data(), env_p.data());
  posix_spawn_file_actions_destroy(&actions);
  r.out->close();
  r.err->close();
  if (rc != 0) {
    r.pid = -1;
    error = "cannot run " + argv[0] + ": " + std::strerror(rc);
  }
  return r;
}

ProcessResult finish(Running& r, int status, const rusage& usage) {
  ProcessResult result;
  result.started = true;
  result.timed_out = r.timed_out;
  result.wall_time = std::chrono::duration<double>(Clock::now() - r.start).count();
  result.max_rss_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;  // Linux: kB
  if (WIFEXITED(status)) result.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) result.signal = WTERMSIG(status);
  result.out = readFile(r.out->path);
  result.err_tail = tailLines(readFile(r.err->path), kErrTailBytes);
  return result;
}

// Kills and reaps whatever is still running when the loop is left by an exception.
struct KillOnExit {
  std::vector<Running>& running;
  ~KillOnExit() {
    for (auto& r : running) {
      if (r.pid <= 0) continue;
      ::kill(r.pid, SIGKILL);
      int status = 0;
      ::waitpid(r.pid, &status, 0);
    }
  }
};

}  // namespace

void runProcesses(const std::vector<ProcessJob>& jobs, int parallel,
                  const std::function<void(std::size_t, const ProcessResult&)>& on_done,
                  const std::vector<std::string>& environment) {
  if (parallel < 1) parallel = 1;
  std::vector<std::string> env = childEnvironment(environment);
  std::vector<Running> running;
  KillOnExit guard{running};
  std::size_t next = 0;
  while (next < jobs.size() || !running.empty()) {
    while (running.size() < static_cast<std::size_t>(parallel) && next < jobs.size()) {
      std::string error;
      const std::size_t index = next++;
      Running r = start(index, jobs[index], env, error);
      if (r.pid < 0) {
        ProcessResult failed;
        failed.error = error;
        if (on_done) on_done(index, failed);
        continue;
      }
      running.push_back(std::move(r));
    }
    bool reaped = false;
    for (std::size_t i = 0; i < running.size();) {
      Running& r = running[i];
      int status = 0;
      rusage usage{};
      const pid_t p = ::wait4(r.pid, &status, WNOHANG, &usage);
      if (p == r.pid || (p < 0 && errno == ECHILD)) {
        if (p < 0) status = 0xff00;  // lost: report exit code 255
        r.pid = -1;
        const ProcessResult result = finish(r, status, usage);
        const std::size_t job = r.job;
        running.erase(running.begin() + static_cast<std::ptrdiff_t>(i));
        reaped = true;
        if (on_done) on_done(job, result);
        continue;
      }
      const double timeout = jobs[r.job].timeout;
      if (!r.timed_out && timeout > 0 &&
          std::chrono::duration<double>(Clock::now() - r.start).count() > timeout) {
        ::kill(r.pid, SIGKILL);
        r.timed_out = true;
      }
      ++i;
    }
    if (!reaped) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

}  // namespace omniplan::bench
