// Subcommands whose layers are still being built. Each says so and exits 2 (nothing written).
#include <fmt/format.h>

#include <cstdio>

#include "commands.hpp"

namespace trajopt::app {
namespace {
int pending(const char* what) {
  fmt::print(stderr, "trajopt {}: not available in this build yet\n", what);
  return exit_usage;
}
}  // namespace
int run_bench(const BenchOptions&) { return pending("bench"); }
}  // namespace trajopt::app
