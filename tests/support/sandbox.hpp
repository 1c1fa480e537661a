#pragma once
// A temporary folder for tests that drive the real binary (TRAJOPT_EXE): files written into it,
// commands run with stdout and stderr captured; removed with everything in it at the end.
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "support/slurp.hpp"

namespace trajopt::testing {

struct CommandResult {
  int code = -1;  // exit status (-1: killed by a signal)
  std::string out, err;
};

class Sandbox {
 public:
  Sandbox() {
    static std::atomic<int> n{0};
    dir_ = std::filesystem::temp_directory_path() /
           ("trajopt_test_" + std::to_string(::getpid()) + "_" + std::to_string(n++));
    std::filesystem::create_directories(dir_);
  }
  ~Sandbox() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  Sandbox(const Sandbox&) = delete;
  Sandbox& operator=(const Sandbox&) = delete;

  std::filesystem::path path(const std::string& n) const { return dir_ / n; }
  std::string write(const std::string& n, const std::string& text) const {
    std::ofstream(dir_ / n, std::ios::binary) << text;
    return (dir_ / n).string();
  }
  // A shell command line.
  CommandResult sh(const std::string& cmd) const {
    const std::string out = (dir_ / "stdout.txt").string(), err = (dir_ / "stderr.txt").string();
    const int rc = std::system((cmd + " > " + out + " 2> " + err).c_str());
    return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, slurp(out), slurp(err)};
  }
  // The trajopt binary with these arguments.
  CommandResult run(const std::string& args) const { return sh(std::string(TRAJOPT_EXE) + " " + args); }
  static std::string slurp(const std::filesystem::path& p) { return trajopt::testing::slurp(p); }

 private:
  std::filesystem::path dir_;
};

}  // namespace trajopt::testing
