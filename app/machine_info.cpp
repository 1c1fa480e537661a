#include "machine_info.hpp"

#include <fstream>
#include <string_view>
#include <thread>

namespace trajopt::app {

MachineInfo machine_info() {
  MachineInfo m;
  m.nproc = std::thread::hardware_concurrency();
  m.cpu_model = "unknown";
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) != 0) continue;
    if (const auto colon = line.find(':'); colon != std::string::npos) {
      const std::string_view v = std::string_view(line).substr(colon + 1);
      const auto b = v.find_first_not_of(" \t");
      m.cpu_model = b == std::string_view::npos ? "" : std::string(v.substr(b, v.find_last_not_of(" \t") - b + 1));
    }
    break;
  }
  return m;
}

}  // namespace trajopt::app
