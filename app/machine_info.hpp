#pragma once
// The machine a benchmark ran on, for summary.csv (docs/performance.md names it with every table).
#include <string>

namespace trajopt::app {

struct MachineInfo {
  unsigned nproc = 0;     // hardware threads
  std::string cpu_model;  // /proc/cpuinfo "model name" (or "unknown")
};

MachineInfo machine_info();

}  // namespace trajopt::app
