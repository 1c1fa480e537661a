#pragma once
// SIGINT/SIGTERM for the commands that run long (run, propagate, bench): while a StopSignals
// object lives, either signal raises stop_flag() instead of killing the process; the work polls
// it, stops early, and the command writes what it has with status `interrupted` and exits 130
// The previous handlers come back when the object goes.
#include <signal.h>

#include <atomic>

namespace trajopt::app {

// Raised by SIGINT/SIGTERM (a lock-free atomic store is async-signal-safe).
const std::atomic<bool>& stop_flag();

class StopSignals {
 public:
  StopSignals();  // clears the flag, installs the handler
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  bool requested() const { return stop_flag().load(std::memory_order_relaxed); }

 private:
  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
};

}  // namespace trajopt::app
