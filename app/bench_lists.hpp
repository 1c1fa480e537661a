#pragma once
// The list options of `trajopt bench` (--integrators, --orders, --tolerances, --steps; docs/cli.md)
// as the typed grid that mission::bench_settings() expands.
#include <stdexcept>
#include <string>
#include <vector>

#include "mission/bench.hpp"

namespace trajopt::app {

// An invalid item (unknown integrator, tolerance ≤ 0, order < 1, ...): the message names the
// option and the item. Usage error → exit 2, nothing written.
class BenchListError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// Each list as given (comma-separated on the command line, split by CLI11); empty lists stay
// empty (mission::BenchGrid's defaults).
mission::BenchGrid parse_bench_lists(const std::vector<std::string>& integrators, const std::vector<std::string>& orders,
                                     const std::vector<std::string>& tolerances, const std::vector<std::string>& steps);

}  // namespace trajopt::app
