#pragma once
// The fully resolved scenario as YAML: deterministic (fixed key order), every default written
// out, doubles in shortest round-trip form, so load(to_yaml(s)) == s.
#include <string>

#include "scenario/scenario.hpp"

namespace trajopt::scenario {

std::string to_yaml(const Scenario& s);

}  // namespace trajopt::scenario
