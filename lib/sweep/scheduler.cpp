#include "sweep/scheduler.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <thread>

extern char** environ;

namespace trajopt::sweep {

namespace {

double now_s() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

struct Running {
  const Job* job = nullptr;
  pid_t pid = -1;
  double start_s = 0, term_s = 0;
  bool timed_out = false, stopped = false, killed = false;
};

// posix_spawn (no fork of a possibly multi-threaded or MPI process): own process group, default
// signal dispositions, stdout and stderr into the log. Returns -1 (and writes why into the log).
pid_t spawn(const Job& job) {
  std::error_code ec;
  std::filesystem::create_directories(job.log.parent_path(), ec);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, job.log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawnattr_t at;
  posix_spawnattr_init(&at);
  sigset_t def, none;
  sigemptyset(&def);
  for (int s : {SIGINT, SIGTERM, SIGPIPE, SIGCHLD}) sigaddset(&def, s);
  sigemptyset(&none);
  posix_spawnattr_setsigdefault(&at, &def);
  posix_spawnattr_setsigmask(&at, &none);
  posix_spawnattr_setpgroup(&at, 0);
  posix_spawnattr_setflags(&at, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);
  std::vector<char*> argv;
  for (const auto& a : job.argv) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &fa, &at, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&at);
  if (rc != 0) {
    if (FILE* f = std::fopen(job.log.c_str(), "a")) {
      std::fprintf(f, "trajopt sweep: cannot start %s: %s\n", argv[0], std::strerror(rc));
      std::fclose(f);
    }
    return -1;
  }
  return pid;
}

}  // namespace

std::string self_executable() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("/proc/self/exe") : p.string();
}

std::size_t run_jobs(const std::vector<Job>& jobs, const SchedulerOptions& o) {
  std::vector<Running> running;
  std::size_t next = 0, ended = 0;
  bool forwarded = false;
  const std::size_t width = static_cast<std::size_t>(std::max(1, o.jobs));
  auto stopping = [&] { return o.stop && o.stop->load(std::memory_order_relaxed); };
  while ((next < jobs.size() && !stopping()) || !running.empty()) {
    while (!stopping() && running.size() < width && next < jobs.size()) {
      const Job& job = jobs[next++];
      if (o.on_start) o.on_start(job);
      Running r{&job, spawn(job), now_s()};
      if (r.pid < 0) {
        ProcessEnd end;
        end.exit_code = 127;
        ++ended;
        if (o.on_end) o.on_end(job, end);
        continue;
      }
      running.push_back(r);
    }
    const double t = now_s();
    if (stopping() && !forwarded) {
      forwarded = true;
      for (Running& r : running) {
        r.stopped = true;
        r.term_s = t;
        ::kill(-r.pid, SIGINT);
      }
    }
    for (Running& r : running) {
      if (!r.timed_out && !r.stopped && o.timeout_s > 0 && t - r.start_s > o.timeout_s) {
        r.timed_out = true;
        r.term_s = t;
        ::kill(-r.pid, SIGTERM);
      }
      if ((r.timed_out || r.stopped) && !r.killed && t - r.term_s > o.kill_grace_s) {
        r.killed = true;
        ::kill(-r.pid, SIGKILL);
      }
    }
    bool any = false;
    for (auto it = running.begin(); it != running.end();) {
      int st = 0;
      const pid_t w = ::waitpid(it->pid, &st, WNOHANG);
      if (w == 0 || (w < 0 && errno == EINTR)) { ++it; continue; }
      ProcessEnd end;
      end.wall_s = now_s() - it->start_s;
      end.timed_out = it->timed_out;
      end.stopped = it->stopped;
      if (w > 0 && WIFEXITED(st)) end.exit_code = WEXITSTATUS(st);
      else if (w > 0 && WIFSIGNALED(st)) end.signal = WTERMSIG(st);
      else end.exit_code = 127;
      ::kill(-it->pid, SIGKILL);  // anything the case left behind in its group
      const Job& job = *it->job;
      it = running.erase(it);
      ++ended;
      any = true;
      if (o.on_end) o.on_end(job, end);
    }
    if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return ended;
}

}  // namespace trajopt::sweep
