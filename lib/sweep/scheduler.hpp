#pragma once
// Runs a sweep's cases as child processes, at most `jobs` at a time, in case order. A child is
// its own process group (a crash, a hang or a kill stays in the case); after case_timeout_s it
// gets SIGTERM (it writes what it has), SIGKILL if still alive 5 s later. When the stop flag
// rises, no new case starts and the running ones get SIGINT.
#include <atomic>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "sweep/records.hpp"

namespace trajopt::sweep {

struct Job {
  std::size_t index = 0;                 // the case
  std::vector<std::string> argv;         // argv[0] is the program
  std::filesystem::path log;             // stdout and stderr of the child
};

struct SchedulerOptions {
  int jobs = 1;
  double timeout_s = 0;                  // 0: no limit
  double kill_grace_s = 5;
  const std::atomic<bool>* stop = nullptr;
  std::function<void(const Job&)> on_start;
  std::function<void(const Job&, const ProcessEnd&)> on_end;  // called in the scheduling thread
};

// Returns the number of jobs that ran to an end (each reported through on_end).
std::size_t run_jobs(const std::vector<Job>& jobs, const SchedulerOptions& o);

// The running executable (/proc/self/exe), for children that are the same program.
std::string self_executable();

}  // namespace trajopt::sweep
