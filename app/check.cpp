// `trajopt check SCENARIO [--set K=V]...`: validate and print the fully resolved scenario as YAML.
#include <fmt/format.h>

#include <cstdio>

#include "commands.hpp"
#include "scenario/emit.hpp"
#include "scenario/load.hpp"

namespace trajopt::app {

int run_check(const CommonOptions& o) {
  try {
    const auto s = scenario::load_scenario(o.scenario, o.sets);
    fmt::print("{}", scenario::to_yaml(s));
    return exit_ok;
  } catch (const scenario::ScenarioError& e) {
    fmt::print(stderr, "trajopt check: {}\n", e.what());
    return exit_usage;
  }
}

}  // namespace trajopt::app
