#pragma once
// The whole content of a file as a string (empty if it cannot be read): test helper for output
// files written by the real binary.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace trajopt::testing {

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace trajopt::testing
