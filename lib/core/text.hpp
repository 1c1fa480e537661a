#pragma once
// Blank trimming shared by the scenario readers, the CSV reader and the command line.
#include <string>
#include <string_view>

namespace trajopt {

// s without its leading and trailing blanks (by default space, tab and carriage return).
inline std::string_view trim_view(std::string_view s, std::string_view blanks = " \t\r") {
  const auto b = s.find_first_not_of(blanks);
  if (b == std::string_view::npos) return {};
  return s.substr(b, s.find_last_not_of(blanks) - b + 1);
}
inline std::string trim(std::string_view s, std::string_view blanks = " \t\r") { return std::string(trim_view(s, blanks)); }

}  // namespace trajopt
