#pragma once
// The tables of SCHEMA.md generated from the options rows (core/options.hpp): each stands between
// "<!-- generated from <source>" and "<!-- end generated -->"; tests/scenario/schema_section_test.cpp
// checks that the committed file holds the current text.
#include <string>
#include <vector>

namespace trajopt::scenario {

struct SchemaTable {
  std::string source;  // the header that holds the rows, as named in the begin marker
  std::string text;    // the Markdown table
};

std::vector<SchemaTable> option_schema_tables();

}  // namespace trajopt::scenario
