#pragma once
// Bounds on what a scenario may contain, so that no input — a typo, a binary file, a device, an
// alias bomb — can hang the loader or exhaust memory (SCHEMA.md "Limits"). Exceeding one is
// invalid input naming the file and line like any other.
#include <cstddef>

namespace trajopt::scenario::limits {

// Size of a scenario, include, CSV table or --params file (bytes).
inline constexpr std::size_t max_file_bytes = std::size_t{16} << 20;
// One INI line (bytes).
inline constexpr std::size_t max_line_bytes = std::size_t{1} << 20;
// Values (scalars, lists, mappings) of one parsed text after YAML aliases are expanded.
inline constexpr std::size_t max_nodes = 200'000;
// Nesting levels: YAML collections inside each other, components of a dotted key.
inline constexpr std::size_t max_depth = 64;

// Included files loaded for one scenario (the same file included twice counts twice).
inline constexpr std::size_t max_includes = 256;

}  // namespace trajopt::scenario::limits
