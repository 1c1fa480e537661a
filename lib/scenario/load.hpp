#pragma once
// Scenario loading: file (YAML, or INI if it ends in .ini) → includes → --set → validation.
#include <string>
#include <vector>

#include "scenario/error.hpp"
#include "scenario/scenario.hpp"

namespace trajopt::scenario {

// Loads, merges includes, applies the "a.b.c=value" overrides in order, validates and returns
// the fully resolved Scenario. Throws ScenarioError (nothing else) for any invalid input;
// relative CSV paths given with --set resolve against the scenario file's directory.
Scenario load_scenario(const std::string& path, const std::vector<std::string>& set_overrides = {});

// The same from an already merged tree (used by tests and by load_scenario).
struct Node;
Scenario scenario_from_tree(const Node& root);

}  // namespace trajopt::scenario
