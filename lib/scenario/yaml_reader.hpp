#pragma once
// YAML text → scenario Nodes through yaml-cpp's event parser (internal to lib/scenario).
// Bounded and total: every input either parses or throws ScenarioError, in time and memory
// proportional to its size — aliases are expanded within limits::max_nodes, nesting within
// limits::max_depth, an alias of its own anchor is an error, and a token the parser cannot place
// (yaml-cpp 0.7 then emits an endless stream of empty documents without consuming it, e.g. a stray
// ',' at the top level) is a syntax error at that token.
#include <string_view>
#include <vector>

#include "scenario/tree.hpp"

namespace trajopt::scenario {

// Every document of `text`; positions are base.file / base.dir and the line in `text`.
std::vector<Node> parse_yaml_documents(std::string_view text, const SourcePos& base);

}  // namespace trajopt::scenario
