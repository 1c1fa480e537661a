#pragma once
// Temporary directories for scenario tests (each test writes its own files); running the binary.
#include <sys/wait.h>

#include <atomic>
#include <cstdlib>
#include <set>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "support/slurp.hpp"

namespace trajopt::scenario::testing {

class TempDir {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    std::random_device rd;
    dir_ = std::filesystem::temp_directory_path() /
           ("trajopt_scenario_" + std::to_string(rd()) + "_" + std::to_string(counter++));
    std::filesystem::create_directories(dir_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write(const std::string& name, const std::string& content) const {
    const auto p = dir_ / name;
    std::filesystem::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << content;
    return p.string();
  }
  const std::filesystem::path& dir() const { return dir_; }

 private:
  std::filesystem::path dir_;
};

struct CliRun {
  int code = -1;
  std::string out, err;
};

// Runs trajopt with `args` in `cwd`; stdout/stderr go to files outside it.
inline CliRun run_in(const std::filesystem::path& cwd, const std::string& args, const TempDir& logs) {
  const std::string out = logs.path("stdout.txt"), err = logs.path("stderr.txt");
  const std::string cmd = "cd '" + cwd.string() + "' && " + std::string(TRAJOPT_EXE) + " " + args + " > '" + out +
                          "' 2> '" + err + "'";
  const int rc = std::system(cmd.c_str());
  CliRun r;
  r.code = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  r.out = trajopt::testing::slurp(out);
  r.err = trajopt::testing::slurp(err);
  return r;
}

inline std::set<std::string> listing(const std::filesystem::path& dir) {
  std::set<std::string> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
    files.insert(std::filesystem::relative(e.path(), dir).string());
  return files;
}

}  // namespace trajopt::scenario::testing
